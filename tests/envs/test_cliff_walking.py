"""CliffWalking-v1 and CliffWalkingSlippery-v1: what is particular to fastgym's CliffWalking
against Gymnasium's (the checks every env gets are in test_every_env.py)."""

import gymnasium as gym
import harness as h
import numpy as np
import pytest

import fastgym
from fastgym import _core
from fastgym.envs.toy_text import CliffWalkingEnv

IDS = ["CliffWalking-v1", "CliffWalkingSlippery-v1"]


@pytest.mark.parametrize("env_id", IDS)
def test_trajectories_equal_gymnasiums_through_make(env_id):
    action_rng = np.random.default_rng(0)
    ours, theirs = h.pair(env_id)
    for seed in range(0, 30, 3):
        h.play(ours, theirs, seed, None, rng=action_rng, steps=500, max_episode_steps=200)
    h.play(ours, theirs, 2**64 + 9, None, rng=action_rng, steps=20_000)


@pytest.mark.parametrize("env_id", IDS)
def test_a_walk_that_reaches_the_goal_and_steps_on(env_id):
    ours, theirs = h.unwrapped_pair(env_id)
    ours.reset(seed=1)
    theirs.reset(seed=1)
    h.play_actions(ours, theirs, [0] + [1] * 11 + [2] * 3 + [0, 3, 2])


@pytest.mark.parametrize("env_id", IDS)
def test_transition_model_is_gymnasiums_entry_for_entry(env_id):
    ours, theirs = h.unwrapped_pair(env_id)
    assert ours.P == theirs.P
    h.assert_same_value(ours.P, theirs.P)
    np.testing.assert_array_equal(ours.initial_state_distrib, theirs.initial_state_distrib)
    np.testing.assert_array_equal(ours._cliff, theirs._cliff)
    for name in ("shape", "start_state_index", "nS", "nA", "is_slippery", "cell_size", "window_size"):
        assert getattr(ours, name) == getattr(theirs, name), name
        assert type(getattr(ours, name)) is type(getattr(theirs, name)), name
    assert ours.observation_space == theirs.observation_space and ours.action_space == theirs.action_space


@pytest.mark.parametrize("clone", h.CLONES)
def test_pickles_and_copies_keep_the_slippery_ice(clone):
    env = fastgym.make("CliffWalkingSlippery-v1")
    env.reset(seed=11)
    for a in (0, 1, 1):
        env.step(a)
    copied = clone(env)
    assert copied.unwrapped.s == env.unwrapped.s and copied.unwrapped.is_slippery
    h.assert_clone_continues(env, clone, 300, lambda obs, t, info: t % 4)
    assert isinstance(gym.make("fastgym/CliffWalkingSlippery-v1").unwrapped, CliffWalkingEnv)


def test_setting_the_state_works_as_in_gymnasium():
    ours, theirs = CliffWalkingEnv(is_slippery=True), gym.make("CliffWalkingSlippery-v1").unwrapped
    ours.reset(seed=3)
    theirs.reset(seed=3)
    for s in (35, 0, 47, 40):
        ours.s = s
        theirs.s = s
        h.play_actions(ours, theirs, range(4), s)
    with pytest.raises(ValueError, match="not a state"):
        ours.s = 48


# -- pictures ----------------------------------------------------------------------------

# Mean absolute difference, in grey levels over the whole frame, between fastgym's frame and
# Gymnasium's. The drawings are alike but not the same (the cliff's texture, the letters,
# flag and agent are drawn differently), which costs about 1.2 levels; a blank frame is 70
# or more away, one mirrored 4 or more, one upside down 39.
MAX_MEAN_ABS_DIFF = 2.5
STATES = [36, 0, 25, 47, 40]


@pytest.fixture(scope="module")
def frames():
    return [(*h.frame_pair("CliffWalking-v1", lambda env: setattr(env, "s", s)), s) for s in STATES]


def test_frames_are_close_to_gymnasiums(frames):
    h.assert_frames_close(frames, h.mean_abs_diff, MAX_MEAN_ABS_DIFF, shape=(256, 768, 3))


def test_threshold_rejects_broken_frames(frames):
    for theirs, ours, s in frames:
        h.assert_rejected(
            theirs, h.mirrored_and_blank(ours) + [np.zeros_like(ours)], h.mean_abs_diff, MAX_MEAN_ABS_DIFF, s
        )


def test_the_agent_is_drawn_where_it_is(frames):
    _, at_start, _ = frames[0]
    _, at_zero, _ = frames[1]
    changed = np.argwhere(np.any(at_start != at_zero, axis=-1))
    assert {(int(y) // 64, int(x) // 64) for y, x in changed} == {(3, 0), (0, 0)}


def test_save_side_by_side(frames, tmp_path):
    theirs, ours, _ = frames[0]
    h.save_side_by_side(theirs, ours, tmp_path / "cliff_walking_compare.png", axis=0)


def test_an_old_pickle_fails_naming_the_version_it_came_from():
    # fastgym 0.1.0's CliffWalkingCore pickled as CliffWalkingCore(is_slippery) and (s, lastaction, rng).
    revived = _core.CliffWalkingCore(False)
    with pytest.raises(
        ValueError, match=r"CliffWalking was pickled by fastgym 0\.1\.0 or earlier \(pickle format version 0"
    ):
        revived.__setstate__((36, None, None))
    env = CliffWalkingEnv(is_slippery=True)
    env.reset(seed=1)
    env.step(1)
    saved = env._core.__getstate__()
    assert saved["params"] == {"is_slippery": True} and saved["state"] == {"s": env.s, "lastaction": 1}
