"""fastgym.dp: exact dynamic programming for Blackjack, checked against Sutton & Barto's
published results and against Gymnasium's Blackjack-v1 games (played by fastgym's batch, some
replayed on Gymnasium's own env: tests/blackjack_games.py)."""

import math

import blackjack_games as bj
import gymnasium as gym
import numpy as np
import pytest

from fastgym import _core, dp

RULES = [
    pytest.param(False, False, id="plain"),
    pytest.param(True, False, id="natural"),
    pytest.param(False, True, id="sab"),
]


def stick_at_20(obs):
    return 0 if obs[0] >= 20 else 1


def book_figure_5_2(obs):
    """The optimal policy of Sutton & Barto (2nd ed.), Figure 5.2, read off the figure:
    the smallest sum to stick on, by dealer card."""
    s, d, u = obs
    if u:
        stick_from = 19 if d in (1, 9, 10) else 18
    elif d in (2, 3):
        stick_from = 13
    elif d in (4, 5, 6):
        stick_from = 12
    else:  # 7, 8, 9, 10 and ace
        stick_from = 17
    return 0 if s >= stick_from else 1


# --------------------------------------------------------------------------- the book


def test_optimal_policy_is_the_books_figure_5_2():
    best = dp.optimal(sab=True)
    assert best.disagreements(book_figure_5_2) == []
    assert best.agreement(book_figure_5_2) == 1.0


def test_book_states_below_12_are_all_hits():
    # The book leaves sums below 12 out because hitting cannot bust there; check that
    # the exact solution agrees it always hits them.
    best = dp.optimal(sab=True)
    low = [obs for obs in dp.DECISION_STATES if obs[0] < 12]
    assert low and all(best.policy[obs] == 1 for obs in low)


def test_example_5_4_state_value_of_stick_at_20():
    # Sutton & Barto, Example 5.4: the state (13, dealer 2, usable ace) is worth about
    # -0.27726 under the policy that sticks only on 20 or 21 (from 100 million episodes).
    sol = dp.evaluate(None, stick_at_20, sab=True)
    assert sol.v[(13, 2, 1)] == pytest.approx(-0.27726, abs=0.002)
    assert sol.v[(13, 2, 1)] == sol.q[(13, 2, 1)][1]


# --------------------------------------------------------------------------- Gymnasium


def _hit_probability(obs):
    """A stochastic policy touching every kind of decision, including hitting a natural."""
    s, d, u = obs
    if s <= 11:
        return 1.0
    if s == 21:
        return 0.15
    if u:
        return 0.9 if s <= 17 else 0.3
    if s <= 16:
        return 0.8 if d in (1, 7, 8, 9, 10) else 0.3
    return 0.1


#: The sample of each rule set: ROWS sub-envs of fastgym's Blackjack batch play GAMES games each
#: (300,000 in all); TRACED rows are replayed on Gymnasium's own env (tests/blackjack_games.py).
#: The standard error of the mean return is then 0.0017: the natural rules' value, 0.0177 above
#: the plain rules', would be 10 standard errors off (at the 30,000 of Gymnasium's games played
#: before, 3.2, inside the bound).
ROWS, GAMES = 10_000, 30
TRACED = (0, ROWS - 1)


@pytest.fixture(scope="module")
def batch_returns():
    """The returns of ``ROWS * GAMES`` of Gymnasium's games under the stochastic policy, for each
    rule set: ``{(natural, sab): returns}``. The same seed deals the same cards and draws the
    same actions under each (the rules change only what a finished hand pays)."""
    table = bj.hit_table(_hit_probability)
    out = {}
    for natural, sab in [(False, False), (True, False), (False, True)]:
        sample = bj.play_batch(table, ROWS, GAMES, seed=2024, traced=TRACED, natural=natural, sab=sab)
        bj.assert_traces_are_gymnasiums(sample, 2024, GAMES, natural=natural, sab=sab)
        out[natural, sab] = sample.returns
    return out


@pytest.mark.parametrize("natural, sab", RULES)
def test_evaluate_matches_gymnasium_games(batch_returns, natural, sab):
    env = gym.make("Blackjack-v1", natural=natural, sab=sab)
    policy = {obs: [1 - _hit_probability(obs), _hit_probability(obs)] for obs in dp.DECISION_STATES}
    exact = dp.evaluate(env, policy).start_value
    returns = batch_returns[natural, sab]
    assert len(returns) == ROWS * GAMES
    se = returns.std(ddof=1) / math.sqrt(len(returns))
    assert abs(returns.mean() - exact) < 4 * se, (returns.mean(), se, exact)


def test_rules_are_read_from_a_wrapped_gymnasium_env():
    for natural, sab in [(False, False), (True, False), (False, True)]:
        env = gym.make("Blackjack-v1", natural=natural, sab=sab)
        sol = dp.optimal(env)
        assert (sol.natural, sol.sab) == (natural, sab)
        assert sol.start_value == dp.optimal(natural=natural, sab=sab).start_value
    # sab overrides natural, as in Gymnasium.
    both = dp.optimal(gym.make("Blackjack-v1", natural=True, sab=True))
    assert both.start_value == dp.optimal(sab=True).start_value


def test_naturals_change_only_the_start_value_and_the_naturals_states():
    plain, natural, sab = (dp.optimal(natural=n, sab=s) for n, s in [(0, 0), (1, 0), (0, 1)])
    # No hand reached by hitting is a natural, so every non-natural hand's value is the same...
    for sol in (natural, sab):
        assert all(np.array_equal(sol.q_non_natural[o], plain.q_non_natural[o]) for o in dp.DECISION_STATES)
    # ...and so is what MC sees everywhere but where a natural is observed, (21, d, 1)...
    others = [o for o in dp.DECISION_STATES if o not in dp.NATURAL_STATES]
    for sol in (natural, sab):
        assert all(np.array_equal(sol.q[o], plain.q[o]) for o in others)
        assert all(sol.v[o] > plain.v[o] for o in dp.NATURAL_STATES)
    # ...but a natural is worth more at the deal: 1.5 for a win under `natural`, and under
    # `sab` a win even against a dealer's three-card 21.
    assert natural.start_value > sab.start_value > plain.start_value


# --------------------------------------------------------------------------- exactness


@pytest.mark.parametrize("natural, sab", RULES)
def test_optimal_policy_evaluates_to_the_optimal_values(natural, sab):
    best = dp.optimal(natural=natural, sab=sab)
    again = dp.evaluate(None, best.policy, natural=natural, sab=sab)
    np.testing.assert_allclose(again.q_table, best.q_table, rtol=0, atol=1e-12)
    assert again.start_value == pytest.approx(best.start_value, abs=1e-12)
    assert again.policy == best.policy


@pytest.mark.parametrize("natural, sab", RULES)
def test_optimal_is_at_least_as_good_as_other_policies(natural, sab):
    best = dp.optimal(natural=natural, sab=sab)
    others = [
        stick_at_20,
        book_figure_5_2,
        lambda obs: 0,
        lambda obs: 0 if obs[0] >= 17 else 1,
        {obs: [0.5, 0.5] for obs in dp.DECISION_STATES},
    ]
    for policy in others:
        sol = dp.evaluate(None, policy, natural=natural, sab=sab)
        assert best.start_value >= sol.start_value
        # Each kind of hand is worth most under the optimal policy...
        assert all(best.v_non_natural[obs] >= sol.v_non_natural[obs] - 1e-12 for obs in dp.DECISION_STATES)
        assert all(best.v_natural[obs] >= sol.v_natural[obs] - 1e-12 for obs in dp.NATURAL_STATES)
        # ...and so is every observation but (21, d, 1), where what MC sees mixes the two
        # kinds in proportions that depend on the policy.
        others = [obs for obs in dp.DECISION_STATES if obs not in dp.NATURAL_STATES]
        assert all(best.v[obs] >= sol.v[obs] - 1e-12 for obs in others)


def test_sticking_everywhere_is_one_dealer_draw():
    # Always sticking makes the game one comparison with the dealer, whose chance of
    # busting is between 0 and 1; the values are the stick column of q.
    sol = dp.evaluate(None, lambda obs: 0)
    for obs in dp.DECISION_STATES:
        assert sol.v[obs] == sol.q[obs][0]
        assert -1.0 <= sol.v[obs] <= 1.0
    assert sol.v[(21, 5, 0)] > sol.v[(20, 5, 0)] > sol.v[(19, 5, 0)]
    assert len({sol.v[(s, 5, 0)] for s in range(4, 17)}) == 1  # below 17 only a dealer bust wins


# --------------------------------------------------------------------------- policy forms


def test_every_policy_form_gives_the_same_values():
    actions = {obs: stick_at_20(obs) for obs in dp.DECISION_STATES}
    table = np.zeros((32, 11, 2), dtype=np.int64)
    probs = np.zeros((32, 11, 2, 2))
    for obs, a in actions.items():
        table[obs] = a
        probs[obs][a] = 1.0
    forms = [
        stick_at_20,
        actions,
        {obs: np.eye(2)[a] for obs, a in actions.items()},
        {(s, d, bool(u)): a for (s, d, u), a in actions.items()},
        table,
        probs,
    ]
    reference = dp.evaluate(None, stick_at_20).q_table
    for form in forms:
        np.testing.assert_array_equal(dp.evaluate(None, form).q_table, reference)


def test_missing_dict_entries_stick():
    partial = {obs: 1 for obs in dp.DECISION_STATES if obs[0] < 15}
    filled = {obs: partial.get(obs, 0) for obs in dp.DECISION_STATES}
    assert dp.evaluate(None, partial).start_value == dp.evaluate(None, filled).start_value


def test_a_stochastic_policy_is_a_mixture_at_each_state():
    mixed = dp.evaluate(None, {obs: [0.25, 0.75] for obs in dp.DECISION_STATES})
    for obs in dp.DECISION_STATES:
        q = mixed.q[obs]
        assert mixed.v[obs] == pytest.approx(0.25 * q[0] + 0.75 * q[1], abs=1e-15)


# --------------------------------------------------------------------------- helpers


def test_state_sets():
    assert len(dp.BOOK_STATES) == len(set(dp.BOOK_STATES)) == 200
    assert len(dp.DECISION_STATES) == len(set(dp.DECISION_STATES)) == 280
    assert set(dp.BOOK_STATES) <= set(dp.DECISION_STATES)
    best = dp.optimal()
    assert set(best.q) == set(best.v) == set(best.policy) == set(dp.DECISION_STATES)
    assert all(isinstance(x, int) for obs in best.q for x in obs)


def test_agreement_disagreements_and_ties():
    best = dp.optimal(sab=True)
    assert best.agreement(best.policy) == 1.0
    assert best.disagreements(best.policy) == []
    wrong = best.disagreements(stick_at_20)
    assert wrong and all(best.policy[obs] != stick_at_20(obs) for obs in wrong)
    assert best.agreement(stick_at_20) == pytest.approx(1 - len(wrong) / 200)
    some = [(12, 4, 0), (20, 4, 0)]
    assert best.agreement(stick_at_20, states=some) == 0.5

    ties = best.ties(0.01)
    assert ties and all(len(actions) == 2 and best.margin(obs) <= 0.01 for obs, actions in ties)
    assert [obs for obs, _ in ties] == [obs for obs in dp.BOOK_STATES if best.margin(obs) <= 0.01]
    assert len(best.ties(math.inf)) == 200
    # An action within `within` of the best agrees.
    flipped = {obs: 1 - a for obs, a in best.policy.items()}
    assert best.agreement(flipped, within=0.01) == len(ties) / 200
    # Leaving out the near-ties leaves out exactly the states below the threshold.
    close = {obs for obs in dp.BOOK_STATES if best.margin(obs) < 0.01}
    assert best.agreement(flipped, exclude_ties_within=0.01) == 0.0
    assert set(best.disagreements(flipped, exclude_ties_within=0.01)) == set(dp.BOOK_STATES) - close
    with pytest.raises(ValueError, match="no states left"):
        best.agreement(flipped, exclude_ties_within=math.inf)


def test_value_error():
    sol = dp.evaluate(None, stick_at_20)
    assert sol.value_error(sol.v) == (0.0, 0.0)
    shifted = {obs: v + 0.1 for obs, v in sol.v.items()}
    err = sol.value_error(shifted)
    assert err.rmse == pytest.approx(0.1) and err.max_abs_error == pytest.approx(0.1)
    assert sol.value_error({}).max_abs_error == max(abs(sol.v[obs]) for obs in dp.BOOK_STATES)
    table = np.zeros((32, 11, 2))
    assert sol.value_error(table) == sol.value_error({})
    assert sol.value_error(lambda obs: sol.v[obs], states=[(5, 1, 0)]) == (0.0, 0.0)


# --------------------------------------------------------------------------- bad inputs


def test_an_env_without_a_model_is_a_type_error():
    with pytest.raises(TypeError, match="CartPole"):
        dp.optimal(gym.make("CartPole-v1"))
    with pytest.raises(TypeError, match="not both"):
        dp.optimal(gym.make("Blackjack-v1"), sab=True)


def test_core_rejects_bad_policy_arrays():
    good = np.full((32, 11, 2, 2), 0.5)
    with pytest.raises(ValueError, match="shape"):
        _core.blackjack_evaluate(False, False, np.full((32, 11, 2), 0.5))
    with pytest.raises(ValueError, match="dtype float64, got float32"):
        _core.blackjack_evaluate(False, False, good.astype(np.float32))
    with pytest.raises(ValueError, match="dtype float64, got int64"):
        _core.blackjack_evaluate(False, False, good.astype(np.int64))
    with pytest.raises(TypeError, match="numpy.ndarray"):
        _core.blackjack_evaluate(False, False, good.tolist())
    nan = good.copy()
    nan[15, 3, 0, 1] = np.nan
    with pytest.raises(ValueError, match=r"\(15, 3, 0\).*NaN"):
        _core.blackjack_evaluate(False, False, nan)
    short = good.copy()
    short[18, 7, 1] = [0.5, 0.4]
    with pytest.raises(ValueError, match=r"\(18, 7, 1\) must sum to 1"):
        _core.blackjack_evaluate(False, False, short)
    negative = good.copy()
    negative[12, 2, 0] = [-1.0, 2.0]
    with pytest.raises(ValueError, match=r"\(12, 2, 0\)"):
        _core.blackjack_evaluate(False, False, negative)
    # Rows off the decision observations are not read; a non-contiguous view is fine.
    off = good.copy()
    off[2, 0, 1] = np.nan
    _core.blackjack_evaluate(False, False, off)
    wide = np.full((32, 11, 2, 4), 0.5)[..., ::2]
    np.testing.assert_array_equal(
        _core.blackjack_evaluate(False, False, wide)[0], _core.blackjack_evaluate(False, False, good)[0]
    )


def test_evaluate_rejects_bad_policies():
    with pytest.raises(ValueError, match=r"at observation \(4, 1, 0\) gave action 2, outside the action space"):
        dp.evaluate(None, lambda obs: 2)
    with pytest.raises(TypeError, match="expected an action"):
        dp.evaluate(None, lambda obs: "hit")
    with pytest.raises(ValueError, match=r"shape \(2,\)"):
        dp.evaluate(None, {(12, 1, 0): [1.0, 0.0, 0.0]})
    with pytest.raises(ValueError, match="must sum to 1"):
        dp.evaluate(None, {(12, 1, 0): [0.3, 0.3]})
    with pytest.raises(TypeError, match="policy must be"):
        dp.evaluate(None, 42)
    with pytest.raises(TypeError, match="needs a policy"):
        dp.evaluate(sab=True)
    with pytest.raises(ValueError, match="not a decision observation"):
        dp.optimal().agreement(stick_at_20, states=[(22, 1, 0)])
