"""fastgym.td: TD(0), SARSA, Q-learning and Expected SARSA, native and generic giving the
same numbers, and learning what dynamic programming says is optimal."""

import gymnasium as gym
import numpy as np
import pytest

import fastgym
from fastgym import _core, dp, mc, td
from fastgym._tabular import rng_state

CONTROL = [td.sarsa, td.q_learning, td.expected_sarsa]


def _same(a, b):
    """Bit-for-bit equality of two results (dense arrays or QTables / dicts)."""
    assert type(a) is type(b)
    for x, y in zip(a, b):
        if isinstance(x, dict):
            assert set(x) == set(y)
            for k in x:
                assert np.array_equal(x[k], y[k]), (k, x[k], y[k])
        else:
            assert x.dtype == y.dtype and np.array_equal(x, y)


# -- native == generic ---------------------------------------------------------------------
ENVS = [
    ("FrozenLake-v1", {}, 300),
    ("FrozenLake-v1", {"is_slippery": False}, 150),
    ("FrozenLake8x8-v1", {}, 100),
    ("CliffWalking-v1", {}, 100),
    ("CliffWalkingSlippery-v1", {}, 20),
    ("Taxi-v4", {}, 40),
    ("Taxi-v4", {"is_rainy": True, "fickle_passenger": True}, 30),
    ("Blackjack-v1", {}, 1000),
]


@pytest.mark.parametrize("fn", CONTROL, ids=lambda f: f.__name__)
@pytest.mark.parametrize("env_id, kwargs, episodes", ENVS, ids=lambda v: str(v))
def test_native_equals_generic_on_gymnasiums_env(fn, env_id, kwargs, episodes):
    kw = dict(alpha=0.3, gamma=0.95, epsilon=0.2, initial_value=0.25, seed=7)
    native_env = fastgym.make(env_id, **kwargs)
    gym_env = gym.make(env_id, **kwargs)
    native = fn(native_env, episodes, **kw)
    generic = fn(gym_env, episodes, **kw)
    _same(native, generic)
    assert native.lengths.dtype == np.int64 and len(native.returns) == episodes
    # The native run continues the env's stream exactly as the Python run did.
    assert native_env.unwrapped.np_random.bit_generator.state == gym_env.unwrapped.np_random.bit_generator.state


@pytest.mark.parametrize("fn", CONTROL, ids=lambda f: f.__name__)
def test_fastgym_envs_run_natively(fn, monkeypatch):
    # With the Python tables gone, only the native loop can run.
    monkeypatch.setattr(td, "_Dense", None)
    monkeypatch.setattr(td, "_Sparse", None)
    ids = (
        "FrozenLake-v1",
        "FrozenLake8x8-v1",
        "CliffWalking-v1",
        "CliffWalkingSlippery-v1",
        "Taxi-v4",
        "Blackjack-v1",
        "InfiniteVariance-v0",
    )
    for env_id in ids:
        result = fn(fastgym.make(env_id), 20, seed=0)
        assert len(result.returns) == 20, env_id
    # The native classes (the toy-text family) are exactly these envs', all marked tabular.
    assert {type(fastgym.make(i).unwrapped) for i in ids} == set(td._native_classes())
    assert len(td.td0_prediction(fastgym.make("Taxi-v4"), 5, "random", seed=0).returns) == 5
    with pytest.raises(TypeError):
        fn(gym.make("FrozenLake-v1"), 1)


@pytest.mark.parametrize("fn", CONTROL, ids=lambda f: f.__name__)
def test_truncated_episodes_bootstrap_the_same_way(fn):
    # A 6-step limit truncates most episodes: SARSA draws A' at a truncation, the others not.
    kw = dict(alpha=0.5, gamma=0.9, epsilon=0.3, seed=11)
    native = fn(fastgym.make("FrozenLake-v1", max_episode_steps=6), 300, **kw)
    generic = fn(gym.make("FrozenLake-v1", max_episode_steps=6), 300, **kw)
    _same(native, generic)
    assert (native.lengths == 6).mean() > 0.3
    # A wrapper the native loop cannot see through runs the generic path, with the same numbers.
    wrapped = gym.wrappers.TransformReward(fastgym.make("FrozenLake-v1", max_episode_steps=6), lambda r: r)
    _same(native, fn(wrapped, 300, **kw))


def test_blackjack_q_is_a_qtable_of_the_updated_observations():
    result = td.q_learning(fastgym.make("Blackjack-v1"), 2000, alpha=0.1, epsilon=0.1, seed=1, initial_value=0.5)
    assert isinstance(result.Q, mc.QTable) and result.counts is result.Q.counts
    assert all(isinstance(k, tuple) and result.Q.counts[k].sum() > 0 for k in result.Q)
    assert result.Q[(99, 99, 0)].tolist() == [0.5, 0.5]  # unseen rows hold the initial value
    assert set(result.greedy_policy()) <= set(result.Q)


@pytest.mark.parametrize(
    "policy",
    [
        "random",
        np.array([1, 2, 1, 0] * 4),
        np.full((16, 4), 0.25),
        {s: (2 if s % 2 else [0.1, 0.4, 0.4, 0.1]) for s in range(16)},
    ],
    ids=["random", "actions", "probabilities", "mixed dict"],
)
def test_td0_native_equals_generic(policy):
    kw = dict(alpha=0.1, gamma=0.9, initial_value=0.3, seed=5)
    native = td.td0_prediction(fastgym.make("FrozenLake-v1"), 400, policy, **kw)
    generic = td.td0_prediction(gym.make("FrozenLake-v1"), 400, policy, **kw)
    _same(native, generic)
    assert native.V.shape == (16,)


def test_td0_on_blackjack_native_equals_a_python_callable():
    native = td.td0_prediction(fastgym.make("Blackjack-v1"), 3000, mc.StickAt(20), alpha=0.05, seed=2)
    generic = td.td0_prediction(gym.make("Blackjack-v1"), 3000, lambda o: 0 if o[0] >= 20 else 1, alpha=0.05, seed=2)
    _same(native, generic)
    assert isinstance(native.V, dict) and (20, 10, 0) in native.V


def test_chunked_runs_and_callbacks_agree_with_one_run():
    kw = dict(alpha=0.2, epsilon=0.1, seed=3)
    plain = td.sarsa(fastgym.make("CliffWalking-v1"), 300, **kw)
    seen_native, seen_generic = [], []
    chunked = td.sarsa(fastgym.make("CliffWalking-v1"), 300, on_chunk=lambda n, Q: seen_native.append((n, Q)), **kw)
    generic = td.sarsa(gym.make("CliffWalking-v1"), 300, on_chunk=lambda n, Q: seen_generic.append((n, Q)), **kw)
    _same(plain, chunked)
    _same(plain, generic)
    assert [n for n, _ in seen_native] == [n for n, _ in seen_generic] == list(range(3, 301, 3))
    for (_, a), (_, b) in zip(seen_native, seen_generic):
        assert np.array_equal(a, b)
    assert np.array_equal(seen_native[-1][1], plain.Q)
    with_bar = td.sarsa(fastgym.make("CliffWalking-v1"), 300, progress=True, **kw)
    _same(plain, with_bar)


def test_native_classes_resume_exactly():
    env = fastgym.make("Taxi-v4").unwrapped
    env.reset(seed=4)
    rng = rng_state(mc.agent_rng(4))
    one = _core.TdControl(env._core, rng, "expected_sarsa", 0.5, 1.0, 0.1, 0.0, 200)
    env.reset(seed=4)
    two = _core.TdControl(env._core, rng, "expected_sarsa", 0.5, 1.0, 0.1, 0.0, 200)
    one.run(500)
    for _ in range(5):
        two.run(100)
    assert np.array_equal(one.q(), two.q()) and one.steps == two.steps == int(one.curves()[1].sum())
    assert one.env_rng_state() == two.env_rng_state() and one.agent_rng_state() == two.agent_rng_state()


# -- learning what dynamic programming says is optimal --------------------------------------
def _start_values(env, policy, gamma):
    return dp.policy_evaluation(env, policy, gamma=gamma).v


def test_q_learning_reaches_the_optimal_value_on_the_deterministic_lake():
    env = fastgym.make("FrozenLake-v1", is_slippery=False)
    best = dp.value_iteration(env, gamma=0.9)
    assert best.v[0] == pytest.approx(0.9**5)
    result = td.q_learning(env, 3000, alpha=0.5, gamma=0.9, epsilon=0.5, seed=0)
    assert result.Q[0].max() == pytest.approx(best.v[0], abs=1e-9)
    assert _start_values(env, result.greedy_policy(), 0.9)[0] == pytest.approx(best.v[0], abs=1e-12)
    # SARSA and Expected SARSA, exploring by optimistic initial values, find a shortest path too.
    for fn in (td.sarsa, td.expected_sarsa):
        r = fn(env, 3000, alpha=0.2, gamma=0.9, epsilon=0.1, initial_value=1.0, seed=0)
        assert _start_values(env, r.greedy_policy(), 0.9)[0] == pytest.approx(best.v[0], abs=1e-12), fn.__name__


def test_learned_policies_on_the_slippery_lake_are_near_optimal():
    env = fastgym.make("FrozenLake-v1")
    gamma = 0.99
    best = dp.value_iteration(env, gamma=gamma)
    random_value = dp.policy_evaluation(env, np.full((16, 4), 0.25), gamma=gamma).v[0]
    assert random_value < 0.1 * best.v[0]
    q = td.q_learning(env, 100_000, alpha=0.01, gamma=gamma, epsilon=0.2, seed=0)
    # Off-policy, Q-learning learns an optimal policy (a best action in every state).
    assert best.agreement(q.Q) == 1.0
    assert _start_values(env, q.greedy_policy(), gamma)[0] == pytest.approx(best.v[0], abs=1e-9)
    # The on-policy methods learn the values of exploring, and come close.
    for fn in (td.sarsa, td.expected_sarsa):
        r = fn(env, 100_000, alpha=0.01, gamma=gamma, epsilon=0.2, seed=0)
        assert _start_values(env, r.greedy_policy(), gamma)[0] > 0.97 * best.v[0], fn.__name__


@pytest.mark.parametrize(
    "fn, episodes, alpha, epsilon",
    [(td.q_learning, 50_000, 0.5, 0.3), (td.expected_sarsa, 20_000, 0.5, 0.1), (td.sarsa, 200_000, 0.05, 0.1)],
    ids=["q_learning", "expected_sarsa", "sarsa"],
)
def test_learned_taxi_policies_are_optimal_from_every_start(fn, episodes, alpha, epsilon):
    env = fastgym.make("Taxi-v4")
    gamma = 0.99
    best = dp.value_iteration(env, gamma=gamma)
    starts = np.flatnonzero(env.unwrapped.initial_state_distrib > 0)
    assert len(starts) == 300
    result = fn(env, episodes, alpha=alpha, gamma=gamma, epsilon=epsilon, seed=0)
    mine = _start_values(env, result.greedy_policy(), gamma)
    np.testing.assert_allclose(mine[starts], best.v[starts], atol=1e-9)


def _greedy_path(env, policy):
    P = env.unwrapped.P
    s, path = 36, [36]
    while s != 47 and len(path) < 100:
        s = int(P[s][int(policy[s])][0][1])
        path.append(s)
    return path


def test_on_the_cliff_q_learning_takes_the_edge_and_sarsa_the_safe_path():
    env = fastgym.make("CliffWalking-v1")
    best = dp.value_iteration(env)
    assert best.v[36] == -13
    q = td.q_learning(env, 500, alpha=0.5, epsilon=0.1, seed=0)
    edge = [36] + list(range(24, 36)) + [47]
    assert _greedy_path(env, q.greedy_policy()) == edge
    assert best.agreement(q.Q, states=edge[:-1]) == 1.0
    for fn in (td.sarsa, td.expected_sarsa):
        r = fn(env, 1000, alpha=0.2, epsilon=0.1, seed=0)
        path = _greedy_path(env, r.greedy_policy())
        assert path[-1] == 47 and len(path) > len(edge), (fn.__name__, path)
        # It keeps a row between itself and the cliff (columns 1 to 10 of row 2 are the edge).
        assert not any(25 <= s <= 34 for s in path), (fn.__name__, path)


def test_example_6_6_sarsa_earns_more_online_than_q_learning():
    env = fastgym.make("CliffWalking-v1")
    runs = 20

    def online(fn):
        return np.mean([fn(env, 500, alpha=0.5, epsilon=0.1, seed=s).returns[100:].mean() for s in range(runs)])

    sarsa, q_learning = online(td.sarsa), online(td.q_learning)
    assert sarsa > q_learning + 10, (sarsa, q_learning)
    assert -35 < sarsa < -15 and -70 < q_learning < -35, (sarsa, q_learning)


def test_td0_approaches_the_values_dp_computes():
    env = fastgym.make("FrozenLake-v1", is_slippery=False)
    exact = dp.policy_evaluation(env, np.full((16, 4), 0.25), gamma=0.9).v
    result = td.td0_prediction(env.unwrapped, 500_000, "random", alpha=0.001, gamma=0.9, seed=0)
    np.testing.assert_allclose(result.V, exact, atol=0.01)
    assert result.counts[5] == 0 and result.counts[0] > 0  # a hole is never left


# -- bad arguments ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    "kwargs, error, words",
    [
        (dict(alpha=0.0), ValueError, "alpha"),
        (dict(alpha=1.5), ValueError, "alpha"),
        (dict(alpha="0.1"), ValueError, "alpha"),
        (dict(gamma=-0.1), ValueError, "gamma"),
        (dict(epsilon=1.1), ValueError, "epsilon"),
        (dict(epsilon=float("nan")), ValueError, "epsilon"),
        (dict(initial_value=float("inf")), ValueError, "initial_value"),
        (dict(seed=-1), ValueError, "seed"),
        (dict(on_chunk=3), TypeError, "on_chunk"),
    ],
)
def test_bad_settings_raise_clear_errors(kwargs, error, words):
    with pytest.raises(error, match=words):
        td.q_learning(fastgym.make("FrozenLake-v1"), 10, **kwargs)


def test_bad_envs_policies_and_counts_raise_clear_errors():
    with pytest.raises(ValueError, match="num_of_episodes"):
        td.sarsa(fastgym.make("FrozenLake-v1"), -1)
    with pytest.raises(ValueError, match="num_of_episodes"):
        td.sarsa(fastgym.make("FrozenLake-v1"), 2.5)
    with pytest.raises(TypeError, match="Discrete action space"):
        td.sarsa(gym.make("Pendulum-v1"), 1)
    with pytest.raises(TypeError, match="hashable"):
        td.q_learning(gym.make("CartPole-v1"), 1)
    lake = fastgym.make("FrozenLake-v1")
    with pytest.raises(ValueError, match="unknown policy"):
        td.td0_prediction(lake, 1, "greedy")
    with pytest.raises(ValueError, match="sum to 1"):
        td.td0_prediction(lake, 1, {0: [0.5, 0.6, 0.0, 0.0]})
    with pytest.raises(ValueError, match="shape"):
        td.td0_prediction(lake, 1, np.zeros((16, 3)))
    with pytest.raises(ValueError, match="policy at observation 0 gave action 7, outside the action space"):
        td.td0_prediction(gym.make("FrozenLake-v1"), 1, lambda s: 7)
    with pytest.raises(TypeError, match="policy must be"):
        td.td0_prediction(lake, 1, 3)
    # The bindings refuse what they cannot run, without a panic.
    rng = rng_state(mc.agent_rng(0))
    core = fastgym.make("Taxi-v4").unwrapped._core
    with pytest.raises(RuntimeError, match="seeded"):
        _core.TdControl(core, rng, "sarsa", 0.5, 1.0, 0.1)
    core.seed(b"\x00")
    with pytest.raises(ValueError, match="unknown TD control method"):
        _core.TdControl(core, rng, "sarsa_lambda", 0.5, 1.0, 0.1)
    with pytest.raises(ValueError, match="alpha"):
        _core.TdControl(core, rng, "sarsa", 0.0, 1.0, 0.1)
    with pytest.raises(ValueError, match="time limit"):
        _core.TdControl(core, rng, "sarsa", 0.5, 1.0, 0.1, 0.0, 0)
    with pytest.raises(TypeError, match="marked tabular in the registry"):
        _core.TdControl(fastgym.make("CartPole-v1").unwrapped._core, rng, "sarsa", 0.5, 1.0, 0.1)
    with pytest.raises(ValueError, match="shape"):
        _core.TdPrediction(core, rng, None, np.full((3, 6), 1 / 6), 0.5, 1.0)
    with pytest.raises(ValueError, match="not an action"):
        _core.TdPrediction(core, rng, [9] * 500, None, 0.5, 1.0)


def test_results_unpack_and_compare_with_dp():
    env = fastgym.make("Taxi-v4")
    Q, returns, lengths, counts = td.q_learning(env, 100, alpha=0.5, seed=1)
    assert Q.shape == counts.shape == (500, 6) and returns.shape == lengths.shape == (100,)
    assert counts.sum() == lengths.sum()
    assert 0.0 <= dp.value_iteration(env).agreement(Q) <= 1.0
    empty = td.expected_sarsa(env, 0, initial_value=2.0, seed=1)
    assert (empty.Q == 2.0).all() and empty.returns.size == 0


def test_example_6_6_runs_and_shows_the_book_s_result(tmp_path, monkeypatch):
    pytest.importorskip("matplotlib")
    import importlib.util
    import sys
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "examples" / "sutton_barto" / "example_6_6.py"
    spec = importlib.util.spec_from_file_location("example_6_6", path)
    example = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, spec.name, example)  # dataclasses look their module up
    spec.loader.exec_module(example)
    out = example.main(example.parse_settings(["--runs", "10", "--expected-sarsa", "--out", str(tmp_path)]))
    assert out["path"].stat().st_size > 20_000 and out["paths_png"].stat().st_size > 10_000
    assert out["online"]["SARSA"] > out["online"]["Q-learning"]
    assert example.path_return(out["paths"]["Q-learning"]) == out["optimal"] == -13
    assert example.path_return(out["paths"]["SARSA"]) < -13
