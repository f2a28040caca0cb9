"""fastgym.make_vec against gymnasium.make_vec(..., vectorization_mode="sync"), bit for bit."""

import os
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import fastgym
from fastgym import atari
from fastgym.error import InvalidAction
from fastgym.vector import FastVectorEnv

MODES = [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP, AutoresetMode.DISABLED]
# id, steps (enough to pass through time limits and terminations)
ENVS = [
    ("CartPole-v1", 600),
    ("CartPole-v0", 250),
    ("MountainCar-v0", 450),
    ("Acrobot-v1", 520),
    ("FrozenLake-v1", 150),
    ("FrozenLake8x8-v1", 250),
    ("CliffWalking-v1", 120),
    ("CliffWalkingSlippery-v1", 120),
    ("Taxi-v4", 250),
    ("Blackjack-v1", 60),
]


def same(a, b, where):
    if isinstance(a, tuple):
        assert isinstance(b, tuple) and len(a) == len(b), f"{where}: {a!r} vs {b!r}"
        for i, (x, y) in enumerate(zip(a, b)):
            same(x, y, f"{where}[{i}]")
    elif isinstance(a, dict):
        assert isinstance(b, dict) and a.keys() == b.keys(), f"{where}: keys {list(a)} != {list(b)}"
        for k in a:
            same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray), f"{where}: {type(a)} vs {type(b)}"
        assert a.dtype == b.dtype and a.shape == b.shape, f"{where}: {a.dtype}{a.shape} vs {b.dtype}{b.shape}"
        if a.dtype == object:
            for i, (x, y) in enumerate(zip(a, b)):
                same(x, y, f"{where}[{i}]")
        else:
            assert np.array_equal(a, b, equal_nan=True), f"{where}: {a} != {b}"
    else:
        assert type(a) is type(b) and a == b, f"{where}: {a!r} != {b!r}"


def discrete_actions(rng, env, t):
    return rng.integers(0, env.single_action_space.n, size=env.num_envs)


def make_both(env_id, n, mode=AutoresetMode.NEXT_STEP, **kw):
    fast = fastgym.make_vec(env_id, n, vector_kwargs={"autoreset_mode": mode}, **kw)
    ref = gymnasium.make_vec(
        f"fastgym/{env_id}", n, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode}, **kw
    )
    assert isinstance(fast, FastVectorEnv)
    return fast, ref


def run_both(env_id, n, mode, seed, steps, max_episode_steps=None, actions=discrete_actions, **env_kwargs):
    kw = dict(env_kwargs) if max_episode_steps is None else {"max_episode_steps": max_episode_steps, **env_kwargs}
    fast = fastgym.make_vec(env_id, n, vector_kwargs={"autoreset_mode": mode}, **kw)
    ref = gymnasium.make_vec(
        f"fastgym/{env_id}", n, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode}, **kw
    )
    assert isinstance(fast, FastVectorEnv)
    assert fast.observation_space == ref.observation_space and fast.action_space == ref.action_space
    assert fast.metadata["autoreset_mode"] == mode
    a, b = fast.reset(seed=seed), ref.reset(seed=seed)
    same(a, b, "reset")
    rng = np.random.default_rng(seed)
    ended_seen = 0
    for t in range(steps):
        act = actions(rng, fast, t)
        if mode == AutoresetMode.DISABLED:
            ended = fast._core.ended()
            if ended.any():
                ended_seen += 1
                s = int(rng.integers(1000)) if t % 2 else None
                a = fast.reset(seed=s if s is None else [s + i for i in range(n)], options={"reset_mask": ended})
                b = ref.reset(seed=s if s is None else [s + i for i in range(n)], options={"reset_mask": ended.copy()})
                same(a, b, f"masked reset {t}")
        a, b = fast.step(act), ref.step(act)
        same(a, b, f"step {t}")
        ended_seen += int(np.any(a[2] | a[3]))
    assert ended_seen > 0, "the run reached no episode end"
    fast.close()
    ref.close()


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize("env_id,steps", ENVS)
def test_equals_sync_vector_env(env_id, steps, mode):
    # CliffWalking has no time limit and rarely ends at random: give it one.
    limit = 40 if env_id.startswith("CliffWalking") else None
    for seed in (0, 7):
        run_both(env_id, 5, mode, seed, steps, max_episode_steps=limit)


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
def test_cartpole_many_seeds_short_limit(mode):
    for seed in range(10):
        run_both("CartPole-v1", 3, mode, seed * 1000, 60, max_episode_steps=17)


@pytest.mark.slow
def test_large_batch_is_thread_count_independent_and_matches_sync():
    # Above the parallel threshold the core splits the batch across threads.
    n = 3000
    fast = fastgym.make_vec("CartPole-v1", n)
    ref = gymnasium.make_vec("fastgym/CartPole-v1", n, vectorization_mode="sync")
    same(fast.reset(seed=3), ref.reset(seed=3), "reset")
    rng = np.random.default_rng(0)
    for t in range(30):
        act = rng.integers(0, 2, size=n)
        same(fast.step(act), ref.step(act), f"step {t}")


#: A run of 60 steps of a vector env, hashed; defined once as source so that the test and
#: the process it starts run the same code.
_DIGEST = """
import hashlib

import numpy as np


def digest(env):
    obs, _ = env.reset(seed=11)
    h = hashlib.sha256(obs.tobytes())
    rng = np.random.default_rng(5)
    for _ in range(60):
        obs, rew, term, trunc, _ = env.step(rng.integers(0, 2, env.num_envs))
        for a in (obs, rew, term, trunc):
            h.update(a.tobytes())
    return h.hexdigest()
"""


_THREAD_MODES = (AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP)
#: The CartPoles of the thread-count test: enough for four threads' parts (the core gives a part
#: at least 256 sub-envs, in whole blocks of 8), uneven ones (280, 280, 280 and 260).
_THREAD_BATCH = 1100


@pytest.fixture(scope="module")
def sync_digests():
    """``_DIGEST`` of the sync env of ``_THREAD_BATCH`` CartPoles in each of ``_THREAD_MODES``: the slow
    half of the thread-count test (Python steps each sub-env), made once for both counts."""
    local: dict = {}
    exec(_DIGEST, local)
    return [
        local["digest"](
            gymnasium.make_vec(
                "fastgym/CartPole-v1",
                _THREAD_BATCH,
                vectorization_mode="sync",
                vector_kwargs={"autoreset_mode": mode},
                max_episode_steps=40,
            )
        )
        for mode in _THREAD_MODES
    ]


@pytest.mark.parametrize("threads", ["1", "4"])
@pytest.mark.slow
def test_the_number_of_threads_does_not_change_the_results(threads, sync_digests):
    """FASTGYM_NUM_THREADS sets the batch's threads (read once per process, so each count
    runs in a process of its own); any count gives the sync env's results."""
    import subprocess
    import sys

    script = _DIGEST + (
        "import fastgym\n"
        "from gymnasium.vector import AutoresetMode\n"
        f"for mode in ({', '.join(f'AutoresetMode.{m.name}' for m in _THREAD_MODES)}):\n"
        "    kwargs = {'autoreset_mode': mode}\n"
        f"    print(digest(fastgym.make_vec('CartPole-v1', {_THREAD_BATCH}, vector_kwargs=kwargs, max_episode_steps=40)))\n"
    )
    env = {**os.environ, "FASTGYM_NUM_THREADS": threads}
    out = subprocess.run(
        [sys.executable, "-c", script], env=env, capture_output=True, text=True, check=True
    ).stdout.split()
    assert len(out) == 2 and out == sync_digests


def test_reset_options_and_seed_list():
    fast = fastgym.make_vec("CartPole-v1", 3)
    ref = gymnasium.make_vec("fastgym/CartPole-v1", 3, vectorization_mode="sync")
    opts = {"low": -0.2, "high": 0.3}
    same(fast.reset(seed=0), ref.reset(seed=0), "first reset")
    same(fast.reset(seed=[5, None, 9], options=opts), ref.reset(seed=[5, None, 9], options=dict(opts)), "reset")
    assert fast.get_attr("np_random_seed")[0] == 5 and fast.get_attr("np_random_seed")[2] == 9
    with pytest.raises(ValueError):
        fast.reset(seed=[1, 2])
    with pytest.raises(TypeError, match="seed must be an int, a list of 3 seeds"):
        fast.reset(seed=1.5)


def test_gymnasium_make_vec_finds_the_vector_entry_point():
    env = gymnasium.make_vec("fastgym/CartPole-v1", num_envs=8, vectorization_mode="vector_entry_point")
    assert isinstance(env, FastVectorEnv) and env.num_envs == 8
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    ref = gymnasium.make_vec("fastgym/CartPole-v1", num_envs=8, vectorization_mode="sync")
    same(env.reset(seed=1), ref.reset(seed=1), "reset")
    for _ in range(600):
        same(env.step(np.ones(8, dtype=np.int64)), ref.step(np.ones(8, dtype=np.int64)), "step")
    # For the ids Gymnasium vectorizes with sync by default (all but CartPole) the fastgym/
    # twin has no vector entry point, as Gymnasium's id has none; fastgym's own spec has it.
    env = gymnasium.make_vec(
        fastgym.spec("Taxi-v4"), num_envs=2, vectorization_mode="vector_entry_point", autoreset_mode="SameStep"
    )
    assert env.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP


@pytest.mark.parametrize(
    "env_id", [i for i, s in fastgym.registry.items() if s.vector_entry_point and not atari._is_atari_spec(s)]
)
def test_every_batched_env_is_gymnasiums_vector_entry_point(env_id):
    env = gymnasium.make_vec(fastgym.spec(env_id), num_envs=3, vectorization_mode="vector_entry_point")
    assert isinstance(env, FastVectorEnv) and env.num_envs == 3
    ref = gymnasium.make_vec(f"fastgym/{env_id}", num_envs=3, vectorization_mode="sync")
    same(env.reset(seed=8), ref.reset(seed=8), "reset")
    env.action_space.seed(8)
    for t in range(30):
        a = env.action_space.sample()
        same(env.step(a), ref.step(a), f"step {t}")


def test_vector_wrappers_work():
    from gymnasium.wrappers.vector import NormalizeObservation, RecordEpisodeStatistics

    fast = NormalizeObservation(RecordEpisodeStatistics(fastgym.make_vec("CartPole-v1", 4)))
    ref = NormalizeObservation(
        RecordEpisodeStatistics(gymnasium.make_vec("fastgym/CartPole-v1", 4, vectorization_mode="sync"))
    )
    same(fast.reset(seed=0), ref.reset(seed=0), "reset")
    episodes = 0
    for t in range(300):
        act = np.array([t % 2, 1, 0, (t // 3) % 2])
        a, b = fast.step(act), ref.step(act)
        for x, y in zip(a[:4], b[:4]):
            assert np.array_equal(x, y)
        if "episode" in a[4]:
            episodes += 1
            assert np.array_equal(a[4]["episode"]["r"], b[4]["episode"]["r"])
            assert np.array_equal(a[4]["episode"]["l"], b[4]["episode"]["l"])
    assert episodes > 0


@pytest.mark.parametrize("env_id", ["MountainCar-v0", "CartPole-v1", "Acrobot-v1", "Taxi-v4"])
@pytest.mark.parametrize("dtype", [np.uint8, np.uint16, np.uint32, np.int8, np.uint64])
def test_integer_action_dtypes_equal_the_sync_env(env_id, dtype):
    """Unsigned actions: MountainCar's ``action - 1`` wraps a zero round in NumPy (with its
    overflow warning, once per sub-env), and uint64 is refused where the env refuses it."""
    n = 4
    fast = fastgym.make_vec(env_id, n)
    ref = gymnasium.make_vec(f"fastgym/{env_id}", n, vectorization_mode="sync")
    same(fast.reset(seed=2), ref.reset(seed=2), "reset")
    rng = np.random.default_rng(1)
    for t in range(120):
        act = rng.integers(0, fast.single_action_space.n, size=n).astype(dtype)
        with warnings.catch_warnings(record=True) as ours:
            warnings.simplefilter("always")
            try:
                a = fast.step(act)
            except InvalidAction as e:
                a = e
        with warnings.catch_warnings(record=True) as theirs:
            warnings.simplefilter("always")
            try:
                b = ref.step(act)
            except (InvalidAction, AssertionError) as e:
                b = e
        if isinstance(b, Exception):
            assert isinstance(a, InvalidAction) and "uint64" in str(a), (t, a, b)
            return
        same(a, b, f"step {t}")

        def overflow(ws):
            return sum("overflow" in str(w.message) for w in ws)

        assert overflow(ours) == overflow(theirs), t


def test_bad_actions_name_the_sub_env():
    env = fastgym.make_vec("CartPole-v1", 4)
    env.reset(seed=0)
    with pytest.raises(InvalidAction, match="sub-env 2"):
        env.step(np.array([0, 1, 2, 0]))
    with pytest.raises(InvalidAction, match="sub-env 0"):
        env.step(np.array([-1, 1, 1, 0]))
    with pytest.raises(InvalidAction, match="shape"):
        env.step(np.zeros(3, dtype=np.int64))
    with pytest.raises(InvalidAction, match="shape"):
        env.step(np.zeros((4, 1), dtype=np.int64))
    with pytest.raises(InvalidAction, match="dtype"):
        env.step(np.zeros(4, dtype=np.float32))
    env.step([0, 1, 1, 0])  # a list works, as np.asarray makes it
    env.step(np.array([0, 1, 1, 0], dtype=np.uint8))


def test_step_before_reset_and_disabled_after_end():
    env = fastgym.make_vec("CartPole-v1", 2, vector_kwargs={"autoreset_mode": "Disabled"}, max_episode_steps=1)
    with pytest.raises(gymnasium.error.ResetNeeded):
        env.step(np.zeros(2, dtype=np.int64))
    env.reset(seed=0)
    env.step(np.zeros(2, dtype=np.int64))
    with pytest.raises(fastgym.error.ResetNeeded, match="sub-env 0"):
        env.step(np.zeros(2, dtype=np.int64))
    with pytest.raises(TypeError):
        env.reset(options={"reset_mask": [True, False]})


def test_render_call_get_set_attr():
    env = fastgym.make_vec("CartPole-v1", 3, render_mode="rgb_array")
    ref = gymnasium.make_vec("fastgym/CartPole-v1", 3, vectorization_mode="sync", render_mode="rgb_array")
    env.reset(seed=2)
    ref.reset(seed=2)
    frames, want = env.render(), ref.render()
    assert isinstance(frames, tuple) and len(frames) == 3
    for f, w in zip(frames, want):
        assert np.array_equal(f, w)
    assert env.get_attr("gravity") == ref.get_attr("gravity")
    env.set_attr("force_mag", 20.0)
    ref.set_attr("force_mag", 20.0)
    for _ in range(20):
        same(env.step(np.ones(3, dtype=np.int64)), ref.step(np.ones(3, dtype=np.int64)), "step")
    assert env.call("render")[0].shape == (400, 600, 3)
    env.close()


@pytest.mark.parametrize(
    "env_id, mode",
    [
        ("MountainCar-v0", "rgb_array"),
        ("MountainCarContinuous-v0", "rgb_array"),
        ("Acrobot-v1", "rgb_array"),
        ("Pendulum-v1", "rgb_array"),
        ("FrozenLake-v1", "rgb_array"),
        ("FrozenLake-v1", "ansi"),
        ("CliffWalking-v1", "ansi"),
        ("Taxi-v4", "rgb_array"),
        ("Taxi-v4", "ansi"),
        ("Blackjack-v1", "rgb_array"),
    ],
)
def test_every_batched_env_renders_its_sub_envs_as_the_sync_env(env_id, mode):
    env = fastgym.make_vec(env_id, 2, render_mode=mode)
    ref = gymnasium.make_vec(f"fastgym/{env_id}", 2, vectorization_mode="sync", render_mode=mode)
    assert isinstance(env, FastVectorEnv)
    same(env.reset(seed=4), ref.reset(seed=4), "reset")
    env.action_space.seed(4)
    for t in range(5):
        a = env.action_space.sample()
        same(env.step(a), ref.step(a), f"step {t}")
    frames, want = env.render(), ref.render()
    assert len(frames) == len(want) == 2
    for f, w in zip(frames, want):
        if mode == "ansi":
            assert f == w
        else:
            assert np.array_equal(f, w)
    same(env.step(env.action_space.sample() * 0), ref.step(ref.action_space.sample() * 0), "after render")
    env.close()
    ref.close()


def test_fallback_to_sync_where_the_core_batch_cannot_serve():
    env = fastgym.make_vec("CartPole-v1", 2, render_mode="human")  # a window per sub-env
    assert isinstance(env, gymnasium.vector.SyncVectorEnv)
    env.close()


@pytest.mark.parametrize("mode", list(AutoresetMode))
def test_infinite_variance_batch_equals_sync(mode):
    """fastgym's own env (no Gymnasium twin): its core batch against the sync env over its
    single envs."""
    for seed in (0, 9):
        run_both("InfiniteVariance-v0", 5, mode, seed, 200)


# -- Box actions: MountainCarContinuous and Pendulum ---------------------------------------

BOX_ENVS = [("Pendulum-v1", 2.0), ("MountainCarContinuous-v0", 1.0)]


def box_actions(bound, dtype=np.float32):
    """Random actions up to 1.5 times beyond the bounds, of `dtype` (or, for "mixed", a
    dtype that changes from step to step, with lists of rows among them)."""

    def act(rng, env, t):
        values = rng.uniform(-1.5 * bound, 1.5 * bound, size=(env.num_envs, 1))
        kind = dtype if dtype != "mixed" else [np.float32, np.float64, np.int64, "list", "int list"][t % 5]
        if kind == "list":
            return [[float(v)] for v in values[:, 0]]
        if kind == "int list":
            return [[int(round(v))] for v in values[:, 0]]
        return np.round(values).astype(kind) if kind == np.int64 else values.astype(kind)

    return act


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize("dtype", [np.float32, np.float64, "mixed"], ids=["float32", "float64", "mixed"])
@pytest.mark.parametrize("env_id,bound", BOX_ENVS)
def test_box_envs_equal_sync_vector_env(env_id, bound, dtype, mode):
    for seed in (0, 7, 123):
        run_both(env_id, 4, mode, seed, 130, max_episode_steps=45, actions=box_actions(bound, dtype))


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
def test_continuous_mountain_car_terminations_equal_sync(mode):
    for seed in (1, 2):
        fast, ref = make_both("MountainCarContinuous-v0", 4, mode, max_episode_steps=300)
        obs, _ = fast.reset(seed=seed)
        same((obs, {}), ref.reset(seed=seed), "reset")
        rng = np.random.default_rng(seed)
        terminations = 0
        for t in range(700):
            if mode == AutoresetMode.DISABLED:
                ended = fast._core.ended()
                if ended.any():
                    a, b = fast.reset(options={"reset_mask": ended}), ref.reset(options={"reset_mask": ended.copy()})
                    same(a, b, f"masked reset {t}")
                    obs = a[0]
            push = np.where(obs[:, 1] >= 0, 1.2, -1.2) + rng.normal(0, 0.1, size=4)
            act = push.reshape(-1, 1).astype(np.float32 if t % 2 else np.float64)
            a, b = fast.step(act), ref.step(act)
            same(a, b, f"step {t}")
            obs = a[0]
            terminations += int(a[2].sum())
        assert terminations > 0


@pytest.mark.parametrize("env_id,bound", BOX_ENVS)
def test_box_reset_options_equal_sync(env_id, bound):
    fast, ref = make_both(env_id, 3)
    opts = {"x_init": 0.5, "y_init": 0.25} if env_id.startswith("Pendulum") else {"low": -0.9, "high": -0.2}
    same(fast.reset(seed=4, options=opts), ref.reset(seed=4, options=dict(opts)), "reset with options")
    act = np.full((3, 1), 0.3, dtype=np.float32)
    same(fast.step(act), ref.step(act), "step")
    bad = (
        [{"x_init": np.inf}, {"x_init": -1.0}, {"y_init": "a"}]
        if env_id.startswith("Pendulum")
        else [{"low": 1.0, "high": 0.0}, {"low": -1e308, "high": 1e308}, {"low": "a"}]
    )
    for options in bad:
        with pytest.raises(Exception) as want:
            ref.reset(seed=1, options=dict(options))
        with pytest.raises(type(want.value)):
            fast.reset(seed=1, options=dict(options))
    # A refused reset changes nothing.
    same(fast.step(act), ref.step(act), "step after refused resets")


@pytest.mark.parametrize("env_id,bound", BOX_ENVS)
def test_bad_box_actions_name_the_sub_env_and_step_nothing(env_id, bound):
    env = fastgym.make_vec(env_id, 4)
    env.reset(seed=0)
    before = env.get_attr("state")
    nan = np.zeros((4, 1), dtype=np.float32)
    nan[2] = np.nan
    with pytest.raises(InvalidAction, match="sub-env 2"):
        env.step(nan)
    inf = np.zeros((4, 1))
    inf[1] = -np.inf
    with pytest.raises(InvalidAction, match="sub-env 1"):
        env.step(inf)
    with pytest.raises(InvalidAction, match="sub-env 3"):
        env.step([[0.0], [0.5], [1.0], [float("nan")]])
    with pytest.raises(InvalidAction, match="sub-env 1"):
        env.step([[0.0], [], [1.0], [0.0]])
    for shape in [(4,), (4, 0), (3, 1), (5, 1), (4, 1, 1)]:
        with pytest.raises(InvalidAction, match="shape"):
            env.step(np.zeros(shape, dtype=np.float32))
    with pytest.raises(InvalidAction, match="rows"):
        env.step([[0.0]] * 3)
    for dtype in [np.bool_, np.complex64, object, np.longdouble]:
        with pytest.raises(InvalidAction, match="dtype"):
            env.step(np.zeros((4, 1), dtype=dtype))
    with pytest.raises(InvalidAction):
        env.step(None)
    if env_id.startswith("MountainCar"):
        # Gymnasium's math.pow(action, 2) overflows: the single env refuses it.
        with pytest.raises(InvalidAction, match="sub-env 0.*overflows"):
            env.step(np.array([[1e200], [0.0], [0.0], [0.0]]))
    after = env.get_attr("state")
    for x, y in zip(before, after):
        assert np.array_equal(x, y)
    # The sync env over fastgym's envs refuses NaN too (on that sub-env).
    ref = gymnasium.make_vec(f"fastgym/{env_id}", 4, vectorization_mode="sync")
    ref.reset(seed=0)
    with pytest.raises(InvalidAction):
        ref.step(nan)


# -- Blackjack -----------------------------------------------------------------------------


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize(
    "rules", [{}, {"sab": False, "natural": True}, {"sab": False, "natural": False}], ids=["sab", "natural", "plain"]
)
def test_blackjack_rules_equal_sync(rules, mode):
    for seed in (3, 11):
        run_both("Blackjack-v1", 6, mode, seed, 80, **rules)


def test_blackjack_observations_and_start_state():
    fast, ref = make_both("Blackjack-v1", 3, AutoresetMode.SAME_STEP)
    obs, info = fast.reset(seed=5)
    assert isinstance(obs, tuple) and len(obs) == 3 and all(o.dtype == np.int64 and o.shape == (3,) for o in obs)
    assert fast.observation_space.contains(obs)
    same((obs, info), ref.reset(seed=5), "reset")
    same(fast.reset(seed=6, options={"state": (13, 2, 0)}), ref.reset(seed=6, options={"state": (13, 2, 0)}), "start")
    same(fast.step(np.zeros(3, dtype=np.int64)), ref.step(np.zeros(3, dtype=np.int64)), "stick")
    with pytest.raises(ValueError):
        fast.reset(options={"state": (3, 2, 0)})
    with pytest.raises(ValueError):
        fast.reset(options={"sate": (13, 2, 0)})
    with pytest.raises(InvalidAction, match="sub-env 1"):
        fast.step(np.array([0, 2, 1]))


# -- call, get_attr and set_attr, as SyncVectorEnv's --------------------------------------

#: Attributes that depend on each sub-env's state, per env.
STATE_ATTRS = {
    "CartPole-v1": ["state", "steps_beyond_terminated"],
    "MountainCar-v0": ["state"],
    "MountainCarContinuous-v0": ["state"],
    "Acrobot-v1": ["state"],
    "Pendulum-v1": ["state", "last_u"],
    "FrozenLake-v1": ["s", "lastaction"],
    "CliffWalking-v1": ["s", "lastaction"],
    "Taxi-v4": ["s", "lastaction", "taxi_orientation"],
    "Blackjack-v1": ["player", "dealer", "dealer_top_card_suit"],
}
COMMON_ATTRS = ["np_random_seed", "_elapsed_steps", "_has_reset", "gravity"]


def same_attr(a, b, where):
    assert len(a) == len(b), where
    for i, (x, y) in enumerate(zip(a, b)):
        if isinstance(x, np.random.Generator):
            assert isinstance(y, np.random.Generator) and x.bit_generator.state == y.bit_generator.state, where
        elif isinstance(x, (np.ndarray, np.generic)):
            assert type(x) is type(y) and x.dtype == y.dtype and np.array_equal(x, y), f"{where}[{i}]: {x!r} != {y!r}"
        elif isinstance(x, tuple):
            assert isinstance(y, tuple) and len(x) == len(y), f"{where}[{i}]"
            same_attr(x, y, f"{where}[{i}]")
        else:
            assert type(x) is type(y) and x == y, f"{where}[{i}]: {x!r} != {y!r}"


def attrs_of(env, names):
    out = {}
    for name in names:
        try:
            out[name] = ("ok", env.get_attr(name))
        except Exception as e:  # noqa: BLE001 - the same error is what is compared
            out[name] = ("error", type(e))
    return out


def compare_attrs(fast, ref, names, where):
    a, b = attrs_of(fast, names), attrs_of(ref, names)
    for name in names:
        assert a[name][0] == b[name][0], f"{where}: {name}: {a[name]} vs {b[name]}"
        if a[name][0] == "ok":
            same_attr(a[name][1], b[name][1], f"{where}: {name}")
        else:
            assert a[name][1] is b[name][1], f"{where}: {name}"


def random_actions(env, rng):
    space = env.single_action_space
    if isinstance(space, gymnasium.spaces.Discrete):
        return rng.integers(0, space.n, size=env.num_envs)
    return rng.uniform(-2, 2, size=(env.num_envs, 1)).astype(np.float32)


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize("env_id", list(STATE_ATTRS))
def test_get_attr_of_state_dependent_attributes_equals_sync(env_id, mode):
    kw = {"max_episode_steps": 12} if env_id != "Blackjack-v1" else {}
    fast, ref = make_both(env_id, 3, mode, **kw)
    names = STATE_ATTRS[env_id] + COMMON_ATTRS + ["np_random"]
    compare_attrs(fast, ref, [n for n in names if not n.startswith("np_random")], "before reset")
    same(fast.reset(seed=9), ref.reset(seed=9), "reset")
    rng = np.random.default_rng(1)
    for t in range(30):
        if mode == AutoresetMode.DISABLED:
            ended = fast._core.ended()
            if ended.any():
                same(fast.reset(options={"reset_mask": ended}), ref.reset(options={"reset_mask": ended.copy()}), "mask")
        act = random_actions(fast, rng)
        same(fast.step(act), ref.step(act), f"step {t}")
        compare_attrs(fast, ref, names, f"step {t}")
    # Reading the attributes changed nothing: the runs go on equal.
    for t in range(10):
        if mode == AutoresetMode.DISABLED:
            ended = fast._core.ended()
            if ended.any():
                same(fast.reset(options={"reset_mask": ended}), ref.reset(options={"reset_mask": ended.copy()}), "mask")
        act = random_actions(fast, rng)
        same(fast.step(act), ref.step(act), f"step after {t}")


def test_np_random_is_the_sub_envs_generator_and_sub_envs_seeded_on_demand():
    fast, ref = make_both("CartPole-v1", 2)
    # Never seeded: reading np_random_seed seeds from OS entropy, as a single env does.
    seeds = fast.get_attr("np_random_seed")
    assert all(isinstance(s, int) and s > 0 for s in seeds) and seeds[0] != seeds[1]
    assert fast.get_attr("np_random_seed") == seeds
    fast.reset(seed=3)
    ref.reset(seed=3)
    gen, want = fast.get_attr("np_random")[1], ref.get_attr("np_random")[1]
    assert gen.random() == want.random()
    # Setting a generator on a sub-env: it draws the next resets from it.
    fast.set_attr("np_random", [np.random.default_rng(1), np.random.default_rng(2)])
    ref.set_attr("np_random", [np.random.default_rng(1), np.random.default_rng(2)])
    compare_attrs(fast, ref, ["np_random_seed", "np_random"], "set np_random")
    same(fast.reset(), ref.reset(), "reset from the set generators")


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
def test_call_methods_equal_sync(mode):
    fast, ref = make_both("CartPole-v1", 3, mode, render_mode="rgb_array")
    same(fast.reset(seed=0), ref.reset(seed=0), "reset")
    for f, r in zip(fast.call("render"), ref.call("render")):
        assert np.array_equal(f, r)
    # A method that changes the sub-envs: each sub-env's own reset, then vector steps.
    same(fast.call("reset", seed=42), ref.call("reset", seed=42), "call reset")
    compare_attrs(fast, ref, ["state", "np_random_seed", "_elapsed_steps"], "after call reset")
    one = np.ones(3, dtype=np.int64)
    same(fast.call("step", 1), ref.call("step", 1), "call step")
    for t in range(40):
        same(fast.step(one), ref.step(one), f"step {t}")
        if mode == AutoresetMode.DISABLED and fast._core.ended().any():
            break
    with pytest.raises(AttributeError):
        fast.get_attr("no_such_attribute")
    # Taxi's methods with arguments.
    fast, ref = make_both("Taxi-v4", 2)
    fast.reset(seed=1)
    ref.reset(seed=1)
    same(fast.call("decode", 17), ref.call("decode", 17), "decode")
    same(fast.call("action_mask", 17), ref.call("action_mask", 17), "action_mask")


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize(
    "env_id,name,values",
    [
        ("CartPole-v1", "gravity", [9.8, 1.62, 24.79, 3.7]),
        ("CartPole-v1", "force_mag", [10.0, 5.0, 10.0, 20.0]),
        ("CartPole-v1", "kinematics_integrator", ["euler", "semi-implicit", "semi-implicit", "euler"]),
        ("Pendulum-v1", "g", [10.0, 9.81, 1.62, 3.7]),
        ("Acrobot-v1", "LINK_MASS_2", [1.0, 2.0, 0.5, 1.0]),
        ("MountainCar-v0", "goal_velocity", [0, 0.01, 0.02, -0.5]),
        ("MountainCarContinuous-v0", "goal_velocity", [0, 0.01, np.float32(0.02), -0.5]),
    ],
)
def test_set_attr_per_sub_env_parameters_equals_sync(env_id, name, values, mode):
    fast, ref = make_both(env_id, 4, mode, max_episode_steps=40)
    same(fast.reset(seed=2), ref.reset(seed=2), "reset")
    rng = np.random.default_rng(3)
    for phase, vals in enumerate([values, values[::-1], values[0]]):
        fast.set_attr(name, vals)
        ref.set_attr(name, vals)
        distinct = len({repr(v) for v in vals}) if isinstance(vals, list) else 1
        assert fast._core.num_groups == distinct
        same_attr(fast.get_attr(name), ref.get_attr(name), name)
        for t in range(60):
            if mode == AutoresetMode.DISABLED:
                ended = fast._core.ended()
                if ended.any():
                    a = fast.reset(options={"reset_mask": ended})
                    same(a, ref.reset(options={"reset_mask": ended.copy()}), f"mask {phase} {t}")
            act = random_actions(fast, rng)
            same(fast.step(act), ref.step(act), f"phase {phase} step {t}")


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
def test_set_attr_of_states_and_grouping_keep_every_sub_env(mode):
    # Different gravities, then the states set by hand, in the middle of episodes.
    fast, ref = make_both("CartPole-v1", 5, mode, max_episode_steps=30)
    same(fast.reset(seed=8), ref.reset(seed=8), "reset")
    one = np.ones(5, dtype=np.int64)
    for t in range(25):
        if mode == AutoresetMode.DISABLED and fast._core.ended().any():
            ended = fast._core.ended()
            same(fast.reset(options={"reset_mask": ended}), ref.reset(options={"reset_mask": ended.copy()}), "mask")
        same(fast.step(one), ref.step(one), f"step {t}")
    for env in (fast, ref):
        env.set_attr("gravity", [9.8, 9.8, 1.0, 1.0, 30.0])
        env.set_attr("state", [np.array([0.1 * i, 0.0, 0.01 * i, 0.0]) for i in range(5)])
    assert fast._core.num_groups == 3
    compare_attrs(fast, ref, ["state", "_elapsed_steps", "gravity"], "set")
    for t in range(60):
        if mode == AutoresetMode.DISABLED:
            ended = fast._core.ended()
            if ended.any():
                same(fast.reset(options={"reset_mask": ended}), ref.reset(options={"reset_mask": ended.copy()}), "mask")
        act = np.arange(5) % 2
        same(fast.step(act), ref.step(act), f"step {t}")


def test_set_attr_checks_the_number_of_values_and_keeps_new_attributes():
    fast, ref = make_both("FrozenLake-v1", 3)
    with pytest.raises(ValueError, match="length equal"):
        fast.set_attr("foo", [1, 2])
    fast.set_attr("foo", [1, 2, 3])
    ref.set_attr("foo", [1, 2, 3])
    assert fast.get_attr("foo") == ref.get_attr("foo") == (1, 2, 3)
    fast.reset(seed=0)
    ref.reset(seed=0)
    fast.set_attr("s", [5, 10, 14])
    ref.set_attr("s", [5, 10, 14])
    for t in range(5):
        act = np.array([1, 2, 1])
        same(fast.step(act), ref.step(act), f"step {t}")
    compare_attrs(fast, ref, ["s", "lastaction", "foo"], "after")


def test_disabled_sub_env_that_ended_stays_refused_after_regrouping():
    fast, ref = make_both("CartPole-v1", 3, AutoresetMode.DISABLED, max_episode_steps=2)
    fast.reset(seed=0)
    ref.reset(seed=0)
    one = np.ones(3, dtype=np.int64)
    fast.step(one)
    ref.step(one)
    fast.step(one)
    ref.step(one)
    fast.set_attr("gravity", [1.0, 2.0, 3.0])
    ref.set_attr("gravity", [1.0, 2.0, 3.0])
    assert fast._core.ended().all()
    with pytest.raises(fastgym.error.ResetNeeded, match="sub-env 0"):
        fast.step(one)
    mask = np.array([True, False, True])
    same(fast.reset(options={"reset_mask": mask}), ref.reset(options={"reset_mask": mask.copy()}), "mask")
    with pytest.raises(fastgym.error.ResetNeeded, match="sub-env 1"):
        fast.step(one)
    same(fast.reset(options={"reset_mask": ~mask}), ref.reset(options={"reset_mask": ~mask}), "mask 2")
    same(fast.step(one), ref.step(one), "step")


BATCHED = [
    "CartPole-v1",
    "MountainCar-v0",
    "MountainCarContinuous-v0",
    "Acrobot-v1",
    "Pendulum-v1",
    "FrozenLake-v1",
    "CliffWalking-v1",
    "Taxi-v4",
    "Blackjack-v1",
]
BAD_BATCH_ACTIONS = [
    None,
    "x",
    1.5,
    -1,
    np.nan,
    [1, 2],
    (),
    object(),
    np.array([[np.inf]] * 3),
    np.zeros((3, 0)),
    np.array([1e300] * 3),
    np.array([2**63] * 3, dtype=np.uint64),
    np.array(["a"] * 3),
    1j,
    [[1.0], [2.0], ["a"]],
    [[np.nan]] * 3,
    np.zeros((3, 1), dtype=np.float16),
]


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize("env_id", BATCHED)
def test_odd_inputs_raise_ordinary_exceptions(env_id, mode):
    env = fastgym.make_vec(env_id, 3, vector_kwargs={"autoreset_mode": mode})
    core = env._core
    calls = [
        lambda: core.final_obs(),
        lambda: core.rng_state(3),
        lambda: core.info_prob(True),
        lambda: core.info_action_mask(),
        lambda: core.cartpole_frames(),
        lambda: core.reset([True]),
        lambda: core.seed([None]),
        lambda: core.seed([None] * 3, [True]),
        lambda: core.export([]),
        lambda: core.export([object()] * 3),
        lambda: core.import_([object()] * 3, [True] * 3, [0] * 3),
        lambda: core.import_([fastgym.make("Taxi-v4").unwrapped._core] * 3, [True] * 3, [0] * 3),
        lambda: core.reset(None, (np.inf, 1.0), None),
        lambda: core.reset(None, None, (99, 99, True)),
        # The generic batches' own.
        lambda: core.frames(),
        lambda: core.infos(True),
        lambda: core.check_reset((np.nan, 1.0)),
        lambda: core.reset(None, (1.0, "a")),
        lambda: core.reset(None, [1.0, 2.0, 3.0]),
        lambda: core.import_([fastgym.make("CartPole-v1").unwrapped._core] * 3, [True] * 3, [0] * 3),
    ]
    for when in ("before reset", "after reset"):
        for a in BAD_BATCH_ACTIONS:
            try:
                env.step(a)
            except BaseException as e:  # noqa: BLE001 - the point is which kind
                assert type(e).__name__ != "PanicException" and isinstance(e, Exception), (when, a, e)
        for call in calls:
            try:
                call()
            except BaseException as e:  # noqa: BLE001
                assert type(e).__name__ != "PanicException" and isinstance(e, Exception), (when, e)
        env.reset(seed=0)
    env.step(env.action_space.sample())  # still usable


def outcome(env, act):
    try:
        return env.step(act)
    except Exception as e:  # noqa: BLE001 - compared
        return type(e)


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize("env_id", BATCHED)
def test_methods_that_step_a_sub_env_then_vector_steps_equal_sync(env_id, mode):
    fast, ref = make_both(env_id, 3, mode)
    names = STATE_ATTRS.get(env_id, ["state"]) + ["_elapsed_steps", "np_random_seed", "_has_reset"]
    # The sub-envs' own reset and step, before any vector reset.
    same(fast.call("reset", seed=4), ref.call("reset", seed=4), "call reset")
    rng = np.random.default_rng(0)
    act = random_actions(fast, rng)
    same(fast.call("step", act[0]), ref.call("step", act[0]), "call step")
    compare_attrs(fast, ref, names, "after call step")
    for t in range(25):
        act = random_actions(fast, rng)
        a, b = outcome(fast, act), outcome(ref, act)
        if isinstance(a, type) or isinstance(b, type):
            # Both refuse: a Blackjack game the method ended; with autoreset disabled, a
            # sub-env that ended (SyncVectorEnv asserts, fastgym raises ResetNeeded).
            assert isinstance(a, type) and isinstance(b, type), (t, a, b)
            assert a is b or (mode == AutoresetMode.DISABLED and b is AssertionError), (t, a, b)
            break
        same(a, b, f"step {t}")
        compare_attrs(fast, ref, names, f"after step {t}")


def test_make_vec_takes_gymnasium_make_vec_s_arguments():
    from gymnasium.wrappers import TimeAwareObservation

    from fastgym.error import BadKeyword

    fast = fastgym.make_vec("CartPole-v1", np.int64(3), vector_kwargs={"autoreset_mode": AutoresetMode.SAME_STEP})
    ref = gymnasium.make_vec("fastgym/CartPole-v1", 3)
    assert fast.num_envs == 3 and type(fast.num_envs) is int
    # fastgym.make_vec names the spec as fastgym.make does; Gymnasium finds it in the namespace.
    assert fast.spec.id == fastgym.make("CartPole-v1").spec.id and ref.spec.id == "fastgym/CartPole-v1"
    assert fast.spec.max_episode_steps == ref.spec.max_episode_steps
    assert fast.spec.kwargs == {**ref.spec.kwargs, "autoreset_mode": AutoresetMode.SAME_STEP}
    again = gymnasium.make_vec(fast.spec)
    assert type(again) is type(fast) and again.num_envs == 3 and again.autoreset_mode == AutoresetMode.SAME_STEP
    # Sub-env wrappers need single sub-envs: the sync env, as gymnasium.make_vec builds it.
    wrapped = fastgym.make_vec("CartPole-v1", 2, wrappers=[TimeAwareObservation])
    assert isinstance(wrapped, gymnasium.vector.SyncVectorEnv) and wrapped.single_observation_space.shape == (5,)
    with pytest.raises(gymnasium.error.Error, match="wrappers"):
        fastgym.make_vec("CartPole-v1", 2, vectorization_mode="vector_entry_point", wrappers=[TimeAwareObservation])
    for mode in (None, "sync"):
        with pytest.raises(BadKeyword, match="Did you mean 'is_slippery'"):
            fastgym.make_vec("FrozenLake-v1", 2, vectorization_mode=mode, is_slipery=False)
    with pytest.raises(ValueError, match="num_envs must be a positive int"):
        fastgym.make_vec("CartPole-v1", True)


def test_np_random_seed_is_the_sub_envs_as_in_the_sync_env():
    fast = fastgym.make_vec("CartPole-v1", 3)
    ref = gymnasium.make_vec("fastgym/CartPole-v1", 3, vectorization_mode="sync")
    unseeded = fast.np_random_seed
    assert len(unseeded) == 3 and all(isinstance(s, int) for s in unseeded)
    assert fast.np_random_seed == unseeded  # seeded from entropy once, as a single env is
    fast.reset(seed=5)
    ref.reset(seed=5)
    assert fast.np_random_seed == ref.np_random_seed == (5, 6, 7)
    fast.reset(seed=[1, None, 3])
    assert fast.np_random_seed[0] == 1 and fast.np_random_seed[2] == 3


def test_bool_actions_are_refused_where_the_sync_env_refuses_them():
    fast = fastgym.make_vec("CartPole-v1", 3)
    ref = gymnasium.make_vec("fastgym/CartPole-v1", 3, vectorization_mode="sync")
    fast.reset(seed=0)
    ref.reset(seed=0)
    bools = np.array([True, False, True])
    for env in (fast, ref):
        with pytest.raises(InvalidAction, match="True"):
            env.step(bools)
    # A list of Python bools reaches each sub-env as an int, which Discrete takes.
    same(fast.step([True, False, True]), ref.step([True, False, True]), "list of bools")


@pytest.mark.parametrize("mode", MODES, ids=lambda m: m.value)
@pytest.mark.parametrize(
    "env_id", ["CartPole-v1", "MountainCar-v0", "MountainCarContinuous-v0", "Acrobot-v1", "Pendulum-v1"]
)
def test_vector_state_is_read_in_one_core_call_and_equals_each_sub_env(env_id, mode):
    """``FastVectorEnv.state`` comes from the core batch in one call (``field_columns``),
    not through ``get_attr``: it equals the sub-envs' own ``state`` (as single envs),
    stacked as columns in float64, through steps, autoresets and a state assigned to a
    sub-env as a single env."""
    env = fastgym.make_vec(env_id, 6, vector_kwargs={"autoreset_mode": mode}, max_episode_steps=9)
    assert env.state is None  # before the first reset (MountainCar's single env has none)
    env.reset(seed=4)
    rng = np.random.default_rng(7)
    first = None
    for t in range(25):
        if t == 5:  # sub-env 0 given sub-env 1's state through a single env
            states = list(env.get_attr("state"))
            env.set_attr("state", [states[1]] + states[1:])
            first = env.state
            assert np.array_equal(first[:, 0], first[:, 1])
        state = env.state
        per_env = np.stack([np.asarray(s, dtype=np.float64) for s in env.get_attr("state")], axis=-1)
        assert state.dtype == np.float64 and state.shape == per_env.shape == (per_env.shape[0], 6), t
        same(state, per_env, ("state", t))
        actions = random_actions(env, rng)
        if mode == AutoresetMode.DISABLED and env.prev_done.any():
            env.reset(options={"reset_mask": env.prev_done})
        else:
            env.step(actions)
    assert first is not None
    # A fresh batch part-reset: any sub-env without a state makes it None, as before.
    partial = fastgym.make_vec(env_id, 2, vector_kwargs={"autoreset_mode": AutoresetMode.DISABLED})
    partial.reset(seed=1, options={"reset_mask": np.array([True, False])})
    assert partial.state is None
