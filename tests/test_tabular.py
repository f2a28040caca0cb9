"""The helpers fastgym.mc and fastgym.td share (fastgym._tabular)."""

from typing import Any

import numpy as np
import pytest

from fastgym import _tabular, dp


def test_blackjack_index_inverts_the_core_s_observation_order():
    assert len(_tabular.BJ_OBS) == len(set(_tabular.BJ_OBS)) == 32 * 11 * 2
    assert [_tabular.blackjack_index(o) for o in _tabular.BJ_OBS] == list(range(len(_tabular.BJ_OBS)))
    assert set(dp.BOOK_STATES) <= set(_tabular.BJ_OBS)


@pytest.mark.parametrize("bad", [-1, 1.5, True, "3"])
def test_check_seed_names_the_bad_seed(bad):
    with pytest.raises(ValueError, match=repr(bad).replace("(", r"\(").replace(".", r"\.")):
        _tabular.check_seed(bad)


def test_rng_state_is_the_generator_s_pcg64_state():
    gen = np.random.default_rng(7)
    gen.random()
    state, inc, has_uint32, uinteger = _tabular.rng_state(gen)
    s = gen.bit_generator.state
    assert (state, inc) == (s["state"]["state"], s["state"]["inc"])
    assert (has_uint32, uinteger) == (bool(s["has_uint32"]), s["uinteger"])


def test_native_env_sees_through_make_s_wrappers_only():
    from gymnasium.wrappers import TransformReward

    import fastgym

    env = fastgym.make("Blackjack-v1")
    native, max_steps = _tabular.native_env(env)
    assert native is env.unwrapped and max_steps is None
    assert _tabular.native_env(TransformReward(env, lambda r: 2 * r)) == (None, None)


@pytest.mark.parametrize("bad", [10**400, float("inf"), float("nan"), True, "1"])
def test_check_initial_refuses_with_a_value_error(bad):
    with pytest.raises(ValueError, match="initial_value must be a finite number"):
        _tabular.check_initial(bad)


def lecture_epsilon_greedy(epsilon, n, q, rng):
    """The lecture's epsilon_greedy_action, its draw from ``rng``: the reference."""
    policy = np.ones(n) * epsilon / n
    policy[np.argmax(q)] = 1 - epsilon + (epsilon / n)
    action = int(rng.choice(n, p=policy))
    return action, float(policy[action])


@pytest.mark.parametrize("n", [1, 2, 3, 4, 6, 7])
def test_epsilon_greedy_draws_what_the_lecture_s_choice_draws(n):
    """The array-free draw picks the action ``Generator.choice(n, p=...)`` picks, with its
    probability, and leaves the generator where that call leaves it, draw after draw: over
    epsilons at the ends (0, 1), ones whose shares round (1/3, 0.7, 0.1) and random ones, Q rows
    with ties, and a NumPy-scalar epsilon (which takes NumPy's own call)."""
    meta = np.random.default_rng(n)
    epsilons = [0.0, 1.0, 0.1, 1 / 3, 0.7, 0.05, *meta.random(6).tolist(), np.float64(0.3)]
    for seed, epsilon in enumerate(epsilons):
        ours, theirs = np.random.default_rng(seed), np.random.default_rng(seed)
        for _ in range(400):
            q = meta.integers(0, 3, size=n).astype(float)
            got = _tabular.epsilon_greedy_with_prob(epsilon, n, q, ours)
            assert got == lecture_epsilon_greedy(epsilon, n, q, theirs), (epsilon, q)
            assert _tabular.epsilon_greedy(epsilon, n, q, ours) == lecture_epsilon_greedy(epsilon, n, q, theirs)[0]
        assert ours.bit_generator.state == theirs.bit_generator.state


def test_epsilon_greedy_matches_choice_at_the_shares_edges():
    """Uniform draws that land exactly on a share's boundary go where NumPy's right-sided search
    sends them: a generator whose next double is a chosen value, on both sides."""

    class Fixed:
        """Stands in for a Generator whose next double is ``u`` (the fast path draws only that)."""

        def __init__(self, u: float):
            self.u = u

        def random(self) -> float:
            return self.u

    for n, epsilon in [(2, 0.5), (3, 0.3), (4, 0.2), (5, 1.0)]:
        low = epsilon / n
        high = 1 - epsilon + low
        for best in range(n):
            q = np.zeros(n)
            q[best] = 1.0
            cdf = np.cumsum([high if a == best else low for a in range(n)])
            cdf /= cdf[-1]
            for u in [0.0, *cdf[:-1], *np.nextafter(cdf[:-1], 0), *np.nextafter(cdf[:-1], 1)]:
                expected = int(cdf.searchsorted(u, side="right"))
                gen: Any = Fixed(float(u))
                assert _tabular.epsilon_greedy(epsilon, n, q, gen) == expected, (n, epsilon, best, u)
