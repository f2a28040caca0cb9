"""CliffWalking-v1 and CliffWalkingSlippery-v1: fastgym's env against Gymnasium's, bit for
bit, and its Python face."""

import copy
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fastgym
from fastgym.envs.toy_text import CliffWalkingEnv
from fastgym.error import InvalidAction, ResetNeeded

IDS = ["CliffWalking-v1", "CliffWalkingSlippery-v1"]


def _types(x):
    return [type(v) for v in x]


def _rng_state(env):
    return env.unwrapped.np_random.bit_generator.state


def _side_by_side(ours, theirs, seed, steps, action_rng, max_episode=None):
    """Plays ``steps`` steps on both envs (resetting at each episode end, and after
    ``max_episode`` steps, seeding the first reset only) and asserts every observation,
    reward, flag and info is identical, Python types included."""
    o1, i1 = ours.reset(seed=seed)
    o2, i2 = theirs.reset(seed=seed)
    assert (o1, i1) == (o2, i2) and _types([o1, i1["prob"]]) == _types([o2, i2["prob"]])
    t = 0
    for _ in range(steps):
        a = int(action_rng.integers(0, 4))
        r1, r2 = ours.step(a), theirs.step(a)
        t += 1
        assert r1 == r2, (seed, a, r1, r2)
        assert _types(r1) == _types(r2) and type(r1[4]["prob"]) is type(r2[4]["prob"])
        assert type(r1[0]) is int and type(r1[1]) is int
        if r1[2] or r1[3] or t == max_episode:
            assert ours.reset() == theirs.reset()
            t = 0
    assert _rng_state(ours) == _rng_state(theirs)


@pytest.mark.parametrize("env_id", IDS)
def test_trajectories_equal_gymnasiums_through_make(env_id):
    action_rng = np.random.default_rng(0)
    ours, theirs = fastgym.make(env_id), gym.make(env_id)
    for seed in range(0, 30, 3):
        _side_by_side(ours, theirs, seed, 500, action_rng, max_episode=200)
    _side_by_side(ours, theirs, 2**64 + 9, 20_000, action_rng)


@pytest.mark.parametrize("env_id", IDS)
def test_a_walk_that_reaches_the_goal_and_steps_on(env_id):
    ours, theirs = fastgym.make(env_id).unwrapped, gym.make(env_id).unwrapped
    ours.reset(seed=1)
    theirs.reset(seed=1)
    for a in [0] + [1] * 11 + [2] * 3 + [0, 3, 2]:
        assert ours.step(a) == theirs.step(a)


@pytest.mark.parametrize("env_id", IDS)
def test_transition_model_is_gymnasiums_entry_for_entry(env_id):
    ours, theirs = fastgym.make(env_id).unwrapped, gym.make(env_id).unwrapped
    assert ours.P.keys() == theirs.P.keys()
    for s in theirs.P:
        assert ours.P[s].keys() == theirs.P[s].keys()
        for a in theirs.P[s]:
            assert ours.P[s][a] == theirs.P[s][a], (s, a)
            for mine, gyms in zip(ours.P[s][a], theirs.P[s][a]):
                assert _types(mine) == _types(gyms), (s, a, mine, gyms)
    np.testing.assert_array_equal(ours.initial_state_distrib, theirs.initial_state_distrib)
    np.testing.assert_array_equal(ours._cliff, theirs._cliff)
    for name in ("shape", "start_state_index", "nS", "nA", "is_slippery", "cell_size", "window_size"):
        assert getattr(ours, name) == getattr(theirs, name), name
        assert type(getattr(ours, name)) is type(getattr(theirs, name)), name
    assert ours.observation_space == theirs.observation_space and ours.action_space == theirs.action_space


def test_registrations_are_gymnasiums():
    for env_id in IDS:
        ours, theirs = fastgym.spec(env_id), gym.spec(env_id)
        assert (ours.kwargs, ours.max_episode_steps, ours.reward_threshold) == (
            theirs.kwargs,
            theirs.max_episode_steps,
            theirs.reward_threshold,
        )
    assert isinstance(gym.make("fastgym/CliffWalkingSlippery-v1").unwrapped, CliffWalkingEnv)


@pytest.mark.parametrize("env_id", IDS)
def test_check_env_passes_without_warnings(env_id):
    env = fastgym.make(env_id)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env.unwrapped)
    assert [str(w.message) for w in caught] == []


def test_np_random_is_a_shared_numpy_generator():
    ours, theirs = fastgym.make("CliffWalkingSlippery-v1"), gym.make("CliffWalkingSlippery-v1")
    ours.reset(seed=5)
    theirs.reset(seed=5)
    g1, g2 = ours.unwrapped.np_random, theirs.unwrapped.np_random
    for k in range(100):
        assert g1.random() == g2.random()
        assert ours.step(k % 4) == theirs.step(k % 4)
    assert g1.bit_generator.state == g2.bit_generator.state


@pytest.mark.parametrize("clone", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
def test_pickle_and_deepcopy_continue_the_same_trajectory(clone):
    env = fastgym.make("CliffWalkingSlippery-v1")
    env.reset(seed=11)
    for a in (0, 1, 1):
        env.step(a)
    twin = clone(env)
    assert twin.unwrapped.s == env.unwrapped.s and twin.unwrapped.is_slippery
    for k in range(300):
        r1, r2 = env.step(k % 4), twin.step(k % 4)
        assert r1 == r2
        if r1[2]:
            assert env.reset() == twin.reset()
    assert _rng_state(env) == _rng_state(twin)


def test_setting_the_state_works_as_in_gymnasium():
    ours, theirs = CliffWalkingEnv(is_slippery=True), gym.make("CliffWalkingSlippery-v1").unwrapped
    ours.reset(seed=3)
    theirs.reset(seed=3)
    for s in (35, 0, 47, 40):
        ours.s = s
        theirs.s = s
        for a in range(4):
            assert ours.step(a) == theirs.step(a)
    with pytest.raises(ValueError, match="not a state"):
        ours.s = 48


@pytest.mark.parametrize("bad", [4, -1, 0.5, "up", None, np.float32(1), np.array([1])])
def test_invalid_actions_are_refused_clearly(bad):
    env = CliffWalkingEnv()
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match=r"invalid action .*Discrete\(4\)"):
        env.step(bad)


def test_step_and_render_before_reset_and_bad_render_mode():
    env = CliffWalkingEnv(render_mode="rgb_array")
    with pytest.raises(ResetNeeded, match="before reset"):
        env.step(0)
    with pytest.raises(ResetNeeded):
        env.render()
    with pytest.raises(ValueError, match="render_mode='video'"):
        CliffWalkingEnv(render_mode="video")


@pytest.mark.parametrize("env_id", IDS)
def test_ansi_text_is_gymnasiums(env_id):
    ours = fastgym.make(env_id, render_mode="ansi")
    theirs = gym.make(env_id, render_mode="ansi")
    rng = np.random.default_rng(3)
    ours.reset(seed=2)
    theirs.reset(seed=2)
    assert ours.render() == theirs.render()
    for _ in range(100):
        a = int(rng.integers(0, 4))
        ours.step(a)
        theirs.step(a)
        assert ours.render() == theirs.render()


# -- pictures ----------------------------------------------------------------------------

# Mean absolute difference, in grey levels over the whole frame, between fastgym's frame and
# Gymnasium's. The drawings are alike but not the same (the cliff's texture, the letters,
# flag and agent are drawn differently), which costs about 1.2 levels; a blank frame is 70
# or more away, one mirrored 4 or more, one upside down 39.
MAX_MEAN_ABS_DIFF = 2.5
STATES = [36, 0, 25, 47, 40]


def gray(frame):
    return frame.astype(np.float64) @ np.array([0.299, 0.587, 0.114])


def mean_abs_diff(a, b):
    return float(np.abs(gray(a) - gray(b)).mean())


@pytest.fixture(scope="module")
def frames():
    pytest.importorskip("pygame")
    theirs = gym.make("CliffWalking-v1", render_mode="rgb_array").unwrapped
    ours = CliffWalkingEnv(render_mode="rgb_array")
    theirs.reset(seed=0)
    ours.reset(seed=0)
    out = []
    for s in STATES:
        theirs.s = ours.s = s
        out.append((theirs.render(), ours.render(), s))
    theirs.close()
    return out


def test_frames_are_close_to_gymnasiums(frames):
    for theirs, ours, s in frames:
        assert ours.shape == theirs.shape == (256, 768, 3) and ours.dtype == np.uint8
        assert mean_abs_diff(theirs, ours) < MAX_MEAN_ABS_DIFF, s


def test_threshold_rejects_broken_frames(frames):
    for theirs, ours, s in frames:
        for broken in (np.full_like(ours, 255), np.zeros_like(ours), ours[:, ::-1], ours[::-1]):
            assert mean_abs_diff(theirs, broken) > MAX_MEAN_ABS_DIFF, s


def test_the_agent_is_drawn_where_it_is(frames):
    _, at_start, _ = frames[0]
    _, at_zero, _ = frames[1]
    changed = np.argwhere(np.any(at_start != at_zero, axis=-1))
    assert {(int(y) // 64, int(x) // 64) for y, x in changed} == {(3, 0), (0, 0)}


def test_human_render_with_the_dummy_driver():
    env = fastgym.make("CliffWalking-v1", render_mode="human")
    env.reset(seed=0)
    for a in (0, 1):
        env.step(a)
    env.close()


def test_save_side_by_side(frames, tmp_path):
    pygame = pytest.importorskip("pygame")
    theirs, ours, _ = frames[0]
    side_by_side = np.ascontiguousarray(np.concatenate([theirs, np.zeros((8, 768, 3), np.uint8), ours], axis=0))
    path = tmp_path / "cliff_walking_compare.png"
    pygame.image.save(pygame.surfarray.make_surface(side_by_side.transpose(1, 0, 2)), str(path))
    assert path.stat().st_size > 0
