"""No Rust panic reaches Python: odd inputs to every env get ordinary exceptions."""

import pickle

import numpy as np
import pytest

import fastgym
from fastgym import envs

BAD_ACTIONS = [
    None,
    "x",
    1.5,
    -1,
    10**30,
    np.nan,
    np.array([np.inf]),
    np.array([[1.0]]),
    [1, 2],
    (),
    object(),
    np.array([], dtype=np.float32),
    np.array([1e300]),
    np.uint64(2**63),
    np.array(3, dtype=np.uint8),
    np.array(["a"]),
    1j,
]
BAD_OPTIONS = [
    {"low": np.nan},
    {"low": 1e308, "high": -1e308},
    {"state": (99, 99, 9)},
    {"x_init": "a"},
    {"reset_mask": 3},
    "options",
]
IDS = [
    i
    for i in fastgym.registry
    if "/" not in i
    and "-ram" not in i
    and "Deterministic" not in i
    and "NoFrameskip" not in i
    and not fastgym.registry[i].entry_point.startswith("fastgym.atari")
]


def _is_panic(e: BaseException) -> bool:
    return type(e).__name__ == "PanicException"


@pytest.mark.parametrize("env_id", IDS)
def test_bad_actions_and_options_raise_ordinary_exceptions(env_id):
    env = fastgym.make(env_id)
    env.reset(seed=0)
    for a in BAD_ACTIONS:
        try:
            env.step(a)
        except BaseException as e:  # noqa: BLE001 - the point is which kind
            assert not _is_panic(e), (env_id, a, e)
            assert isinstance(e, Exception)
    for options in BAD_OPTIONS:
        try:
            env.reset(seed=1, options=options)
        except BaseException as e:  # noqa: BLE001
            assert not _is_panic(e), (env_id, options, e)


@pytest.mark.parametrize("cls", [envs.toy_text.FrozenLakeEnv, envs.toy_text.CliffWalkingEnv, envs.toy_text.TaxiEnv])
def test_state_set_before_reset_is_a_clear_error(cls):
    env = cls()
    with pytest.raises(fastgym.error.ResetNeeded):
        env.s = 3
        env.step(0)


@pytest.mark.parametrize("env_id", IDS)
def test_a_corrupt_pickle_is_refused_not_a_panic(env_id):
    core = fastgym.make(env_id).unwrapped._core
    state = core.__getstate__()
    for broken in (None, (), (1,), "x"):
        try:
            type(core).__new__(type(core), *core.__getnewargs__()).__setstate__(broken)
        except BaseException as e:  # noqa: BLE001
            assert not _is_panic(e), (env_id, broken, e)
    pickle.loads(pickle.dumps(core)).__setstate__(state)


ODD_VALUES = [*BAD_ACTIONS, np.inf, np.array([np.inf] * 4), [None] * 4, True]
GENERIC = [i for i in IDS if hasattr(fastgym.make(i).unwrapped._core, "batch")]


@pytest.mark.parametrize("env_id", GENERIC)
def test_the_generic_cores_refuse_odd_values_and_dict_pickles_without_panics(env_id):
    core = fastgym.make(env_id).unwrapped._core
    names = [(core.set_param, n) for n in core.param_names] + [(core.set, n) for n in core.state_fields]
    for when in ("before reset", "after reset"):
        for setter, name in names:
            for v in ODD_VALUES:
                try:
                    setter(name, v)
                except BaseException as e:  # noqa: BLE001
                    assert not _is_panic(e) and isinstance(e, Exception), (env_id, when, name, v, e)
        for options in (None, (1.0,), ("a", "b"), (np.nan, 1.0), 3, [1.0, 2.0, 3.0]):
            try:
                core.reset(options)
            except BaseException as e:  # noqa: BLE001
                assert not _is_panic(e) and isinstance(e, Exception), (env_id, when, options, e)
        core.seed(b"\x00")
        core.reset()
    state = core.__getstate__()
    for part, broken in [("params", None), ("params", {}), ("state", 3), ("state", {}), ("rng", "x"), ("version", "1")]:
        if (part, broken) == ("params", {}) and not core.param_names:
            continue  # an env without parameters (InfiniteVariance) has nothing to miss
        d = dict(state, **{part: broken})
        with pytest.raises(Exception) as info:  # noqa: PT011 - which kind is the point
            type(core)().__setstate__(d)
        assert not _is_panic(info.value), (env_id, part, broken)
