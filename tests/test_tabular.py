"""The helpers fastgym.mc and fastgym.td share (fastgym._tabular)."""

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
