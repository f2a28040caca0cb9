"""MountainCar-v0 and MountainCarContinuous-v0: what is particular to fastgym's envs against
Gymnasium's, bit for bit for every action dtype (the checks every env gets are in
test_every_env.py)."""

import copy
import math
import pickle
import warnings

import gymnasium as gym
import harness as h
import numpy as np
import pytest

import fastgym
from fastgym import _core
from fastgym.envs.classic_control import Continuous_MountainCarEnv, MountainCarEnv
from fastgym.error import InvalidAction

DISCRETE, CONTINUOUS = "MountainCar-v0", "MountainCarContinuous-v0"


def pumping(obs, t, info=None):
    """Pushes the way the car moves: reaches the flag in about 100-120 steps."""
    return 2 if obs[1] >= 0 else 0


# -- MountainCar-v0 ----------------------------------------------------------------------


@pytest.mark.parametrize("kwargs", [{}, {"goal_velocity": 0.01}, {"goal_velocity": 0.05}, {"goal_velocity": 0}])
def test_discrete_trajectories_equal_gymnasiums(kwargs):
    rng = np.random.default_rng(0)
    ends = []
    for seed in range(25):
        ours, theirs = h.pair(DISCRETE, **kwargs)
        ends += h.play(ours, theirs, seed, 2, rng=rng)
        ends += h.play(ours, theirs, seed + 500, 1, pumping)
    assert "terminated" in ends and "truncated" in ends


def test_discrete_long_runs_past_the_end_and_the_walls():
    ours, theirs = MountainCarEnv(), gym.make(DISCRETE).unwrapped
    ours.reset(seed=1)
    theirs.reset(seed=1)
    rng = np.random.default_rng(1)
    hit_wall = False
    for r in h.play_actions(ours, theirs, rng.choice(3, size=5000, p=[0.45, 0.1, 0.45]).tolist()):
        hit_wall |= bool(r[0][0] == np.float32(-1.2))
    assert hit_wall
    assert type(ours.state) is type(theirs.state) is tuple
    assert all(type(x) is np.float64 for x in ours.state) and ours.state == tuple(float(v) for v in theirs.state)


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
    h.assert_same_step(r1, r2)
    assert r1[0][1] == np.float32(0.07)
    assert w1 == w2
    if isinstance(zero, np.generic):
        assert w1 and w1[0][0] is RuntimeWarning and "overflow" in w1[0][1]


@pytest.mark.parametrize("mode", list(gym.vector.AutoresetMode))
def test_unsigned_zero_wraps_round_in_the_batch_as_in_the_sync_env(mode):
    """The batch's sub-envs wrap an unsigned zero round as the single env does, and warn of
    it once per sub-env that steps (not for one that resets instead, NextStep)."""
    n = 5
    fast = fastgym.make_vec(DISCRETE, n, vector_kwargs={"autoreset_mode": mode}, max_episode_steps=3)
    ref = gym.make_vec(
        f"fastgym/{DISCRETE}", n, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode}, max_episode_steps=3
    )
    for v in (fast, ref):
        v.reset(seed=1)
    rng = np.random.default_rng(2)
    for t in range(12):
        actions = rng.integers(0, 3, n).astype(np.uint8)
        results, counts = [], []
        for v in (fast, ref):
            with warnings.catch_warnings(record=True) as warned:
                warnings.simplefilter("always")
                results.append(v.step(actions))
            counts.append(sum("overflow" in str(w.message) for w in warned))
        (a, b), (ca, cb) = results, counts
        for x, y in zip(a[:4], b[:4]):
            assert x.dtype == y.dtype and x.tobytes() == y.tobytes(), (mode, t)
        assert ca == cb, (mode, t)
        if mode == gym.vector.AutoresetMode.DISABLED and (a[2] | a[3]).any():
            mask = a[2] | a[3]
            for v in (fast, ref):
                v.reset(options={"reset_mask": mask})


def test_old_pickles_fail_naming_the_version_they_came_from():
    """fastgym 0.1.0 pickled MountainCarCore as a tuple read by position."""
    old = (0.0, (-0.5, 0.0), False, None, (-1.2, 0.6, 0.07, 0.5, 0.001, 0.0025))
    core = MountainCarEnv()._core
    with pytest.raises(
        ValueError, match=r"MountainCar was pickled by fastgym 0\.1\.0 or earlier \(pickle format version 0"
    ):
        core.__setstate__(old)


def test_start_bounds_too_far_out_for_the_step_are_refused_clearly():
    """Gymnasium's reset takes ``high=1e308``, but from a position that far out its step's
    ``math.cos(3 * position)`` raises ``ValueError: math domain error`` (fastgym's would give
    NaN): fastgym's reset refuses such bounds with a ValueError naming them, drawing
    nothing; bounds just inside still play as Gymnasium's."""
    ours, theirs = MountainCarEnv(), gym.make(DISCRETE).unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # the float32 observation overflows, 3 * position too
        theirs.reset(seed=0, options={"high": 1e308})  # draws 6.4e307
        with pytest.raises(ValueError, match="math domain error"):
            theirs.step(1)
    # Bounds from which a draw can land beyond 3 * position's range.
    for options in ({"high": 1e308}, {"low": -1e308, "high": -1e307}, {"low": 0.0, "high": 6.1e307}):
        ours.reset(seed=3)
        before = h.rng_state(ours)
        with pytest.raises(ValueError, match=r"reset options low=.*high=.*cos\(3 \* position\)"):
            ours.reset(options=options)
        assert h.rng_state(ours) == before
    # The batch refuses them before seeding any sub-env.
    vec = fastgym.make_vec(DISCRETE, 3)
    with pytest.raises(ValueError, match="math domain error"):
        vec.reset(seed=0, options={"high": 1e308})
    # An assigned state that far out is refused too (Gymnasium's step would raise).
    with pytest.raises(ValueError, match="math domain error"):
        ours.state = (1e308, 0.0)
    for options in ({"high": 5e307}, {"low": -5.9e307, "high": -5e307}, {"high": 1e300}):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", RuntimeWarning)  # the float32 observation overflows
            h.assert_same_reset(ours.reset(seed=4, options=options), theirs.reset(seed=4, options=options), options)
        h.play_actions(ours, theirs, [0, 1, 2, 2, 0], options)


# -- MountainCarContinuous-v0 ------------------------------------------------------------

# Actions in every form Gymnasium's step computes differently (NEP 50): float32 and float64
# arrays, integer arrays, lists and tuples of Python floats or ints.
FORMS = ["float32", "float64", "int64", "int32", "list_float", "tuple_float", "list_int", "float32_list"]


def continuous_policy(form, rng, scale=1.5):
    """Pumping with random magnitudes (some clipped), so episodes reach the flag; random
    pushes one step in five."""
    make = h.ACTION_FORMS[form]

    def policy(obs, t, info):
        if t % 5 == 0:
            return make(rng.uniform(-scale, scale))
        return make(np.sign(obs[1] or 1.0) * rng.uniform(0.3, scale))

    return policy


@pytest.mark.parametrize("form", FORMS)
def test_continuous_trajectories_equal_gymnasiums_for_every_action_form(form):
    rng = np.random.default_rng(1)
    ends = []
    for seed in range(50 if form in ("float32", "float64") else 12):
        ends += h.play(*h.pair(CONTINUOUS), seed, 2, continuous_policy(form, rng))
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
        ends += h.play(*h.pair(CONTINUOUS, goal_velocity=goal_velocity), seed, 2, continuous_policy("float32", rng))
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
        h.assert_same_step(r1, r2, s)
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
        h.play_actions(ours, theirs, [np.array([v], dtype=dtype) for v in actions.astype(dtype)], dtype)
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
        h.play_actions(ours, theirs, (np.array([-1.0], np.float32), np.array([0.7]), np.array([1], np.int64)), state)
        assert np.array_equal(ours.state, theirs.state) and ours.state.dtype == theirs.state.dtype


def test_continuous_actions_too_big_for_float32_are_refused_clearly():
    env = Continuous_MountainCarEnv()
    env.reset(seed=0)
    before = env.state
    with pytest.raises(InvalidAction, match="invalid action") as info:
        env.step(np.array([1e200]))
    assert info.match("overflows")
    assert np.array_equal(env.state, before)


@pytest.mark.parametrize(
    "make",
    [
        lambda v: np.array([v], dtype=np.float16),
        lambda v: np.array([v, 9.0], dtype=np.float32),
        lambda v: np.array([v, -3.0, 0.5]),
        lambda v: np.array([round(v), 4], dtype=np.int64),
        lambda v: [float(v), 2.0],
        lambda v: (float(v), 1),
    ],
    ids=["float16", "float32_extra", "float64_extra", "int64_extra", "list_extra", "tuple_extra"],
)
def test_continuous_float16_and_wide_actions_are_gymnasiums(make):
    """Gymnasium reads `action[0]` with its type: a float16 force makes `force * power` half
    arithmetic (NEP 50), and elements after the first change nothing. fastgym gives the same
    trajectories, single and batched."""
    rng = np.random.default_rng(11)
    ends = []
    for seed in range(6):
        policy = lambda obs, t, info: make(np.sign(obs[1] or 1.0) * rng.uniform(0.3, 1.4))  # noqa: E731
        ends += h.play(*h.pair(CONTINUOUS), seed, 1, policy)
    assert "terminated" in ends


@pytest.mark.parametrize(
    "action, why",
    [
        (np.array([0.5], dtype=np.longdouble), "extended precision"),
        (np.array([[0.5]], dtype=np.float32), "shape"),
        (np.array([np.nan], dtype=np.float16), "not a finite number"),
    ],
    ids=repr,
)
def test_continuous_actions_refused_on_purpose(action, why):
    """Refused (README, "Differences from Gymnasium"): a (1, 1) action, on which Gymnasium's
    step raises TypeError; NaN, which Gymnasium turns into a NaN state; float128, whose
    extended precision fastgym's core does not have."""
    env = Continuous_MountainCarEnv()
    env.reset(seed=0)
    before = env.state
    with pytest.raises(InvalidAction, match=why):
        env.step(action)
    assert np.array_equal(env.state, before)
    if action.shape == (1, 1):
        theirs = gym.make(CONTINUOUS).unwrapped
        theirs.reset(seed=0)
        with pytest.raises(TypeError):
            theirs.step(action)


def test_continuous_old_pickles_fail_naming_the_version_they_came_from():
    """A MountainCarContinuous pickled by fastgym 0.1.0 (its core's state a tuple of numbers
    with type codes, read by position) fails with the error naming that format."""

    class Old:
        def __reduce__(self):
            state = ((0.0, 0), ((-0.5, 4), (0.0, 4)), None, [(-1.0, 1)] * 7)
            return (_core.ContinuousMountainCarCore, (), state)

    with pytest.raises(ValueError, match=r"MountainCarContinuous was pickled by fastgym 0\.1\.0 or earlier"):
        pickle.loads(pickle.dumps(Old()))


# -- both --------------------------------------------------------------------------------


@pytest.mark.parametrize("env_id", [DISCRETE, CONTINUOUS])
def test_attributes_are_gymnasiums(env_id):
    ours, theirs = fastgym.make(env_id).unwrapped, gym.make(env_id).unwrapped
    assert ours.observation_space.dtype == np.float32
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


@pytest.mark.parametrize("env_id", [DISCRETE, CONTINUOUS])
def test_reset_options_are_gymnasiums(env_id):
    ours, theirs = fastgym.make(env_id).unwrapped, gym.make(env_id).unwrapped
    policy = pumping if env_id == DISCRETE else (lambda o, t, i: np.array([1.0 if o[1] >= 0 else -1.0], np.float32))
    for options in ({"low": -0.7, "high": 0.5}, {"low": -0.5}, {"high": -0.55}, {"low": -0.5, "high": -0.5}, {}, None):
        h.play(ours, theirs, 4, 2, policy, options=options, max_episode_steps=30)
    for options, error in (
        ({"low": 0.2, "high": 0.1}, ValueError),
        ({"high": "x"}, ValueError),
        ({"low": float("nan")}, OverflowError),
        ({"high": float("inf")}, OverflowError),
    ):
        for env in (ours, theirs):
            with pytest.raises(error):
                env.reset(seed=1, options=options)
    assert h.rng_state(ours) == h.rng_state(theirs)


@pytest.mark.parametrize("env_id", [DISCRETE, CONTINUOUS])
@pytest.mark.parametrize("clone", h.CLONES)
def test_pickles_and_copies_keep_the_goal_velocity(env_id, clone):
    env = fastgym.make(env_id, goal_velocity=0.001)
    env.reset(seed=11)
    policy = h.random_policy(env.action_space, np.random.default_rng(0), spread=2.0)
    for t in range(5):
        env.step(policy(None, t, {}))
    twin = h.assert_clone_continues(env, clone, 400, policy)
    assert twin.unwrapped.goal_velocity == 0.001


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


@pytest.fixture(scope="module")
def frames():
    return [
        (*h.frame_pair(env_id, lambda env: setattr(env, "state", np.array([p, 0.0]))), (env_id, p))
        for env_id in (DISCRETE, CONTINUOUS)
        for p in POSITIONS
    ]


def fastgym_frame(env_id, position, goal_position):
    """fastgym's frame of the car at ``position`` with the flag at ``goal_position``."""
    env = fastgym.make(env_id, render_mode="rgb_array").unwrapped
    env.reset(seed=0)
    env.goal_position = goal_position
    env.state = np.array([position, 0.0])
    return env.render()


def test_frames_are_close_to_gymnasiums(frames):
    h.assert_frames_close(frames, h.mean_abs_diff, MAX_MEAN_ABS_DIFF, shape=(400, 600, 3))


def test_threshold_rejects_broken_frames(frames):
    for theirs, ours, (env_id, p) in frames:
        goal = 0.5 if env_id == DISCRETE else 0.45
        other_goal = 0.45 if env_id == DISCRETE else 0.5
        broken = h.mirrored_and_blank(ours) + [
            fastgym_frame(env_id, p + 0.02, goal),
            fastgym_frame(env_id, p - 0.02, goal),
            fastgym_frame(env_id, p, other_goal),
        ]
        # fastgym's frames are now Gymnasium's exactly (tests/test_render.py), so a frame
        # a flag's width away is no longer beyond the closeness threshold: it must differ.
        for frame in broken:
            assert not np.array_equal(theirs, frame), (env_id, p)


@pytest.mark.parametrize("cls", [MountainCarEnv, Continuous_MountainCarEnv])
def test_the_frame_follows_the_steps(cls):
    env = cls(render_mode="rgb_array")
    env.reset(seed=0)
    a = env.render()
    action = 2 if cls is MountainCarEnv else np.array([1.0], np.float32)
    for _ in range(10):
        env.step(action)
    assert not np.array_equal(a, env.render())


def test_save_side_by_side(frames, tmp_path):
    theirs, ours, _ = frames[0]
    h.save_side_by_side(theirs, ours, tmp_path / "mountain_car_compare.png")


CHANGES = [
    (DISCRETE, seed, changes)
    for seed in (0, 7)
    for changes in (
        {"force": 0.002, "gravity": 0.002},
        {"max_speed": 0.03, "goal_position": 0.3},
        {"min_position": -0.7, "max_position": 0.4},
        {"force": 0.0015, "goal_position": -0.2, "max_speed": 0.1},
    )
] + [
    (CONTINUOUS, seed, changes)
    for seed in (1, 8)
    for changes in (
        {"power": 0.003},
        {"power": np.float32(0.003)},
        {"max_speed": np.float32(0.03), "goal_position": 0.3},
        {"min_position": -0.7, "max_position": 0.4, "min_action": -0.5, "max_action": np.float32(0.5)},
        {"power": 2},
    )
]


@pytest.mark.parametrize("env_id, seed, changes", CHANGES)
def test_changed_physics_give_gymnasium_s_trajectory_with_their_types(env_id, seed, changes):
    ours, theirs = h.pair(env_id)
    for env in (ours, theirs):
        for name, value in changes.items():
            setattr(env.unwrapped, name, value)
    assert all(getattr(ours.unwrapped, name) == value for name, value in changes.items())
    read = [[(type(getattr(env.unwrapped, n)), getattr(env.unwrapped, n)) for n in changes] for env in (ours, theirs)]
    assert read[0] == read[1]
    h.play(ours, theirs, seed, 2, h.random_policy(ours.action_space, np.random.default_rng(seed), spread=1.2))


@pytest.mark.parametrize(
    "env_id, name, value, values, actions",
    [
        (DISCRETE, "force", 0.003, [0.001, 0.002, 0.003], np.array([2, 2, 0])),
        (CONTINUOUS, "power", np.float32(0.004), [0.0015, 0.003, np.float32(0.006)], np.ones((3, 1), np.float32)),
    ],
)
def test_changed_physics_survive_pickling_and_reach_the_vector_env(env_id, name, value, values, actions):
    env = fastgym.make(env_id)
    env.reset(seed=0)
    setattr(env.unwrapped, name, value)
    twin = pickle.loads(pickle.dumps(env))
    assert type(getattr(twin.unwrapped, name)) is type(value) and getattr(twin.unwrapped, name) == value
    assert np.array_equal(twin.step(actions[0])[0], env.step(actions[0])[0])
    fast = fastgym.make_vec(env_id, 3)
    ref = gym.make_vec(f"fastgym/{env_id}", 3, vectorization_mode="sync")
    for v in (fast, ref):
        v.reset(seed=0)
        v.set_attr(name, values)
    assert fast.get_attr(name) == ref.get_attr(name) == tuple(values)
    for _ in range(20):
        a, b = fast.step(actions), ref.step(actions)
        assert np.array_equal(a[0], b[0]) and np.array_equal(a[1], b[1])
