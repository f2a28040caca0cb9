"""CartPole-v0/v1: what is particular to fastgym's CartPole against Gymnasium's (the checks
every env gets are in test_every_env.py)."""

import warnings

import gymnasium as gym
import harness as h
import numpy as np
import pytest

import fastgym
from fastgym.envs.classic_control import CartPoleEnv

pytestmark = h.QUIET

IDS = ["CartPole-v0", "CartPole-v1"]
KWARGS = [{}, {"sutton_barto_reward": True}]


def balancing(obs):
    """A controller that keeps the pole up for hundreds of steps (so episodes truncate)."""
    return int(obs[2] + 0.5 * obs[3] > 0)


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("kwargs", KWARGS)
def test_trajectories_equal_gymnasiums(env_id, kwargs):
    action_rng = np.random.default_rng(7)
    ends = []
    for seed in range(0, 60):
        ends += h.play(*h.pair(env_id, **kwargs), seed, 8, rng=action_rng, max_episode_steps=1000)
    for seed in range(1000, 1003):
        ends += h.play(*h.pair(env_id, **kwargs), seed, 2, h.by_obs(balancing), max_episode_steps=1000)
    assert "terminated" in ends and "truncated" in ends


def test_attributes_are_gymnasiums():
    ours, theirs = CartPoleEnv(), gym.make("CartPole-v1").unwrapped
    assert ours.observation_space.dtype == np.float32
    assert np.array_equal(ours.observation_space.high, theirs.observation_space.high)
    for name in (
        "gravity",
        "masscart",
        "masspole",
        "total_mass",
        "length",
        "polemass_length",
        "force_mag",
        "tau",
        "kinematics_integrator",
        "theta_threshold_radians",
        "x_threshold",
        "screen_width",
        "screen_height",
    ):
        assert getattr(ours, name) == getattr(theirs, name), name
    assert ours._sutton_barto_reward is theirs._sutton_barto_reward is False
    assert ours.state is theirs.state is None and ours.steps_beyond_terminated is None


def test_stepping_after_termination_goes_on_as_in_gymnasium():
    for kwargs in KWARGS:
        ours, theirs = CartPoleEnv(**kwargs), gym.make("CartPole-v1", **kwargs).unwrapped
        for seed in range(5):
            actions = np.random.default_rng(seed).integers(0, 2, 300).tolist()
            caught = []
            for env in (ours, theirs):
                env.reset(seed=seed)
                with warnings.catch_warnings(record=True) as warned:
                    warnings.simplefilter("always")
                    results = [env.step(a) for a in actions]
                caught.append(([str(w.message) for w in warned], results))
            (w1, r1), (w2, r2) = caught
            for t, (a, b) in enumerate(zip(r1, r2)):
                h.assert_same_step(a, b, (kwargs, seed, t))
            assert w1 == w2 and len(w1) == 1 and "already returned terminated = True" in w1[0]
            assert ours.steps_beyond_terminated == theirs.steps_beyond_terminated > 0
            assert ours.state.dtype == np.float64 and np.array_equal(ours.state, theirs.state)


def test_reset_options_are_gymnasiums():
    ours, theirs = CartPoleEnv(), gym.make("CartPole-v1").unwrapped
    for options in (
        {"low": -0.1, "high": 0.1},
        {"low": -0.01},
        {"high": 0.2},
        {"low": 0.03, "high": 0.03},
        {"low": -3, "high": 3},
        {},
        None,
        {"other": 1},
    ):
        h.assert_same_reset(ours.reset(seed=4, options=options), theirs.reset(seed=4, options=options), options)
        h.play_actions(ours, theirs, (0, 1, 1, 0, 1), options)
        h.assert_same_reset(ours.reset(options=options), theirs.reset(options=options), options)
    for options, error in (
        ({"low": 0.2}, ValueError),
        ({"high": "x"}, ValueError),
        ({"low": None}, ValueError),
        ({"low": float("nan")}, OverflowError),
        ({"low": -1e308, "high": 1e308}, OverflowError),
    ):
        for env in (ours, theirs):
            with pytest.raises(error):
                env.reset(seed=1, options=options)
        assert h.rng_state(ours) == h.rng_state(theirs)


def test_changed_physics_match_gymnasiums():
    changes = [
        dict(gravity=3.7),
        dict(length=1.0),
        dict(masspole=0.5),
        dict(force_mag=5, tau=0.01),
        dict(kinematics_integrator="semi-implicit euler"),
        dict(x_threshold=1.0, theta_threshold_radians=0.1),
        dict(total_mass=2.0, polemass_length=0.2),
    ]
    for change in changes:
        ours, theirs = CartPoleEnv(), gym.make("CartPole-v1").unwrapped
        for name, value in change.items():
            setattr(ours, name, value)
            setattr(theirs, name, value)
        assert ours.total_mass == theirs.total_mass  # derived values are not recomputed
        rng = np.random.default_rng(0)
        for ep in range(5):
            h.play(ours, theirs, ep, 1, rng=rng, max_episode_steps=200)


def test_state_can_be_read_and_set_like_gymnasiums():
    ours, theirs = CartPoleEnv(), gym.make("CartPole-v1").unwrapped
    ours.reset(seed=0)
    theirs.reset(seed=0)
    h.play_actions(ours, theirs, [1] * 5)
    assert ours.state.dtype == theirs.state.dtype == np.float64 and np.array_equal(ours.state, theirs.state)
    for state in ([0.1, -0.2, 0.05, 0.3], np.array([2.3, 1.0, -0.2, -1.0])):
        ours.state = state
        theirs.state = np.array(state, dtype=np.float64)
        h.play_actions(ours, theirs, (0, 1, 1), state)


@pytest.mark.parametrize("clone", h.CLONES)
def test_pickles_and_copies_keep_the_physics_and_the_steps_beyond_termination(clone):
    env = fastgym.make("CartPole-v1")
    env.reset(seed=11)
    env.unwrapped.gravity = 9.0
    for _ in range(5):
        env.step(0)
    twin = h.assert_clone_continues(env, clone, 200, h.random_policy(env.action_space, np.random.default_rng(0)))
    assert twin.unwrapped.gravity == 9.0
    # After termination too: the count of steps beyond it travels with the state.
    raw = CartPoleEnv()
    raw.reset(seed=2)
    while not raw.step(0)[2]:
        pass
    copied = clone(raw)
    assert copied.steps_beyond_terminated == raw.steps_beyond_terminated == 0
    with pytest.warns(UserWarning, match="already returned terminated"):
        copied.step(0)


# -- pictures ----------------------------------------------------------------------------

# Mean absolute difference, in grey levels over the whole frame, between fastgym's frame
# and Gymnasium's. The two drawings differ only along anti-aliased edges, which costs
# about 0.015 levels; a blank frame is 1.8 levels or more away, one upside down or mirrored
# 2.3 or more, a cart 6 pixels off 0.3 or more, a pole leaning 0.05 rad off about 0.28.
MAX_MEAN_ABS_DIFF = 0.1
STATES = [
    (0.0, 0.0, 0.0, 0.0),
    (1.0, 0.0, 0.2, 0.0),
    (-2.0, 0.5, -0.35, 0.0),
    (0.3, 0.0, -0.1, 0.0),
    (-0.7, 0.0, 0.05, 1.0),
]


def set_to(state):
    return lambda env: setattr(env, "state", np.array(state))


@pytest.fixture(scope="module")
def frames():
    return [(*h.frame_pair("CartPole-v1", set_to(state)), state) for state in STATES]


def frame_at(x, theta):
    """fastgym's frame of the cart at ``x`` with the pole at ``theta``."""
    env = CartPoleEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.state = np.array([x, 0.0, theta, 0.0])
    return env.render()


def test_frames_are_close_to_gymnasiums(frames):
    h.assert_frames_close(frames, h.mean_abs_diff, MAX_MEAN_ABS_DIFF, shape=(400, 600, 3))


def test_threshold_rejects_broken_frames(frames):
    for theirs, ours, state in frames:
        x, _, theta, _ = state
        broken = [frame_at(x + 0.05, theta), frame_at(x, theta + 0.05)]
        # (A centred upright picture is its own mirror image.)
        broken += h.mirrored_and_blank(ours) if x != 0 or theta != 0 else h.mirrored_and_blank(ours)[:2]
        h.assert_rejected(theirs, broken, h.mean_abs_diff, MAX_MEAN_ABS_DIFF, state)


def test_the_frame_follows_the_steps():
    env = CartPoleEnv(render_mode="rgb_array")
    env.reset(seed=0)
    a = env.render()
    for _ in range(10):
        env.step(1)
    assert not np.array_equal(a, env.render())


def test_save_side_by_side(frames, tmp_path):
    theirs, ours, _ = frames[1]
    h.save_side_by_side(theirs, ours, tmp_path / "cartpole_compare.png")
