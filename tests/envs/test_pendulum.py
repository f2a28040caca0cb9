"""Pendulum-v1: what is particular to fastgym's Pendulum against Gymnasium's (the checks every
env gets are in test_every_env.py)."""

import pickle

import gymnasium as gym
import harness as h
import numpy as np
import pytest

import fastgym
from fastgym import _core
from fastgym.envs.classic_control import PendulumEnv
from fastgym.error import InvalidAction

GymPendulum = type(gym.make("Pendulum-v1").unwrapped)


def assert_same_last_u(ours, theirs):
    u1, u2 = ours.unwrapped.last_u, theirs.unwrapped.last_u
    assert type(u1) is type(u2)
    if u1 is not None:
        assert u1.tobytes() == u2.tobytes()


#: The action forms Gymnasium's Pendulum computes differently (the dtype decides the precision).
MAKERS = {name: h.ACTION_FORMS[name] for name in ("float32", "float64", "int64", "int8", "list_float", "tuple_int")}


def same_last_u(ours, theirs, where):
    """A ``play`` check: ``last_u`` is None after reset, and Gymnasium's after every step."""
    if where[2] == "reset":
        assert ours.unwrapped.last_u is None
    assert_same_last_u(ours, theirs)


def play_pendulum(ours, theirs, seed, episodes, action_rng, make_action, options=None, spread=3.0):
    """Plays whole episodes (to the time limit: Pendulum never terminates) on both envs, reseeding
    only the first; actions go beyond the torque limit both ways."""
    policy = lambda obs, t, info: make_action(action_rng.uniform(-spread, spread))  # noqa: E731
    ends = h.play(ours, theirs, seed, episodes, policy, options=options, check=same_last_u)
    assert ends == ["truncated"] * episodes


def test_trajectories_equal_gymnasiums_over_many_seeds():
    action_rng = np.random.default_rng(0)
    ours, theirs = fastgym.make("Pendulum-v1"), gym.make("Pendulum-v1")
    names = list(MAKERS)
    for seed in range(60):
        play_pendulum(ours, theirs, seed * 104729, 2, action_rng, MAKERS[names[seed % len(names)]])


def test_big_seeds_with_float32_actions_and_the_registration():
    for seed in (2**32, 2**64 + 1, 2**127):
        play_pendulum(*h.pair("Pendulum-v1"), seed, 1, np.random.default_rng(1), MAKERS["float32"])
    ours = fastgym.spec("Pendulum-v1")
    assert (ours.max_episode_steps, ours.reward_threshold) == (200, None)
    play_pendulum(
        gym.make("fastgym/Pendulum-v1"), gym.make("Pendulum-v1"), 3, 1, np.random.default_rng(2), MAKERS["float64"]
    )


def test_attributes_are_gymnasiums():
    ours, theirs = PendulumEnv(), GymPendulum()
    assert ours.action_space.dtype == ours.observation_space.dtype == np.float32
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
                h.assert_same_step(r1, r2)
                got.append(r1[1])
            rewards[dtype] = got
        differ += sum(a != b for a, b in zip(rewards[np.float32], rewards[np.float64]))
    assert differ > 0


OUT_OF_RANGE = [5.0, -5.0, 2.0000002, 1e30, -1e30, 3.4e38, 100, -7]


@pytest.mark.parametrize(
    "value, maker",
    [(v, m) for v in OUT_OF_RANGE for m in ("float32", "float64", "list_float")]
    + [(v, "int64") for v in (5, -5, 100, -7, 2**62, -(2**63))],
)
def test_out_of_range_actions_are_clipped_as_gymnasium_clips(value, maker):
    action = np.array([value], dtype=np.int64) if maker == "int64" else MAKERS[maker](value)
    ours, theirs = PendulumEnv(), GymPendulum()
    ours.reset(seed=4)
    theirs.reset(seed=4)
    h.assert_same_step(ours.step(action), theirs.step(action))
    assert abs(ours.last_u) == 2.0
    assert_same_last_u(ours, theirs)


@pytest.mark.parametrize("g", [9.81, 0.0, 12, np.float64(3.7), 25.5])
def test_the_g_keyword(g):
    ours, theirs = fastgym.make("Pendulum-v1", g=g), gym.make("Pendulum-v1", g=g)
    assert ours.unwrapped.g == g and type(ours.unwrapped.g) is type(g)
    play_pendulum(ours, theirs, 9, 2, np.random.default_rng(5), MAKERS["float32"])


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
    play_pendulum(ours, theirs, 13, 1, np.random.default_rng(6), MAKERS[maker], spread=4.0)


@pytest.mark.parametrize("g", ["10", "strong", [1], None])
def test_a_g_that_is_not_a_number_is_refused_with_gymnasiums_error_type(g):
    """Gymnasium stores ``g='10'`` and raises TypeError at the first step (``3 * '10' / 2.0``);
    fastgym refuses it with the same error type at once, naming it."""
    theirs = GymPendulum(g=g)
    theirs.reset(seed=0)
    with pytest.raises(TypeError):
        theirs.step(np.array([0.5], dtype=np.float32))
    with pytest.raises(TypeError, match=r"g: expected a number"):
        PendulumEnv(g=g)
    with pytest.raises(TypeError, match=r"g: expected a number"):
        fastgym.make("Pendulum-v1", g=g)
    env = PendulumEnv()
    with pytest.raises(TypeError, match=r"g: expected a number"):
        env.g = g
    assert env.g == 10.0 and type(env.g) is float


def test_old_pickles_fail_naming_the_version_they_came_from():
    """A Pendulum pickled by fastgym 0.1.0 (its core's state a tuple read by position) fails
    with the error naming that format, through ``pickle.loads`` as such a pickle is loaded."""

    class Old:
        def __reduce__(self):
            params = (8.0, 2.0, 0.05, 10.0, 1.0, 1.0)
            return (_core.PendulumCore, (), (params, (0.1, 0.2), (0.5, True), None))

    with pytest.raises(
        ValueError, match=r"Pendulum was pickled by fastgym 0\.1\.0 or earlier \(pickle format version 0"
    ):
        pickle.loads(pickle.dumps(Old()))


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
    play_pendulum(*h.pair("Pendulum-v1"), 7, 2, np.random.default_rng(7), MAKERS["float32"], options)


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
    h.assert_raises_as_gymnasium(
        lambda: ours.reset(seed=1, options=options), lambda: theirs.reset(seed=1, options=options), prefix_only=False
    )
    h.assert_same_reset(ours.reset(), theirs.reset())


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
        h.assert_same_value(ours._get_obs(), theirs._get_obs())
    for th in angles[:2000]:
        state = np.array([th, rng.uniform(-8, 8)])
        ours.state, theirs.state = state, state.copy()
        action = np.array([rng.uniform(-2.5, 2.5)], dtype=np.float32)
        h.assert_same_step(ours.step(action), theirs.step(action))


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


@pytest.mark.parametrize("clone", h.CLONES)
def test_pickles_and_copies_keep_the_parameters_and_last_u(clone):
    env = fastgym.make("Pendulum-v1", g=9.81)
    env.unwrapped.max_torque = 1.7
    env.reset(seed=11)
    for _ in range(50):
        env.step(np.array([1.9], dtype=np.float32))
    rng = np.random.default_rng(9)
    twin = h.assert_clone_continues(
        env, clone, 400, lambda obs, t, info: np.array([rng.uniform(-3, 3)], dtype=np.float32)
    )
    assert type(twin.unwrapped.last_u) is np.float32 and twin.unwrapped.last_u == env.unwrapped.last_u
    assert twin.unwrapped.g == 9.81 and twin.unwrapped.max_torque == 1.7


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


def set_scene(theta, last_u):
    def set_state(env):
        env.state = np.array([theta, 0.0])
        if last_u is not None:
            env.last_u = np.float32(last_u)

    return set_state


@pytest.fixture(scope="module")
def frames():
    return [(*h.frame_pair("Pendulum-v1", set_scene(*state)), state) for state in STATES]


def frame_of(theta, last_u):
    """fastgym's frame of the pendulum at ``theta`` with the arrow of ``last_u`` (None: none)."""
    env = PendulumEnv(render_mode="rgb_array")
    env.reset(seed=0)
    set_scene(theta, last_u)(env)
    if last_u is None:
        env.last_u = None
    return env.render()


def test_frames_look_like_gymnasiums(frames):
    h.assert_frames_close(frames, h.mismatch, MAX_MISMATCH, shape=(500, 500, 3))
    for _, ours, (theta, u) in frames:
        assert np.array_equal(ours, frame_of(theta, u))


def test_the_threshold_rejects_broken_frames(frames):
    for theirs, ours, (theta, u) in frames:
        broken = h.mirrored_and_blank(ours)
        if u is not None and abs(u) >= 1:
            broken.append(frame_of(theta, -u))
        if u is not None and abs(u) >= 1.3:
            broken.append(frame_of(theta, None))
        h.assert_rejected(theirs, broken, h.mismatch, MAX_MISMATCH, (theta, u))


def test_frames_through_an_episode_and_the_screen_size():
    actions = [np.array([2.0 if k % 6 < 3 else -1.5], dtype=np.float32) for k in range(15)]
    h.assert_frames_follow_gymnasium("Pendulum-v1", actions, h.mismatch, MAX_MISMATCH, every=5)
    env = PendulumEnv(render_mode="rgb_array")
    env.reset(seed=0)
    env.screen_dim = 120
    assert env.render().shape == (120, 120, 3)


# -- actions and parameters Gymnasium takes as they come (issue 17) ------------------------


def test_float16_actions_keep_gymnasiums_half_precision_arithmetic():
    """NumPy computes `0.001 * u**2` and `3/(m l²) * u` in float16 for a float16 action (each
    operation in float32, rounded to half): the trajectories are Gymnasium's, and differ from
    those of the same values as float32 actions."""
    f16 = lambda v: np.array([v], dtype=np.float16)  # noqa: E731
    for seed in range(12):
        play_pendulum(*h.pair("Pendulum-v1"), seed, 1, np.random.default_rng(seed), f16)
    ours, other = PendulumEnv(), PendulumEnv()
    ours.reset(seed=0)
    other.reset(seed=0)
    rewards = [(ours.step(f16(v))[1], other.step(f16(v).astype(np.float32))[1]) for v in np.linspace(-1.9, 1.9, 40)]
    assert any(a != b for a, b in rewards)
    assert type(ours.last_u) is np.float16


@pytest.mark.parametrize(
    "action",
    [
        np.array([0.7, 5.0], dtype=np.float32),
        np.array([-3.1, 0.2, 9.0]),
        np.array([1, 2], dtype=np.int64),
        np.array([1.3, -1.0], dtype=np.float16),
        [0.4, 2.5],
        (1, 7.5),
    ],
    ids=repr,
)
def test_actions_with_extra_elements_are_read_as_gymnasium_reads_them(action):
    """Gymnasium clips the whole action and takes its first element: the others change
    nothing, and fastgym reads the first element with the action's dtype the same way."""
    ours, theirs = PendulumEnv(), GymPendulum()
    ours.reset(seed=5)
    theirs.reset(seed=5)
    for _ in range(20):
        h.assert_same_step(ours.step(action), theirs.step(action), action)
        assert_same_last_u(ours, theirs)


@pytest.mark.parametrize("env_id, spread, steps", [("Pendulum-v1", 3.0, 60), ("MountainCarContinuous-v0", 1.5, 200)])
def test_a_batch_of_float16_or_wide_actions_equals_the_sync_vector_env(env_id, spread, steps):
    """Both Box envs (MountainCarContinuous's single-env cases are in test_mountain_car.py):
    each sub-env reads its row's first element with the array's dtype, float16 included."""
    fast = fastgym.make_vec(env_id, 3)
    ref = gym.make_vec(f"fastgym/{env_id}", 3, vectorization_mode="sync")
    for env in (fast, ref):
        env.reset(seed=2)
    rng = np.random.default_rng(3)
    for t in range(steps):
        act = rng.uniform(-spread, spread, size=(3, 1 + t % 3)).astype(np.float16 if t % 2 else np.float32)
        a, b = fast.step(act), ref.step(act)
        for x, y in zip(a[:4], b[:4]):
            assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), t


@pytest.mark.parametrize(
    "action, why",
    [
        (np.array([0.5], dtype=np.longdouble), "extended precision"),
        (np.array([[0.5]], dtype=np.float32), "shape"),
        (np.array([], dtype=np.float32), "shape"),
        (np.array(0.5), "shape"),
        (np.array([np.nan], dtype=np.float16), "not a finite number"),
        (np.array([np.inf, 0.0]), "not a finite number"),
    ],
    ids=repr,
)
def test_actions_gymnasium_computes_garbage_with_are_refused(action, why):
    """What stays refused on purpose (README, "Differences from Gymnasium"): NaN and infinite
    torques, which Gymnasium turns into NaN states; a (1, 1) action, for which Gymnasium
    returns observations of shape (3, 1) outside its space; float128, whose extended precision
    fastgym's core does not have."""
    env = fastgym.make("Pendulum-v1")
    env.reset(seed=0)
    before = env.unwrapped.state
    with pytest.raises(InvalidAction, match=why):
        env.step(action)
    assert np.array_equal(env.unwrapped.state, before)


@pytest.mark.parametrize("g", [np.float32(9.81), np.float32(10.0), np.float16(3.5), np.int64(12)])
def test_a_numpy_g_keeps_its_type_and_gymnasiums_arithmetic(g):
    """Gymnasium computes `3 * g / (2 * l)` in `g`'s type (NEP 50): a float32 `g` gives float32
    arithmetic there, and other bits than the same value as a Python float."""
    ours, theirs = fastgym.make("Pendulum-v1", g=g), gym.make("Pendulum-v1", g=g)
    assert type(ours.unwrapped.g) is type(g) and ours.unwrapped.g == g
    for maker in ("float32", "float64"):
        play_pendulum(ours, theirs, 21, 1, np.random.default_rng(8), MAKERS[maker])
    twin = pickle.loads(pickle.dumps(ours))
    assert type(twin.unwrapped.g) is type(g)


def test_a_float32_g_differs_from_the_same_python_float_in_gymnasium_too():
    rewards = {}
    for g in (np.float32(9.81), float(np.float32(9.81))):
        env = GymPendulum(g=g)
        env.reset(seed=1)
        rewards[type(g)] = [env.step(np.array([0.3]))[0].tobytes() for _ in range(50)]
        ours = PendulumEnv(g=g)
        ours.reset(seed=1)
        assert [ours.step(np.array([0.3]))[0].tobytes() for _ in range(50)] == rewards[type(g)]
    assert rewards[np.float32] != rewards[float]
