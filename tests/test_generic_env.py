"""The generic env classes of the extension (`env.rs`, one pair per env in `registry.rs`):
parameters and state fields by name, the named and versioned pickle, the batch made from a
single core, per-sub-env parameters in one batch, and sub-envs moved into single cores and
back. Checked on CartPole, the first env on them, against Gymnasium itself."""

import pickle

import gymnasium
import numpy as np
import pytest

import fastgym
from fastgym import _core

GENERIC = [name for name in dir(_core) if name.endswith("Core") and hasattr(getattr(_core, name), "batch")]


def test_the_registry_gives_each_env_a_core_and_a_batch_class():
    assert "CartPoleCore" in GENERIC
    for name in GENERIC:
        core = getattr(_core, name)()
        batch = core.batch(2, "next_step")
        assert type(batch).__name__ == name.replace("Core", "Batch")
        assert batch.num_envs == 2
        assert core.state_fields and isinstance(core.param_names, list)  # InfiniteVariance has no params


def test_parameters_by_name_and_clear_errors():
    core = _core.CartPoleCore(sutton_barto_reward=True, gravity=1.6)
    assert core.param("gravity") == 1.6 and core.param("sutton_barto_reward") is True
    assert core.params()["masspole"] == 0.1
    core.set_param("force_mag", 5)
    assert core.param("force_mag") == 5.0
    with pytest.raises(AttributeError, match=r'CartPole has no parameter "gravty"; it has \["gravity"'):
        core.param("gravty")
    with pytest.raises(AttributeError, match="gravty"):
        _core.CartPoleCore(gravty=1.0)
    with pytest.raises(TypeError, match="gravity: expected a number"):
        core.set_param("gravity", "strong")
    with pytest.raises(AttributeError, match="state field"):
        core.get("velocity")


def test_state_fields_before_and_after_reset():
    core = _core.CartPoleCore()
    assert core.get("state") is None and core.get("steps_beyond_terminated") is None
    from fastgym.error import ResetNeeded

    with pytest.raises(ResetNeeded):
        core.set("steps_beyond_terminated", 3)
    core.set("steps_beyond_terminated", None)  # nothing to change
    core.set("state", [0.0, 0.1, 0.2, 0.3])
    assert core.get("state") == (0.0, 0.1, 0.2, 0.3)
    with pytest.raises(ValueError, match="expected 4 numbers"):
        core.set("state", [1.0])
    assert core.get("state") == (0.0, 0.1, 0.2, 0.3)


def test_the_pickle_is_a_named_versioned_dict_and_round_trips_mid_episode():
    env = fastgym.make("CartPole-v1", sutton_barto_reward=True)
    env.reset(seed=3)
    env.unwrapped.gravity = 3.0
    for _ in range(5):
        env.step(1)
    saved = env.unwrapped._core.__getstate__()
    assert saved["version"] == 1 and saved["env"] == "CartPole"
    assert saved["params"]["gravity"] == 3.0 and saved["params"]["sutton_barto_reward"] is True
    assert set(saved["state"]) == {"state", "state_dtype", "steps_beyond_terminated"}
    copy = pickle.loads(pickle.dumps(env))
    for _ in range(30):
        a, b = env.step(0), copy.step(0)
        assert a[0].tobytes() == b[0].tobytes() and a[1:4] == b[1:4]


def test_old_pickles_fail_naming_the_version_they_came_from():
    core = _core.CartPoleCore()
    # fastgym 0.1.0's CartPoleCore pickled as CartPoleCore(sutton_barto) and a tuple.
    old = (False, ([9.8, 1.0, 0.1, 1.1, 0.5, 0.05, 10.0, 0.02, 0.2, 2.4], True), ([0.0] * 4, None), None)
    revived = _core.CartPoleCore(False)
    with pytest.raises(ValueError, match=r"fastgym 0\.1\.0 or earlier \(pickle format version 0"):
        revived.__setstate__(old)
    future = core.__getstate__()
    future["version"] = 7
    with pytest.raises(ValueError, match="format version 7"):
        core.__setstate__(future)
    broken = core.__getstate__()
    del broken["params"]["gravity"]
    with pytest.raises(ValueError, match='no parameter "gravity"'):
        core.__setstate__(broken)


def test_a_batch_with_a_parameter_per_sub_env_steps_as_sync():
    n = 11  # a full block of eight and a short one
    fast = fastgym.make_vec("CartPole-v1", n)
    ref = gymnasium.make_vec("CartPole-v1", n, vectorization_mode="sync")
    gravities = [9.8 if i % 3 else 1.0 + i for i in range(n)]
    for env in (fast, ref):
        env.reset(seed=1)
        env.set_attr("gravity", gravities)
    assert fast._core.num_groups == len(set(gravities))
    rng = np.random.default_rng(0)
    for t in range(300):
        act = rng.integers(0, 2, n)
        a, b = fast.step(act), ref.step(act)
        assert a[0].tobytes() == b[0].tobytes(), t
        assert np.array_equal(a[1], b[1]) and np.array_equal(a[2], b[2]) and np.array_equal(a[3], b[3])
    assert fast.get_attr("gravity") == tuple(gravities)


def test_sub_envs_move_into_single_cores_and_back_by_direct_copies():
    batch = _core.CartPoleCore().batch(3, "disabled", 50)
    batch.seed([bytes([i]) for i in range(3)])
    batch.reset()
    batch.step(np.array([1, 1, 0]))
    cores = [_core.CartPoleCore() for _ in range(3)]
    assert batch.export(cores) == [(True, 1)] * 3
    assert cores[1].get("state") is not None and cores[1].rng_state() == batch.rng_state(1)
    cores[2].set_param("gravity", 2.0)
    cores[2].set("state", [0.0, 0.0, 0.5, 0.0])
    batch.import_(cores, [True] * 3, [1, 1, 1])
    assert batch.num_groups == 2
    obs, reward, terminated, truncated = batch.step(np.array([0, 0, 0]))
    assert terminated.tolist() == [False, False, True]
    with pytest.raises(fastgym.error.ResetNeeded, match="sub-env 2 has terminated"):
        batch.step(np.array([0, 0, 0]))
    with pytest.raises(TypeError):
        batch.export([fastgym.make("Taxi-v4").unwrapped._core, _core.CartPoleCore(), _core.CartPoleCore()])


def test_batch_reset_options_are_checked_before_any_sub_env_resets():
    batch = _core.CartPoleCore().batch(2, "next_step")
    batch.seed([b"\x00", b"\x01"])
    with pytest.raises(OverflowError, match="exceeds valid bounds"):
        batch.reset(None, (0.0, np.inf))
    assert batch.ended().tolist() == [False, False]
    with pytest.raises(fastgym.error.ResetNeeded, match="has not been reset"):
        batch.step(np.array([0, 0]))
    obs = batch.reset(None, (0.2, 0.3))
    assert ((obs >= 0.2) & (obs < 0.3)).all()
