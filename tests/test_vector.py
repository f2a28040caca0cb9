"""fastgym.make_vec against gymnasium.make_vec(..., vectorization_mode="sync"), bit for bit."""

import gymnasium
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import fastgym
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


def run_both(env_id, n, mode, seed, steps, max_episode_steps=None):
    kw = {} if max_episode_steps is None else {"max_episode_steps": max_episode_steps}
    fast = fastgym.make_vec(env_id, n, vector_kwargs={"autoreset_mode": mode}, **kw)
    ref = gymnasium.make_vec(f"fastgym/{env_id}", n, vectorization_mode="sync", vector_kwargs={"autoreset_mode": mode}, **kw)
    assert isinstance(fast, FastVectorEnv)
    assert fast.observation_space == ref.observation_space and fast.action_space == ref.action_space
    assert fast.metadata["autoreset_mode"] == mode
    a, b = fast.reset(seed=seed), ref.reset(seed=seed)
    same(a, b, "reset")
    rng = np.random.default_rng(seed)
    ended_seen = 0
    for t in range(steps):
        actions = rng.integers(0, fast.single_action_space.n, size=n)
        if mode == AutoresetMode.DISABLED:
            ended = fast._core.ended()
            if ended.any():
                ended_seen += 1
                s = int(rng.integers(1000)) if t % 2 else None
                a = fast.reset(seed=s if s is None else [s + i for i in range(n)], options={"reset_mask": ended})
                b = ref.reset(seed=s if s is None else [s + i for i in range(n)], options={"reset_mask": ended.copy()})
                same(a, b, f"masked reset {t}")
        a, b = fast.step(actions), ref.step(actions)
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


def test_reset_options_and_seed_list():
    fast = fastgym.make_vec("CartPole-v1", 3)
    ref = gymnasium.make_vec("fastgym/CartPole-v1", 3, vectorization_mode="sync")
    opts = {"low": -0.2, "high": 0.3}
    same(fast.reset(seed=0), ref.reset(seed=0), "first reset")
    same(fast.reset(seed=[5, None, 9], options=opts), ref.reset(seed=[5, None, 9], options=dict(opts)), "reset")
    assert fast.get_attr("np_random_seed")[0] == 5 and fast.get_attr("np_random_seed")[2] == 9
    with pytest.raises(ValueError):
        fast.reset(seed=[1, 2])


def test_gymnasium_make_vec_finds_the_vector_entry_point():
    env = gymnasium.make_vec("fastgym/CartPole-v1", num_envs=8, vectorization_mode="vector_entry_point")
    assert isinstance(env, FastVectorEnv) and env.num_envs == 8
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    ref = gymnasium.make_vec("fastgym/CartPole-v1", num_envs=8, vectorization_mode="sync")
    same(env.reset(seed=1), ref.reset(seed=1), "reset")
    for _ in range(600):
        same(env.step(np.ones(8, dtype=np.int64)), ref.step(np.ones(8, dtype=np.int64)), "step")
    env = gymnasium.make_vec("fastgym/Taxi-v4", num_envs=2, vectorization_mode="vector_entry_point", autoreset_mode="SameStep")
    assert env.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP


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


def test_fallback_to_sync_for_envs_without_a_core_batch():
    env = fastgym.make_vec("Pendulum-v1", 2)
    assert isinstance(env, gymnasium.vector.SyncVectorEnv)
    env.reset(seed=0)
    env.step(env.action_space.sample())
