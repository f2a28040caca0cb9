"""The checks every registered env gets, parametrised from ``fastgym.registry`` as Gymnasium's own
env tests are from its registry: random play against Gymnasium 1.4's env bit for bit, seeds, the
NumPy generator, the registration, ``check_env``, pickling and copying mid-episode, rendering in
each mode and refusing bad actions. Each env's own file tests what is particular to it."""

import functools
import re
import warnings
from pathlib import Path

import gymnasium as gym
import harness as h
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import fastgym
from fastgym.error import InvalidAction, ResetNeeded

pytestmark = [
    pytest.mark.filterwarnings("ignore:.*is out of date:DeprecationWarning"),
    pytest.mark.filterwarnings("ignore:.*already returned terminated = True:UserWarning"),
    pytest.mark.filterwarnings("ignore:.*overflow encountered:RuntimeWarning"),
]

#: The Python types of a step's observation and reward, as Gymnasium's env gives them.
STEP_TYPES = {
    "Acrobot-v1": (np.ndarray, float),
    "Blackjack-v1": (tuple, float),
    "CartPole-v0": (np.ndarray, float),
    "CartPole-v1": (np.ndarray, float),
    "CliffWalking-v1": (int, int),
    "CliffWalkingSlippery-v1": (int, int),
    "FrozenLake-v1": (int, int),
    "FrozenLake8x8-v1": (int, int),
    "InfiniteVariance-v0": (int, float),
    "MountainCar-v0": (np.ndarray, float),
    "MountainCarContinuous-v0": (np.ndarray, float),
    "Pendulum-v1": (np.ndarray, np.float64),
    "Taxi-v4": (int, int),
    "LunarLander-v3": (np.ndarray, np.float64),
    "LunarLanderContinuous-v3": (np.ndarray, np.float64),
    # (Gymnasium's reward has the action's float type: a sampled action is float32)
    "BipedalWalker-v3": (np.ndarray, np.float32),
    "BipedalWalkerHardcore-v3": (np.ndarray, np.float32),
    "CarRacing-v3": (np.ndarray, float),
}

#: What ``check_env`` warns about for Gymnasium's own env too (fastgym's warns the same and only
#: that): CartPole's infinite velocity bounds, Pendulum's unnormalised action space.
CHECK_ENV_WARNS = {
    "CartPole-v0": (2, "infinity"),
    "CartPole-v1": (2, "infinity"),
    "Pendulum-v1": (1, "symmetric and normalized"),
}

# Actions a Discrete(n) space refuses, and ones it takes, each made from n.
BAD_DISCRETE = {
    "n": lambda n: n,
    "-1": lambda n: -1,
    "0.5": lambda n: 0.5,
    "str": lambda n: "left",
    "None": lambda n: None,
    "1.0": lambda n: 1.0,
    "float64": lambda n: np.float64(1.0),
    "float32": lambda n: np.float32(1),
    "array([1])": lambda n: np.array([1]),
    "[0]": lambda n: [0],
    "2**70": lambda n: 2**70,
    "bool_": lambda n: np.bool_(True),
}
GOOD_DISCRETE = {
    "0": lambda n: 0,
    "1": lambda n: 1,
    "n-1": lambda n: n - 1,
    "True": lambda n: True,
    "False": lambda n: False,
    "int64(n-1)": lambda n: np.int64(n - 1),
    "int8": lambda n: np.int8(0),
    "int32": lambda n: np.int32(1),
    "uint8": lambda n: np.uint8(1),
    "uint8(n-1)": lambda n: np.uint8(n - 1),
    "uint16": lambda n: np.uint16(1),
    "uint32": lambda n: np.uint32(0),
    "array(1)": lambda n: np.array(1),
    "array(0)": lambda n: np.array(0),
}


# Actions a Box of shape (1,) refuses, with what the error says.
def bad_box(n: int) -> list[tuple[object, str]]:
    """Bad actions for a ``Box`` of shape ``(n,)``, each with the pattern of its error (for
    ``n == 1`` the actions the shape-(1,) envs are tested with: ``np.array([np.nan])``, ...)."""
    shape = rf"\({n},\)"
    return [
        (np.full(n, np.nan, dtype=np.float32), "NaN is not a finite number"),
        (np.full(n, np.inf), "inf is not a finite number"),
        ([-np.inf] * n, "inf is not a finite number"),
        (np.array([], np.float32), rf"shape \[0\] but the action space has shape {shape}"),
        (np.ones((1, n)), rf"shape \[1, {n}\] but the action space has shape {shape}"),
        (np.array(1.0), rf"shape \[\] but the action space has shape {shape}"),
        (np.float32(0.5), rf"shape \[\] but the action space has shape {shape}"),
        (0.5, rf"shape \[\] but the action space has shape {shape}"),
        ([[1.0] * n, [2.0] * n], rf"shape \[2, {n}\]"),
        ("torque", "dtype <U6 is not supported"),
        (None, "dtype object is not supported"),
        (np.full(n, 1 + 2j), "dtype complex128 is not supported"),
        (np.array(["x"] * n), "dtype <U1 is not supported"),
        (np.full(n, True), "dtype bool is not supported"),
        (np.ones(n, dtype=np.longdouble), "dtype float128 is not supported"),
    ]


BAD_BOX_CASES = len(bad_box(1))


@functools.cache
def _gymnasium_metadata(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (an old id's deprecation)
        return gym.make(env_id).metadata


DISCRETE_IDS = [i for i in h.OWN_IDS if isinstance(fastgym.make(i).action_space, gym.spaces.Discrete)]
BOX_IDS = [i for i in h.OWN_IDS if i not in DISCRETE_IDS]


def render_modes(env_id):
    return fastgym.make(env_id).metadata["render_modes"]


#: Each env id with each render mode it offers.
RENDER_CASES = [pytest.param(i, mode) for i in h.OWN_IDS for mode in render_modes(i)]


def test_the_registry_is_covered():
    assert set(STEP_TYPES) == set(h.OWN_IDS), "a newly registered env needs its step types here"
    assert set(h.OWN_IDS) - set(h.REFERENCE_IDS) == {"InfiniteVariance-v0"}, "an env with no Gymnasium twin"
    assert len(DISCRETE_IDS) >= 9 and BOX_IDS == [
        "BipedalWalker-v3",
        "BipedalWalkerHardcore-v3",
        "CarRacing-v3",
        "LunarLanderContinuous-v3",
        "MountainCarContinuous-v0",
        "Pendulum-v1",
    ]


# -- play against Gymnasium -----------------------------------------------------------------------


#: Envs whose own module plays this at length (random actions beyond the bounds, many seeds,
#: several episodes from each): here one seed's episodes, not eight.
PLAYED_AT_LENGTH = {
    "Acrobot-v1": "test_acrobot.py::test_trajectories_equal_gymnasiums_over_many_seeds",
    "BipedalWalker-v3": "test_bipedal_walker.py::test_consecutive_random_episodes_on_one_env_equal_gymnasiums",
    "BipedalWalkerHardcore-v3": "test_bipedal_walker.py::test_consecutive_random_episodes_on_one_env_equal_gymnasiums",
    "LunarLander-v3": "test_lunar_lander.py::test_random_episodes_equal_gymnasiums_over_many_seeds",
    "LunarLanderContinuous-v3": "test_lunar_lander.py::test_random_episodes_equal_gymnasiums_over_many_seeds",
}


def test_the_envs_played_at_length_are_played_there():
    for env_id, where in PLAYED_AT_LENGTH.items():
        module, name = where.split("::")
        text = (Path(__file__).parent / module).read_text()
        assert f"def {name}(" in text and f'"{env_id}"' in text, where


@pytest.mark.parametrize("env_id", h.REFERENCE_IDS)
def test_random_play_equals_gymnasiums(env_id):
    """Uniform random actions (for a Box, also beyond its bounds), over several seeds, each seeding
    only the first of several episodes."""
    ours, theirs = h.pair(env_id)
    rng = np.random.default_rng(12)
    for seed in range(1 if env_id in PLAYED_AT_LENGTH else h.steps(env_id, 8)):
        policy = h.random_policy(ours.action_space, rng, spread=1.5)
        h.play(ours, theirs, seed, 3, policy, max_episode_steps=h.steps(env_id, 300))


@pytest.mark.parametrize("env_id", h.REFERENCE_IDS)
def test_big_seeds(env_id):
    """Each big seed's first episode, and the next one from its generator: what the seed
    decides is the first reset (SeedSequence's entropy words) and the generator's state."""
    for seed in h.BIG_SEEDS:
        h.play(*h.pair(env_id), seed, 2, rng=np.random.default_rng(seed % 97), max_episode_steps=h.steps(env_id, 60))


@pytest.mark.parametrize("env_id", h.OWN_IDS)
def test_step_types(env_id):
    obs_type, reward_type = STEP_TYPES[env_id]
    env = fastgym.make(env_id)
    obs, info = env.reset(seed=0)
    assert type(obs) is obs_type and type(info) is dict
    if obs_type is tuple:
        assert all(type(x) is int for x in obs)
    result = env.step(env.action_space.sample())
    assert type(result[0]) is obs_type and type(result[1]) is reward_type
    assert type(result[2]) is bool and type(result[3]) is bool and type(result[4]) is dict


@pytest.mark.parametrize("env_id", h.REFERENCE_IDS)
def test_unseeded_reset_draws_os_entropy_and_reports_it(env_id):
    ours = fastgym.make(env_id)
    first = ours.reset()
    seed = ours.unwrapped.np_random_seed
    assert isinstance(seed, int) and 0 <= seed < 2**128
    replay = gym.make(env_id)
    h.assert_same_reset(first, replay.reset(seed=seed))
    policy = h.random_policy(ours.action_space, np.random.default_rng(0))
    for t in range(6):
        a = policy(None, t, {})
        r1, r2 = ours.step(a), replay.step(a)
        h.assert_same_step(r1, r2, t)
        if r1[2] or r1[3]:
            break


@pytest.mark.parametrize("env_id", h.OWN_IDS)
def test_bad_seeds_are_refused_like_gymnasium(env_id):
    for bad in (-1, 1.5, "3"):
        with pytest.raises(gym.error.Error, match="Seed must be"):
            fastgym.make(env_id).unwrapped.reset(seed=bad)


@pytest.mark.parametrize("env_id", h.REFERENCE_IDS)
def test_np_random_is_a_shared_numpy_generator(env_id):
    ours, theirs = h.pair(env_id)
    policy = h.random_policy(ours.action_space, np.random.default_rng(1))
    # (8 rounds at least: a reset comes between draws at the seventh)
    h.assert_np_random_shared(ours, theirs, lambda: policy(None, 0, {}), rounds=max(8, h.steps(env_id, 40)))


# -- the registration ----------------------------------------------------------------------------


@pytest.mark.parametrize("env_id", h.REFERENCE_IDS)
def test_the_registration_is_gymnasiums(env_id):
    ours, theirs = fastgym.spec(env_id), gym.spec(env_id)
    assert (ours.max_episode_steps, ours.reward_threshold, ours.kwargs) == (
        theirs.max_episode_steps,
        theirs.reward_threshold,
        theirs.kwargs,
    )


@pytest.mark.parametrize("env_id", h.REFERENCE_IDS)
def test_gymnasium_make_with_the_namespace(env_id):
    env = gym.make(f"fastgym/{env_id}")
    assert isinstance(env.unwrapped, type(fastgym.make(env_id).unwrapped))
    h.play(env, gym.make(env_id), 3, 2, rng=np.random.default_rng(0), max_episode_steps=h.steps(env_id, 100))


@pytest.mark.parametrize("env_id", h.REFERENCE_IDS)
def test_spaces_and_metadata_are_gymnasiums(env_id):
    ours, theirs = h.pair(env_id)
    assert ours.observation_space == theirs.observation_space
    assert ours.action_space == theirs.action_space
    assert ours.observation_space.dtype == theirs.observation_space.dtype
    assert ours.action_space.dtype == theirs.action_space.dtype
    # (fastgym's Blackjack also draws itself as text.)
    extra = {"Blackjack-v1": ["ansi"]}.get(env_id, [])
    theirs_metadata = dict(theirs.metadata, render_modes=theirs.metadata["render_modes"] + extra)
    assert ours.metadata == ours.unwrapped.metadata == theirs_metadata


#: Each env id with None and "rgb_array" where it offers it.
CHECK_ENV_CASES = [(i, mode) for i in h.OWN_IDS for mode in (None, "rgb_array") if mode in [None, *render_modes(i)]]


@pytest.mark.parametrize("env_id, render_mode", CHECK_ENV_CASES)
def test_check_env_warns_only_what_it_warns_for_gymnasiums_own(env_id, render_mode, monkeypatch):
    # Its render check makes and draws an env in each declared mode, the same loop whatever
    # the env's own mode: the None case leaves it to the rgb_array case, where there is one.
    skip = render_mode is None and (env_id, "rgb_array") in CHECK_ENV_CASES
    if not skip:
        h.unpace(monkeypatch, env_id)  # (the render check draws in each mode, human too)
    env = fastgym.make(env_id, render_mode=render_mode).unwrapped
    ours = h.warnings_of(lambda: check_env(env, skip_render_check=skip))
    count, about = CHECK_ENV_WARNS.get(env_id, (0, ""))
    assert len(ours) == count and all(about in m for m in ours), ours
    if env_id in h.REFERENCE_IDS:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # (an old id's deprecation, at make)
            theirs = gym.make(env_id, render_mode=render_mode).unwrapped
        assert ours == h.warnings_of(lambda: check_env(theirs, skip_render_check=skip))


# -- copies --------------------------------------------------------------------------------------


@pytest.mark.parametrize("env_id", h.OWN_IDS)
@pytest.mark.parametrize("clone", h.CLONES)
@pytest.mark.parametrize("where", ["after_reset", "mid_episode"])
def test_pickle_and_deepcopy_continue_the_same_trajectory(env_id, clone, where):
    env = fastgym.make(env_id)
    policy = h.random_policy(env.action_space, np.random.default_rng(3))
    env.reset(seed=11)
    if where == "mid_episode":
        taken = 0
        while taken < 5:
            r = env.step(policy(None, taken, {}))
            taken += 1
            if r[2] or r[3]:
                env.reset()
                taken = 0
    h.assert_clone_continues(env, clone, h.steps(env_id, 300), policy)


# -- rendering -----------------------------------------------------------------------------------


@pytest.mark.parametrize("env_id, render_mode", RENDER_CASES)
def test_render_in_each_mode(env_id, render_mode, monkeypatch):
    """Frames (or text) after reset and after steps, of Gymnasium's size; ``close`` leaves the env
    as Gymnasium's (``isopen``)."""
    if render_mode == "human":
        h.unpace(monkeypatch, env_id)
    env = fastgym.make(env_id, render_mode=render_mode)
    assert env.render_mode == env.unwrapped.render_mode == render_mode
    env.reset(seed=0)
    env.action_space.seed(0)
    frames = [env.render()]
    for _ in range(2):
        result = env.step(env.action_space.sample())
        if result[2] or result[3]:
            env.reset()
        frames.append(env.render())
    env.close()
    if render_mode not in ("ansi", "human"):  # rgb_array, or another frame (state_pixels)
        for frame in frames:
            assert isinstance(frame, np.ndarray) and frame.dtype == np.uint8 and frame.ndim == 3
            assert frame.shape == frames[0].shape and frame.shape[2] == 3
    elif render_mode == "ansi":
        assert all(isinstance(text, str) and text for text in frames)
    else:
        assert render_mode == "human" and frames == [None, None, None]
        assert getattr(env.unwrapped, "isopen", False) is False
    if env_id in h.REFERENCE_IDS and render_mode in _gymnasium_metadata(env_id)["render_modes"]:
        theirs = gym.make(env_id, render_mode=render_mode)
        theirs.reset(seed=0)
        frame = theirs.render()
        theirs.close()
        if render_mode not in ("ansi", "human"):
            assert frame.shape == frames[0].shape
        assert getattr(env.unwrapped, "isopen", None) == getattr(theirs.unwrapped, "isopen", None)


@pytest.mark.parametrize("env_id", [i for i in h.REFERENCE_IDS if "ansi" in _gymnasium_metadata(i)["render_modes"]])
def test_ansi_text_is_gymnasiums(env_id):
    ours, theirs = h.pair(env_id, render_mode="ansi")
    h.play(ours, theirs, 2, 3, rng=np.random.default_rng(3), max_episode_steps=100, check=h.same_render)


@pytest.mark.parametrize(
    "env_id, render_mode",
    [(i, m) for i in h.REFERENCE_IDS for m in _gymnasium_metadata(i)["render_modes"] if m != "human"],
)
def test_render_before_reset_is_none_or_a_clear_error_as_in_gymnasium(env_id, render_mode):
    """Where Gymnasium's env draws nothing before reset, fastgym's returns None too; where
    Gymnasium's fails (reading a state it has not got), fastgym's raises ResetNeeded saying so."""
    ours = fastgym.make(env_id, render_mode=render_mode).unwrapped
    try:
        expected = gym.make(env_id, render_mode=render_mode).unwrapped.render()
    except Exception:
        with pytest.raises(gym.error.ResetNeeded, match="reset"):
            ours.render()
    else:
        assert expected is None and ours.render() is None


@pytest.mark.parametrize(
    "env_id", [i for i in h.OWN_IDS if isinstance(getattr(type(fastgym.make(i).unwrapped), "s", None), property)]
)
def test_the_state_before_reset_is_a_clear_error(env_id):
    with pytest.raises(ResetNeeded):
        fastgym.make(env_id).unwrapped.s


@pytest.mark.parametrize("env_id", h.OWN_IDS)
def test_render_without_a_mode_warns_like_gymnasium(env_id):
    env = fastgym.make(env_id)
    with pytest.warns(UserWarning, match="without specifying any render mode"):
        assert env.unwrapped.render() is None
    env.reset(seed=0)
    with pytest.warns(UserWarning, match="without specifying any render mode"):
        assert env.unwrapped.render() is None


# -- bad input -----------------------------------------------------------------------------------


def _float_params(env_id):
    """The names of an env's parameters (its ``_params`` table) whose value is a float."""
    env = fastgym.make(env_id).unwrapped
    return [n for n in type(env)._params if isinstance(getattr(env, n), (float, np.floating))]


#: Every env with a float parameter, with those parameters.
FLOAT_PARAMS = {i: names for i in h.REFERENCE_IDS if (names := _float_params(i))}


@pytest.mark.parametrize("env_id", list(FLOAT_PARAMS))
def test_a_nan_parameter_is_refused_naming_it(env_id):
    """Gymnasium takes a NaN parameter and steps to NaN states; fastgym refuses it where it
    is set, naming it, and keeps the value it had (the env goes on playing Gymnasium's
    trajectory)."""
    assert len(FLOAT_PARAMS) >= 6, FLOAT_PARAMS  # the classic-control and Box2D envs
    ours, theirs = h.pair(env_id)
    for name in FLOAT_PARAMS[env_id]:
        before = getattr(ours.unwrapped, name)
        for nan in (float("nan"), np.float32("nan")):
            with pytest.raises(ValueError, match=rf"{name}=nan is not a number"):
                setattr(ours.unwrapped, name, nan)
            h.assert_same_value(getattr(ours.unwrapped, name), before, name)
    h.play(ours, theirs, 3, steps=h.steps(env_id, 40))


@pytest.mark.parametrize("env_id", h.OWN_IDS)
def test_step_before_reset(env_id):
    env = fastgym.make(env_id)
    with pytest.raises(ResetNeeded, match="before reset"):
        env.unwrapped.step(env.action_space.sample())
    assert isinstance(ResetNeeded("x"), gym.error.ResetNeeded)


def _twins(env_id):
    """Two fastgym envs in the same state."""
    a, b = fastgym.make(env_id).unwrapped, fastgym.make(env_id).unwrapped
    h.assert_same_reset(a.reset(seed=0), b.reset(seed=0))
    return a, b


def _refused_and_untouched(env_id, bad, pattern):
    env, twin = _twins(env_id)
    with pytest.raises(InvalidAction, match="invalid action") as info:
        env.step(bad)
    assert isinstance(info.value, ValueError)
    assert re.search(pattern, str(info.value)), str(info.value)
    # The refused action changed nothing: the env goes on as its twin that never saw it.
    good = env.action_space.sample()
    h.assert_same_step(env.step(good), twin.step(good))
    assert h.rng_state(env) == h.rng_state(twin)


#: The envs that, as Gymnasium's toy text, look an action up as a key of ``P[s]``: they take an
#: integral float or an ``np.bool_`` as the int it equals, and refuse an unhashable NumPy array
#: (even of 0 dimensions) with a ``TypeError``, as Gymnasium's lookup does
#: (tests/test_dropin.py::test_discrete_actions_of_other_types_do_what_gymnasium_does).
KEY_LOOKUP_IDS = {
    "FrozenLake-v1",
    "FrozenLake8x8-v1",
    "CliffWalking-v1",
    "CliffWalkingSlippery-v1",
    "Taxi-v4",
    "InfiniteVariance-v0",
}
TAKEN_AS_KEYS = {"1.0", "float64", "float32", "bool_"}


@pytest.mark.parametrize("env_id", DISCRETE_IDS)
@pytest.mark.parametrize("bad", BAD_DISCRETE)
def test_invalid_discrete_actions_are_refused_clearly(env_id, bad):
    if env_id in KEY_LOOKUP_IDS and bad in TAKEN_AS_KEYS:
        pytest.skip("taken as the int it equals, as Gymnasium's P[s] lookup takes it (test_dropin.py)")
    n = int(fastgym.make(env_id).action_space.n)
    bad = BAD_DISCRETE[bad](n)
    assert bad not in fastgym.make(env_id).action_space
    if env_id == "Acrobot-v1" and bad == -1:
        pytest.skip("Gymnasium's Acrobot indexes AVAIL_TORQUE with the action, so -1 is taken (test_acrobot.py)")
    _refused_and_untouched(env_id, bad, rf"invalid action .*(Discrete\({n}\)|uint64)")


@pytest.mark.parametrize("env_id", DISCRETE_IDS)
@pytest.mark.parametrize("good", GOOD_DISCRETE)
def test_actions_the_space_accepts_work_as_in_gymnasium(env_id, good):
    """Each is stepped (up to three times) as Gymnasium steps it, or where Gymnasium's env cannot
    take it (its toy text index their model with the action), as the same action as an int."""
    ours, twin = _twins(env_id)
    good = GOOD_DISCRETE[good](int(ours.action_space.n))
    assert good in ours.action_space
    if env_id in KEY_LOOKUP_IDS and isinstance(good, np.ndarray):
        # Unhashable, so not a key of P[s]: Gymnasium's lookup raises TypeError, and so does fastgym.
        if env_id in h.REFERENCE_IDS:
            reference = gym.make(env_id).unwrapped
            reference.reset(seed=0)
            with pytest.raises(TypeError):
                reference.step(good)
        with pytest.raises(TypeError, match="invalid action"):
            ours.step(good)
        return
    if env_id in h.REFERENCE_IDS:
        twin = gym.make(env_id).unwrapped
        twin.reset(seed=0)
    for k in range(3):
        result = ours.step(good)
        try:
            expected = twin.step(good if env_id in h.REFERENCE_IDS else int(good))
        except (TypeError, IndexError):
            expected = twin.step(int(good))
        h.assert_same_step(result, expected, (good, k))
        if result[2] or result[3]:
            break


@pytest.mark.parametrize("env_id", BOX_IDS)
@pytest.mark.parametrize("case", range(BAD_BOX_CASES), ids=[repr(b) for b, _ in bad_box(1)])
def test_invalid_box_actions_are_refused_clearly(env_id, case):
    (n,) = fastgym.make(env_id).action_space.shape
    bad, pattern = bad_box(n)[case]
    _refused_and_untouched(env_id, bad, pattern)


@pytest.mark.parametrize(
    "env_id",
    [i for i in DISCRETE_IDS if i in h.REFERENCE_IDS],
)
def test_an_unsigned_64_bit_action_is_refused_where_gymnasium_refuses_it(env_id):
    """``np.uint64`` does not cast to the space's int64, so it is not in the space. Gymnasium's envs
    that check their action refuse it, and fastgym's with a clear error naming it; where
    Gymnasium's takes it, fastgym's steps as Gymnasium's."""
    action = np.uint64(1)
    assert action not in fastgym.make(env_id).action_space
    theirs = gym.make(env_id).unwrapped
    theirs.reset(seed=0)
    try:
        expected = theirs.step(action)
    except AssertionError:
        _refused_and_untouched(env_id, action, r"invalid action .*uint64")
    else:
        ours, _ = _twins(env_id)
        h.assert_same_step(ours.step(action), expected)
