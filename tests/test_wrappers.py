"""fastgym.make's wrappers: Gymnasium's chain, Gymnasium's results and state, and a step that
runs no Python code once the env checker is done."""

import copy
import gc
import pickle
import sys
import weakref

import gymnasium as gym
import numpy as np
import pytest

import fastgym
from fastgym import wrappers


def _layers(env):
    out = []
    while isinstance(env, gym.Wrapper):
        out.append(env)
        env = env.env
    return out


def _chain(env):
    return [type(layer).__name__ for layer in _layers(env)]


def _layer(env, name):
    return next(layer for layer in _layers(env) if type(layer).__name__ == name)


def _stepping(env, actions):
    """Steps ``env`` with ``actions`` (resetting, unobserved, where an episode ends): the
    results, and the Python functions the steps ran, as ``(file name, function name)``."""
    ran, results = [], []

    def profile(frame, event, arg):
        if event == "call":
            ran.append((frame.f_code.co_filename.rsplit("/", 1)[-1], frame.f_code.co_name))

    for a in actions:
        sys.setprofile(profile)
        try:
            result = env.step(a)
        finally:
            sys.setprofile(None)
        results.append(result)
        if result[2] or result[3]:
            env.reset()
    return results, ran


def _same(a, b):
    assert np.array_equal(a[0], b[0]) and a[1:4] == b[1:4] and a[4] == b[4]
    assert type(a) is type(b) is tuple and type(a[3]) is type(b[3])


def test_the_chain_is_gymnasiums_made_of_fastgym_classes():
    ours, theirs = fastgym.make("CartPole-v1"), gym.make("fastgym/CartPole-v1")
    assert _chain(ours) == _chain(theirs) == ["TimeLimit", "OrderEnforcing", "PassiveEnvChecker"]
    for mine, gyms in zip(_layers(ours), _layers(theirs)):
        assert type(mine) is getattr(wrappers, type(mine).__name__)
        assert isinstance(mine, type(gyms)) and type(gyms) is getattr(gym.wrappers, type(gyms).__name__)
    for env in (ours, theirs):  # classes are what they were made as, through use and copies
        env.reset(seed=0)
        env.step(0)
        env.step(1)
    assert [type(x) for x in _layers(copy.deepcopy(ours))] == [type(x) for x in _layers(ours)]
    assert [type(x).__module__ for x in _layers(theirs)] == ["gymnasium.wrappers.common"] * 3


@pytest.mark.parametrize("env_id", ["CartPole-v1", "MountainCar-v0", "Pendulum-v1", "Blackjack-v1", "Taxi-v4"])
def test_results_and_wrapper_state_equal_gymnasiums_wrappers(env_id):
    ours, theirs = fastgym.make(env_id), gym.make(env_id)
    assert _chain(ours) == _chain(theirs)
    assert isinstance(ours, type(theirs))
    theirs.action_space.seed(3)
    names = {
        "TimeLimit": ("_elapsed_steps", "_max_episode_steps"),
        "OrderEnforcing": ("_has_reset", "has_reset"),
        "PassiveEnvChecker": ("checked_reset", "checked_step", "checked_data_reuse", "_previous_data"),
    }
    for episode in range(6):
        seed = 100 + episode if episode % 2 == 0 else None
        o1, _ = ours.reset(seed=seed)
        o2, _ = theirs.reset(seed=seed)
        assert np.array_equal(o1, o2)
        while True:
            a = theirs.action_space.sample()
            r1, r2 = ours.step(a), theirs.step(a)
            assert np.array_equal(r1[0], r2[0]) and r1[1:4] == r2[1:4]
            for layer in _chain(theirs):
                for name in names[layer]:
                    mine, gyms = getattr(_layer(ours, layer), name), getattr(_layer(theirs, layer), name)
                    if name == "_previous_data":  # the last (obs, info), until the second step
                        mine, gyms = mine is None, gyms is None
                    assert type(mine) is type(gyms) and mine == gyms
            if r1[2] or r1[3]:
                break


def test_steps_run_no_python_once_the_env_checker_is_done():
    ours, theirs = fastgym.make("CartPole-v1"), gym.make("fastgym/CartPole-v1")
    for env in (ours, theirs):
        env.reset(seed=5)
    first, ran = _stepping(ours, [0])
    assert ("passive_env_checker.py", "env_step_passive_checker") in ran  # the first step is checked
    second, ran = _stepping(ours, [1])
    assert ("passive_env_checker.py", "env_data_reuse_passive_checker") in ran  # the second too
    rest, ran = _stepping(ours, [0, 1] * 20)
    assert ran == []
    # The same steps through Gymnasium's wrapper classes over the same env run each wrapper.
    expected, ran = _stepping(theirs, [0, 1] + [0, 1] * 20)
    assert {("common.py", "step"), ("core.py", "step")} <= set(ran)
    for a, b in zip(first + second + rest, expected):
        _same(a, b)


def test_time_limit_truncates_and_follows_the_attribute():
    env = fastgym.make("MountainCar-v0", max_episode_steps=5)
    env.reset(seed=0)
    flags = [env.step(1)[3] for _ in range(5)]
    assert flags == [False, False, False, False, True]
    env.reset(seed=0)
    env._max_episode_steps = 2
    assert [env.step(1)[3] for _ in range(2)] == [False, True]
    # Past the limit it keeps truncating, as Gymnasium's does.
    assert env.step(1)[3] is True and env._elapsed_steps == 3


def test_first_step_runs_the_env_checker_and_order_is_enforced():
    env = fastgym.make("CartPole-v1")
    with pytest.raises(gym.error.ResetNeeded, match="Cannot call env.step\\(\\) before calling env.reset\\(\\)"):
        env.step(0)
    checker = env.env.env
    assert type(checker).__name__ == "PassiveEnvChecker" and checker.checked_step is False
    env.reset(seed=0)
    env.step(0)
    assert checker.checked_step is True and checker.checked_data_reuse is False
    env.step(0)
    assert checker.checked_data_reuse is True and checker._previous_data is None


def test_the_env_checker_catches_a_step_that_reuses_its_data_as_gymnasiums_does():
    """A step assigned to the env that hands out the same observation object twice is
    reported by the checker's second-step check through fastgym's wrappers too."""
    for make in (fastgym.make, lambda i: gym.make(f"fastgym/{i}")):
        env = make("CartPole-v1")
        env.reset(seed=0)
        original, kept = env.unwrapped.step, {}

        def reusing(action, original=original, kept=kept):
            obs, *rest = original(action)
            kept.setdefault("obs", obs)
            return (kept["obs"], *rest)

        env.unwrapped.step = reusing
        env.step(0)
        with pytest.warns(UserWarning, match="share an object"):
            env.step(0)


@pytest.mark.parametrize("clone", [lambda e: pickle.loads(pickle.dumps(e)), copy.deepcopy])
def test_envs_pickle_and_copy_with_their_wrappers_state(clone):
    env = fastgym.make("CartPole-v1")
    env.reset(seed=4)
    env.step(1)
    env.step(1)
    twin = clone(env)
    assert [type(x) for x in _layers(twin)] == [type(x) for x in _layers(env)]
    assert twin._elapsed_steps == 2 and twin._max_episode_steps == 500 and twin.env._has_reset is True
    assert twin.env.env.checked_step is True and twin.env.env.checked_data_reuse is True
    assert twin.env.env.env is twin.unwrapped is not env.unwrapped
    a, ran = _stepping(twin, [0])
    assert ran == []  # still one call
    assert np.array_equal(a[0][0], env.step(0)[0])
    for _ in range(30):
        a, b = env.step(0), twin.step(0)
        assert np.array_equal(a[0], b[0]) and a[1:4] == b[1:4]
        if a[2] or a[3]:
            env.reset(seed=1)
            twin.reset(seed=1)
    assert env._elapsed_steps == twin._elapsed_steps


def test_a_shallow_copy_shares_what_gymnasiums_shares():
    for make in (fastgym.make, lambda i: gym.make(f"fastgym/{i}")):
        env = make("CartPole-v1")
        env.reset(seed=0)
        twin = copy.copy(env)
        assert twin.env is env.env and twin is not env
        twin.step(0)
        assert (twin._elapsed_steps, env._elapsed_steps) == (1, 0)


def test_user_wrappers_around_and_inside_the_chain_run_as_in_gymnasium():
    results = []
    for make in (fastgym.make, lambda i: gym.make(f"fastgym/{i}")):
        env = gym.wrappers.RecordEpisodeStatistics(make("CartPole-v1"))
        # A wrapper put between two of make's: the walk down the chain finds it.
        order = _layer(env, "OrderEnforcing")
        order.env = gym.wrappers.TransformReward(order.env, lambda r: 10 * r)
        env.reset(seed=2)
        run = [env.step(i % 2) for i in range(40)]
        results.append((run, env.unwrapped.state.tolist()))
    for a, b in zip(results[0][0], results[1][0]):
        assert np.array_equal(a[0], b[0]) and a[1:4] == b[1:4]  # info holds episode timings
    assert results[0][0][0][1] == 10.0 and results[0][1] == results[1][1]


def test_the_wrappers_state_can_be_set_as_on_gymnasiums():
    ours, theirs = fastgym.make("CartPole-v1"), gym.make("CartPole-v1")
    for env in (ours, theirs):
        env.reset(seed=0)
        env.step(0)
        env.env._has_reset = False
        with pytest.raises(gym.error.ResetNeeded):
            env.step(0)
        env.env._has_reset = 1  # any true value, as Gymnasium's `not self._has_reset` reads it
        env.step(0)
        env.env._has_reset = True
        # A time-limit counter that is no int takes Gymnasium's own code path.
        env._elapsed_steps = 3.0
        env._max_episode_steps = 5
        assert env.step(0)[3] is False and env._elapsed_steps == 4.0
        assert env.step(0)[3] is True and type(env._elapsed_steps) is float
        env._elapsed_steps = 2**70  # beyond 64 bits: still Python's ints
        assert env.step(0)[3] is True and env._elapsed_steps == 2**70 + 1
        del env._elapsed_steps
        with pytest.raises(AttributeError, match="_elapsed_steps"):
            env._elapsed_steps
        with pytest.raises(AttributeError, match="_elapsed_steps"):
            env.step(0)
    env = fastgym.make("CartPole-v1")
    assert env._elapsed_steps is None and env._max_episode_steps == 500
    env.reset(seed=0)
    assert env._elapsed_steps == 0 and env.get_wrapper_attr("_elapsed_steps") == 0
    assert not env.env.env.has_wrapper_attr("_elapsed_steps")  # only the TimeLimit has it


def test_a_step_before_reset_fails_as_in_gymnasium_without_order_enforcing():
    import dataclasses

    spec = dataclasses.replace(fastgym.spec("CartPole-v1"), order_enforce=False, disable_env_checker=True)
    errors = []
    for make in (fastgym.make, gym.make):
        env = make(spec)
        assert _chain(env) == ["TimeLimit"]
        with pytest.raises(Exception) as info:
            env.step(0)
        errors.append((type(info.value), str(info.value)))
    assert errors[0] == errors[1]


def test_a_fused_env_is_collected_once_dropped():
    env = fastgym.make("CartPole-v1")
    env.reset(seed=0)
    env.step(0)
    refs = [weakref.ref(x) for x in [*_layers(env), env.unwrapped]]
    del env
    gc.collect()
    assert [r() for r in refs] == [None] * 4


@pytest.mark.parametrize("env_id", ["CartPole-v1", "Taxi-v4", "Pendulum-v1"])
def test_a_step_assigned_to_the_env_runs_on_every_step_as_in_gymnasium(env_id):
    """Replacing ``env.unwrapped.step`` (to log or change what it returns) takes effect on
    every step through ``make``'s wrappers, as it does in Gymnasium, not only the first."""
    runs = []
    for make in (fastgym.make, gym.make):
        env = make(env_id)
        env.reset(seed=3)
        env.action_space.seed(3)
        base = env.unwrapped
        original = base.step
        calls = []

        def doubled(action, original=original, calls=calls):
            calls.append(action)
            obs, reward, terminated, truncated, info = original(action)
            return obs, 2.0 * float(reward), terminated, truncated, info

        base.step = doubled
        rewards = [env.step(env.action_space.sample())[1] for _ in range(5)]
        runs.append((len(calls), rewards))
    assert runs[0] == runs[1] and runs[0][0] == 5


def test_a_step_assigned_to_a_wrapper_runs_and_deleting_it_restores_the_one_call():
    env = fastgym.make("CartPole-v1")
    env.reset(seed=0)
    env.step(0)
    env.step(0)
    checker = _layer(env, "PassiveEnvChecker")
    calls = []
    checker.step = lambda action: (calls.append(action), checker.env.step(action))[1]
    env.step(1)
    env.step(0)
    assert calls == [1, 0] and env._elapsed_steps == 4
    del checker.step
    _, ran = _stepping(env, [1, 1])
    assert calls == [1, 0] and ran == [] and env._elapsed_steps == 6


def test_a_result_that_is_no_tuple_is_finished_as_gymnasiums_time_limit_does():
    results = []
    for make in (fastgym.make, lambda i, **k: gym.make(f"fastgym/{i}", **k)):
        env = make("CartPole-v1", max_episode_steps=5)
        env.reset(seed=0)
        env.step(0)
        env.step(0)  # the env checker's two steps, which would refuse a list
        original = env.unwrapped.step
        env.unwrapped.step = lambda action, original=original: list(original(action))
        results.append([env.step(0) for _ in range(3)])
        env.unwrapped.step = lambda action: (1, 2, 3)
        with pytest.raises(ValueError, match="not enough values to unpack"):
            env.step(0)
    for a, b in zip(*results):
        _same(a, b)
    assert [r[3] for r in results[0]] == [False, False, True]


def test_a_wrapper_subclass_that_overrides_step_is_called():
    class Noisy(wrappers.OrderEnforcing):
        calls = 0

        def step(self, action):
            Noisy.calls += 1
            return super().step(action)

    base = fastgym.make("CartPole-v1", disable_env_checker=True, max_episode_steps=-1).unwrapped
    env = wrappers.TimeLimit(Noisy(wrappers.PassiveEnvChecker(base)), 50)
    env.reset(seed=0)
    for _ in range(5):
        env.step(0)
    assert Noisy.calls == 5 and env._elapsed_steps == 5


def test_a_step_assigned_before_make_or_overridden_runs():
    calls = []

    from fastgym.envs.classic_control.cartpole import CartPoleEnv

    class Logged(CartPoleEnv):
        def __init__(self, **kwargs):
            super().__init__(**kwargs)
            inner = self.step
            self.step = lambda action: (calls.append(action), inner(action))[1]

    class Overridden(CartPoleEnv):
        def step(self, action):
            calls.append(-action)
            return super().step(action)

    for i, entry_point in enumerate((Logged, Overridden)):
        fastgym.register(id=f"LoggedCartPole-v{i}", entry_point=entry_point, max_episode_steps=500)
        try:
            env = fastgym.make(f"LoggedCartPole-v{i}")
            env.reset(seed=0)
            for _ in range(5):
                env.step(1)
        finally:  # a class entry point would leave the registry unable to serialise its specs
            del fastgym.registry[f"LoggedCartPole-v{i}"], gym.registry[f"fastgym/LoggedCartPole-v{i}"]
    assert calls == [1] * 5 + [-1] * 5


def test_copies_of_an_env_with_an_assigned_step_keep_it():
    env = fastgym.make("CartPole-v1")
    env.reset(seed=0)
    twin = copy.copy(env)  # a second chain over the same env: it sees the same step
    seen = []
    original = env.unwrapped.step
    env.unwrapped.step = lambda action: (seen.append(action), original(action))[1]
    env.step(0)
    twin.step(1)
    assert seen == [0, 1]
    # A deep copy keeps an assigned step, as Gymnasium's does.
    clone = copy.deepcopy(env)
    clone.step(1)
    assert seen == [0, 1, 1]


def test_human_rendering_runs_the_envs_python_step_under_the_one_call():
    pytest.importorskip("pygame")
    env = fastgym.make("CartPole-v1", render_mode="human")
    try:
        env.reset(seed=0)
        env.step(0)
        env.step(0)
        _, ran = _stepping(env, [1, 0])
        assert ran.count(("_base.py", "step")) == 2 and ran.count(("_base.py", "render")) == 2
        assert ("common.py", "step") not in ran
    except fastgym.error.NoDisplay:
        pytest.skip("no display")
    finally:
        env.close()


def test_a_render_mode_gymnasium_wraps_gets_gymnasiums_chain():
    ours = fastgym.make("CartPole-v1", render_mode="rgb_array_list")
    theirs = gym.make("fastgym/CartPole-v1", render_mode="rgb_array_list")
    assert _chain(ours) == _chain(theirs) == ["RenderCollection", "TimeLimit", "OrderEnforcing", "PassiveEnvChecker"]
    ours.reset(seed=0)
    ours.step(0)
    assert len(ours.render()) == 2
