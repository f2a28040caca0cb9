"""Every ``rgb_array`` frame against Gymnasium 1.4's, pixel for pixel.

fastgym's env and Gymnasium's are driven through the same long random episodes (the same
seeds, the same actions, resets when an episode ends) and every frame of every state is
compared with ``np.array_equal``. Where a frame differs, the failure says how many pixels
differ and where (the box holding them, the first of them and both colours there), so a
regression cannot hide behind a looser comparison.
"""

from __future__ import annotations

import os

import harness as h
import numpy as np
import pytest

import fastgym

gym = pytest.importorskip("gymnasium")
pytest.importorskip("pygame")

from gymnasium.envs.toy_text.frozen_lake import generate_random_map  # noqa: E402

# States per (env, keyword set, seed): resets start a new episode inside the same run (several
# episodes a seed, three seeds an entry; FASTGYM_RENDER_STEPS=1000 for a longer look).
STEPS = int(os.environ.get("FASTGYM_RENDER_STEPS", "60"))
SEEDS = (0, 1, 2)


def _taxi_heading(env) -> int:
    """The way Gymnasium's taxi faces in its next frame: its draw turns it to the last move
    (actions 0-3), and keeps it otherwise (pickup, drop-off, reset)."""
    return env.lastaction if env.lastaction in (0, 1, 2, 3) else env.taxi_orientation


def _taxi_turned(env, key) -> None:
    """What Gymnasium's taxi draw changes besides the picture: the heading it keeps."""
    env.taxi_orientation = key[1]


#: Gymnasium's envs whose frame is a function of a little of their state, by id prefix: the key
#: of that state, and what a draw changes in the env that the next draws read (or None). In
#: Gymnasium 1.4's source, FrozenLake's and CliffWalking's drawing reads only the agent's cell
#: ``s`` besides the map, fixed per env; Taxi's reads ``s`` (the taxi's cell, the passenger and
#: the destination) and the taxi's heading, which the draw itself turns to the last move and
#: keeps. ``drive`` has Gymnasium draw such a frame once per key (its pygame blits are most of
#: this module's time) and compares each of fastgym's frames, every step, against Gymnasium's
#: for that state (putting back what the skipped draw would have changed); the first repeated
#: key is drawn again by Gymnasium and must come out the same, which checks that nothing else
#: moves the picture. The frames drawn are kept for the module (DRAWN), so that the seeds of
#: one env and keywords share them.
FRAME_OF = {
    "FrozenLake": (lambda env: int(env.s), None),
    "CliffWalking": (lambda env: int(env.s), None),
    "Taxi": (lambda env: (int(env.s), _taxi_heading(env)), _taxi_turned),
}
DRAWN: dict[str, dict] = {}


def gymnasium_frames(env_id: str, theirs, kwargs: dict):
    """``frame()``: Gymnasium's frame of ``theirs``'s current state (see FRAME_OF)."""
    found = next((f for prefix, f in FRAME_OF.items() if env_id.startswith(prefix)), None)
    if found is None:
        return theirs.render
    key_of, drawn_changes = found
    drawn = DRAWN.setdefault(f"{env_id} {kwargs}", {})
    redrawn: list = []

    def frame():
        key = key_of(theirs.unwrapped)
        if key not in drawn:
            drawn[key] = theirs.render()
        elif not redrawn:  # (at each seed)
            redrawn.append(key)
            h.assert_same_frame(theirs.render(), drawn[key], f"Gymnasium's own frame, drawn again at {key}")
        elif drawn_changes is not None:
            drawn_changes(theirs.unwrapped, key)
        return drawn[key]

    return frame


def drive(env_id: str, kwargs: dict, seed: int, steps: int = STEPS, setup=None) -> int:
    """Steps fastgym's and Gymnasium's env through the same random episodes, comparing
    the frame of every state; returns how many frames were compared."""
    ours = fastgym.make(env_id, render_mode="rgb_array", **kwargs)
    theirs = gym.make(env_id, render_mode="rgb_array", **kwargs)
    their_frame = gymnasium_frames(env_id, theirs, kwargs)
    if setup is not None:
        setup(ours.unwrapped)
        setup(theirs.unwrapped)
    theirs.action_space.seed(seed)
    episode = 0
    ours.reset(seed=seed)
    theirs.reset(seed=seed)
    compared = 0
    for t in range(steps):
        context = f"{env_id} {kwargs} seed {seed}, step {t} (episode {episode})"
        h.assert_same_frame(ours.render(), their_frame(), context)
        compared += 1
        action = theirs.action_space.sample()
        _, _, term_o, trunc_o, _ = ours.step(action)
        _, _, term_t, trunc_t, _ = theirs.step(action)
        assert (term_o, trunc_o) == (term_t, trunc_t), context
        if term_t or trunc_t:
            h.assert_same_frame(ours.render(), their_frame(), context + ", last state")
            compared += 1
            episode += 1
            ours.reset(seed=seed * 1000 + episode)
            theirs.reset(seed=seed * 1000 + episode)
    ours.close()
    theirs.close()
    return compared


CLASSIC = [
    ("CartPole-v0", {}),
    ("CartPole-v1", {}),
    ("CartPole-v1", {"sutton_barto_reward": True}),
    ("MountainCar-v0", {}),
    ("MountainCarContinuous-v0", {}),
    ("Acrobot-v1", {}),
    ("Pendulum-v1", {}),
    ("Pendulum-v1", {"g": 9.81}),
]

TOY_TEXT = [
    ("FrozenLake-v1", {}),
    ("FrozenLake-v1", {"is_slippery": False}),
    ("FrozenLake-v1", {"map_name": "8x8"}),
    ("FrozenLake8x8-v1", {}),
    ("FrozenLake-v1", {"desc": ["SFH", "FFG"]}),
    ("FrozenLake-v1", {"desc": ["SFFFFFFFFH", "FFFFFFFFFG"]}),
    ("FrozenLake-v1", {"desc": generate_random_map(size=10, seed=3)}),
    ("FrozenLake-v1", {"desc": generate_random_map(size=11, seed=4), "is_slippery": False}),
    ("FrozenLake-v1", {"desc": generate_random_map(size=16, seed=5)}),
    ("FrozenLake-v1", {"desc": ["S" + "F" * 8 + "G"] * 3}),
    ("Taxi-v4", {}),
    ("Taxi-v4", {"is_rainy": True}),
    ("Taxi-v4", {"fickle_passenger": True}),
    ("CliffWalking-v1", {}),
    ("CliffWalking-v1", {"is_slippery": True}),
    ("CliffWalkingSlippery-v1", {}),
    ("Blackjack-v1", {}),
    ("Blackjack-v1", {"natural": True}),
    ("Blackjack-v1", {"sab": True}),
]


#: Entries whose frames are another entry's, state for state, for the same seed: they change only
#: a reward or a longer time limit than these episodes reach (CartPole-v0's 200 steps, the
#: Sutton & Barto reward, Blackjack's payouts: the same cards come), or name the same env by
#: another id. They run one seed, which shows that their id and keywords reach the same
#: drawing; the entry they repeat runs every seed.
SAME_FRAMES = [
    ("CartPole-v0", {}),
    ("CartPole-v1", {"sutton_barto_reward": True}),
    ("FrozenLake8x8-v1", {}),
    ("CliffWalkingSlippery-v1", {}),
    ("Blackjack-v1", {"natural": True}),
    ("Blackjack-v1", {"sab": True}),
]
EPISODES = [
    pytest.param(env_id, kwargs, seed, id=f"{env_id}-{kwargs}-{seed}")
    for env_id, kwargs in CLASSIC + TOY_TEXT
    for seed in (SEEDS[:1] if (env_id, kwargs) in SAME_FRAMES else SEEDS)
]


@pytest.mark.parametrize(("env_id", "kwargs", "seed"), EPISODES)
def test_frames_equal_gymnasiums_through_random_episodes(env_id, kwargs, seed):
    assert drive(env_id, kwargs, seed) >= STEPS


@pytest.mark.parametrize(
    ("env_id", "attrs"),
    [
        ("CartPole-v1", {"x_threshold": 3.0}),
        ("CartPole-v1", {"x_threshold": 1.5, "length": 0.9}),
        ("CartPole-v1", {"length": 0.25}),
    ],
)
def test_cartpole_frames_follow_its_changed_attributes(env_id, attrs):
    def setup(env):
        for name, value in attrs.items():
            setattr(env, name, value)

    assert drive(env_id, {}, 7, setup=setup) >= STEPS


def test_blackjack_frames_for_every_card_and_sum():
    """Every card Gymnasium can show face up, every dealer value and every player sum,
    with and without a usable ace, through the env's own ``render``."""
    theirs = gym.make("Blackjack-v1", render_mode="rgb_array").unwrapped
    ours = fastgym.make("Blackjack-v1", render_mode="rgb_array").unwrapped
    theirs.reset(seed=0)
    ours.reset(seed=0)
    core = ours._core  # the generic core's state fields, the hands Gymnasium's env keeps
    for rank, value in zip("A23456789JQK", [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 10, 10], strict=True):
        for suit in "CDHS":
            for player in ([2, 2], [1, 2], [1, 10], [10, 10, 10]):  # sums 4, soft 13, soft 21, 30
                theirs.dealer_top_card_value_str, theirs.dealer_top_card_suit = rank, suit
                theirs.dealer = [value, 5]
                theirs.player = player
                core.set("dealer", theirs.dealer)
                core.set("player", theirs.player)
                core.set("suit", suit)
                if value == 10:
                    core.set("face", rank)
                assert ours.dealer_top_card_value_str + ours.dealer_top_card_suit == rank + suit
                h.assert_same_frame(ours.render(), theirs.render(), f"{rank}{suit} {theirs._get_obs()}")


@pytest.mark.parametrize("seed", [0, 5])
def test_vector_cartpole_frames_equal_gymnasiums(seed):
    """The core batch's frames against Gymnasium's sync vector env (whose sub-envs it
    reproduces, seeds and autoresets included)."""
    n = 3
    ours = fastgym.make_vec("CartPole-v1", n, render_mode="rgb_array")
    theirs = gym.make_vec("CartPole-v1", n, vectorization_mode="sync", render_mode="rgb_array")
    ours.reset(seed=seed)
    theirs.reset(seed=seed)
    rng = np.random.default_rng(seed)
    for t in range(60):
        for k, (a, b) in enumerate(zip(ours.render(), theirs.render(), strict=True)):
            h.assert_same_frame(a, b, f"sub-env {k}, step {t}")
        actions = rng.integers(0, 2, size=n)
        ours.step(actions)
        theirs.step(actions)
    ours.close()
    theirs.close()


def test_hand_set_states_far_off_the_picture_clip_as_gymnasium():
    """States Gymnasium never reaches by stepping, far outside the track, still clip as
    pygame clips."""
    for x, theta in [(2.6, 0.3), (-2.55, -1.4), (2.45, 3.0), (-3.0, 0.0), (0.0, np.pi), (1.0, -2.9)]:
        ours = fastgym.make("CartPole-v1", render_mode="rgb_array").unwrapped
        theirs = gym.make("CartPole-v1", render_mode="rgb_array").unwrapped
        ours.reset(seed=0)
        theirs.reset(seed=0)
        state = np.array([x, 0.0, theta, 0.0])
        ours.state = state
        theirs.state = state
        h.assert_same_frame(ours.render(), theirs.render(), f"x={x}, theta={theta}")


def test_frame_difference_names_the_pixels():
    a = np.zeros((4, 5, 3), dtype=np.uint8)
    b = a.copy()
    assert h.frame_difference(a, b) is None
    b[1, 3] = (9, 8, 7)
    b[2, 4, 0] = 1
    message = h.frame_difference(a, b)
    assert message.startswith("2 of 20 pixels differ, within x 3..4, y 1..2")
    assert "(x=3, y=1): ours [0, 0, 0], Gymnasium's [9, 8, 7]" in message
    assert "shape" in h.frame_difference(a, b[:, :4])


def test_blackjack_frame_shape_dtype_and_the_refused_cards():
    env = fastgym.make("Blackjack-v1", render_mode="rgb_array").unwrapped
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (376, 384, 3) and frame.dtype == np.uint8 and frame.flags.c_contiguous
    for field, bad in [("suit", "X"), ("suit", "CS"), ("suit", ""), ("face", "T"), ("face", 10), ("suit", None)]:
        with pytest.raises(ValueError, match=rf"{field}: expected one of") as info:
            env._core.set(field, bad)
        assert str(bad) in str(info.value)
    assert np.array_equal(env.render(), frame)  # nothing was changed
