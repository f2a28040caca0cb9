"""fastgym.dp on any finite MDP: policy evaluation, policy iteration and value iteration,
checked against a plain NumPy implementation on random MDPs and on Gymnasium's own
FrozenLake, Taxi and CliffWalking models."""

import gymnasium as gym
import numpy as np
import pytest

import fastgym
from fastgym import dp

GYM_ENVS = [
    pytest.param("FrozenLake-v1", {}, id="FrozenLake"),
    pytest.param("FrozenLake-v1", {"is_slippery": False}, id="FrozenLake-dry"),
    pytest.param("FrozenLake8x8-v1", {}, id="FrozenLake8x8"),
    pytest.param("Taxi-v4", {}, id="Taxi"),
    pytest.param("Taxi-v4", {"is_rainy": True}, id="Taxi-rainy"),
    pytest.param("CliffWalking-v1", {}, id="CliffWalking"),
    pytest.param("CliffWalkingSlippery-v1", {}, id="CliffWalkingSlippery"),
]


# --------------------------------------------------------------------------- a reference


def dense(P):
    """``T[s, a, s']``, the probability of going on to ``s'`` (terminal entries excluded:
    they have no future), and ``R[s, a]``, the expected reward."""
    S, A = len(P), len(P[0])
    T, R = np.zeros((S, A, S)), np.zeros((S, A))
    for s in range(S):
        for a in range(A):
            for p, s2, r, done in P[s][a]:
                R[s, a] += p * r
                if not done:
                    T[s, a, s2] += p
    return T, R


def numpy_value_iteration(P, gamma, tol=1e-13, max_sweeps=200_000):
    T, R = dense(P)
    V = np.zeros(len(P))
    for _ in range(max_sweeps):
        Q = R + gamma * T @ V
        V_new = Q.max(axis=1)
        if np.max(np.abs(V_new - V)) < tol:
            return V_new, R + gamma * T @ V_new
        V = V_new
    raise AssertionError("reference value iteration did not converge")


def numpy_policy_evaluation(P, pi, gamma):
    """The exact values of ``pi`` (probabilities ``(S, A)``) by one linear solve."""
    T, R = dense(P)
    T_pi = np.einsum("sa,sat->st", pi, T)
    R_pi = (pi * R).sum(axis=1)
    V = np.linalg.solve(np.eye(len(P)) - gamma * T_pi, R_pi)
    return V, R + gamma * T @ V


def random_mdp(rng, S=25, A=4, branches=3, end=0.1):
    """A random MDP, as a dict ``P``: every action ends the episode with probability at
    least ``end`` (so every policy ends, and gamma=1 is fine)."""
    P = {}
    for s in range(S):
        P[s] = {}
        for a in range(A):
            nexts = rng.integers(0, S, size=branches)
            probs = rng.dirichlet(np.ones(branches)) * (1 - end)
            entries = [(float(p), int(n), float(rng.normal()), False) for p, n in zip(probs, nexts)]
            entries.append((end, int(rng.integers(S)), float(rng.normal()), True))
            P[s][a] = entries
    return P


def assert_policy_is_greedy(sol, q_ref, tol=1e-7):
    """Each action of ``sol.policy`` is a best action of the reference ``q``."""
    best = q_ref.max(axis=1)
    chosen = q_ref[np.arange(len(best)), sol.policy]
    assert np.all(chosen >= best - tol), np.flatnonzero(chosen < best - tol)


# --------------------------------------------------------------------------- agreement


@pytest.mark.parametrize("gamma", [0.5, 0.9, 0.99, 1.0])
def test_random_mdps_agree_with_numpy(gamma):
    rng = np.random.default_rng(int(gamma * 100))
    for _ in range(5):
        P = random_mdp(rng)
        v_ref, q_ref = numpy_value_iteration(P, gamma)
        for solve in (dp.value_iteration, dp.policy_iteration):
            sol = solve(P, gamma=gamma)
            assert sol.converged and sol.gamma == gamma
            assert sol.v.shape == (25,) and sol.q.shape == (25, 4) and sol.policy.dtype == np.int64
            np.testing.assert_allclose(sol.v, v_ref, atol=1e-8)
            np.testing.assert_allclose(sol.q, q_ref, atol=1e-8)
            assert_policy_is_greedy(sol, q_ref)
        pi = rng.dirichlet(np.ones(4), size=25)
        v_pi, q_pi = numpy_policy_evaluation(P, pi, gamma)
        ev = dp.policy_evaluation(P, pi, gamma=gamma)
        np.testing.assert_allclose(ev.v, v_pi, atol=1e-8)
        np.testing.assert_allclose(ev.q, q_pi, atol=1e-8)
        np.testing.assert_array_equal(ev.policy, np.argmax(ev.q, axis=1))


@pytest.mark.parametrize("env_id, kwargs", GYM_ENVS)
@pytest.mark.parametrize("gamma", [0.9, 1.0])
def test_gymnasium_models_agree_with_numpy(env_id, kwargs, gamma):
    env = gym.make(env_id, **kwargs)
    P = env.unwrapped.P
    v_ref, q_ref = numpy_value_iteration(P, gamma)
    vi, pi = dp.value_iteration(env, gamma=gamma), dp.policy_iteration(env, gamma=gamma)
    for sol in (vi, pi):
        np.testing.assert_allclose(sol.v, v_ref, atol=1e-7)
        np.testing.assert_allclose(sol.q, q_ref, atol=1e-7)
        assert_policy_is_greedy(sol, q_ref)
    # Policy iteration finds value iteration's policy, up to ties.
    assert vi.agreement(pi) == pi.agreement(vi) == 1.0
    tied = {s for s, _ in vi.ties()}
    assert all(vi.policy[s] == pi.policy[s] for s in range(len(P)) if s not in tied)
    # The start value is the expected return from Gymnasium's initial distribution.
    assert vi.start_value == pytest.approx(env.unwrapped.initial_state_distrib @ v_ref, abs=1e-7)
    # A stochastic policy, evaluated exactly by a linear solve (discounted: the uniform
    # policy takes thousands of steps to deliver a Taxi passenger).
    S, A = q_ref.shape
    uniform = np.full((S, A), 1.0 / A)
    v_u, _ = numpy_policy_evaluation(P, uniform, 0.95)
    np.testing.assert_allclose(dp.evaluate(env, uniform, gamma=0.95).v, v_u, atol=1e-7)


def test_evaluating_the_optimal_policy_gives_the_optimal_values():
    env = gym.make("FrozenLake8x8-v1")
    best = dp.optimal(env)
    again = dp.evaluate(env, best.policy)
    np.testing.assert_allclose(again.v, best.v, atol=1e-8)
    assert again.algorithm == "policy_evaluation"
    np.testing.assert_allclose(dp.evaluate(env, best).v, again.v)  # a solution is a policy too


def test_known_optima():
    # Taxi: Gymnasium's registration says "optimum = 8.46", a figure from older versions;
    # with today's 300 start states the best expected return is 7.93 (13.07 steps).
    assert dp.optimal(fastgym.make("Taxi-v4")).start_value == pytest.approx(7.93, abs=1e-9)
    # CliffWalking: 13 steps along the cliff edge.
    assert dp.optimal(gym.make("CliffWalking-v1")).start_value == pytest.approx(-13.0, abs=1e-9)
    # FrozenLake 4x4, with no time limit: 0.8235 (Gymnasium's "0.74" is within 100 steps).
    lake = dp.optimal(gym.make("FrozenLake-v1"))
    assert lake.start_value == pytest.approx(14 / 17, abs=1e-8)
    # Sutton & Barto's discounting: the same lake at gamma=0.9 is worth far less.
    assert dp.optimal(gym.make("FrozenLake-v1"), gamma=0.9).start_value == pytest.approx(0.0689, abs=1e-4)


def test_fastgym_and_gymnasium_taxi_solve_alike():
    ours = dp.optimal(fastgym.make("Taxi-v4", is_rainy=True))
    theirs = dp.optimal(gym.make("Taxi-v4", is_rainy=True))
    np.testing.assert_array_equal(ours.v, theirs.v)
    np.testing.assert_array_equal(ours.policy, theirs.policy)


def test_solvers_agree_on_the_large_models():
    # How long they take is benchmarks/bench_dp.py's business (BENCHMARKS.md); here, that
    # both solvers finish, converged, with the same values, on the models it times.
    for env in (gym.make("FrozenLake8x8-v1"), fastgym.make("Taxi-v4"), gym.make("Taxi-v4", is_rainy=True)):
        vi, pi = dp.value_iteration(env), dp.policy_iteration(env)
        assert vi.converged and pi.converged
        np.testing.assert_allclose(vi.v, pi.v, atol=1e-8)
        assert vi.agreement(pi.policy) == 1.0


# --------------------------------------------------------------------------- the API


class CorridorEnv(gym.Env):
    """A user's own env with a tabular model: walk right along 0 - 1 - 2 to the exit, 1 a
    step; action 0 waits (and pays 0), action 1 steps right (and pays -1 but +10 on exit)."""

    observation_space = gym.spaces.Discrete(3)
    action_space = gym.spaces.Discrete(2)

    def __init__(self):
        self.P = {
            s: {
                0: [(1.0, s, 0.0, False)],
                1: [(1.0, s + 1, -1.0, False)] if s < 2 else [(1.0, 2, 10.0, True)],
            }
            for s in range(3)
        }
        self.initial_state_distrib = np.array([1.0, 0.0, 0.0])


def test_a_users_own_env_and_p_in_any_form():
    env = CorridorEnv()
    # Undiscounted, waiting (free) and walking on are equally good: a tie, to action 0.
    undiscounted = dp.optimal(env)
    np.testing.assert_allclose(undiscounted.v, [8.0, 9.0, 10.0])
    np.testing.assert_array_equal(undiscounted.policy, [0, 0, 0])
    assert undiscounted.ties() == [(0, (0, 1)), (1, (0, 1)), (2, (0, 1))]
    assert undiscounted.start_value == 8.0
    # Discounted, waiting loses.
    sol = dp.optimal(env, gamma=0.9)
    np.testing.assert_allclose(sol.v, [6.2, 8.0, 10.0])
    np.testing.assert_array_equal(sol.policy, [1, 1, 1])
    assert sol.ties() == []
    as_lists = [[env.P[s][a] for a in range(2)] for s in range(3)]
    for model in (env.P, as_lists, dp.tabular_model(env)):
        again = dp.value_iteration(model, gamma=0.9)
        np.testing.assert_array_equal(again.v, sol.v)
        assert again.start_value is None  # no env, no initial distribution
    # Waiting forever earns nothing: finite (zero) values even undiscounted.
    waiting = dp.evaluate(env, [0, 0, 0])
    np.testing.assert_array_equal(waiting.v, [0.0, 0.0, 0.0])
    assert waiting.converged
    # The same policy, in every form a policy can take.
    forms = [
        np.array([1, 0, 1]),
        [1, 0, 1],
        {0: 1, 2: 1},
        lambda s: 1 - s % 2,
        np.array([[0, 1], [1, 0], [0, 1]], dtype=float),
        {0: [0.0, 1.0], 2: 1},
    ]
    values = [dp.policy_evaluation(env, f).v for f in forms]
    for v in values:
        np.testing.assert_array_equal(v, values[0])


def test_solution_helpers():
    env = gym.make("Taxi-v4")
    best = dp.optimal(env)
    assert "start_value=7.93" in repr(best)
    assert best.n_states == 500 and best.n_actions == 6
    assert not best.v.flags.writeable and not best.q.flags.writeable and not best.policy.flags.writeable
    assert best.agreement(best.policy) == 1.0 and best.disagreements(best.q) == []
    always_south = np.zeros(500, dtype=np.int64)
    share = best.agreement(always_south)
    assert 0.0 < share < 1.0
    wrong = best.disagreements(always_south)
    assert len(wrong) == round((1 - share) * 500)
    assert best.agreement(always_south, states=wrong) == 0.0
    s = wrong[0]
    assert 0 not in best.optimal_actions(s) and best.margin(s) >= 0
    # Taxi has many equally short routes: ties, each listing every best action.
    ties = best.ties()
    assert ties and all(len(actions) > 1 for _, actions in ties)
    state, actions = ties[0]
    assert best.optimal_actions(state) == actions and best.margin(state) == 0.0
    assert all(best.agreement({state: a}, states=[state]) == 1.0 for a in actions)
    err = best.value_error(best.v + 0.5)
    assert err.rmse == pytest.approx(0.5) and err.max_abs_error == pytest.approx(0.5)
    assert best.value_error({}, states=[s]).max_abs_error == abs(best.v[s])
    assert best.value_error(best) == (0.0, 0.0)
    with pytest.raises(ValueError, match="500 is not a state"):
        best.agreement(always_south, states=[500])


def test_max_iter_returns_the_sweeps_done():
    # Sutton & Barto's Figure 4.1 shows the values after k sweeps: max_iter gives them.
    env = CorridorEnv()
    one = dp.value_iteration(env, max_iter=1)
    assert one.iterations == one.sweeps == 1 and not one.converged
    np.testing.assert_allclose(one.v, [0.0, 0.0, 10.0])  # in place: state 2 sees the exit first
    assert dp.value_iteration(env, max_iter=0).v.tolist() == [0.0, 0.0, 0.0]
    stopped = dp.policy_iteration(gym.make("FrozenLake8x8-v1"), max_iter=1)
    assert stopped.iterations == 1 and not stopped.converged


# --------------------------------------------------------------------------- errors


def p_with(entry):
    return {0: {0: entry}, 1: {0: [(1.0, 1, 0.0, True)]}}


@pytest.mark.parametrize(
    "P, error, match",
    [
        (p_with([(0.5, 1, 0.0, False), (0.4, 0, 0.0, False)]), ValueError, r"P\[0\]\[0\]: probabilities sum to 0.9"),
        (
            p_with([(1.0, 2, 0.0, False)]),
            ValueError,
            r"P\[0\]\[0\]\[0\]: next state 2 is not a state \(expected 0 to 1\)",
        ),
        (p_with([(1.0, -1, 0.0, False)]), ValueError, r"next state -1 is not a state"),
        (p_with([(float("nan"), 1, 0.0, False)]), ValueError, r"P\[0\]\[0\]\[0\]: probability NaN"),
        (p_with([(1.5, 1, 0.0, False), (-0.5, 0, 0.0, False)]), ValueError, r"P\[0\]\[0\]\[1\]: probability -0.5"),
        (p_with([(1.0, 1, float("nan"), False)]), ValueError, r"reward NaN is not a finite number"),
        (p_with([]), ValueError, r"P\[0\]\[0\] is empty"),
        (p_with([(1.0, 1, 0.0)]), TypeError, r"must be a \(prob, next_state, reward, terminated\) tuple"),
        (p_with([(1.0, 1.5, 0.0, False)]), TypeError, r"next_state must be an int"),
        (p_with([("1", 1, 0.0, False)]), TypeError, r"the probability must be a number"),
        (
            {0: {0: [(1.0, 0, 0.0, True)], 1: [(1.0, 0, 0.0, True)]}, 1: {0: [(1.0, 0, 0.0, True)]}},
            ValueError,
            r"P\[1\] has 1 actions but P\[0\] has 2",
        ),
        ({1: {0: [(1.0, 0, 0.0, True)]}}, ValueError, r"P has no entry 0"),
        ({}, ValueError, "no states"),
        (42, TypeError, r"finite envs with a tabular model P.*int has no P"),
        ({0: 5}, TypeError, r"P\[0\] must be a dict or list"),
    ],
)
def test_bad_models_are_refused_clearly(P, error, match):
    with pytest.raises(error, match=match):
        dp.value_iteration(P)


def test_bad_settings_and_policies():
    env = CorridorEnv()
    with pytest.raises(ValueError, match=r"gamma must be a number in \[0.0, 1.0\], got 1.5"):
        dp.value_iteration(env, gamma=1.5)
    with pytest.raises(ValueError, match=r"theta must be a number in \[0.0, inf\], got -1.0"):
        dp.policy_iteration(env, theta=-1.0)
    with pytest.raises(ValueError, match="gamma must be a number"):
        dp.value_iteration(env, gamma="0.9")
    with pytest.raises(ValueError, match="max_iter must be a whole number"):
        dp.value_iteration(env, max_iter=-3)
    with pytest.raises(ValueError, match=r"policy at observation 1 gave action 2, outside the action space"):
        dp.policy_evaluation(env, [0, 2, 0])
    with pytest.raises(ValueError, match=r"policy at observation 0: probabilities must sum to 1, they sum to 0.5"):
        dp.policy_evaluation(env, np.array([[0.25, 0.25], [1, 0], [1, 0]]))
    with pytest.raises(ValueError, match=r"shape \(3,\) \(an action per observation\) or \(3, 2\)"):
        dp.policy_evaluation(env, np.zeros(4, dtype=int))
    with pytest.raises(ValueError, match="must be of integers"):
        dp.policy_evaluation(env, np.zeros(3))
    with pytest.raises(TypeError, match="policy must be"):
        dp.policy_evaluation(env, 3.5)
    with pytest.raises(TypeError, match="needs a policy"):
        dp.evaluate(env)


def test_unbounded_returns_raise_not_converged_naming_the_states():
    # Always driving south never delivers anyone: -1 a step, forever.
    env = gym.make("Taxi-v4")
    south = np.zeros(500, dtype=np.int64)
    with pytest.raises(dp.NotConverged, match=r"gamma=1.*never ends an episode from states 0, 1, 2"):
        dp.evaluate(env, south)
    assert issubclass(dp.NotConverged, RuntimeError)
    # Discounted, it has a value: -1 / (1 - gamma).
    np.testing.assert_allclose(dp.evaluate(env, south, gamma=0.9).v, -10.0, atol=1e-8)
    # With max_iter given, the values after that many sweeps come back unconverged.
    partial = dp.evaluate(env, south, max_iter=50)
    assert not partial.converged and np.all(partial.v == -50.0)
    # A model whose best return grows without end.
    loop = {0: {0: [(1.0, 0, 1.0, False)]}}
    with pytest.raises(dp.NotConverged, match="unbounded"):
        dp.value_iteration(loop, max_iter=None)
    assert dp.value_iteration(loop, gamma=0.5).v[0] == pytest.approx(2.0)


def test_dispatch():
    # Blackjack keeps its exact solver; everything with a P gets the general one.
    assert isinstance(dp.optimal(gym.make("Blackjack-v1")), dp.BlackjackSolution)
    assert isinstance(dp.optimal(sab=True), dp.BlackjackSolution)
    assert isinstance(dp.optimal(gym.make("FrozenLake-v1")), dp.TabularSolution)
    assert isinstance(dp.optimal(CorridorEnv().P), dp.TabularSolution)
    with pytest.raises(TypeError, match=r"CartPoleEnv \(CartPole-v1\) has no P"):
        dp.optimal(gym.make("CartPole-v1"))
    with pytest.raises(TypeError, match="not both"):
        dp.optimal(gym.make("Blackjack-v1"), sab=True)
    with pytest.raises(TypeError, match="Blackjack's rules"):
        dp.optimal(gym.make("FrozenLake-v1"), sab=True)
    with pytest.raises(ValueError, match="undiscounted"):
        dp.optimal(gym.make("Blackjack-v1"), gamma=0.9)
    with pytest.raises(ValueError, match=r"P has 3 states but its space has 4"):
        broken = CorridorEnv()
        broken.observation_space = gym.spaces.Discrete(4)
        dp.optimal(broken)
