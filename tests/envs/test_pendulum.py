"""Pendulum-v1: fastgym's env against Gymnasium's, bit for bit, and its Python face."""

import copy
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fastgym
from fastgym import _core
from fastgym.envs.classic_control import PendulumEnv
from fastgym.error import InvalidAction, ResetNeeded

GymPendulum = type(gym.make("Pendulum-v1").unwrapped)


def _rng_state(env):
    return env.unwrapped.np_random.bit_generator.state


def assert_same_obs(o1, o2):
    assert isinstance(o1, np.ndarray) and o1.dtype == o2.dtype == np.float32
    assert o1.shape == o2.shape == (3,)
    assert o1.tobytes() == o2.tobytes(), (o1, o2)


def assert_same_step(r1, r2):
    assert len(r1) == len(r2) == 5
    assert_same_obs(r1[0], r2[0])
    assert type(r1[1]) is type(r2[1]) is np.float64
    assert r1[1].tobytes() == r2[1].tobytes(), (r1[1], r2[1])
    assert type(r1[2]) is type(r2[2]) is bool and r1[2] is r2[2] is False
    assert type(r1[3]) is type(r2[3]) is bool and r1[3] == r2[3]
    assert r1[4] == r2[4] == {}


def assert_same_last_u(ours, theirs):
    u1, u2 = ours.unwrapped.last_u, theirs.unwrapped.last_u
    assert type(u1) is type(u2)
    if u1 is not None:
        assert u1.tobytes() == u2.tobytes()


#: Ways of making an action from a value, each as a caller might: the dtype decides the
#: precision of Gymnasium's arithmetic.
MAKERS = {
    "float32": lambda v: np.array([v], dtype=np.float32),
    "float64": lambda v: np.array([v], dtype=np.float64),
    "int64": lambda v: np.array([round(v)], dtype=np.int64),
    "int8": lambda v: np.array([round(v)], dtype=np.int8),
    "list": lambda v: [float(v)],
    "tuple_of_int": lambda v: (int(round(v)),),
}


def play(ours, theirs, seed, episodes, action_rng, make_action, options=None, spread=3.0):
    """Plays whole episodes (to the time limit) on both envs, reseeding only the first,
    asserting every step is identical; actions go beyond the torque limit both ways."""
    for ep in range(episodes):
        s = seed if ep == 0 else None
        o1, i1 = ours.reset(seed=s, options=options)
        o2, i2 = theirs.reset(seed=s, options=options)
        assert_same_obs(o1, o2)
        assert i1 == i2 == {}
        assert ours.unwrapped.last_u is None
        while True:
            action = make_action(action_rng.uniform(-spread, spread))
            r1, r2 = ours.step(action), theirs.step(action)
            assert_same_step(r1, r2)
            if r1[3]:
                break
        assert_same_last_u(ours, theirs)
    assert _rng_state(ours) == _rng_state(theirs)


def test_trajectories_equal_gymnasiums_over_many_seeds():
    action_rng = np.random.default_rng(0)
    ours, theirs = fastgym.make("Pendulum-v1"), gym.make("Pendulum-v1")
    names = list(MAKERS)
    for seed in range(60):
        play(ours, theirs, seed * 104729, 2, action_rng, MAKERS[names[seed % len(names)]])


def test_big_seeds_and_the_registration():
    for seed in (2**32, 2**64 + 1, 2**127):
        play(fastgym.make("Pendulum-v1"), gym.make("Pendulum-v1"), seed, 1, np.random.default_rng(1), MAKERS["float32"])
    ours, theirs = fastgym.spec("Pendulum-v1"), gym.spec("Pendulum-v1")
    assert (
        (ours.max_episode_steps, ours.reward_threshold)
        == (theirs.max_episode_steps, theirs.reward_threshold)
        == (200, None)
    )
    env = gym.make("fastgym/Pendulum-v1")
    assert isinstance(env.unwrapped, PendulumEnv)
    play(env, gym.make("Pendulum-v1"), 3, 1, np.random.default_rng(2), MAKERS["float64"])


def test_spaces_attributes_and_metadata_are_gymnasiums():
    ours, theirs = PendulumEnv(), GymPendulum()
    assert ours.observation_space == theirs.observation_space
    assert ours.action_space == theirs.action_space
    assert ours.action_space.dtype == ours.observation_space.dtype == np.float32
    assert ours.metadata == theirs.metadata
    for name in ("max_speed", "max_torque", "dt", "g", "m", "l", "screen_dim", "isopen"):
        assert getattr(ours, name) == getattr(theirs, name), name
        assert type(getattr(ours, name)) is type(getattr(theirs, name)), name


def test_the_action_dtype_decides_the_precision_as_in_gymnasium():
    """NumPy 2 computes `0.001 * u**2` and `3/(m l²) * u` in float32 for a float32 action:
    the same values as float32 and as float64 actions give different bits, and each is
    Gymnasium's."""
    differ = 0
    for seed in range(20):
        rewards = {}
        for dtype in (np.float32, np.float64):
            ours, theirs = PendulumEnv(), GymPendulum()
            ours.reset(seed=seed)
            theirs.reset(seed=seed)
            got = []
            for v in np.linspace(-1.9, 1.9, 25):
                action = np.array([np.float32(v)], dtype=dtype)
                r1, r2 = ours.step(action), theirs.step(action)
                assert_same_step(r1, r2)
                got.append(r1[1])
            rewards[dtype] = got
        differ += sum(a != b for a, b in zip(rewards[np.float32], rewards[np.float64]))
    assert differ > 0


OUT_OF_RANGE = [5.0, -5.0, 2.0000002, 1e30, -1e30, 3.4e38, 100, -7]


@pytest.mark.parametrize(
    "value, maker",
    [(v, m) for v in OUT_OF_RANGE for m in ("float32", "float64", "list")]
    + [(v, "int64") for v in (5, -5, 100, -7, 2**62, -(2**63))],
)
def test_out_of_range_actions_are_clipped_as_gymnasium_clips(value, maker):
    action = np.array([value], dtype=np.int64) if maker == "int64" else MAKERS[maker](value)
    ours, theirs = PendulumEnv(), GymPendulum()
    ours.reset(seed=4)
    theirs.reset(seed=4)
    assert_same_step(ours.step(action), theirs.step(action))
    assert abs(ours.last_u) == 2.0
    assert_same_last_u(ours, theirs)


@pytest.mark.parametrize("g", [9.81, 0.0, 12, np.float64(3.7), 25.5])
def test_the_g_keyword(g):
    ours, theirs = fastgym.make("Pendulum-v1", g=g), gym.make("Pendulum-v1", g=g)
    assert ours.unwrapped.g == g and type(ours.unwrapped.g) is type(g)
    play(ours, theirs, 9, 2, np.random.default_rng(5), MAKERS["float32"])


@pytest.mark.parametrize(
    "changes",
    [
        {"max_torque": 1.7},
        {"max_torque": 3},
        {"max_speed": 3, "dt": 0.01},
        {"m": 0.5, "l": 1.3},
        {"g": 5, "m": 2.0, "l": 0.7, "dt": 0.08, "max_speed": 12.5},
    ],
)
@pytest.mark.parametrize("maker", ["float32", "float64"])
def test_changed_attributes(changes, maker):
    ours, theirs = fastgym.make("Pendulum-v1"), gym.make("Pendulum-v1")
    for name, value in changes.items():
        setattr(ours.unwrapped, name, value)
        setattr(theirs.unwrapped, name, value)
    play(ours, theirs, 13, 1, np.random.default_rng(6), MAKERS[maker], spread=4.0)


def test_bad_attributes_are_refused_clearly():
    env = PendulumEnv()
    with pytest.raises(ValueError, match=r"PendulumEnv\.g='strong': expected a number"):
        env.g = "strong"
    assert env.g == 10.0
    with pytest.raises(ValueError, match=r"PendulumEnv\.g=\[1\]: expected a number"):
        PendulumEnv(g=[1])


@pytest.mark.parametrize(
    "options",
    [
        None,
        {},
        {"x_init": np.pi / 2, "y_init": 0.5},
        {"x_init": 1},
        {"y_init": 0},
        {"x_init": "2.5"},
        {"x_init": 0.0, "y_init": 8},
        {"x_init": np.float32(7.5), "y_init": 3},
    ],
)
def test_reset_options(options):
    play(
        fastgym.make("Pendulum-v1"), gym.make("Pendulum-v1"), 7, 2, np.random.default_rng(7), MAKERS["float32"], options
    )


@pytest.mark.parametrize(
    "options",
    [
        {"x_init": "abc"},
        {"x_init": None},
        {"y_init": [1.0]},
        {"x_init": -1.0},
        {"y_init": -0.0},
        {"y_init": np.inf},
        {"x_init": np.nan},
        {"x_init": 1e308},
        {"x_init": -np.inf},
    ],
)
def test_bad_reset_options_raise_what_gymnasium_raises(options):
    ours, theirs = PendulumEnv(), GymPendulum()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        with pytest.raises(Exception) as expected:
            theirs.reset(seed=1, options=options)
        with pytest.raises(type(expected.value)) as got:
            ours.reset(seed=1, options=options)
    assert type(got.value) is type(expected.value)
    assert str(expected.value) in str(got.value)
    assert_same_obs(ours.reset()[0], theirs.reset()[0])


def test_observations_of_many_angles():
    """`np.cos`/`np.sin` of float64 scalars are the C library's, as Rust's are: compare
    Gymnasium's observation of many angles, small and large."""
    ours, theirs = PendulumEnv(), GymPendulum()
    ours.reset(seed=0)
    theirs.reset(seed=0)
    rng = np.random.default_rng(8)
    angles = np.concatenate([rng.uniform(-4, 4, 4000), rng.uniform(-1e6, 1e6, 1000), rng.normal(0, 1e-3, 1000)])
    for th in angles:
        state = np.array([th, rng.uniform(-8, 8)])
        ours.state, theirs.state = state, state.copy()
        assert ours.state.dtype == np.float64 and ours.state.tobytes() == theirs.state.tobytes()
        assert_same_obs(ours._get_obs(), theirs._get_obs())
    for th in angles[:2000]:
        state = np.array([th, rng.uniform(-8, 8)])
        ours.state, theirs.state = state, state.copy()
        action = np.array([rng.uniform(-2.5, 2.5)], dtype=np.float32)
        assert_same_step(ours.step(action), theirs.step(action))


def test_last_u_is_gymnasiums():
    ours, theirs = PendulumEnv(), GymPendulum()
    ours.reset(seed=3)
    theirs.reset(seed=3)
    assert ours.last_u is None
    for name, maker in MAKERS.items():
        action = maker(1.3)
        ours.step(action)
        theirs.step(action)
        assert_same_last_u(ours, theirs)
        assert type(ours.last_u) is (np.float32 if name == "float32" else np.float64)
    ours.reset()
    assert ours.last_u is None
    ours.last_u = np.float32(-0.5)
    assert type(ours.last_u) is np.float32 and ours.last_u == -0.5


def test_check_env_warns_only_what_it_warns_for_gymnasiums_own():
    def warnings_of(env):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            check_env(env.unwrapped)
        return [str(w.message) for w in caught]

    for render_mode in (None, "rgb_array"):
        theirs = warnings_of(gym.make("Pendulum-v1", render_mode=render_mode))
        assert warnings_of(fastgym.make("Pendulum-v1", render_mode=render_mode)) == theirs
        assert len(theirs) == 1 and "symmetric and normalized" in theirs[0]


def test_np_random_is_a_shared_numpy_generator():
    ours, theirs = fastgym.make("Pendulum-v1"), gym.make("Pendulum-v1")
    ours.reset(seed=5)
    theirs.reset(seed=5)
    g1, g2 = ours.unwrapped.np_random, theirs.unwrapped.np_random
    assert isinstance(g1, np.random.Generator)
    for _ in range(30):
        assert g1.random() == g2.random()
        a = np.array([g1.uniform(-2, 2)], dtype=np.float32)
        g2.uniform(-2, 2)
        assert_same_step(ours.step(a), theirs.step(a))
        assert_same_obs(ours.reset()[0], theirs.reset()[0])
    assert g1.bit_generator.state == g2.bit_generator.state
    ours.unwrapped.np_random = np.random.default_rng(99)
    theirs.unwrapped.np_random = np.random.default_rng(99)
    assert_same_obs(ours.reset()[0], theirs.reset()[0])
    assert ours.unwrapped.np_random_seed == theirs.unwrapped.np_random_seed == -1


def test_unseeded_reset_draws_os_entropy_and_reports_it():
    env = PendulumEnv()
    o1, _ = env.reset()
    seed = env.np_random_seed
    assert isinstance(seed, int) and 0 <= seed < 2**128
    assert_same_obs(o1, GymPendulum().reset(seed=seed)[0])


@pytest.mark.parametrize("clone", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
def test_pickle_and_deepcopy_continue_the_same_trajectory(clone):
    env = fastgym.make("Pendulum-v1", g=9.81)
    env.unwrapped.max_torque = 1.7
    env.reset(seed=11)
    for _ in range(50):
        env.step(np.array([1.9], dtype=np.float32))
    twin = clone(env)
    assert type(twin.unwrapped.last_u) is np.float32 and twin.unwrapped.last_u == env.unwrapped.last_u
    assert twin.unwrapped.g == 9.81 and twin.unwrapped.max_torque == 1.7
    rng = np.random.default_rng(9)
    for _ in range(400):
        a = np.array([rng.uniform(-3, 3)], dtype=np.float32)
        r1, r2 = env.step(a), twin.step(a)
        assert_same_step(r1, r2)
        if r1[3]:
            assert_same_obs(env.reset()[0], twin.reset()[0])
    assert _rng_state(env) == _rng_state(twin)


@pytest.mark.parametrize(
    "bad, expected",
    [
        (np.array([np.nan], dtype=np.float32), "NaN is not a finite number"),
        (np.array([np.inf]), "inf is not a finite number"),
        ([-np.inf], "inf is not a finite number"),
        (np.array([1.0, 2.0]), r"shape \[2\] but the action space has shape \(1,\)"),
        (np.array([[1.0]]), r"shape \[1, 1\] but the action space has shape \(1,\)"),
        (np.array(1.0), r"shape \[\] but the action space has shape \(1,\)"),
        (np.float32(0.5), r"shape \[\] but the action space has shape \(1,\)"),
        (0.5, r"shape \[\] but the action space has shape \(1,\)"),
        ("torque", "dtype <U6 is not supported"),
        (None, "dtype object is not supported"),
        (np.array([1 + 2j]), "dtype complex128 is not supported"),
        (np.array([True]), "dtype bool is not supported"),
        (np.array([1.0], dtype=np.float16), "dtype float16 is not supported"),
        ([[1.0], [2.0]], r"shape \[2, 1\]"),
    ],
)
def test_invalid_actions_are_refused_clearly(bad, expected):
    env = PendulumEnv()
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match="invalid action") as info:
        env.step(bad)
    assert __import__("re").search(expected, str(info.value)), str(info.value)
    assert isinstance(info.value, ValueError)


def test_step_before_reset():
    with pytest.raises(ResetNeeded, match="before reset"):
        PendulumEnv().step(np.array([0.0], dtype=np.float32))


# -- the picture ---------------------------------------------------------------------------

#: Share of the pixels Gymnasium draws (non-white) at which the two frames differ by more
#: than 64 levels in some channel. The drawings agree but for anti-aliasing at the edges
#: and the arrow (Gymnasium's is a smoothly scaled picture, fastgym's is drawn): 3.5-7% on
#: the states below; a blank frame is 100% away, a mirrored or upside-down one 110% or
#: more, one with the arrow turning the wrong way (|u| >= 1) 18% or more, one without the
#: arrow (|u| >= 1.3) 17% or more. `test_the_threshold_rejects_broken_frames` checks them.
MAX_MISMATCH = 0.12
#: (theta, last_u) of the states compared: none upright or hanging, where a mirror image
#: would look the same, and torques of both signs and several sizes.
STATES = [(0.4, -2.0), (2.5, 1.3), (-1.2, 0.6), (-2.2, -1.1), (1.0, 2.0), (-0.6, None)]


def mismatch(theirs, ours):
    drawn = (theirs != 255).any(-1).mean()
    return float((np.abs(theirs.astype(int) - ours.astype(int)).max(-1) > 64).mean() / drawn)


def frames(theta, last_u):
    theirs = gym.make("Pendulum-v1", render_mode="rgb_array").unwrapped
    ours = PendulumEnv(render_mode="rgb_array")
    theirs.reset(seed=0)
    ours.reset(seed=0)
    theirs.state, ours.state = np.array([theta, 0.0]), np.array([theta, 0.0])
    if last_u is not None:
        theirs.last_u, ours.last_u = np.float32(last_u), np.float32(last_u)
    out = theirs.render(), ours.render()
    theirs.close()
    return out


@pytest.fixture(scope="module")
def pairs():
    return [frames(*s) for s in STATES]


def test_frames_look_like_gymnasiums(pairs):
    for (theirs, ours), (theta, u) in zip(pairs, STATES):
        assert ours.shape == theirs.shape == (500, 500, 3) and ours.dtype == np.uint8
        assert mismatch(theirs, ours) < MAX_MISMATCH, (theta, u)
        assert np.array_equal(ours, _core.render_pendulum(theta, None if u is None else float(np.float32(u))))


def test_the_threshold_rejects_broken_frames(pairs):
    for (theirs, ours), (theta, u) in zip(pairs, STATES):
        assert mismatch(theirs, np.full_like(ours, 255)) > MAX_MISMATCH
        assert mismatch(theirs, ours[:, ::-1]) > MAX_MISMATCH
        assert mismatch(theirs, ours[::-1]) > MAX_MISMATCH
        if u is not None and abs(u) >= 1:
            assert mismatch(theirs, _core.render_pendulum(theta, -u)) > MAX_MISMATCH
        if u is not None and abs(u) >= 1.3:
            assert mismatch(theirs, _core.render_pendulum(theta, None)) > MAX_MISMATCH


def test_frames_through_episodes_and_render_modes():
    theirs = gym.make("Pendulum-v1", render_mode="rgb_array")
    ours = fastgym.make("Pendulum-v1", render_mode="rgb_array")
    theirs.reset(seed=4)
    ours.reset(seed=4)
    assert mismatch(theirs.render(), ours.render()) < MAX_MISMATCH
    for k in range(15):
        a = np.array([2.0 if k % 6 < 3 else -1.5], dtype=np.float32)
        theirs.step(a)
        ours.step(a)
        if k % 5 == 4:
            assert mismatch(theirs.render(), ours.render()) < MAX_MISMATCH
    theirs.close()
    with pytest.raises(ResetNeeded):
        PendulumEnv(render_mode="rgb_array").render()
    with pytest.warns(UserWarning, match="without specifying any render mode"):
        assert fastgym.make("Pendulum-v1").unwrapped.render() is None
    with pytest.raises(ValueError, match="render_mode='video'"):
        PendulumEnv(render_mode="video")
    env = PendulumEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.screen_dim = 120
    assert env.render().shape == (120, 120, 3)


def test_human_render_with_the_dummy_driver():
    env = fastgym.make("Pendulum-v1", render_mode="human")
    env.reset(seed=0)
    for _ in range(3):
        env.step(np.array([1.0], dtype=np.float32))
    env.close()
    assert env.unwrapped.isopen is False
