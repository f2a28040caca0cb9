"""CartPole-v0/v1: fastgym's env against Gymnasium's, bit for bit, and its Python face."""

import copy
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fastgym
from fastgym import _core
from fastgym.envs.classic_control import CartPoleEnv
from fastgym.error import InvalidAction, ResetNeeded

pytestmark = [
    pytest.mark.filterwarnings("ignore:.*CartPole-v0 is out of date:DeprecationWarning"),
    pytest.mark.filterwarnings("ignore:.*already returned terminated = True:UserWarning"),
]

IDS = ["CartPole-v0", "CartPole-v1"]
KWARGS = [{}, {"sutton_barto_reward": True}]


def _rng_state(env):
    return env.unwrapped.np_random.bit_generator.state


def assert_same_step(r1, r2, where=""):
    o1, o2 = r1[0], r2[0]
    assert isinstance(o1, np.ndarray) and o1.dtype == o2.dtype == np.float32 and o1.shape == (4,), where
    assert np.array_equal(o1, o2), (where, o1, o2)
    assert r1[1] == r2[1] and type(r1[1]) is type(r2[1]) is float, (where, r1[1], r2[1])
    assert r1[2:4] == r2[2:4] and all(type(x) is bool for x in r1[2:4]), (where, r1[2:4], r2[2:4])
    assert r1[4] == r2[4] == {}, where


def balancing(obs):
    """A controller that keeps the pole up for hundreds of steps (so episodes truncate)."""
    return int(obs[2] + 0.5 * obs[3] > 0)


def play(ours, theirs, seed, episodes, action_rng, policy="random"):
    """Plays ``episodes`` on both envs, seeding only the first reset, and asserts every
    observation, reward, flag and info is identical. Returns how the episodes ended."""
    ends = []
    for ep in range(episodes):
        s = seed if ep == 0 else None
        (o1, i1), (o2, i2) = ours.reset(seed=s), theirs.reset(seed=s)
        assert o1.dtype == o2.dtype == np.float32 and np.array_equal(o1, o2) and i1 == i2 == {}
        for t in range(1000):
            a = int(action_rng.integers(2)) if policy == "random" else balancing(o1)
            r1, r2 = ours.step(a), theirs.step(a)
            assert_same_step(r1, r2, (seed, ep, t))
            o1 = r1[0]
            if r1[2] or r1[3]:
                ends.append("terminated" if r1[2] else "truncated")
                break
    assert _rng_state(ours) == _rng_state(theirs)
    return ends


@pytest.mark.parametrize("env_id", IDS)
@pytest.mark.parametrize("kwargs", KWARGS)
def test_trajectories_equal_gymnasiums(env_id, kwargs):
    action_rng = np.random.default_rng(7)
    ends = []
    for seed in range(0, 60):
        ends += play(fastgym.make(env_id, **kwargs), gym.make(env_id, **kwargs), seed, 8, action_rng)
    for seed in range(1000, 1003):
        ends += play(fastgym.make(env_id, **kwargs), gym.make(env_id, **kwargs), seed, 2, action_rng, policy="balance")
    assert "terminated" in ends and "truncated" in ends


def test_big_seeds_and_registered_specs():
    for seed in (2**32, 2**64 + 1, 2**127, 2**300 + 5):
        play(fastgym.make("CartPole-v1"), gym.make("CartPole-v1"), seed, 3, np.random.default_rng(seed % 97))
    for env_id in IDS:
        ours, theirs = fastgym.spec(env_id), gym.spec(env_id)
        assert (ours.max_episode_steps, ours.reward_threshold, ours.kwargs) == (
            theirs.max_episode_steps,
            theirs.reward_threshold,
            theirs.kwargs,
        )


def test_spaces_and_metadata_are_gymnasiums():
    ours, theirs = CartPoleEnv(), gym.make("CartPole-v1").unwrapped
    assert ours.observation_space == theirs.observation_space
    assert ours.observation_space.dtype == np.float32
    assert np.array_equal(ours.observation_space.high, theirs.observation_space.high)
    assert ours.action_space == theirs.action_space
    assert ours.metadata == theirs.metadata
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
                assert_same_step(a, b, (kwargs, seed, t))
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
        o1, _ = ours.reset(seed=4, options=options)
        o2, _ = theirs.reset(seed=4, options=options)
        assert np.array_equal(o1, o2), options
        for a in (0, 1, 1, 0, 1):
            assert_same_step(ours.step(a), theirs.step(a), options)
        o1, _ = ours.reset(options=options)
        o2, _ = theirs.reset(options=options)
        assert np.array_equal(o1, o2), options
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
        assert _rng_state(ours) == _rng_state(theirs)


def test_np_random_is_shared_with_user_code():
    ours, theirs = fastgym.make("CartPole-v1"), gym.make("CartPole-v1")
    ours.reset(seed=5)
    theirs.reset(seed=5)
    g1, g2 = ours.unwrapped.np_random, theirs.unwrapped.np_random
    for _ in range(20):
        assert g1.random() == g2.random()
        assert np.array_equal(ours.reset()[0], theirs.reset()[0])
        assert_same_step(ours.step(1), theirs.step(1))
    assert g1.bit_generator.state == g2.bit_generator.state
    ours.unwrapped.np_random = np.random.default_rng(99)
    theirs.unwrapped.np_random = np.random.default_rng(99)
    assert np.array_equal(ours.reset()[0], theirs.reset()[0])
    assert ours.unwrapped.np_random_seed == theirs.unwrapped.np_random_seed == -1


def test_unseeded_reset_draws_os_entropy_and_reports_it():
    env = CartPoleEnv()
    obs, _ = env.reset()
    seed = env.np_random_seed
    assert isinstance(seed, int) and 0 <= seed < 2**128
    replay = gym.make("CartPole-v1").unwrapped
    assert np.array_equal(replay.reset(seed=seed)[0], obs)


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
            ours.reset(seed=ep)
            theirs.reset(seed=ep)
            for t in range(200):
                a = int(rng.integers(2))
                r1, r2 = ours.step(a), theirs.step(a)
                assert_same_step(r1, r2, (change, ep, t))
                if r1[2]:
                    break


def test_state_can_be_read_and_set_like_gymnasiums():
    ours, theirs = CartPoleEnv(), gym.make("CartPole-v1").unwrapped
    ours.reset(seed=0)
    theirs.reset(seed=0)
    for _ in range(5):
        ours.step(1)
        theirs.step(1)
    assert ours.state.dtype == theirs.state.dtype == np.float64 and np.array_equal(ours.state, theirs.state)
    for state in ([0.1, -0.2, 0.05, 0.3], np.array([2.3, 1.0, -0.2, -1.0])):
        ours.state = state
        theirs.state = np.array(state, dtype=np.float64)
        for a in (0, 1, 1):
            assert_same_step(ours.step(a), theirs.step(a), state)


def test_check_env_warns_only_as_for_gymnasiums_own_cartpole():
    """The observation space has infinite velocity bounds, as Gymnasium's does; check_env
    warns about them for both, and about nothing else."""
    caught = {}
    for name, env in (("ours", fastgym.make("CartPole-v1").unwrapped), ("theirs", gym.make("CartPole-v1").unwrapped)):
        with warnings.catch_warnings(record=True) as w:
            warnings.simplefilter("always")
            check_env(env, skip_render_check=False)
        caught[name] = [str(x.message) for x in w]
    assert caught["ours"] == caught["theirs"]
    assert all("infinity" in m for m in caught["ours"]) and len(caught["ours"]) == 2


def test_gymnasium_make_with_namespace():
    env = gym.make("fastgym/CartPole-v1")
    assert isinstance(env.unwrapped, CartPoleEnv)
    play(env, gym.make("CartPole-v1"), 3, 5, np.random.default_rng(0))


@pytest.mark.parametrize("clone", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
def test_pickle_and_deepcopy_continue_the_same_trajectory(clone):
    env = fastgym.make("CartPole-v1")
    env.reset(seed=11)
    env.unwrapped.gravity = 9.0
    for _ in range(5):
        env.step(0)
    twin = clone(env)
    assert twin.unwrapped.gravity == 9.0
    rng = np.random.default_rng(0)
    for _ in range(200):
        a = int(rng.integers(2))
        r1, r2 = env.step(a), twin.step(a)
        assert_same_step(r1, r2)
        if r1[2] or r1[3]:
            assert np.array_equal(env.reset()[0], twin.reset()[0])
    assert _rng_state(env) == _rng_state(twin)
    # After termination too: the count of steps beyond it travels with the state.
    raw = CartPoleEnv()
    raw.reset(seed=2)
    while not raw.step(0)[2]:
        pass
    copied = clone(raw)
    assert copied.steps_beyond_terminated == raw.steps_beyond_terminated == 0
    with pytest.warns(UserWarning, match="already returned terminated"):
        copied.step(0)


@pytest.mark.parametrize(
    "bad", [2, -1, 0.5, "left", None, 1.0, np.float64(1.0), np.array([1]), [0], np.uint64(1), np.bool_(True)]
)
def test_invalid_actions_are_refused_clearly(bad):
    env = CartPoleEnv()
    env.reset(seed=0)
    assert bad not in env.action_space
    before = env.state
    with pytest.raises(InvalidAction, match=r"invalid action .*(Discrete\(2\)|uint64)"):
        env.step(bad)
    assert np.array_equal(env.state, before)  # untouched
    assert isinstance(InvalidAction("x"), ValueError)


@pytest.mark.parametrize("good", [0, 1, True, False, np.int64(1), np.int8(0), np.uint8(1), np.uint32(0), np.array(1)])
def test_actions_the_space_accepts_work_as_in_gymnasium(good):
    ours, theirs = CartPoleEnv(), gym.make("CartPole-v1").unwrapped
    ours.reset(seed=0)
    theirs.reset(seed=0)
    assert good in ours.action_space
    assert_same_step(ours.step(good), theirs.step(good))


def test_step_before_reset():
    with pytest.raises(ResetNeeded, match="before reset"):
        CartPoleEnv().step(0)


def test_bad_render_mode_is_refused():
    with pytest.raises(ValueError, match="render_mode='video'"):
        CartPoleEnv(render_mode="video")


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


def gray(frame):
    return frame.astype(np.float64) @ np.array([0.299, 0.587, 0.114])


def mean_abs_diff(a, b):
    return float(np.abs(gray(a) - gray(b)).mean())


@pytest.fixture(scope="module")
def frames():
    pytest.importorskip("pygame")
    theirs_env = gym.make("CartPole-v1", render_mode="rgb_array").unwrapped
    ours_env = CartPoleEnv(render_mode="rgb_array")
    theirs_env.reset(seed=0)
    ours_env.reset(seed=0)
    out = []
    for state in STATES:
        theirs_env.state = np.array(state)
        ours_env.state = state
        out.append((theirs_env.render(), ours_env.render(), state))
    theirs_env.close()
    return out


def test_frames_are_close_to_gymnasiums(frames):
    for theirs, ours, state in frames:
        assert ours.shape == theirs.shape == (400, 600, 3) and ours.dtype == np.uint8
        assert mean_abs_diff(theirs, ours) < MAX_MEAN_ABS_DIFF, state


def test_threshold_rejects_broken_frames(frames):
    for theirs, ours, state in frames:
        x, _, theta, _ = state
        broken = [
            np.full_like(ours, 255),
            ours[::-1],
            _core.render_cartpole(x + 0.05, theta),
            _core.render_cartpole(x, theta + 0.05),
        ]
        if x != 0 or theta != 0:
            broken.append(ours[:, ::-1])
        for frame in broken:
            assert mean_abs_diff(theirs, frame) > MAX_MEAN_ABS_DIFF, state


def test_render_modes():
    env = CartPoleEnv(render_mode="rgb_array")
    assert env.render() is None  # before reset, as in Gymnasium
    env.reset(seed=0)
    a = env.render()
    for _ in range(10):
        env.step(1)
    assert not np.array_equal(a, env.render())
    with pytest.warns(UserWarning, match="without specifying any render mode"):
        assert fastgym.make("CartPole-v1").unwrapped.render() is None


def test_human_render_with_the_dummy_driver():
    env = fastgym.make("CartPole-v1", render_mode="human")
    env.reset(seed=0)
    for _ in range(3):
        env.step(1)
    env.close()
    assert env.unwrapped.isopen is False


def test_save_side_by_side(frames, tmp_path):
    pygame = pytest.importorskip("pygame")
    theirs, ours, _ = frames[1]
    side_by_side = np.ascontiguousarray(np.concatenate([theirs, np.zeros((400, 8, 3), np.uint8), ours], axis=1))
    path = tmp_path / "cartpole_compare.png"
    pygame.image.save(pygame.surfarray.make_surface(side_by_side.transpose(1, 0, 2)), str(path))
    assert path.stat().st_size > 0
