"""A float32 (or float16) state assigned by hand to a classic-control env: Gymnasium keeps
NumPy's types, so its next step computes in that precision (NEP 50), with NumPy's own
float32 ``np.sin``/``np.cos``; fastgym's must give the same bits and the same types."""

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


def _cartpole_pair(**attrs):
    ours, theirs = fastgym.make("CartPole-v1").unwrapped, gym.make("CartPole-v1").unwrapped
    for k, v in attrs.items():
        setattr(ours, k, v)
        setattr(theirs, k, v)
    return ours, theirs


@pytest.mark.parametrize("dtype", [np.float32, np.float16])
@pytest.mark.parametrize("integrator", ["euler", "semi-implicit"])
def test_cartpole_steps_an_assigned_state_in_its_dtype(dtype, integrator):
    """Assigned float32/float16 states, small and large (so that termination, and NumPy's
    trig in every quadrant, are reached): each next step is Gymnasium's, bits, types and
    the state's dtype before and after (float64 again, as Gymnasium stores it)."""
    rng = np.random.default_rng(11)
    ours, theirs = _cartpole_pair(kinematics_integrator=integrator)
    ours.reset(seed=3)
    theirs.reset(seed=3)
    differs = 0
    for k in range(3000):
        scale = [0.05, 0.3, 3.0, 40.0][k % 4]
        state = (rng.uniform(-1, 1, 4) * scale * [2.4, 2.0, 0.21, 3.0]).astype(dtype)
        ours.state, theirs.state = state, state.copy()
        h.assert_same_value(ours.state, theirs.state, k)
        a = int(rng.integers(2))
        h.assert_same_step(ours.step(a), theirs.step(a), k)
        h.assert_same_value(ours.state, theirs.state, k)
        assert ours.state.dtype == np.float64
        # The float64 arithmetic of the same values would differ: the test can tell.
        plain = fastgym.make("CartPole-v1").unwrapped
        plain.kinematics_integrator = integrator
        plain.reset(seed=0)
        plain.state = state.astype(np.float64)
        plain.step(a)
        differs += not np.array_equal(plain.state, theirs.state)
        # Steps after it are float64 again, as Gymnasium's.
        h.assert_same_step(ours.step(1 - a), theirs.step(1 - a), k)
    assert differs > 2000


def test_cartpole_observation_assigned_back_continues_as_gymnasium():
    """The use case: an observation (float32) assigned as the state, over whole episodes,
    single env and through the vector env's set_attr and state."""
    rng = np.random.default_rng(2)
    for seed in range(20):
        ours, theirs = _cartpole_pair()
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
