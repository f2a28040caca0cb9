"""Blackjack-v1: what is particular to fastgym's Blackjack against Gymnasium's (the checks every
env gets are in test_every_env.py)."""

import os
import subprocess
import sys

import gymnasium as gym
import harness as h
import numpy as np
import pytest

from fastgym.envs import BlackjackEnv
from fastgym.error import ResetNeeded

RULES = [
    dict(natural=False, sab=False),
    dict(natural=True, sab=False),
    dict(natural=False, sab=True),
    dict(natural=True, sab=True),
]


@pytest.mark.parametrize("rules", RULES)
def test_trajectories_equal_gymnasiums(rules):
    action_rng = np.random.default_rng(1)
    for seed in range(0, 200, 7):
        ours, theirs = h.pair("Blackjack-v1", **rules)
        assert h.play(ours, theirs, seed, 60, rng=action_rng).count("terminated") == 60
        h.play(ours, theirs, seed + 10_000, 30, h.by_obs(lambda obs: 0 if obs[0] >= 19 else 1))


def test_big_seeds_over_many_games():
    for seed in (2**32, 2**64 + 1, 2**127, 2**300 + 5):
        h.play(*h.pair("Blackjack-v1"), seed, 20, rng=np.random.default_rng(seed % 97))


def test_dealer_card_picture_is_drawn_as_gymnasium_draws_it():
    ours, theirs = BlackjackEnv(), gym.make("Blackjack-v1").unwrapped
    for seed in range(300):
        ours.reset(seed=seed)
        theirs.reset(seed=seed)
        assert ours.dealer_top_card_suit == theirs.dealer_top_card_suit
        assert ours.dealer_top_card_value_str == theirs.dealer_top_card_value_str
        assert ours.player == theirs.player and ours.dealer == theirs.dealer


@pytest.mark.parametrize("rules", RULES)
def test_steps_after_the_end_are_gymnasiums(rules):
    """Gymnasium steps on after a game has ended (a stick scores the hands again, a hit draws
    and busts again); so does fastgym, drawing the same cards."""
    rng = np.random.default_rng(7)
    for seed in range(40):
        ours, theirs = h.pair("Blackjack-v1", **rules)
        h.assert_same_reset(ours.reset(seed=seed), theirs.reset(seed=seed))
        actions = [int(a) for a in rng.integers(0, 2, size=12)]
        # The wrappers' checks aside (PassiveEnvChecker warns only), as Gymnasium's env is stepped.
        h.play_actions(ours.unwrapped, theirs.unwrapped, actions, seed)
        assert ours.unwrapped.player == theirs.unwrapped.player and ours.unwrapped.dealer == theirs.unwrapped.dealer
        assert h.rng_state(ours) == h.rng_state(theirs)


def test_step_before_reset_needs_a_reset():
    with pytest.raises(ResetNeeded, match="before reset"):
        BlackjackEnv().step(1)
    assert isinstance(ResetNeeded("x"), gym.error.ResetNeeded)


def test_an_old_pickle_fails_naming_its_version():
    """fastgym 0.1.0 pickled BlackjackCore as ``BlackjackCore(natural, sab)`` and a tuple."""
    from fastgym import _core

    old = (False, True, ([10, 6], [7, 3], 1, 0), False, None)
    revived = _core.BlackjackCore(False, True)
    with pytest.raises(
        ValueError, match=r"Blackjack was pickled by fastgym 0\.1\.0 or earlier \(pickle format version 0"
    ):
        revived.__setstate__(old)


def test_the_pickle_names_the_hands_and_refuses_impossible_ones():
    env = BlackjackEnv(sab=True)
    env.reset(seed=2, options={"state": (16, 10, 0)})
    saved = env._core.__getstate__()
    assert saved["env"] == "Blackjack" and saved["params"] == {"natural": False, "sab": True}
    assert saved["state"]["player"] == (10, 6) and saved["state"]["dealer"][0] == 10 and not saved["state"]["over"]
    saved["state"]["player"] = [11, 2]
    with pytest.raises(ValueError, match="card values 1 to 10"):
        env._core.__setstate__(saved)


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


def test_rules_are_attributes_as_in_gymnasium():
    env = BlackjackEnv()
    assert (env.natural, env.sab) == (False, False)
    env.natural = 1
    assert env.natural is True
    ours, theirs = h.unwrapped_pair("Blackjack-v1")
    for env in (ours, theirs):
        env.sab, env.natural = False, True
    # A winning natural pays 1.5 under the changed rules, as in Gymnasium.
    rewards = set()
    for seed in range(300):
        h.assert_same_reset(ours.reset(seed=seed), theirs.reset(seed=seed))
        rewards.add(h.play_actions(ours, theirs, [0], seed)[0][1])
    assert 1.5 in rewards


@pytest.mark.slow
def test_human_render_without_a_display_runs_as_gymnasiums():
    # pygame falls back to an invisible window, as it does for Gymnasium's env (issue 18).
    code = (
        "import fastgym\n"
        "env = fastgym.make('Blackjack-v1', render_mode='human')\n"
        # Unpaced: the window's clock would wait a quarter second a frame (4 fps); no pace is checked.
        + h.unpaced_line()
        + "env.reset(seed=0)\nenv.step(0)\nprint('rendered', env.render())\nenv.close()\n"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("DISPLAY", "WAYLAND_DISPLAY", "SDL_VIDEODRIVER")}
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "rendered None" in out.stdout
