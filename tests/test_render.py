"""fastgym's Blackjack picture (`_core.render_blackjack`) against Gymnasium's own frames.

The drawing is fastgym's own (font, cards, suits), so the frames cannot match pixel for
pixel; what must match is the structure: the same felt, the cards and the text in the same
places. The comparison runs on states Gymnasium itself deals, rendered by both.
"""

import os

import numpy as np
import pytest

from fastgym import _core

gym = pytest.importorskip("gymnasium")
pytest.importorskip("pygame")

HEIGHT, WIDTH = 376, 384
FELT = np.array([196, 216, 158], dtype=np.uint8)
# Gymnasium's face-up card: top-left (96, 72), 80 x 112.
FACE_UP = (slice(72, 72 + 112), slice(96, 96 + 80))
DOWNSAMPLE = 8
# Mean absolute difference, in grey levels, of the two frames downsampled 8x. The two
# drawings differ in their fonts and card details, which costs about 5-6.5 levels on the
# states below; a frame without cards or text (plain felt) is 9 or more away, and one with
# the right parts in the wrong places (upside down, or the cards swapped) 13 or more.
# Between the two sits the threshold; `test_threshold_rejects_broken_frames` checks that
# these broken frames do fail it.
MAX_MEAN_ABS_DIFF = 8.0
# (seed, hits): states dealt at reset, and a few after the player hits once.
STATES = [(seed, 0) for seed in range(6)] + [(seed, 1) for seed in range(6, 9)]
OUT_PNG = "/tmp/blackjack_compare.png"


def gray(frame):
    return frame.astype(np.float64) @ np.array([0.299, 0.587, 0.114])


def downsampled(frame, k=DOWNSAMPLE):
    g = gray(frame)
    h, w = g.shape[0] // k * k, g.shape[1] // k * k
    return g[:h, :w].reshape(h // k, k, w // k, k).mean(axis=(1, 3))


def mean_abs_diff(a, b):
    return float(np.abs(downsampled(a) - downsampled(b)).mean())


def felt_share(frame):
    return float((frame == FELT).all(axis=-1).mean())


def light_share(frame):
    return float((gray(frame[FACE_UP]) >= 200).mean())


def hand_value(cards):
    """The player's sum and usable ace, as Blackjack scores a hand."""
    total = sum(cards)
    usable = 1 in cards and total + 10 <= 21
    return (total + 10 if usable else total), usable


def gymnasium_state(seed, hits=0):
    """Gymnasium's frame for a dealt state, and the arguments that draw it in fastgym."""
    env = gym.make("Blackjack-v1", render_mode="rgb_array")
    obs, _ = env.reset(seed=seed)
    for _ in range(hits):
        obs, _, terminated, _, _ = env.step(1)
        if terminated:
            break
    u = env.unwrapped
    player_sum, usable_ace = hand_value(u.player)
    args = (player_sum, int(u.dealer[0]), usable_ace, u.dealer_top_card_value_str + u.dealer_top_card_suit)
    assert args[:3] == (int(obs[0]), int(obs[1]), bool(obs[2]))
    frame = env.render()
    env.close()
    return frame, args


@pytest.fixture(scope="module")
def pairs():
    """(Gymnasium's frame, fastgym's frame, arguments) for states dealt from several seeds,
    with at least one usable ace among them."""
    out = []
    for seed, hits in STATES:
        theirs, args = gymnasium_state(seed, hits)
        out.append((theirs, _core.render_blackjack(*args), args))
    seed = 0
    while not any(args[2] for _, _, args in out):
        theirs, args = gymnasium_state(100 + seed)
        if args[2]:
            out.append((theirs, _core.render_blackjack(*args), args))
        seed += 1
    return out


def test_shape_and_dtype():
    frame = _core.render_blackjack(15, 10, True, "KS")
    assert isinstance(frame, np.ndarray)
    assert frame.shape == (HEIGHT, WIDTH, 3)
    assert frame.dtype == np.uint8
    assert frame.flags.c_contiguous


def test_every_card_name_gymnasium_uses_draws():
    for rank in "A23456789JQK":
        for suit in "CDHS":
            frame = _core.render_blackjack(20, 10, False, rank + suit)
            assert frame.shape == (HEIGHT, WIDTH, 3)


@pytest.mark.parametrize("bad", ["", "K", "10H", "TH", "KX", "ks", "KSS", "1S", "🂡"])
def test_bad_card_name_raises_value_error(bad):
    with pytest.raises(ValueError, match="dealer_card") as info:
        _core.render_blackjack(15, 10, False, bad)
    assert repr(bad) in str(info.value) or f'"{bad}"' in str(info.value)
    assert "rank" in str(info.value) and "suit" in str(info.value)


@pytest.mark.parametrize("args", [(256, 10, False, "KS"), (15, -1, False, "KS")])
def test_out_of_range_numbers_raise(args):
    with pytest.raises(OverflowError):
        _core.render_blackjack(*args)


def test_deterministic_and_state_dependent():
    a = _core.render_blackjack(14, 4, False, "4C")
    assert np.array_equal(a, _core.render_blackjack(14, 4, False, "4C"))
    assert not np.array_equal(a, _core.render_blackjack(15, 4, False, "4C"))
    assert not np.array_equal(a, _core.render_blackjack(14, 5, False, "4C"))
    assert not np.array_equal(a, _core.render_blackjack(14, 4, True, "4C"))
    assert not np.array_equal(a, _core.render_blackjack(14, 4, False, "4S"))


def test_felt_share_matches_gymnasium(pairs):
    for theirs, ours, args in pairs:
        assert abs(felt_share(theirs) - felt_share(ours)) < 0.10, args


def test_face_up_card_is_light_in_both(pairs):
    for theirs, ours, args in pairs:
        assert light_share(theirs) > 0.6, args
        assert light_share(ours) > 0.6, args


def test_downsampled_frames_are_close(pairs):
    for theirs, ours, args in pairs:
        assert mean_abs_diff(theirs, ours) < MAX_MEAN_ABS_DIFF, args


def test_threshold_rejects_broken_frames(pairs):
    for theirs, ours, args in pairs:
        blank = np.broadcast_to(FELT, ours.shape)
        swapped = ours.copy()
        swapped[:, 96:176], swapped[:, 208:288] = ours[:, 208:288], ours[:, 96:176]
        for broken in (blank, ours[::-1], swapped):
            assert mean_abs_diff(theirs, broken) > MAX_MEAN_ABS_DIFF, args


def test_save_side_by_side(pairs):
    pygame = pytest.importorskip("pygame")
    theirs, ours, _ = next(p for p in pairs if p[2][2])
    gap = np.full((HEIGHT, 8, 3), 255, dtype=np.uint8)
    side_by_side = np.ascontiguousarray(np.concatenate([theirs, gap, ours], axis=1))
    surface = pygame.surfarray.make_surface(side_by_side.transpose(1, 0, 2))
    pygame.image.save(surface, OUT_PNG)
    assert os.path.getsize(OUT_PNG) > 0
