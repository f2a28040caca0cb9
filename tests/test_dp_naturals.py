"""fastgym.dp's Blackjack values are what Monte Carlo estimates, naturals included: at
(21, d, 1), the visit-weighted average of a natural and a soft 21 reached by hitting.

Checked against every-visit Monte Carlo, written in NumPy (tests/blackjack_games.py, independent of fastgym.mc and
fastgym.dp), at tolerances derived from the standard errors of the estimates (a Bonferroni
bound over the states checked), and by fastgym's native MC prediction converging to them on
all 200 states. The games are Gymnasium's: most are played by fastgym's Blackjack batch, whose
sub-env ``i`` plays, game for game, Gymnasium's Blackjack-v1 seeded ``seed + i`` (the env tests
prove the env bit-identical; here some rows are replayed on Gymnasium's own env and must give
the same games), many more games than Gymnasium's pure-Python env plays in the time; and a
small sample is played on Gymnasium's own env, checked the same way."""

import math
from statistics import NormalDist

import blackjack_games as bj
import gymnasium as gym
import numpy as np
import pytest

import fastgym
from fastgym import dp, mc

RULES = [
    pytest.param(False, False, id="plain"),
    pytest.param(True, False, id="natural"),
    pytest.param(False, True, id="sab"),
]


def bonferroni_z(checks: int, alpha: float = 1e-3) -> float:
    """The two-sided z bound that keeps the chance of any false alarm over ``checks``
    independent-ish comparisons below ``alpha``."""
    return NormalDist().inv_cdf(1 - alpha / (2 * checks))


def every_visit_estimates(count: dict, total: dict, squares: dict) -> dict:
    """Per observation: the visits, the mean return that followed them and its standard error."""
    out = {}
    for o, k in count.items():
        mean = total[o] / k
        var = max(squares[o] / k - mean * mean, 0.0)
        out[o] = (k, mean, math.sqrt(var / k))
    return out


def gymnasium_every_visit(policy, n: int, seed: int, replay: dict | None = None, **rules):
    """Every-visit MC on Gymnasium's Blackjack-v1: per observation, the visits, the mean
    return that followed them and its standard error.

    ``replay`` (a name: keyword dict of other rules) pays each of the same games again under
    other rules, in Gymnasium's env for those rules: the rules change only what a finished hand
    pays, not which cards come, so the games are the same. A stick is replayed as the stick of
    the other env given the two final hands (the dealer's has already stood, at 17 or more, so
    that env's step draws nothing and only scores); a bust pays -1 in Gymnasium's hit branch,
    which reads no rule. Returns ``{None: the estimates under rules, name: ..., ...}``."""
    env = gym.make("Blackjack-v1", **rules).unwrapped  # Gymnasium's own env, its checks skipped for speed
    env.reset(seed=seed)
    others = {name: gym.make("Blackjack-v1", **other).unwrapped for name, other in (replay or {}).items()}
    for other in others.values():
        other.reset(seed=seed)
    count: dict = {}
    totals: dict = {name: {} for name in [None, *others]}
    squares: dict = {name: {} for name in [None, *others]}
    for _ in range(n):
        obs, _ = env.reset()
        seen = []
        while True:
            seen.append(obs)
            action = policy(obs)
            obs, reward, terminated, truncated, _ = env.step(action)
            if terminated or truncated:
                break
        rewards = {None: reward}
        for name, other in others.items():
            if action == 0:  # a stick: the other rules score the same two hands
                other.player, other.dealer = list(env.player), list(env.dealer)
                _, rewards[name], done, _, _ = other.step(0)
                assert done and other.dealer == env.dealer, "the replayed dealer drew a card"
            else:
                rewards[name] = reward
        for o in seen:  # Blackjack pays at the end: every visit's return is the game's
            count[o] = count.get(o, 0) + 1
            for name, r in rewards.items():
                totals[name][o] = totals[name].get(o, 0.0) + r
                squares[name][o] = squares[name].get(o, 0.0) + r * r
    return {name: every_visit_estimates(count, totals[name], squares[name]) for name in totals}


def assert_every_visit_agrees(estimates: dict, n: int, exact, z: float, min_visits: int, returns=None) -> list:
    """Every book state seen at least ``min_visits`` times has a mean return within ``z``
    standard errors of ``exact.v`` and was visited, out of ``n`` games, within ``z`` binomial
    standard errors of ``exact.visits``. Returns the states checked.

    With ``returns``, the bounds ``(lo, hi)`` of a game's return, the standard error is the
    largest a return in them with mean ``exact.v`` can have, ``sqrt((hi - v)(v - lo) / k)``
    (Bhatia-Davis), not the sample's: a few dozen visits of a natural's state, nearly all paid
    1.5, would understate it."""
    checked = [obs for obs in dp.BOOK_STATES if estimates.get(obs, (0,))[0] >= min_visits]
    for obs in checked:
        k, mean, se = estimates[obs]
        if returns is not None:
            lo, hi = returns
            se = math.sqrt((hi - exact.v[obs]) * (exact.v[obs] - lo) / k)
        assert abs(mean - exact.v[obs]) <= z * se, (obs, k, mean, se, exact.v[obs])
        # The visits are the exact ones too: a binomial count out of n games.
        p = exact.visits[obs]
        assert abs(k / n - p) <= z * math.sqrt(p * (1 - p) / n), (obs, k / n, p)
    return checked


#: The batch samples: ROWS sub-envs play GAMES games each (500,000 in all); the TRACED rows are
#: replayed on Gymnasium's own env. Their power, worked out from the exact values and visits (a
#: return in [lo, hi] with mean v has a variance of at most (hi - v)(v - lo), Bhatia-Davis;
#: ``z`` is 4.56 for 200 states): under StickAt(20), values that left the naturals out
#: (``v_non_natural``) would sit, in expectation, 11 to 44 standard errors off at the ten
#: naturals' states under the natural rules and 14 to 20 at eight of them under Sutton &
#: Barto's, so ``len(off) >= 8`` fails in well under 1e-12 of samples (at the 150,000 games
#: Gymnasium's env could play in the time it was 0.9993 under Sutton & Barto's). The rarest
#: of the 200 states, (12, d, 1) for d != 10, expect 227 visits under either policy, so
#: ``k >= 20`` fails in under 1e-60 of samples.
ROWS, GAMES = 10_000, 50
TRACED = (0, 1, ROWS - 1)


@pytest.fixture(scope="module")
def stick_at_20_on_the_batch():
    """StickAt(20)'s every-visit estimates on the batch, for each rule set: ``{(natural, sab):
    sample}``. The rules change only what a finished hand pays, so the same seed
    deals the same cards under each."""
    table = bj.hit_table(mc.StickAt(20))
    return {
        (natural, sab): bj.play_batch(table, ROWS, GAMES, seed=7, traced=TRACED, natural=natural, sab=sab)
        for natural, sab in [(True, False), (False, True)]
    }


@pytest.mark.parametrize("natural, sab", RULES[1:])
def test_values_are_every_visit_mc_on_gymnasiums_games(stick_at_20_on_the_batch, natural, sab):
    exact = dp.evaluate(None, mc.StickAt(20), natural=natural, sab=sab)
    sample = stick_at_20_on_the_batch[natural, sab]
    bj.assert_traces_are_gymnasiums(sample, 7, GAMES, natural=natural, sab=sab)
    estimates = sample.every_visit()
    z = bonferroni_z(len(dp.BOOK_STATES))
    checked = assert_every_visit_agrees(estimates, ROWS * GAMES, exact, z, min_visits=20)
    assert len(checked) == 200  # every state of the book is visited often enough
    # The values of a non-natural hand alone are not what MC sees at the naturals' states.
    off = [
        obs for obs in dp.NATURAL_STATES if abs(estimates[obs][1] - exact.v_non_natural[obs]) > z * estimates[obs][2]
    ]
    assert len(off) >= 8


#: Games of Gymnasium's own env: StickAt(20) under the natural rules, replayed under Sutton &
#: Barto's (``gymnasium_every_visit``). Few, for time; the checks above have the power.
GYMNASIUM_GAMES = 10_000
#: The book states it expects 60 visits or more (from the exact visits, under both rule sets),
#: all but surely (a Poisson count of mean 60 is below 20 with a chance of 1e-10) checked.
MIN_CHECKED_ON_GYMNASIUM = 104


def test_values_are_every_visit_mc_on_gymnasiums_own_env():
    out = gymnasium_every_visit(
        mc.StickAt(20), GYMNASIUM_GAMES, seed=7, natural=True, sab=False, replay={"sab": {"sab": True}}
    )
    for (natural, sab), estimates in [((True, False), out[None]), ((False, True), out["sab"])]:
        exact = dp.evaluate(None, mc.StickAt(20), natural=natural, sab=sab)
        z, returns = bonferroni_z(200), (-1.0, 1.5 if natural else 1.0)
        checked = assert_every_visit_agrees(estimates, GYMNASIUM_GAMES, exact, z, min_visits=20, returns=returns)
        assert len(checked) >= MIN_CHECKED_ON_GYMNASIUM, len(checked)


#: The optimal-policy check's sample, as large: values that left the naturals out would sit
#: 15 to 23 standard errors off, in expectation, at 8 of the 10 naturals' states (at the
#: 100,000 of Gymnasium's games it played before, 6.8 to 10.2).
OPTIMAL_ROWS, OPTIMAL_GAMES = ROWS, GAMES


def test_optimal_values_are_every_visit_mc_on_gymnasiums_games_under_the_optimal_policy():
    best = dp.optimal(sab=True)
    table = bj.hit_table(lambda obs: best.policy[obs])
    sample = bj.play_batch(table, OPTIMAL_ROWS, OPTIMAL_GAMES, seed=11, traced=TRACED, sab=True)
    bj.assert_traces_are_gymnasiums(sample, 11, OPTIMAL_GAMES, sab=True)
    estimates = sample.every_visit()
    z = bonferroni_z(200)
    for obs in dp.BOOK_STATES:
        k, mean, se = estimates[obs]
        assert k >= 20 and abs(mean - best.v[obs]) <= z * se, (obs, k, mean, se, best.v[obs])
    # A natural makes (21, d, 1) worth more than a soft 21 reached by hitting, less than a natural.
    assert all(best.v_non_natural[o] < best.v[o] < best.v_natural[o] for o in dp.NATURAL_STATES)


def test_mc_prediction_converges_to_the_values_on_all_200_states():
    env = fastgym.make("Blackjack-v1", sab=True)
    policy = mc.StickAt(20)
    exact = dp.evaluate(env, policy)
    rmse = []
    sizes = [10**5, 10**6, 10**7]
    for n in sizes:
        Q = mc.every_visit_mc_prediction(env, n, policy=policy, seed=3)
        V = Q.state_values(policy)
        assert set(dp.BOOK_STATES) <= set(V)
        rmse.append(exact.value_error(V).rmse)
    assert rmse[0] > rmse[1] > rmse[2]
    # |G| <= 1, so a state's estimate from k visits has a standard error of at most
    # 1/sqrt(k), with k about n * visits: the RMSE of unbiased estimates is at most this.
    for n, r in zip(sizes, rmse):
        bound = math.sqrt(np.mean([1.0 / (n * exact.visits[obs]) for obs in dp.BOOK_STATES]))
        assert r <= bound, (n, r, bound)
    # Against the values of non-natural hands alone, the RMSE stops at a floor instead.
    floor = exact.value_error(exact.v_non_natural).rmse
    stuck = math.sqrt(np.mean([(V[obs] - exact.v_non_natural[obs]) ** 2 for obs in dp.BOOK_STATES]))
    assert stuck > 0.9 * floor and stuck > 2 * rmse[-1]


def test_native_mc_under_the_optimal_policy_agrees_on_all_200_states():
    env = fastgym.make("Blackjack-v1", sab=True)
    best = dp.optimal(env)
    Q = mc.every_visit_mc_prediction(env, 10**7, policy=best.policy, seed=5)
    z = bonferroni_z(200)
    for obs in dp.BOOK_STATES:
        a = best.policy[obs]
        k = Q.counts[obs][a]
        assert abs(Q[obs][a] - best.v[obs]) <= z / math.sqrt(k), (obs, Q[obs][a], best.v[obs], k)


@pytest.mark.parametrize("natural, sab", RULES)
def test_the_split_is_kept_and_weighted_by_the_visits(natural, sab):
    for sol in (dp.optimal(natural=natural, sab=sab), dp.evaluate(None, mc.StickAt(18), natural=natural, sab=sab)):
        assert set(sol.v_natural) == set(sol.q_natural) == set(sol.natural_visits) == set(dp.NATURAL_STATES)
        for obs in dp.DECISION_STATES:
            if obs in sol.v_natural:
                w = sol.natural_visits[obs] / sol.visits[obs]
                assert 0 < w <= 1
                expected = w * sol.v_natural[obs] + (1 - w) * sol.v_non_natural[obs]
                assert sol.v[obs] == pytest.approx(expected, abs=1e-12)
                np.testing.assert_allclose(
                    sol.q[obs], w * sol.q_natural[obs] + (1 - w) * sol.q_non_natural[obs], atol=1e-12
                )
                # Hitting a natural continues as hitting a soft 21 does.
                assert sol.q_natural[obs][1] == sol.q_non_natural[obs][1]
            else:
                assert sol.v[obs] == sol.v_non_natural[obs]
                np.testing.assert_array_equal(sol.q[obs], sol.q_non_natural[obs])
        if not (natural or sab):  # a natural is just 21: no difference anywhere (up to rounding)
            assert all(sol.v[o] == pytest.approx(sol.v_non_natural[o], abs=1e-15) for o in dp.DECISION_STATES)
        else:
            assert all(sol.v[obs] > sol.v_non_natural[obs] for obs in dp.NATURAL_STATES)


def test_visits_are_the_deal_for_a_policy_that_always_sticks():
    sol = dp.evaluate(None, lambda obs: 0, sab=True)
    deal = {}
    cards = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
    p = {c: (4 / 13 if c == 10 else 1 / 13) for c in cards}
    for d in cards:
        for c1 in cards:
            for c2 in cards:
                usable = 1 in (c1, c2) and c1 + c2 + 10 <= 21
                obs = (c1 + c2 + 10 * usable, d, int(usable))
                deal[obs] = deal.get(obs, 0.0) + p[d] * p[c1] * p[c2]
    for obs in dp.DECISION_STATES:
        assert sol.visits[obs] == pytest.approx(deal.get(obs, 0.0), abs=1e-15)
    # Always sticking, a soft 21 is always a natural.
    for obs in dp.NATURAL_STATES:
        assert sol.natural_visits[obs] == pytest.approx(sol.visits[obs], abs=1e-15)
        assert sol.v[obs] == pytest.approx(sol.v_natural[obs], abs=1e-15)
