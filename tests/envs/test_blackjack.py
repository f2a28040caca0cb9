"""Blackjack-v1: fastgym's env against Gymnasium's, bit for bit, and its Python face."""

import copy
import pickle
import subprocess
import sys
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fastgym
from fastgym.envs import BlackjackEnv
from fastgym.error import InvalidAction, ResetNeeded

RULES = [
    dict(natural=False, sab=False),
    dict(natural=True, sab=False),
    dict(natural=False, sab=True),
    dict(natural=True, sab=True),
]


def _rng_state(env):
    return env.unwrapped.np_random.bit_generator.state


def _play_side_by_side(ours, theirs, seed, episodes, action_rng, policy="random"):
    """Plays ``episodes`` games on both envs, reseeding only the first, and asserts every
    observation, reward, flag and info is identical."""
    for ep in range(episodes):
        s = seed if ep == 0 else None
        o1, i1 = ours.reset(seed=s)
        o2, i2 = theirs.reset(seed=s)
        assert o1 == o2 and i1 == i2
        assert all(type(x) is int for x in o1)
        while True:
            if policy == "random":
                action = int(action_rng.integers(0, 2))
            else:
                action = 0 if o1[0] >= policy else 1
            r1, r2 = ours.step(action), theirs.step(action)
            assert r1 == r2, (seed, ep, r1, r2)
            assert type(r1[1]) is type(r2[1]) is float
            o1 = r1[0]
            if r1[2] or r1[3]:
                break
    assert _rng_state(ours) == _rng_state(theirs)


@pytest.mark.parametrize("rules", RULES)
def test_trajectories_equal_gymnasiums(rules):
    action_rng = np.random.default_rng(1)
    for seed in range(0, 200, 7):
        ours = fastgym.make("Blackjack-v1", **rules)
        theirs = gym.make("Blackjack-v1", **rules)
        _play_side_by_side(ours, theirs, seed, 60, action_rng)
        _play_side_by_side(ours, theirs, seed + 10_000, 30, action_rng, policy=19)


def test_big_seeds_and_registered_defaults():
    for seed in (2**32, 2**64 + 1, 2**127, 2**300 + 5):
        _play_side_by_side(
            fastgym.make("Blackjack-v1"), gym.make("Blackjack-v1"), seed, 20, np.random.default_rng(seed % 97)
        )
    assert fastgym.spec("Blackjack-v1").kwargs == gym.spec("Blackjack-v1").kwargs


def test_dealer_card_picture_is_drawn_as_gymnasium_draws_it():
    ours, theirs = BlackjackEnv(), gym.make("Blackjack-v1").unwrapped
    for seed in range(300):
        ours.reset(seed=seed)
        theirs.reset(seed=seed)
        assert ours.dealer_top_card_suit == theirs.dealer_top_card_suit
        assert ours.dealer_top_card_value_str == theirs.dealer_top_card_value_str
        assert ours.player == theirs.player and ours.dealer == theirs.dealer


def test_unseeded_reset_draws_os_entropy_and_reports_it():
    env = BlackjackEnv()
    env.reset()
    seed = env.np_random_seed
    assert isinstance(seed, int) and 0 <= seed < 2**128
    replay = gym.make("Blackjack-v1").unwrapped
    replay.reset(seed=seed)
    fresh = BlackjackEnv()
    fresh.reset(seed=seed)
    assert fresh.player == replay.player and fresh.dealer == replay.dealer


def test_np_random_is_a_shared_numpy_generator():
    ours, theirs = fastgym.make("Blackjack-v1"), gym.make("Blackjack-v1")
    ours.reset(seed=5)
    theirs.reset(seed=5)
    g1, g2 = ours.unwrapped.np_random, theirs.unwrapped.np_random
    assert isinstance(g1, np.random.Generator)
    # Draw from the generators between steps, as user code may: both envs must see it.
    for _ in range(50):
        assert g1.random() == g2.random()
        assert ours.step(1) == theirs.step(1)
        o1, _ = ours.reset()
        o2, _ = theirs.reset()
        assert o1 == o2
        assert g1.integers(0, 13) == g2.integers(0, 13)
    assert g1.bit_generator.state == g2.bit_generator.state
    # Assigning a generator adopts its state, as Gymnasium does.
    ours.unwrapped.np_random = np.random.default_rng(99)
    theirs.unwrapped.np_random = np.random.default_rng(99)
    assert ours.reset()[0] == theirs.reset()[0]
    assert ours.unwrapped.np_random_seed == theirs.unwrapped.np_random_seed == -1


def test_check_env_passes_without_warnings():
    env = fastgym.make("Blackjack-v1")
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []


def test_gymnasium_make_with_namespace():
    env = gym.make("fastgym/Blackjack-v1")
    assert isinstance(env.unwrapped, BlackjackEnv)
    _play_side_by_side(env, gym.make("Blackjack-v1"), 3, 20, np.random.default_rng(0))


@pytest.mark.parametrize("clone", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
def test_pickle_and_deepcopy_continue_the_same_trajectory(clone):
    env = fastgym.make("Blackjack-v1")
    env.reset(seed=11)
    while env.step(1)[2]:  # stop mid-game
        env.reset()
    twin = clone(env)
    for _ in range(40):
        r1, r2 = env.step(1), twin.step(1)
        assert r1 == r2
        if r1[2]:
            assert env.reset() == twin.reset()
    assert _rng_state(env) == _rng_state(twin)


@pytest.mark.parametrize("bad", [2, -1, 0.5, "hit", None, 1.0, np.float64(1.0), np.array([1]), [0]])
def test_invalid_actions_are_refused_clearly(bad):
    env = BlackjackEnv()
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match=r"invalid action .*Discrete\(2\)"):
        env.step(bad)
    assert isinstance(InvalidAction("x"), ValueError)


@pytest.mark.parametrize("good", [0, 1, True, False, np.int64(1), np.int8(0), np.uint8(1), np.array(1)])
def test_actions_the_space_accepts_work(good):
    env = BlackjackEnv()
    env.reset(seed=0)
    assert good in env.action_space
    env.step(good)


def test_step_before_reset_and_after_the_end():
    env = BlackjackEnv()
    with pytest.raises(ResetNeeded, match="before reset"):
        env.step(0)
    env.reset(seed=0)
    env.step(0)  # sticking always ends the game
    with pytest.raises(ResetNeeded, match="episode has ended"):
        env.step(1)
    assert isinstance(ResetNeeded("x"), gym.error.ResetNeeded)


def test_bad_seeds_are_refused_like_gymnasium():
    for bad in (-1, 1.5, "3"):
        with pytest.raises(gym.error.Error, match="Seed must be"):
            BlackjackEnv().reset(seed=bad)


def test_ansi_render_shows_both_hands():
    env = BlackjackEnv(render_mode="ansi")
    env.reset(seed=3)
    text = env.render()
    player, _dealer = env.player, env.dealer
    assert "dealer" in text and "player" in text and "??" in text
    assert f"{env.dealer_top_card_value_str}{env.dealer_top_card_suit}" in text
    assert f"{sum(player) + (10 if 1 in player and sum(player) + 10 <= 21 else 0):>3} |" in text
    env.step(0)
    revealed = env.render()
    assert "??" not in revealed  # the dealer's hand is shown once the game is over


def test_rgb_array_render():
    env = BlackjackEnv(render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (376, 384, 3) and frame.dtype == np.uint8
    env2 = BlackjackEnv(render_mode="rgb_array")
    env2.reset(seed=1)
    assert env2._core.obs() != env._core.obs()
    assert not np.array_equal(frame, env2.render())


def test_human_render_with_the_dummy_driver():
    env = BlackjackEnv(render_mode="human")
    env.reset(seed=0)
    env.step(1)
    env.close()


def test_human_render_without_a_display_fails_clearly():
    code = (
        "import fastgym, sys\n"
        "env = fastgym.make('Blackjack-v1', render_mode='human')\n"
        "try:\n    env.reset(seed=0)\nexcept fastgym.error.NoDisplay as e:\n    print('NoDisplay:', e); sys.exit(0)\n"
        "sys.exit(1)\n"
    )
    env = {
        k: v for k, v in __import__("os").environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")
    }
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "needs a display" in out.stdout


def test_bad_render_mode_is_refused():
    with pytest.raises(ValueError, match="render_mode='video'"):
        BlackjackEnv(render_mode="video")
