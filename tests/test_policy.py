"""fastgym.policy: one reading of a policy for every algorithm of mc, td and dp, one error
for an action outside the action space, and the same argument checks and error types in
every public function, all under fastgym.error.FastgymError."""

import inspect

import gymnasium as gym
import numpy as np
import pytest

import fastgym
from fastgym import _tabular, dp, error, experiment, mc, td
from fastgym.policy import Policy, read_policy


def blackjack():
    return fastgym.make("Blackjack-v1", sab=True)


def frozen_lake():
    return fastgym.make("FrozenLake-v1")


def hit_below_20(obs):
    return obs[0] < 20  # a bool: True hits


# ------------------------------------------------------------------- every algorithm, one reading


def test_a_bool_policy_works_everywhere_and_equals_the_int_one():
    as_int = mc.StickAt(20)
    assert dp.evaluate(None, hit_below_20, sab=True).v == dp.evaluate(None, as_int, sab=True).v
    env = blackjack()
    a = mc.every_visit_mc_prediction(env, 20_000, policy=hit_below_20, seed=1)
    b = mc.every_visit_mc_prediction(env, 20_000, policy=lambda o: int(o[0] < 20), seed=1)
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    a = mc.off_policy_mc_prediction(env, 5_000, hit_below_20, seed=2)
    b = mc.off_policy_mc_prediction(env, 5_000, lambda o: int(o[0] < 20), seed=2)
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    a = td.td0_prediction(env, 5_000, hit_below_20, seed=3).V
    b = td.td0_prediction(env, 5_000, lambda o: int(o[0] < 20), seed=3).V
    assert a == b
    lake = frozen_lake()
    even_down = lambda s: s % 2 == 0  # noqa: E731  (True = 1 = down)
    ints = np.array([int(s % 2 == 0) for s in range(16)])
    np.testing.assert_array_equal(
        dp.policy_evaluation(lake, even_down, gamma=0.9).v, dp.policy_evaluation(lake, ints, gamma=0.9).v
    )
    np.testing.assert_array_equal(
        td.td0_prediction(lake, 300, even_down, seed=4).V, td.td0_prediction(lake, 300, ints, seed=4).V
    )


def test_every_form_gives_the_same_blackjack_values():
    actions = {obs: int(obs[0] < 20) for obs in dp.DECISION_STATES}
    table = np.zeros((32, 11, 2), dtype=np.int64)
    probs = np.zeros((32, 11, 2, 2))
    for obs, a in actions.items():
        table[obs] = a
        probs[obs][a] = 1.0
    Q = mc.QTable(2)
    for obs, a in actions.items():
        Q[obs][a] = 1.0
    forms = [
        mc.StickAt(20),
        hit_below_20,
        actions,
        {obs: np.eye(2)[a] for obs, a in actions.items()},
        table,
        table.astype(bool),
        probs,
        Q,
    ]
    reference = dp.evaluate(None, actions, sab=True).q_table
    for form in forms:
        np.testing.assert_array_equal(dp.evaluate(None, form, sab=True).q_table, reference, err_msg=repr(form)[:60])
    # A solution stands for its policy (the greedy policy of its q).
    best = dp.optimal(sab=True)
    np.testing.assert_array_equal(
        dp.evaluate(None, best, sab=True).q_table, dp.evaluate(None, best.policy, sab=True).q_table
    )


def test_array_forms_reach_the_native_loops_of_mc_and_td():
    env = blackjack()
    table = np.zeros((32, 11, 2), dtype=np.int64)
    for obs in dp.DECISION_STATES:
        table[obs] = int(obs[0] < 20)
    a = mc.every_visit_mc_prediction(env, 50_000, policy=table, seed=8)
    b = mc.every_visit_mc_prediction(env, 50_000, policy=mc.StickAt(20), seed=8)
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)
    assert td.td0_prediction(env, 5_000, table, seed=9).V == td.td0_prediction(env, 5_000, mc.StickAt(20), seed=9).V


def test_random_and_named_policies():
    lake = frozen_lake()
    random = dp.policy_evaluation(lake, "random", gamma=0.9).v
    np.testing.assert_allclose(random, dp.policy_evaluation(lake, np.full((16, 4), 0.25), gamma=0.9).v, atol=1e-12)
    assert dp.evaluate(None, "stick_at_20", sab=True).v == dp.evaluate(None, mc.StickAt(20), sab=True).v
    with pytest.raises(error.InvalidPolicy, match="unknown policy 'stick_at_21'"):
        dp.evaluate(None, "stick_at_21")


def test_the_greedy_policy_of_a_qtable_or_td_result_is_compared_directly():
    lake = frozen_lake()
    best = dp.optimal(lake, gamma=0.99)
    result = td.q_learning(lake, 2_000, seed=0)
    assert best.agreement(result) == best.agreement(result.Q) == best.agreement(result.greedy_policy())
    Q = mc.every_visit_mc_control(blackjack(), 50_000, alpha=0.01, seed=0)
    bj = dp.optimal(sab=True)
    assert bj.agreement(Q) == bj.agreement(Q.greedy_policy())


# ------------------------------------------------------------------- one error for a bad action

BAD_ACTION = [
    ("dp.evaluate", lambda p: dp.evaluate(None, p, sab=True), "(4, 1, 0)"),
    ("mc.every_visit_mc_prediction", lambda p: mc.every_visit_mc_prediction(blackjack(), 10, policy=p, seed=0), "("),
    ("mc.off_policy_mc_prediction", lambda p: mc.off_policy_mc_prediction(blackjack(), 10, p, seed=0), "("),
    ("mc.off_policy_state_value", lambda p: mc.off_policy_state_value(blackjack(), (13, 2, 1), 10, p, seed=0), "("),
    ("td.td0_prediction", lambda p: td.td0_prediction(blackjack(), 10, p, seed=0), "("),
    ("dp.policy_evaluation", lambda p: dp.policy_evaluation(frozen_lake(), p), "observation 0"),
    ("td.td0_prediction (FrozenLake)", lambda p: td.td0_prediction(frozen_lake(), 10, p, seed=0), "observation 0"),
]


@pytest.mark.parametrize("name, call, where", BAD_ACTION, ids=[b[0] for b in BAD_ACTION])
def test_an_action_outside_the_space_is_one_error_naming_the_observation(name, call, where):
    for policy in (lambda obs: 7, lambda obs: np.int64(-1)):
        with pytest.raises(
            error.InvalidPolicyAction, match=r"at observation .*gave action (7|-1), outside the action space"
        ) as info:
            call(policy)
        assert where in str(info.value)
        assert isinstance(info.value, (error.FastgymError, ValueError, error.InvalidAction))


@pytest.mark.parametrize(
    "policy, match",
    [
        (lambda obs: "hit", "gave 'hit' of type str"),
        (lambda obs: 1.0, "gave 1.0 of type float"),
        (lambda obs: [0.3, 0.3], "must sum to 1"),
        (lambda obs: [1.5, -0.5], "finite and non-negative"),
        (lambda obs: [0.0, 0.5, 0.5], r"must have shape \(2,\)"),
        (42, "policy must be one of"),
        (np.zeros((32, 11, 2)), "must be of integers"),
        (np.zeros((3, 3), dtype=int), r"must have shape \(32, 11, 2\)"),
    ],
)
def test_unreadable_policies_raise_invalid_policy_everywhere(policy, match):
    calls = [
        lambda: dp.evaluate(None, policy, sab=True),
        lambda: mc.off_policy_mc_prediction(blackjack(), 10, policy, seed=0),
        lambda: td.td0_prediction(blackjack(), 10, policy, seed=0),
    ]
    for call in calls:
        with pytest.raises(error.InvalidPolicy, match=match) as info:
            call()
        assert isinstance(info.value, error.FastgymError)
        assert isinstance(info.value, TypeError) and isinstance(info.value, ValueError)


def test_read_policy_answers():
    read = read_policy({(12, 1, 0): True, (13, 1, 0): [0.25, 0.75]}, 2)
    assert read.answer((12, 1, 0)) == 1 and isinstance(read.answer((12, 1, 0)), int)
    np.testing.assert_array_equal(read.answer((13, 1, 0)), [0.25, 0.75])
    assert read.answer((14, 1, 0)) == 0  # missing: action 0
    assert read.action((13, 1, 0)) == 1 and read.tabulable and not read.random
    assert read_policy(read, 2) is read
    assert not read_policy(lambda o: 0, 2).tabulable and read_policy(mc.StickAt(20), 2).tabulable
    assert read_policy("random", 3).random
    np.testing.assert_array_equal(read_policy("random", 4).row(0), [0.25] * 4)
    with pytest.raises(error.InvalidPolicy, match="needs an env whose observations index it"):
        read_policy(np.zeros(4, dtype=int), 2)
    assert isinstance(read_policy(np.zeros(4, dtype=int), 2, obs_shape=(4,)), Policy)


# ------------------------------------------------------------------- argument checks, one family

BAD_ARGUMENTS = [
    (lambda: mc.every_visit_mc_prediction(blackjack(), -1, policy="random"), "num_of_episodes"),
    (lambda: mc.first_visit_mc_prediction(blackjack(), 10, policy="random", gamma=2), "gamma"),
    (lambda: mc.every_visit_mc_control(blackjack(), 10, alpha=0), "alpha"),
    (lambda: mc.every_visit_mc_control(blackjack(), 10, alpha=2), "alpha"),
    (lambda: mc.every_visit_mc_control(blackjack(), 10, alpha=0.1, epsilon_decay=1.5), "epsilon_decay"),
    (lambda: mc.exploring_starts_mc_control(blackjack(), 10, seed=-1), "seed"),
    (lambda: mc.on_policy_mc_control(blackjack(), 10, epsilon=-0.1), "epsilon"),
    (lambda: mc.off_policy_mc_prediction(blackjack(), 10, "random", weighted="yes"), "weighted"),
    (lambda: mc.off_policy_mc_control(blackjack(), 10, initial_value=float("nan")), "initial_value"),
    (lambda: mc.epsilon_greedy_action(1.5, 2, [0, 0]), "epsilon"),
    (lambda: td.sarsa(frozen_lake(), 10, alpha=0), "alpha"),
    (lambda: td.q_learning(frozen_lake(), 10, gamma=1.5), "gamma"),
    (lambda: td.expected_sarsa(frozen_lake(), 10, epsilon=2), "epsilon"),
    (lambda: td.td0_prediction(frozen_lake(), 1.5, "random"), "num_of_episodes"),
    (lambda: td.q_learning(gym.make("Pendulum-v1"), 10), "Discrete"),
    (lambda: dp.value_iteration(frozen_lake(), gamma=1.5), "gamma"),
    (lambda: dp.policy_iteration(frozen_lake(), theta=-1), "theta"),
    (lambda: dp.policy_evaluation(frozen_lake(), "random", max_iter=-1), "max_iter"),
    (lambda: dp.optimal(gym.make("CartPole-v1")), "CartPole"),
    (lambda: dp.optimal(sab=True, gamma=0.9), "gamma"),
    (lambda: dp.tabular_model({0: {0: [(0.5, 0, 0.0, False)]}}), "sum"),
    (lambda: dp.optimal(sab=True).agreement(mc.StickAt(20), within=-1), "within"),
    (lambda: dp.optimal(frozen_lake()).value_error(np.zeros(3)), "shape"),
]


@pytest.mark.parametrize("call, name", BAD_ARGUMENTS, ids=[b[1] + str(i) for i, b in enumerate(BAD_ARGUMENTS)])
def test_bad_arguments_are_fastgym_errors_naming_them(call, name):
    with pytest.raises(error.InvalidArgument, match=name):
        call()


def test_the_algorithms_errors_are_under_fastgym_error():
    assert dp.NotConverged is error.NotConverged
    assert issubclass(error.NotConverged, (error.FastgymError, RuntimeError))
    assert issubclass(experiment.AlgorithmUnavailable, error.FastgymError)
    assert issubclass(experiment.AlgorithmUnavailable, RuntimeError)
    for cls in (error.InvalidArgument, error.ArgumentTypeError, error.InvalidPolicy, error.InvalidPolicyAction):
        assert issubclass(cls, error.FastgymError) and issubclass(cls, ValueError)
    # Always "up" walks into the top wall for ever, at -1 a step: unbounded with gamma=1.
    with pytest.raises(error.NotConverged) as info:
        dp.policy_evaluation(fastgym.make("CliffWalking-v1"), np.zeros(48, dtype=int))
    assert isinstance(info.value, error.FastgymError)


def test_one_blackjack_test():
    assert dp._is_blackjack is mc._is_blackjack is _tabular.is_blackjack
    assert _tabular.is_blackjack(gym.make("Blackjack-v1").unwrapped)
    assert _tabular.is_blackjack(blackjack().unwrapped)
    assert not _tabular.is_blackjack(frozen_lake().unwrapped)


# ------------------------------------------------------------------- one solution interface


def test_both_solutions_have_one_interface():
    names = ["agreement", "disagreements", "value_error", "ties", "optimal_actions", "margin"]
    for name in names:
        a = inspect.signature(getattr(dp.BlackjackSolution, name))
        b = inspect.signature(getattr(dp.TabularSolution, name))
        assert list(a.parameters) == list(b.parameters), name
        assert [p.default for p in a.parameters.values()] == [p.default for p in b.parameters.values()], name
    bj, lake = dp.optimal(sab=True), dp.optimal(frozen_lake(), gamma=0.9)
    for sol in (bj, lake):
        (state, actions) = sol.ties(1.0)[0]
        assert isinstance(actions, tuple) and len(actions) > 1 and sol.margin(state) <= 1.0
        assert sol.agreement(sol.policy) == 1.0 and sol.disagreements(sol.policy) == []
        assert sol.value_error(sol.v) == (0.0, 0.0)
        assert isinstance(sol.value_error(sol.v), dp.ValueErrorSummary)
        assert len(sol.default_states) == (200 if sol is bj else 16)
