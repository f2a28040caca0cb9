"""MountainCar-v0 and MountainCarContinuous-v0: fastgym's envs against Gymnasium's, bit for
bit (for every action dtype), and their Python face."""

import copy
import math
import pickle
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fastgym
from fastgym import _core
from fastgym.envs.classic_control import Continuous_MountainCarEnv, MountainCarEnv
from fastgym.error import InvalidAction, ResetNeeded

DISCRETE, CONTINUOUS = "MountainCar-v0", "MountainCarContinuous-v0"


def _rng_state(env):
    return env.unwrapped.np_random.bit_generator.state


def assert_same_step(r1, r2, where=""):
    o1, o2 = r1[0], r2[0]
    assert isinstance(o1, np.ndarray) and o1.dtype == o2.dtype == np.float32 and o1.shape == (2,), where
    assert np.array_equal(o1, o2), (where, o1, o2)
    assert r1[1] == r2[1] and type(r1[1]) is type(r2[1]) is float, (where, r1[1], r2[1])
    assert r1[2:4] == r2[2:4] and all(type(x) is bool for x in r1[2:4]), (where, r1[2:4], r2[2:4])
    assert r1[4] == r2[4] == {}, where


def play(ours, theirs, seed, episodes, policy, options=None):
    """Plays ``episodes`` on both envs (seeding only the first reset); ``policy(obs, t)``
    gives the action. Asserts every step is identical and returns how the episodes ended."""
    ends = []
    for ep in range(episodes):
        s = seed if ep == 0 else None
        (o1, i1), (o2, i2) = ours.reset(seed=s, options=options), theirs.reset(seed=s, options=options)
        assert o1.dtype == o2.dtype == np.float32 and np.array_equal(o1, o2) and i1 == i2 == {}
        for t in range(2000):
            a = policy(o1, t)
            r1, r2 = ours.step(a), theirs.step(a)
            assert_same_step(r1, r2, (seed, ep, t, a))
            o1 = r1[0]
            if r1[2] or r1[3]:
                ends.append("terminated" if r1[2] else "truncated")
                break
    assert _rng_state(ours) == _rng_state(theirs)
    return ends


def pumping(obs, t):
    """Pushes the way the car moves: reaches the flag in about 100-120 steps."""
    return 2 if obs[1] >= 0 else 0


# -- MountainCar-v0 ----------------------------------------------------------------------


@pytest.mark.parametrize("kwargs", [{}, {"goal_velocity": 0.01}, {"goal_velocity": 0.05}, {"goal_velocity": 0}])
def test_discrete_trajectories_equal_gymnasiums(kwargs):
    rng = np.random.default_rng(0)
    ends = []
    for seed in range(50):
        ours, theirs = fastgym.make(DISCRETE, **kwargs), gym.make(DISCRETE, **kwargs)
        ends += play(ours, theirs, seed, 2, lambda o, t: int(rng.integers(3)))
        ends += play(ours, theirs, seed + 500, 1, pumping)
    assert "terminated" in ends and "truncated" in ends


def test_discrete_long_runs_past_the_end_and_the_walls():
    ours, theirs = MountainCarEnv(), gym.make(DISCRETE).unwrapped
    ours.reset(seed=1)
    theirs.reset(seed=1)
    rng = np.random.default_rng(1)
    hit_wall = False
    for t, a in enumerate(rng.choice(3, size=5000, p=[0.45, 0.1, 0.45]).tolist()):
        r1, r2 = ours.step(a), theirs.step(a)
        assert_same_step(r1, r2, t)
        hit_wall |= bool(r1[0][0] == np.float32(-1.2))
    assert hit_wall
    assert type(ours.state) is type(theirs.state) is tuple
    assert all(type(x) is np.float64 for x in ours.state) and ours.state == tuple(float(v) for v in theirs.state)


def test_discrete_actions_in_every_integer_type():
    for action in (0, 1, 2, True, False, np.int64(2), np.int8(0), np.int32(1), np.uint8(2), np.uint16(1), np.array(0)):
        ours, theirs = MountainCarEnv(), gym.make(DISCRETE).unwrapped
        ours.reset(seed=3)
        theirs.reset(seed=3)
        for _ in range(3):
            assert_same_step(ours.step(action), theirs.step(action), repr(action))


@pytest.mark.parametrize("zero", [np.uint8(0), np.uint16(0), np.uint32(0), np.array(0, dtype=np.uint8)])
def test_unsigned_zero_wraps_round_as_in_gymnasium(zero):
    """``action - 1`` of an unsigned NumPy zero wraps round in Gymnasium's step (a huge push
    to the right, with NumPy's overflow warning): fastgym does the same."""
    ours, theirs = MountainCarEnv(), gym.make(DISCRETE).unwrapped
    ours.reset(seed=0)
    theirs.reset(seed=0)
    caught = []
    for env in (ours, theirs):
        with warnings.catch_warnings(record=True) as warned:
            warnings.simplefilter("always")
            caught.append((env.step(zero), [(w.category, str(w.message)) for w in warned]))
    (r1, w1), (r2, w2) = caught
    assert_same_step(r1, r2)
    assert r1[0][1] == np.float32(0.07)
    assert w1 == w2
    if isinstance(zero, np.generic):
        assert w1 and w1[0][0] is RuntimeWarning and "overflow" in w1[0][1]


@pytest.mark.parametrize("bad", [3, -1, 0.5, "left", None, 1.0, np.float32(1), np.array([1]), [0], np.uint64(1)])
def test_discrete_invalid_actions_are_refused_clearly(bad):
    env = MountainCarEnv()
    env.reset(seed=0)
    assert bad not in env.action_space
    before = env.state
    with pytest.raises(InvalidAction, match=r"invalid action .*(Discrete\(3\)|uint64)"):
        env.step(bad)
    assert np.array_equal(env.state, before)


# -- MountainCarContinuous-v0 ------------------------------------------------------------

# Actions in every form Gymnasium's step computes differently (NEP 50): float32 and float64
# arrays, integer arrays, lists and tuples of Python floats or ints.
ACTION_FORMS = {
    "float32": lambda v: np.array([v], dtype=np.float32),
    "float64": lambda v: np.array([v], dtype=np.float64),
    "int64": lambda v: np.array([round(v)], dtype=np.int64),
    "int32": lambda v: np.array([round(v)], dtype=np.int32),
    "list_float": lambda v: [float(v)],
    "tuple_float": lambda v: (float(v),),
    "list_int": lambda v: [int(round(v))],
    "float32_list": lambda v: [np.float32(v)],
}


def continuous_policy(form, rng, scale=1.5):
    """Pumping with random magnitudes (some clipped), so episodes reach the flag; random
    pushes one step in five."""
    make = ACTION_FORMS[form]

    def policy(obs, t):
        if t % 5 == 0:
            return make(rng.uniform(-scale, scale))
        return make(np.sign(obs[1] or 1.0) * rng.uniform(0.3, scale))

    return policy


@pytest.mark.parametrize("form", list(ACTION_FORMS))
def test_continuous_trajectories_equal_gymnasiums_for_every_action_form(form):
    rng = np.random.default_rng(1)
    ends = []
    for seed in range(50 if form in ("float32", "float64") else 12):
        ours, theirs = fastgym.make(CONTINUOUS), gym.make(CONTINUOUS)
        ends += play(ours, theirs, seed, 2, continuous_policy(form, rng))
    assert "terminated" in ends


def test_continuous_precision_depends_on_the_action_dtype_in_gymnasium():
    """The same forces as float32 and as float64 give different trajectories in Gymnasium;
    fastgym gives each one bit for bit (so the tests above do exercise both)."""
    forces = np.random.default_rng(2).uniform(-1, 1, 200)
    runs = {}
    for dtype in (np.float32, np.float64):
        for name, env in (("ours", Continuous_MountainCarEnv()), ("theirs", gym.make(CONTINUOUS).unwrapped)):
            env.reset(seed=0)
            runs[name, dtype] = np.array([env.step(np.array([f], dtype=dtype))[0] for f in forces.astype(np.float32)])
    assert not np.array_equal(runs["theirs", np.float32], runs["theirs", np.float64])
    for dtype in (np.float32, np.float64):
        assert np.array_equal(runs["ours", dtype], runs["theirs", dtype])


@pytest.mark.parametrize("goal_velocity", [0, 0.01, 0.05, np.float32(0.01), np.float64(0.01), -1])
def test_continuous_goal_velocity_compares_as_in_gymnasium(goal_velocity):
    rng = np.random.default_rng(4)
    ends = []
    for seed in range(8):
        ours, theirs = (
            fastgym.make(CONTINUOUS, goal_velocity=goal_velocity),
            gym.make(CONTINUOUS, goal_velocity=goal_velocity),
        )
        ends += play(ours, theirs, seed, 2, continuous_policy("float32", rng))
    assert "terminated" in ends
    assert fastgym.make(CONTINUOUS, goal_velocity=goal_velocity).unwrapped.goal_velocity is goal_velocity


def test_continuous_goal_velocity_at_the_float32_boundary():
    """A Python float goal is rounded to float32 against the float32 velocity: a velocity
    equal to float32(goal) but below the float64 goal still ends the episode."""
    push = np.array([0.2], np.float32)
    ends = 0
    for s in np.random.default_rng(5).uniform([0.45, 0.01], [0.5, 0.07], size=(50, 2)).astype(np.float32):
        probe = gym.make(CONTINUOUS, goal_velocity=-1).unwrapped
        probe.reset(seed=0)
        probe.state = s.copy()
        v = probe.step(push)[0][1]
        goal = float(v) + float(np.spacing(v)) / 4  # above v in float64, v in float32
        ours, theirs = Continuous_MountainCarEnv(goal_velocity=goal), gym.make(CONTINUOUS, goal_velocity=goal).unwrapped
        for env in (ours, theirs):
            env.reset(seed=0)
            env.state = s.copy()
        r1, r2 = ours.step(push), theirs.step(push)
        assert_same_step(r1, r2, s)
        ends += r1[2]
    assert ends == 50


def test_continuous_long_runs_with_wild_actions():
    rng = np.random.default_rng(6)
    for dtype in (np.float32, np.float64):
        ours, theirs = Continuous_MountainCarEnv(), gym.make(CONTINUOUS).unwrapped
        ours.reset(seed=9)
        theirs.reset(seed=9)
        actions = np.concatenate(
            [rng.uniform(-1, 1, 3000), rng.standard_normal(1000) * 100, rng.uniform(-1e30, 1e30, 100)]
        )
        for t, v in enumerate(actions.astype(dtype)):
            a = np.array([v], dtype=dtype)
            assert_same_step(ours.step(a), theirs.step(a), (dtype, t, v))
        assert ours.state.dtype == theirs.state.dtype == np.float32
        assert np.array_equal(ours.state, theirs.state)


def test_continuous_state_can_be_read_and_set_like_gymnasiums():
    ours, theirs = Continuous_MountainCarEnv(), gym.make(CONTINUOUS).unwrapped
    ours.reset(seed=0)
    theirs.reset(seed=0)
    assert ours.state.dtype == theirs.state.dtype == np.float64 and np.array_equal(ours.state, theirs.state)
    for state in (np.array([-1.19, -0.07], np.float32), np.array([0.44, 0.069]), (0.3, 0.05), [-1.2, 0]):
        ours.state = state
        theirs.state = copy.copy(state)
        for a in (np.array([-1.0], np.float32), np.array([0.7]), np.array([1], np.int64)):
            assert_same_step(ours.step(a), theirs.step(a), (state, a))
        assert np.array_equal(ours.state, theirs.state) and ours.state.dtype == theirs.state.dtype


@pytest.mark.parametrize(
    "bad, message",
    [
        (np.array([np.nan], np.float32), "not a finite number"),
        (np.array([np.inf]), "not a finite number"),
        ([float("-inf")], "not a finite number"),
        (np.array([0.1, 0.2], np.float32), r"shape \[2\].*\(1,\)"),
        (np.array([[0.5]], np.float32), r"shape \[1, 1\]"),
        (0.5, r"shape \[\]"),
        (np.float32(0.5), r"shape \[\]"),
        ("a", "dtype"),
        (None, "dtype|expected"),
        (np.array([1 + 2j]), "dtype"),
        (np.array(["x"]), "dtype"),
        (np.array([1e200]), "overflows"),
    ],
)
def test_continuous_invalid_actions_are_refused_clearly(bad, message):
    env = Continuous_MountainCarEnv()
    env.reset(seed=0)
    before = env.state
    with pytest.raises(InvalidAction, match="invalid action") as info:
        env.step(bad)
    assert info.match(message)
    assert np.array_equal(env.state, before)


# -- both --------------------------------------------------------------------------------


@pytest.mark.parametrize("env_id", [DISCRETE, CONTINUOUS])
def test_spaces_metadata_and_specs_are_gymnasiums(env_id):
    ours, theirs = fastgym.make(env_id).unwrapped, gym.make(env_id).unwrapped
    assert ours.observation_space == theirs.observation_space and ours.observation_space.dtype == np.float32
    assert ours.action_space == theirs.action_space
    assert ours.metadata == theirs.metadata
    names = [
        "min_position",
        "max_position",
        "max_speed",
        "goal_position",
        "goal_velocity",
        "screen_width",
        "screen_height",
    ]
    names += ["force", "gravity"] if env_id == DISCRETE else ["min_action", "max_action", "power"]
    for name in names:
        assert getattr(ours, name) == getattr(theirs, name), name
    for name in ("low", "high") if env_id == DISCRETE else ("low_state", "high_state"):
        assert np.array_equal(getattr(ours, name), getattr(theirs, name)) and getattr(ours, name).dtype == np.float32
    a, b = fastgym.spec(env_id), gym.spec(env_id)
    assert (a.max_episode_steps, a.reward_threshold, a.kwargs) == (b.max_episode_steps, b.reward_threshold, b.kwargs)


@pytest.mark.parametrize("env_id", [DISCRETE, CONTINUOUS])
def test_reset_options_are_gymnasiums(env_id):
    ours, theirs = fastgym.make(env_id).unwrapped, gym.make(env_id).unwrapped
    policy = pumping if env_id == DISCRETE else (lambda o, t: np.array([1.0 if o[1] >= 0 else -1.0], np.float32))
    for options in ({"low": -0.7, "high": 0.5}, {"low": -0.5}, {"high": -0.55}, {"low": -0.5, "high": -0.5}, {}, None):
        o1, _ = ours.reset(seed=4, options=options)
        o2, _ = theirs.reset(seed=4, options=options)
        assert np.array_equal(o1, o2), options
        for t in range(30):
            a = policy(o1, t)
            r1 = ours.step(a)
            assert_same_step(r1, theirs.step(a), options)
            o1 = r1[0]
        assert np.array_equal(ours.reset(options=options)[0], theirs.reset(options=options)[0])
    for options, error in (
        ({"low": 0.2, "high": 0.1}, ValueError),
        ({"high": "x"}, ValueError),
        ({"low": float("nan")}, OverflowError),
        ({"high": float("inf")}, OverflowError),
    ):
        for env in (ours, theirs):
            with pytest.raises(error):
                env.reset(seed=1, options=options)
    assert _rng_state(ours) == _rng_state(theirs)


@pytest.mark.parametrize("env_id", [DISCRETE, CONTINUOUS])
def test_check_env_passes_without_warnings(env_id):
    env = fastgym.make(env_id).unwrapped
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env)
    assert [str(w.message) for w in caught] == []


@pytest.mark.parametrize("env_id", [DISCRETE, CONTINUOUS])
def test_np_random_is_shared_with_user_code(env_id):
    ours, theirs = fastgym.make(env_id), gym.make(env_id)
    ours.reset(seed=5)
    theirs.reset(seed=5)
    g1, g2 = ours.unwrapped.np_random, theirs.unwrapped.np_random
    for _ in range(20):
        assert g1.random() == g2.random()
        assert np.array_equal(ours.reset()[0], theirs.reset()[0])
    assert g1.bit_generator.state == g2.bit_generator.state
    ours.unwrapped.np_random = np.random.default_rng(99)
    theirs.unwrapped.np_random = np.random.default_rng(99)
    assert np.array_equal(ours.reset()[0], theirs.reset()[0])


@pytest.mark.parametrize("env_id", [DISCRETE, CONTINUOUS])
@pytest.mark.parametrize("clone", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
def test_pickle_and_deepcopy_continue_the_same_trajectory(env_id, clone):
    env = fastgym.make(env_id, goal_velocity=0.001)
    env.reset(seed=11)
    rng = np.random.default_rng(0)
    act = (lambda: int(rng.integers(3))) if env_id == DISCRETE else (lambda: rng.uniform(-2, 2, 1).astype(np.float32))
    for _ in range(5):
        env.step(act())
    twin = clone(env)
    assert twin.unwrapped.goal_velocity == 0.001
    for _ in range(400):
        a = act()
        r1, r2 = env.step(a), twin.step(a)
        assert_same_step(r1, r2)
        if r1[2] or r1[3]:
            assert np.array_equal(env.reset()[0], twin.reset()[0])
    assert _rng_state(env) == _rng_state(twin)


@pytest.mark.parametrize("cls", [MountainCarEnv, Continuous_MountainCarEnv])
def test_step_before_reset_and_bad_render_mode(cls):
    action = 0 if cls is MountainCarEnv else np.array([0.0], np.float32)
    with pytest.raises(ResetNeeded, match="before reset"):
        cls().step(action)
    with pytest.raises(ValueError, match="render_mode='video'"):
        cls(render_mode="video")


def test_gymnasium_make_with_namespace():
    env = gym.make("fastgym/MountainCar-v0")
    assert isinstance(env.unwrapped, MountainCarEnv)
    play(env, gym.make(DISCRETE), 3, 2, pumping)
    assert isinstance(gym.make("fastgym/MountainCarContinuous-v0").unwrapped, Continuous_MountainCarEnv)


def test_continuous_reward_is_gymnasiums_math_pow():
    """The cost is ``math.pow(action, 2) * 0.1`` through the C library's pow, which is not
    always the correctly rounded ``action * action``: fastgym calls the same pow."""
    env = Continuous_MountainCarEnv()
    env.reset(seed=0)
    forces = np.random.default_rng(8).uniform(-50, 50, 20_000)
    differs = 0
    for f in forces:
        env.state = (np.float32(-0.5), np.float32(0.0))
        reward = env.step(np.array([f]))[1]
        assert reward == 0 - math.pow(f, 2) * 0.1
        differs += reward != 0 - (f * f) * 0.1
    assert differs > 0


# -- pictures ----------------------------------------------------------------------------

# Mean absolute difference, in grey levels over the whole frame, between fastgym's frame
# and Gymnasium's. The drawings differ along anti-aliased edges (the curve above all),
# about 0.11 levels; a blank frame is 1.2 levels or more away, one upside down or mirrored
# 2.3 or more, the car 0.02 off 0.3 or more, the flag at the other env's goal 0.26.
MAX_MEAN_ABS_DIFF = 0.2
POSITIONS = [-0.5, -1.2, 0.0, 0.45, 0.6, -0.9, -0.3]


def gray(frame):
    return frame.astype(np.float64) @ np.array([0.299, 0.587, 0.114])


def mean_abs_diff(a, b):
    return float(np.abs(gray(a) - gray(b)).mean())


@pytest.fixture(scope="module")
def frames():
    pytest.importorskip("pygame")
    out = []
    for env_id, cls in ((DISCRETE, MountainCarEnv), (CONTINUOUS, Continuous_MountainCarEnv)):
        theirs, ours = gym.make(env_id, render_mode="rgb_array").unwrapped, cls(render_mode="rgb_array")
        theirs.reset(seed=0)
        ours.reset(seed=0)
        for p in POSITIONS:
            theirs.state = np.array([p, 0.0])
            ours.state = np.array([p, 0.0])
            out.append((theirs.render(), ours.render(), (env_id, p)))
        theirs.close()
    return out


def test_frames_are_close_to_gymnasiums(frames):
    for theirs, ours, where in frames:
        assert ours.shape == theirs.shape == (400, 600, 3) and ours.dtype == np.uint8
        assert mean_abs_diff(theirs, ours) < MAX_MEAN_ABS_DIFF, where


def test_threshold_rejects_broken_frames(frames):
    for theirs, ours, (env_id, p) in frames:
        goal = 0.5 if env_id == DISCRETE else 0.45
        other_goal = 0.45 if env_id == DISCRETE else 0.5
        broken = [
            np.full_like(ours, 255),
            ours[::-1],
            ours[:, ::-1],
            _core.render_mountain_car(p + 0.02, goal),
            _core.render_mountain_car(p - 0.02, goal),
            _core.render_mountain_car(p, other_goal),
        ]
        # fastgym's frames are now Gymnasium's exactly (tests/test_render.py), so a frame
        # a flag's width away is no longer beyond the closeness threshold: it must differ.
        for frame in broken:
            assert not np.array_equal(theirs, frame), (env_id, p)


@pytest.mark.parametrize("cls", [MountainCarEnv, Continuous_MountainCarEnv])
def test_render_modes(cls):
    env = cls(render_mode="rgb_array")
    with pytest.raises(ResetNeeded):
        env.render()
    env.reset(seed=0)
    a = env.render()
    action = 2 if cls is MountainCarEnv else np.array([1.0], np.float32)
    for _ in range(10):
        env.step(action)
    assert not np.array_equal(a, env.render())
    with pytest.warns(UserWarning, match="without specifying any render mode"):
        assert cls().render() is None


@pytest.mark.parametrize("env_id", [DISCRETE, CONTINUOUS])
def test_human_render_with_the_dummy_driver(env_id):
    env = fastgym.make(env_id, render_mode="human")
    env.reset(seed=0)
    action = 2 if env_id == DISCRETE else np.array([1.0], np.float32)
    for _ in range(3):
        env.step(action)
    env.close()
    assert env.unwrapped.isopen is False


def test_save_side_by_side(frames, tmp_path):
    pygame = pytest.importorskip("pygame")
    theirs, ours, _ = frames[0]
    side_by_side = np.ascontiguousarray(np.concatenate([theirs, np.zeros((400, 8, 3), np.uint8), ours], axis=1))
    path = tmp_path / "mountain_car_compare.png"
    pygame.image.save(pygame.surfarray.make_surface(side_by_side.transpose(1, 0, 2)), str(path))
    assert path.stat().st_size > 0


@pytest.mark.parametrize(
    "changes",
    [
        {"force": 0.002, "gravity": 0.002},
        {"max_speed": 0.03, "goal_position": 0.3},
        {"min_position": -0.7, "max_position": 0.4},
        {"force": 0.0015, "goal_position": -0.2, "max_speed": 0.1},
    ],
)
@pytest.mark.parametrize("seed", [0, 7])
def test_changed_physics_give_gymnasium_s_trajectory(changes, seed):
    ours, theirs = fastgym.make("MountainCar-v0"), gym.make("MountainCar-v0")
    for env in (ours, theirs):
        for name, value in changes.items():
            setattr(env.unwrapped, name, value)
    assert all(getattr(ours.unwrapped, name) == value for name, value in changes.items())
    rng = np.random.default_rng(seed)
    play(ours, theirs, seed, 2, lambda obs, t: int(rng.integers(3)))


def test_changed_physics_survive_pickling_and_reach_the_vector_env():
    env = fastgym.make("MountainCar-v0")
    env.reset(seed=0)
    env.unwrapped.force = 0.003
    twin = pickle.loads(pickle.dumps(env))
    assert twin.unwrapped.force == 0.003
    assert np.array_equal(twin.step(2)[0], env.step(2)[0])
    fast = fastgym.make_vec("MountainCar-v0", 3)
    ref = gym.make_vec("fastgym/MountainCar-v0", 3, vectorization_mode="sync")
    for v in (fast, ref):
        v.reset(seed=0)
        v.set_attr("force", [0.001, 0.002, 0.003])
    assert fast.get_attr("force") == (0.001, 0.002, 0.003)
    for _ in range(20):
        a, b = fast.step(np.array([2, 2, 0])), ref.step(np.array([2, 2, 0]))
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])


@pytest.mark.parametrize(
    "changes",
    [
        {"power": 0.003},
        {"power": np.float32(0.003)},
        {"max_speed": np.float32(0.03), "goal_position": 0.3},
        {"min_position": -0.7, "max_position": 0.4, "min_action": -0.5, "max_action": np.float32(0.5)},
        {"power": 2},
    ],
)
@pytest.mark.parametrize("seed", [1, 8])
def test_continuous_changed_physics_give_gymnasium_s_trajectory_with_their_types(changes, seed):
    ours, theirs = fastgym.make("MountainCarContinuous-v0"), gym.make("MountainCarContinuous-v0")
    for env in (ours, theirs):
        for name, value in changes.items():
            setattr(env.unwrapped, name, value)
    read = [[(type(getattr(env.unwrapped, n)), getattr(env.unwrapped, n)) for n in changes] for env in (ours, theirs)]
    assert read[0] == read[1]
    rng = np.random.default_rng(seed)
    play(ours, theirs, seed, 2, lambda obs, t: rng.uniform(-1.2, 1.2, 1).astype(np.float32))


def test_continuous_physics_survive_pickling_and_reach_the_vector_env():
    env = fastgym.make("MountainCarContinuous-v0")
    env.reset(seed=0)
    env.unwrapped.power = np.float32(0.004)
    twin = pickle.loads(pickle.dumps(env))
    assert type(twin.unwrapped.power) is np.float32 and twin.unwrapped.power == np.float32(0.004)
    push = np.array([1.0], dtype=np.float32)
    assert np.array_equal(twin.step(push)[0], env.step(push)[0])
    fast = fastgym.make_vec("MountainCarContinuous-v0", 3)
    ref = gym.make_vec("fastgym/MountainCarContinuous-v0", 3, vectorization_mode="sync")
    for v in (fast, ref):
        v.reset(seed=0)
        v.set_attr("power", [0.0015, 0.003, np.float32(0.006)])
    for _ in range(20):
        pushes = np.ones((3, 1), dtype=np.float32)
        a, b = fast.step(pushes), ref.step(pushes)
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
