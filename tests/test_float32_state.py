"""A float32 (or float16) state assigned by hand to a classic-control env: Gymnasium keeps
NumPy's types, so its next step computes in that precision (NEP 50), with NumPy's own
float32 ``np.sin``/``np.cos``; fastgym's must give the same bits and the same types."""

import zlib

import gymnasium as gym
import harness as h
import numpy as np
import pytest

import fastgym
from fastgym import _core

pytestmark = h.QUIET


def _bits_equal(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Elementwise: the same float32 bits, or both NaN."""
    return (a.view(np.uint32) == b.view(np.uint32)) | (np.isnan(a) & np.isnan(b))


def _float32_inputs(n: int, rng: np.random.Generator) -> np.ndarray:
    """Angles of every size: those a state holds, the Cody-Waite range's edges, the C
    library fallback beyond them, random bit patterns (every exponent), and specials."""
    parts = [
        rng.uniform(-np.pi, np.pi, n).astype(np.float32),
        rng.uniform(-100, 100, n).astype(np.float32),
        rng.uniform(-2e5, 2e5, n // 4).astype(np.float32),  # both sides of 71476 and 117436
        rng.integers(0, 2**32, n, dtype=np.uint64).astype(np.uint32).view(np.float32),
        np.array([0.0, -0.0, np.inf, -np.inf, np.nan, 71476.0625, 71476.07, 117435.992, 117436.0], np.float32),
        np.nextafter(np.float32([71476.0625, 117435.992]), np.float32(np.inf)),
    ]
    return np.concatenate(parts)


@pytest.mark.parametrize("cos", [False, True], ids=["sin", "cos"])
@pytest.mark.filterwarnings("ignore:invalid value encountered")  # infinities and NaN among the inputs
def test_the_cores_float32_trig_is_numpys(cos):
    """Millions of float32 inputs: the core's sine and cosine are NumPy's bit for bit, in
    the polynomial's range and in the C library fallback beyond it."""
    x = _float32_inputs(1_000_000, np.random.default_rng(5))
    want = (np.cos if cos else np.sin)(x)
    got = _core.np_trig_f32(x, cos)
    same = _bits_equal(got, want)
    assert same.all(), (x[~same][:5], got[~same][:5], want[~same][:5])
    # Not the rounded float64 result: the cases where NumPy differs from it are covered.
    rounded = (np.cos if cos else np.sin)(x.astype(np.float64)).astype(np.float32)
    assert (~_bits_equal(rounded, want)).sum() > 1000
    # Scalars take the same loop as arrays.
    for v in x[:2000]:
        f = np.cos if cos else np.sin
        assert _bits_equal(np.array([f(v)]), _core.np_trig_f32(np.array([v]), cos)).all()


def _pair(env_id: str, seed: int | None, **attrs):
    """fastgym's and Gymnasium's unwrapped env, given ``attrs``, each reset with ``seed``
    (unless it is None)."""
    ours, theirs = fastgym.make(env_id).unwrapped, gym.make(env_id).unwrapped
    for k, v in attrs.items():
        setattr(ours, k, v)
        setattr(theirs, k, v)
    if seed is not None:
        ours.reset(seed=seed)
        theirs.reset(seed=seed)
    return ours, theirs


def _assign_state(ours, theirs, state: np.ndarray, where) -> None:
    """Assign ``state`` by hand to both envs; each reads it back as the other does."""
    ours.state, theirs.state = state, state.copy()
    h.assert_same_value(ours.state, theirs.state, where)


@pytest.mark.parametrize("dtype", [np.float32, np.float16])
@pytest.mark.parametrize("integrator", ["euler", "semi-implicit"])
def test_cartpole_steps_an_assigned_state_in_its_dtype(dtype, integrator):
    """Assigned float32/float16 states, small and large (so that termination, and NumPy's
    trig in every quadrant, are reached): each next step is Gymnasium's, bits, types and
    the state's dtype before and after (float64 again, as Gymnasium stores it)."""
    rng = np.random.default_rng(11)
    ours, theirs = _pair("CartPole-v1", 3, kinematics_integrator=integrator)
    plain = fastgym.make("CartPole-v1").unwrapped
    plain.kinematics_integrator = integrator
    differs = 0
    for k in range(1000):
        scale = [0.05, 0.3, 3.0, 40.0][k % 4]
        state = (rng.uniform(-1, 1, 4) * scale * [2.4, 2.0, 0.21, 3.0]).astype(dtype)
        _assign_state(ours, theirs, state, k)
        a = int(rng.integers(2))
        h.assert_same_step(ours.step(a), theirs.step(a), k)
        h.assert_same_value(ours.state, theirs.state, k)
        assert ours.state.dtype == np.float64
        # The float64 arithmetic of the same values would differ: the test can tell.
        plain.reset(seed=0)
        plain.state = state.astype(np.float64)
        plain.step(a)
        differs += not np.array_equal(plain.state, theirs.state)
        # Steps after it are float64 again, as Gymnasium's.
        h.assert_same_step(ours.step(1 - a), theirs.step(1 - a), k)
    assert differs > 600, differs


def test_cartpole_observation_assigned_back_continues_as_gymnasium():
    """The use case: an observation (float32) assigned as the state, over whole episodes,
    single env and through the vector env's set_attr and state."""
    rng = np.random.default_rng(2)
    for seed in range(20):
        ours, theirs = _pair("CartPole-v1", None)
        obs, _ = ours.reset(seed=seed)
        theirs.reset(seed=seed)
        for t in range(200):
            if t % 3 == 0:
                ours.state, theirs.state = obs, obs.copy()
            a = int(rng.integers(2))
            r1, r2 = ours.step(a), theirs.step(a)
            h.assert_same_step(r1, r2, (seed, t))
            obs = r1[0]
            if r1[2]:
                break


def test_cartpole_vector_env_set_attr_keeps_the_dtype():
    n = 4
    ours = fastgym.make_vec("CartPole-v1", n, vectorization_mode="vector_entry_point")
    theirs = gym.make_vec("CartPole-v1", n, vectorization_mode="sync")
    o1, _ = ours.reset(seed=8)
    theirs.reset(seed=8)
    rng = np.random.default_rng(4)
    for t in range(60):
        if t % 5 == 0:
            states = [(rng.uniform(-1, 1, 4) * [2.4, 2, 0.2, 3]).astype(np.float32) for _ in range(n)]
            ours.set_attr("state", states)
            theirs.set_attr("state", [s.copy() for s in states])
            for a, b in zip(ours.get_attr("state"), theirs.get_attr("state")):
                h.assert_same_value(a, b, t)
        actions = rng.integers(2, size=n)
        r1, r2 = ours.step(actions), theirs.step(actions)
        for x, y in zip(r1[:4], r2[:4]):
            assert np.array_equal(x, y) and x.dtype == y.dtype, t
    ours.close()
    theirs.close()


def test_cartpole_vector_state_assignment_keeps_float32():
    """``FastVectorEnv.state = columns`` of float32: each sub-env steps as a single env (as
    Gymnasium's SyncVectorEnv's sub-envs do) with that state."""
    n = 3
    ours = fastgym.make_vec("CartPole-v1", n, vectorization_mode="vector_entry_point")
    theirs = gym.make_vec("CartPole-v1", n, vectorization_mode="sync")
    ours.reset(seed=1)
    theirs.reset(seed=1)
    rng = np.random.default_rng(9)
    for t in range(20):
        columns = (rng.uniform(-1, 1, (4, n)) * np.array([[2.4], [2], [0.2], [3]])).astype(np.float32)
        ours.state = columns
        theirs.set_attr("state", [columns[:, i].copy() for i in range(n)])
        actions = rng.integers(2, size=n)
        r1, r2 = ours.step(actions), theirs.step(actions)
        for x, y in zip(r1[:4], r2[:4]):
            assert np.array_equal(x, y) and x.dtype == y.dtype, t
        assert np.array_equal(ours.state, np.stack(theirs.get_attr("state"), axis=1))


#: Pendulum actions of each dtype a caller might give (the dtype decides the precision).
_PENDULUM_ACTIONS = {
    "float32": lambda v: np.array([v], np.float32),
    "float64": lambda v: np.array([v], np.float64),
    "float16": lambda v: np.array([v], np.float16),
    "int64": lambda v: np.array([round(v)], np.int64),
    "mixed": lambda v: np.array([v], [np.float32, np.float64][int(abs(v) * 1000) % 2]),
}


@pytest.mark.parametrize("dtype", [np.float32, np.float16, np.float64])
@pytest.mark.parametrize("action", list(_PENDULUM_ACTIONS))
@pytest.mark.parametrize(
    "attrs",
    [
        {},
        {"g": np.float32(9.81)},
        {"l": np.float32(1.3), "m": 0.7},
        {"max_torque": np.float64(1.5), "dt": np.float32(0.05)},
        {"max_speed": np.float32(6), "m": np.float16(1.5)},
    ],
    ids=["plain", "g32", "ml", "torque64-dt32", "speed32-m16"],
)
def test_pendulum_keeps_an_assigned_states_dtype_for_the_episode(dtype, action, attrs):
    """A float32/float16 state assigned by hand, then whole episodes of steps: every step is
    Gymnasium's (observation bits, the reward's value and NumPy type, `np.float32` while
    the arithmetic stays float32) and the state keeps Gymnasium's dtype after each step;
    assigned again every so often, at angles of every size."""
    rng = np.random.default_rng(zlib.crc32(f"pendulum {np.dtype(dtype)} {action} {sorted(attrs)}".encode()))
    form = _PENDULUM_ACTIONS[action]
    reward_types = set()
    for seed in range(2):
        ours, theirs = _pair("Pendulum-v1", seed, **attrs)
        for t in range(200):
            if t % 50 == 0:
                scale = [1.0, 4.0, 100.0, 3000.0][(t // 50 + seed) % 4]
                state = (rng.uniform(-1, 1, 2) * [scale, 8.0]).astype(dtype)
                _assign_state(ours, theirs, state, (seed, t))
                h.assert_same_value(ours._get_obs(), theirs._get_obs(), (seed, t))
            a = form(rng.uniform(-2.5, 2.5))
            r1, r2 = ours.step(a), theirs.step(a.copy())
            h.assert_same_step(r1, r2, (seed, t, a))
            h.assert_same_value(ours.state, theirs.state, (seed, t))
            h.assert_same_value(ours.last_u, theirs.last_u, (seed, t))
            reward_types.add(type(r2[1]))
    if action in ("float32", "float16") and dtype == np.float32 and not attrs:
        assert reward_types == {np.float32}, reward_types


def test_pendulum_float32_state_through_make():
    """Through ``make``'s wrappers, with the action space's float32 samples."""
    ours, theirs = fastgym.make("Pendulum-v1"), gym.make("Pendulum-v1")
    ours.reset(seed=4)
    theirs.reset(seed=4)
    state = np.float32([2.5, -3.0])
    ours.unwrapped.state, theirs.unwrapped.state = state, state.copy()
    for t in range(250):
        a = ours.action_space.sample()
        r1, r2 = ours.step(a), theirs.step(a)
        h.assert_same_step(r1, r2, t)
        if r1[3]:
            break


#: MountainCar actions as a caller might give them: a Python int, or a NumPy integer (whose
#: `action - 1` NumPy 2 treats as strong, where a Python int's is weak).
_MC_ACTIONS = {
    "int": int,
    "int64": np.int64,
    "int8": np.int8,
    "uint8": np.uint8,
    "mixed": lambda a: [int, np.int64][a % 2](a),
}


@pytest.mark.parametrize("dtype", [np.float32, np.float16, np.float64])
@pytest.mark.parametrize("form", list(_MC_ACTIONS))
@pytest.mark.filterwarnings("ignore:overflow encountered")  # np.uint8(0) - 1, as in Gymnasium
def test_mountain_car_steps_an_assigned_state_as_gymnasium(dtype, form):
    """Float32/float16 states assigned by hand, over whole episodes: each step is
    Gymnasium's (observation, reward, flags) and so is the state after it, a tuple whose
    items keep NumPy 2's types (float32 with Python int actions, float64 once a NumPy int
    has promoted it, the int 0 at the left wall)."""
    rng = np.random.default_rng(zlib.crc32(f"mountain car {np.dtype(dtype)} {form}".encode()))
    make = _MC_ACTIONS[form]
    kinds = set()
    for seed in range(8):
        ours, theirs = _pair("MountainCar-v0", seed)
        for t in range(200):
            if t % 40 == 0:
                # Near the left wall, the goal, and anywhere.
                centre = [-1.19, 0.49, rng.uniform(-1.2, 0.6)][(t // 40 + seed) % 3]
                state = np.array([centre + rng.uniform(-0.02, 0.02), rng.uniform(-0.07, 0.07)]).astype(dtype)
                _assign_state(ours, theirs, state, (seed, t))
            a = make(int(rng.integers(3)))
            r1, r2 = ours.step(a), theirs.step(a)
            h.assert_same_step(r1, r2, (seed, t, a))
            h.assert_same_value(ours.state, theirs.state, (seed, t))
            kinds.add(tuple(type(v).__name__ for v in theirs.state))
            if r1[2]:
                break
    if dtype == np.float32 and form == "int":
        assert ("float32", "float32") in kinds and ("float32", "int") in kinds, kinds


def test_mountain_car_float32_state_promotes_with_a_numpy_action():
    """The difference the action's type makes: the same float32 state stepped with ``1`` and
    with ``np.int64(1)`` gives other bits, each Gymnasium's."""
    state = np.float32([-0.52, 0.0123])
    results = []
    for a in (2, np.int64(2)):
        ours, theirs = _pair("MountainCar-v0", 0)
        ours.state, theirs.state = state, state.copy()
        h.assert_same_step(ours.step(a), theirs.step(a))
        h.assert_same_value(ours.state, theirs.state)
        results.append(theirs.state)
    assert type(results[0][1]) is np.float32 and type(results[1][1]) is np.float64


@pytest.mark.parametrize("dtype", [np.float16, np.float32, np.float64])
def test_acrobot_assigned_state_keeps_its_dtype_until_the_step(dtype):
    """A float16 (or float32) state assigned by hand reads back with its dtype, and its
    observation (``_get_ob``: NumPy's cosine and sine of that dtype) and termination test
    are Gymnasium's; the step from it is float64 (``np.append`` of the Python float torque
    promotes), also as Gymnasium's, over whole episodes."""
    rng = np.random.default_rng(7)
    differs = 0
    for seed in range(10):
        ours, theirs = _pair("Acrobot-v1", seed)
        for t in range(150):
            if t % 10 == 0:
                scale = [0.1, 3.0, 12.0][t % 3]
                state = (rng.uniform(-1, 1, 4) * [scale, scale, 4.0, 9.0]).astype(dtype)
                _assign_state(ours, theirs, state, (seed, t))
                obs = theirs._get_ob()
                h.assert_same_value(ours._get_ob(), obs, (seed, t))
                assert ours._terminal() == theirs._terminal(), (seed, t)
                wide = np.array([np.cos(state[0].astype(np.float64)), np.sin(state[0].astype(np.float64))], np.float32)
                differs += not np.array_equal(obs[:2], wide)
            a = int(rng.integers(3))
            h.assert_same_step(ours.step(a), theirs.step(a), (seed, t))
            h.assert_same_value(ours.state, theirs.state, (seed, t))
    if dtype != np.float64:
        assert differs > 5, differs  # the dtype's own trig is not the float64 one's


@pytest.mark.parametrize(
    ("dtype", "attrs"),
    [
        (np.float32, {"gravity": np.float64(9.8)}),
        (np.float32, {"gravity": np.int64(10)}),
        (np.float32, {"force_mag": np.float64(10.0), "tau": np.float64(0.02)}),
        (np.float32, {"x_threshold": np.float64(0.3)}),
        (np.float32, {"masspole": np.float32(0.2), "length": np.float64(0.6)}),
        (np.float16, {"gravity": np.float32(9.8)}),
        (np.float16, {"tau": np.float32(0.02), "polemass_length": np.float32(0.05)}),
        (np.float16, {"theta_threshold_radians": np.float32(0.1)}),
        (np.float16, {"gravity": np.float16(9.8), "total_mass": 1.1}),
        (np.float64, {"gravity": np.float32(9.8), "tau": np.int64(1)}),
    ],
    ids=lambda v: "-".join(f"{k}={type(x).__name__}" for k, x in v.items()) if isinstance(v, dict) else v.__name__,
)
def test_cartpole_numpy_parameters_promote_an_assigned_states_step(dtype, attrs):
    """NumPy scalar parameters keep their type, as Gymnasium's attributes do, and promote
    the step from a float32/float16 state as NumPy 2 does (a float64 or integer parameter
    to float64, a float32 one a float16 state to float32): bits, types, termination."""
    rng = np.random.default_rng(len(attrs) * 31 + dtype(0).itemsize)
    ours, theirs = _pair("CartPole-v1", 1, **attrs)
    for k in attrs:
        h.assert_same_value(getattr(ours, k), getattr(theirs, k), k)
    # Python floats of the same values would give other bits: the types matter.
    plain = fastgym.make("CartPole-v1").unwrapped
    for name, v in attrs.items():
        setattr(plain, name, float(v))
    differs = 0
    for k in range(600):
        scale = [0.05, 0.3, 3.0][k % 3]
        state = (rng.uniform(-1, 1, 4) * scale * [2.4, 2.0, 0.21, 3.0]).astype(dtype)
        ours.state, theirs.state = state, state.copy()
        a = int(rng.integers(2))
        h.assert_same_step(ours.step(a), theirs.step(a), k)
        h.assert_same_value(ours.state, theirs.state, k)
        plain.reset(seed=0)
        plain.state = state
        plain.step(a)
        differs += not np.array_equal(plain.state, theirs.state)
    # Where a parameter widens the arithmetic (not the thresholds, which only compare).
    widening = [
        k
        for k, v in attrs.items()
        if "threshold" not in k and isinstance(v, np.generic) and np.result_type(v, dtype) != dtype
    ]
    if widening:
        assert differs > 30, (widening, differs)


@pytest.mark.parametrize(
    ("env_id", "dtype", "scale", "actions"),
    [
        ("Pendulum-v1", np.float32, [3, 8], lambda rng, n: rng.uniform(-2, 2, (n, 1)).astype(np.float32)),
        ("Pendulum-v1", np.float16, [3, 8], lambda rng, n: rng.uniform(-2, 2, (n, 1)).astype(np.float16)),
        ("MountainCar-v0", np.float32, [1.2, 0.07], lambda rng, n: rng.integers(3, size=n)),
        # A list of Python ints: each sub-env gets a Python int (weak), so the state stays float32.
        ("MountainCar-v0", np.float32, [1.2, 0.07], lambda rng, n: rng.integers(3, size=n).tolist()),
        ("Acrobot-v1", np.float16, [3, 3, 4, 9], lambda rng, n: rng.integers(3, size=n)),
    ],
    ids=lambda v: v.__name__ if isinstance(v, type) else None,
)
def test_vector_env_set_attr_keeps_the_states_dtype(env_id, dtype, scale, actions):
    """States assigned through the vector env's ``set_attr`` step each sub-env as Gymnasium's
    sync vector env steps its own (rewards a float64 array there), and read back alike."""
    n = 3
    ours = fastgym.make_vec(env_id, n, vectorization_mode="vector_entry_point")
    theirs = gym.make_vec(env_id, n, vectorization_mode="sync")
    ours.reset(seed=5)
    theirs.reset(seed=5)
    rng = np.random.default_rng(2)
    for t in range(60):
        if t % 15 == 0:
            states = [(rng.uniform(-1, 1, len(scale)) * scale).astype(dtype) for _ in range(n)]
            ours.set_attr("state", states)
            theirs.set_attr("state", [s.copy() for s in states])
        a = actions(rng, n)
        r1, r2 = ours.step(a), theirs.step(a)
        for x, y in zip(r1[:4], r2[:4]):
            h.assert_same_value(x, y, t)
        for x, y in zip(ours.get_attr("state"), theirs.get_attr("state")):
            h.assert_same_value(x, y, t)
    ours.close()
    theirs.close()


@pytest.mark.parametrize(
    ("env_id", "shape"),
    [("CartPole-v1", 4), ("Pendulum-v1", 2), ("Acrobot-v1", 4), ("MountainCar-v0", 2)],
)
def test_a_state_of_another_shape_is_refused_naming_the_expected_one(env_id, shape):
    """An assigned state must have the state's shape: another length (or a 2-d array) is
    refused, naming the shape expected, and leaves the state as it was."""
    env = fastgym.make(env_id).unwrapped
    env.reset(seed=0)
    before = env.state
    for bad in (np.zeros(shape + 1, np.float32), np.zeros(shape - 1), np.zeros((1, shape))):
        with pytest.raises(ValueError, match=rf"expected {shape} numbers .*\(shape \({shape},\)\)"):
            env.state = bad
        h.assert_same_value(env.state, before)


def test_mountain_car_pickles_each_state_value_with_its_type():
    """One state field carries the types (a float32 position, the wall's int 0): a pickle
    taken there goes on as the env does, types and all."""
    import pickle

    ours, theirs = _pair("MountainCar-v0", 0)
    state = np.float32([-1.19, -0.05])
    ours.state, theirs.state = state, state.copy()
    h.assert_same_step(ours.step(0), theirs.step(0))
    assert [type(v) for v in theirs.state] == [np.float32, int]
    twin = pickle.loads(pickle.dumps(ours))
    h.assert_same_value(twin.state, theirs.state)
    for t in range(30):
        h.assert_same_step(twin.step(2), theirs.step(2), t)
        h.assert_same_value(twin.state, theirs.state, t)
    with pytest.raises(ValueError, match="integral Python int|float64, float32 or float16"):
        ours._core.set("state", [np.int64(1), 0.0])


@pytest.mark.parametrize("core", ["AcrobotCore", "MountainCarCore"])
def test_pickles_from_before_the_state_changed_fail_naming_their_version(core):
    """Acrobot's `float32` field became `state_dtype`, MountainCar's dtype fields went into
    its state's values: their pickles are format version 2, and a version 1 one is refused
    naming its version (rather than loading a float32 state as float64)."""
    env = getattr(_core, core)()
    saved = env.__getstate__()
    assert saved["version"] == 2
    saved["version"] = 1
    with pytest.raises(ValueError, match="pickled in format version 1; .* reads version 2"):
        env.__setstate__(saved)
