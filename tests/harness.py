"""The differential harness every env test uses.

fastgym promises each env's trajectory is Gymnasium 1.4's, bit for bit, for the same seed and
actions. The helpers here play a fastgym env and Gymnasium's side by side and assert every
observation (type, dtype, shape and bits), reward (value, bits and type), flag, info and, at the
end, the NumPy generator's state identical. ``tests/envs/test_every_env.py`` runs the checks
every registered env gets, parametrised from ``fastgym.registry``; each env's own file holds what
is particular to it (a quirk, a parameter, its picture) and plays through the same helpers.

Only the public API is used (``fastgym.make``, ``env.unwrapped`` attributes, ``np_random``), so
the harness does not depend on how the cores and bindings are built.
"""

from __future__ import annotations

import copy
import functools
import pickle
import reprlib
import warnings
from collections.abc import Callable, Iterable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import fastgym
from fastgym import atari

#: Every env fastgym registers itself (Atari's ids are ale-py's envs, tested in test_atari.py).
OWN_IDS = sorted(i for i, s in fastgym.registry.items() if not atari._is_atari_spec(s))
#: Those Gymnasium 1.4 registers too: the differential tests run on these.
REFERENCE_IDS = [i for i in OWN_IDS if i in gym.registry]


def frames_observed(env_id: str) -> bool:
    """Whether the env's observation is an image (a uint8 ``(height, width, 3)`` Box): its
    steps each draw a frame, on both sides (CarRacing's take milliseconds in Gymnasium), so
    the checks every env gets play it shorter (``steps``)."""
    space = fastgym.make(env_id).observation_space
    return isinstance(space, gym.spaces.Box) and space.dtype == np.uint8 and len(space.shape) == 3


def steps(env_id: str, n: int) -> int:
    """``n`` steps (or episodes, seeds), a tenth of them (at least one) for an env whose
    observations are frames (``frames_observed``)."""
    return max(1, n // 10) if frames_observed(env_id) else n


#: A policy: ``policy(obs, t, info)`` gives the action at step ``t`` of an episode.
Policy = Callable[[Any, int, dict], Any]

#: The two ways of copying an env, as pytest parameters.
CLONES = [
    pytest.param(lambda e: pickle.loads(pickle.dumps(e)), id="pickle"),
    pytest.param(copy.deepcopy, id="deepcopy"),
]

#: Seeds past 32, 64 and 128 bits: SeedSequence's entropy takes several words.
BIG_SEEDS = [2**32, 2**64 + 1, 2**127, 2**300 + 5]


#: A frame rate at which a ``human`` window's clock never waits.
UNPACED_FPS = 10_000


def unpace(monkeypatch: pytest.MonkeyPatch, env_id: str) -> None:
    """Until the test ends, the ``human`` windows of ``env_id``'s envs, fastgym's and
    Gymnasium's, made from now on (by the test or by ``check_env``), skip their clock's wait
    after each frame: both classes' ``render_fps`` is ``UNPACED_FPS``, which each side's
    ``clock.tick`` reads (the toy text's 4 fps wait a quarter second a frame; no test asserts
    a pace, which benchmarks/ measures). Every drawing call stays as it was."""
    for cls in _env_classes(env_id):
        if "render_fps" in cls.metadata:
            monkeypatch.setitem(cls.metadata, "render_fps", UNPACED_FPS)


def unpaced_line(indent: int = 0) -> str:
    """A line of a child process's source (after its ``env`` is made, ``indent`` spaces in)
    that unpaces that one instance as :func:`unpace` does its classes: the instance's own
    ``metadata`` with ``UNPACED_FPS``, which both sides' windows read."""
    return " " * indent + f"env.unwrapped.metadata = {{**env.unwrapped.metadata, 'render_fps': {UNPACED_FPS:_}}}\n"


@functools.cache
def _env_classes(env_id: str) -> tuple[type, ...]:
    """The env classes of ``env_id``, fastgym's and (where it has the id) Gymnasium's."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # (an old id's deprecation, at make)
        classes = [type(fastgym.make(env_id).unwrapped)]
        if env_id in gym.registry:
            classes.append(type(gym.make(env_id, disable_env_checker=True).unwrapped))
    return tuple(classes)


def rng_state(env: gym.Env) -> dict:
    return env.unwrapped.np_random.bit_generator.state


def _float_bits(x: Any) -> bytes:
    return np.float64(x).tobytes()


def _short(x: Any) -> str:
    return reprlib.repr(x)


def _container(x: Any) -> type | None:
    """The built-in container ``x`` is (a read-only copy subclasses one), or None."""
    for kind in (dict, list, tuple):
        if isinstance(x, kind):
            return kind
    return None


#: Leaf types compared with ``==`` (as the last branch below does), taken on the fast path.
_PLAIN = frozenset({int, bool, str, type(None)})


def assert_same_value(a: Any, b: Any, where: Any = None) -> None:
    """``a`` and ``b`` are the same: the same Python type, and for arrays the same dtype, shape
    and bytes, for floats the same bits (so -0.0 is not 0.0), recursively through tuples, lists
    and dicts (which may be read-only subclasses, as fastgym's copies of its model are)."""
    # The leaves of nearly every step (an array, a float, an int or bool), of one exact type,
    # pass here on the checks the walk below makes for them; anything else, or a difference,
    # goes to the walk, which asserts it with its message.
    leaf = type(a)
    if leaf is type(b):
        if leaf is np.ndarray:
            if a.dtype == b.dtype and a.shape == b.shape and a.tobytes() == b.tobytes():
                return
        elif leaf is float:
            if _float_bits(a) == _float_bits(b):
                return
        elif leaf in _PLAIN and a == b:
            return
    kind = _container(a)
    if kind is not None:
        assert _container(b) is kind, (where, _short(a), _short(b))
        assert len(a) == len(b), (where, _short(a), _short(b))
        if kind is dict:
            assert a.keys() == b.keys(), (where, _short(a), _short(b))
            for k in a:
                assert_same_value(a[k], b[k], (where, k))
        else:
            for k, (x, y) in enumerate(zip(a, b)):
                assert_same_value(x, y, (where, k))
        return
    assert type(a) is type(b), (where, _short(a), _short(b), type(a), type(b))
    if isinstance(a, np.ndarray):
        assert a.dtype == b.dtype and a.shape == b.shape, (where, a.dtype, b.dtype, a.shape, b.shape)
        assert a.tobytes() == b.tobytes(), (where, a, b)
    elif isinstance(a, np.generic):
        assert a.dtype == b.dtype and a.tobytes() == b.tobytes(), (where, a, b)
    elif isinstance(a, float):
        assert _float_bits(a) == _float_bits(b), (where, a, b)
    else:
        assert a == b, (where, _short(a), _short(b))


def assert_same_reset(r1: tuple, r2: tuple, where: Any = None) -> None:
    """Two ``reset`` results are identical: the observation and the info."""
    assert isinstance(r1, tuple) and isinstance(r2, tuple) and len(r1) == len(r2) == 2, (where, r1, r2)
    assert_same_value(r1[0], r2[0], (where, "obs"))
    assert type(r1[1]) is type(r2[1]) is dict, where
    assert_same_value(r1[1], r2[1], (where, "info"))


def assert_same_step(r1: tuple, r2: tuple, where: Any = None) -> None:
    """Two ``step`` results are identical: the observation, the reward (its value, bits and type),
    both flags (Python bools) and the info."""
    assert isinstance(r1, tuple) and isinstance(r2, tuple) and len(r1) == len(r2) == 5, (where, r1, r2)
    assert_same_value(r1[0], r2[0], (where, "obs"))
    assert_same_value(r1[1], r2[1], (where, "reward"))
    assert type(r1[2]) is type(r2[2]) is bool and r1[2] == r2[2], (where, "terminated", r1[2], r2[2])
    assert type(r1[3]) is type(r2[3]) is bool and r1[3] == r2[3], (where, "truncated", r1[3], r2[3])
    assert type(r1[4]) is type(r2[4]) is dict, where
    assert_same_value(r1[4], r2[4], (where, "info"))


def assert_in_space(obs: Any, space: gym.Space, where: Any = None) -> None:
    """An observation has its space's dtype and shape (for a Box) and lies in it."""
    if isinstance(space, gym.spaces.Box):
        assert isinstance(obs, np.ndarray) and obs.dtype == space.dtype and obs.shape == space.shape, (where, obs)
    assert obs in space, (where, obs, space)


#: Ways of making a Box action of shape (1,) from a value, each as a caller might: the dtype
#: decides the precision of Gymnasium's arithmetic (NEP 50).
ACTION_FORMS: dict[str, Callable[[float], Any]] = {
    "float32": lambda v: np.array([v], dtype=np.float32),
    "float64": lambda v: np.array([v], dtype=np.float64),
    "int64": lambda v: np.array([round(v)], dtype=np.int64),
    "int32": lambda v: np.array([round(v)], dtype=np.int32),
    "int8": lambda v: np.array([round(v)], dtype=np.int8),
    "list_float": lambda v: [float(v)],
    "tuple_float": lambda v: (float(v),),
    "list_int": lambda v: [int(round(v))],
    "tuple_int": lambda v: (int(round(v)),),
    "float32_list": lambda v: [np.float32(v)],
}

#: The warnings Gymnasium gives that the env tests expect: an old id's, and stepping on after
#: termination. (``pytestmark = QUIET`` in a test file.)
QUIET = [
    pytest.mark.filterwarnings("ignore:.*is out of date:DeprecationWarning"),
    pytest.mark.filterwarnings("ignore:.*already returned terminated = True:UserWarning"),
]


def random_policy(space: gym.Space, rng: np.random.Generator, spread: float = 1.0) -> Policy:
    """Uniform random actions drawn from ``rng`` (not from the env): ints for a Discrete space,
    arrays of the space's dtype for a Box, ``spread`` times wider than its bounds (so a spread
    above 1 also tries actions the env clips)."""
    if isinstance(space, gym.spaces.Discrete):
        start, n = int(space.start), int(space.n)
        return lambda obs, t, info: int(rng.integers(start, start + n))
    assert isinstance(space, gym.spaces.Box), space
    low, high = space.low.astype(np.float64) * spread, space.high.astype(np.float64) * spread
    return lambda obs, t, info: rng.uniform(low, high).astype(space.dtype)


def by_obs(f: Callable[[Any], Any]) -> Policy:
    """A policy of the observation alone."""
    return lambda obs, t, info: f(obs)


def play(
    ours: gym.Env,
    theirs: gym.Env,
    seed: int | None,
    episodes: int | None = 1,
    policy: Policy | None = None,
    *,
    options: dict | None = None,
    steps: int | None = None,
    max_episode_steps: int | None = None,
    rng: np.random.Generator | None = None,
    check: Callable[[gym.Env, gym.Env, Any], None] | None = None,
    same_reset: Callable[[tuple, tuple, Any], None] | None = None,
    same_step: Callable[[tuple, tuple, Any], None] | None = None,
) -> list[str]:
    """Plays ``ours`` and ``theirs`` side by side, seeding only the first reset (later episodes go
    on from the generator's state, as a training loop does), with ``options`` at every reset, and
    asserts every reset and step result identical and, at the end, the generators' states.

    ``episodes`` episodes are played, or (with ``steps``) that many steps in all, resetting at each
    episode's end; ``max_episode_steps`` cuts an episode short. ``policy(obs, t, info)`` gives the
    actions (by default uniform random ones from ``rng``); ``check(ours, theirs, where)``, if given,
    runs after every reset and step; ``same_reset`` and ``same_step`` (by default
    ``assert_same_reset`` and ``assert_same_step``) compare the results. Returns how each episode ended: ``"terminated"``,
    ``"truncated"``, ``"cut"`` (by ``max_episode_steps``) or ``"unfinished"`` (by ``steps``)."""
    assert episodes is not None or steps is not None
    if policy is None:
        policy = random_policy(ours.action_space, rng if rng is not None else np.random.default_rng(seed or 0))
    same_reset = same_reset or assert_same_reset
    same_step = same_step or assert_same_step
    ends: list[str] = []
    total = 0
    episode = 0
    while (episodes is None or episode < episodes) and (steps is None or total < steps):
        s = seed if episode == 0 else None
        r1, r2 = ours.reset(seed=s, options=options), theirs.reset(seed=s, options=options)
        same_reset(r1, r2, (seed, episode, "reset"))
        assert_in_space(r1[0], theirs.observation_space, (seed, episode, "reset"))
        if check is not None:
            check(ours, theirs, (seed, episode, "reset"))
        obs, info = r1
        t = 0
        while True:
            if steps is not None and total >= steps:
                ends.append("unfinished")
                break
            action = policy(obs, t, info)
            where = (seed, episode, t, action)
            r1, r2 = ours.step(action), theirs.step(action)
            same_step(r1, r2, where)
            if check is not None:
                check(ours, theirs, where)
            obs, info = r1[0], r1[4]
            t += 1
            total += 1
            if r1[2] or r1[3]:
                ends.append("terminated" if r1[2] else "truncated")
                break
            if max_episode_steps is not None and t >= max_episode_steps:
                ends.append("cut")
                break
        episode += 1
    assert rng_state(ours) == rng_state(theirs), (seed, "generator state")
    return ends


def same_render(ours: gym.Env, theirs: gym.Env, where: Any) -> None:
    """A ``play`` check: both envs draw the same (text, for the toy text envs' ``ansi``)."""
    assert ours.render() == theirs.render(), where


def frame_difference(ours: np.ndarray, theirs: np.ndarray) -> str | None:
    """None when the frames are equal; otherwise what differs, and where."""
    if ours.shape != theirs.shape or ours.dtype != theirs.dtype:
        return f"shape/dtype {ours.shape} {ours.dtype} vs Gymnasium's {theirs.shape} {theirs.dtype}"
    if np.array_equal(ours, theirs):
        return None
    differ = (ours != theirs).any(axis=-1)
    ys, xs = np.nonzero(differ)
    y, x = int(ys[0]), int(xs[0])
    return (
        f"{len(ys)} of {differ.size} pixels differ, within x {xs.min()}..{xs.max()}, "
        f"y {ys.min()}..{ys.max()}; first at (x={x}, y={y}): ours {ours[y, x].tolist()}, "
        f"Gymnasium's {theirs[y, x].tolist()}"
    )


def assert_same_frame(ours: Any, theirs: Any, where: Any) -> np.ndarray:
    """Asserts two ``rgb_array`` frames (uint8, height x width x 3) equal pixel for pixel,
    naming what differs and where; returns ours."""
    assert isinstance(ours, np.ndarray) and ours.dtype == np.uint8 and ours.ndim == 3, where
    problem = frame_difference(ours, theirs)
    assert problem is None, f"{where}: {problem}"
    return ours


def play_actions(ours: gym.Env, theirs: gym.Env, actions: Iterable[Any], where: Any = None) -> list[tuple]:
    """Steps both envs through ``actions`` (no reset), asserting each step identical; returns
    fastgym's results."""
    out = []
    for t, a in enumerate(actions):
        r1, r2 = ours.step(a), theirs.step(a)
        assert_same_step(r1, r2, (where, t, a))
        out.append(r1)
    return out


def pair(env_id: str, **kwargs: Any) -> tuple[gym.Env, gym.Env]:
    """fastgym's and Gymnasium's env for ``env_id``, each made through its ``make``."""
    return fastgym.make(env_id, **kwargs), gym.make(env_id, **kwargs)


def unwrapped_pair(env_id: str, **kwargs: Any) -> tuple[Any, Any]:
    """fastgym's and Gymnasium's env for ``env_id``, unwrapped (no time limit, no checker)."""
    ours, theirs = pair(env_id, **kwargs)
    return ours.unwrapped, theirs.unwrapped


def assert_clone_continues(env: gym.Env, clone: Callable[[gym.Env], gym.Env], steps: int, policy: Policy) -> gym.Env:
    """Copies ``env`` with ``clone`` where it stands (mid-episode) and asserts the copy goes on
    exactly as the original: the same steps, resets at each episode's end and generator state.
    Returns the copy."""
    twin = clone(env)
    assert twin is not env and twin.unwrapped is not env.unwrapped
    assert rng_state(twin) == rng_state(env)
    obs, info, t = None, {}, 0
    for k in range(steps):
        a = policy(obs, t, info)
        r1, r2 = env.step(a), twin.step(a)
        assert_same_step(r1, r2, ("clone", k, a))
        obs, info, t = r1[0], r1[4], t + 1
        if r1[2] or r1[3]:
            z1, z2 = env.reset(), twin.reset()
            assert_same_reset(z1, z2, ("clone reset", k))
            (obs, info), t = z1, 0
    assert rng_state(env) == rng_state(twin)
    return twin


def assert_raises_as_gymnasium(ours_call: Callable[[], Any], theirs_call: Callable[[], Any], prefix_only: bool) -> None:
    """Both calls raise, with the same exception type, and fastgym's message holds Gymnasium's
    (with ``prefix_only``, its text before any " (")."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        with pytest.raises(Exception) as expected:
            theirs_call()
        with pytest.raises(type(expected.value)) as got:
            ours_call()
    assert type(got.value) is type(expected.value)
    message = str(expected.value)
    if prefix_only:
        message = message.split(" (")[0]
    assert message in str(got.value), (str(got.value), message)


def warnings_of(call: Callable[[], Any]) -> list[str]:
    """The messages of every warning ``call`` emits."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        call()
    return [str(w.message) for w in caught]


def assert_np_random_shared(ours: gym.Env, theirs: gym.Env, step: Callable[[], Any], rounds: int) -> None:
    """User code drawing from ``env.unwrapped.np_random`` between steps draws from the env's own
    generator, as in Gymnasium: draws, steps and resets interleaved stay identical."""
    ours.reset(seed=5)
    theirs.reset(seed=5)
    g1, g2 = ours.unwrapped.np_random, theirs.unwrapped.np_random
    assert isinstance(g1, np.random.Generator)
    for k in range(rounds):
        assert g1.random() == g2.random(), k
        a = step()
        r1, r2 = ours.step(a), theirs.step(a)
        assert_same_step(r1, r2, ("np_random", k))
        assert g1.integers(0, 13) == g2.integers(0, 13), k
        if r1[2] or r1[3] or k % 7 == 6:
            assert_same_reset(ours.reset(), theirs.reset(), ("np_random reset", k))
    assert g1.bit_generator.state == g2.bit_generator.state
    # Assigning a generator adopts it, as Gymnasium does.
    ours.unwrapped.np_random = np.random.default_rng(99)
    theirs.unwrapped.np_random = np.random.default_rng(99)
    assert_same_reset(ours.reset(), theirs.reset(), "after assigning np_random")
    assert ours.unwrapped.np_random_seed == theirs.unwrapped.np_random_seed == -1


# -- pictures ------------------------------------------------------------------------------------


def gray(frame: np.ndarray) -> np.ndarray:
    return frame.astype(np.float64) @ np.array([0.299, 0.587, 0.114])


def mean_abs_diff(a: np.ndarray, b: np.ndarray) -> float:
    """Mean absolute difference of two frames, in grey levels over the whole frame."""
    return float(np.abs(gray(a) - gray(b)).mean())


def mismatch(theirs: np.ndarray, ours: np.ndarray) -> float:
    """The share of the pixels Gymnasium draws (non-white) at which the frames differ by more
    than 64 levels in some channel."""
    drawn = (theirs != 255).any(-1).mean()
    return float((np.abs(theirs.astype(int) - ours.astype(int)).max(-1) > 64).mean() / drawn)


def mirrored_and_blank(frame: np.ndarray) -> list[np.ndarray]:
    """Broken versions of a good frame that a frame comparison must reject: blank white,
    upside down and mirrored."""
    return [np.full_like(frame, 255), frame[::-1], frame[:, ::-1]]


def frame_pair(env_id: str, set_state: Callable[[Any], None], **kwargs: Any) -> tuple[np.ndarray, np.ndarray]:
    """Gymnasium's frame and fastgym's of one scene: both envs (unwrapped, ``rgb_array``) are reset
    with seed 0, put in the scene by ``set_state(env)`` and drawn."""
    pytest.importorskip("pygame")
    theirs = gym.make(env_id, render_mode="rgb_array", **kwargs).unwrapped
    ours = fastgym.make(env_id, render_mode="rgb_array", **kwargs).unwrapped
    frames = []
    for env in (theirs, ours):
        env.reset(seed=0)
        set_state(env)
        frames.append(env.render())
    theirs.close()
    return frames[0], frames[1]


def assert_frames_close(
    frames: Iterable[tuple[np.ndarray, np.ndarray, Any]],
    metric: Callable[[np.ndarray, np.ndarray], float],
    threshold: float,
    shape: tuple[int, ...] | None = None,
) -> None:
    """Each (Gymnasium's, fastgym's, scene) has fastgym's frame of Gymnasium's shape (and ``shape``),
    of bytes, and within ``threshold`` of Gymnasium's by ``metric(theirs, ours)``."""
    for theirs, ours, scene in frames:
        assert ours.dtype == np.uint8 and ours.shape == theirs.shape, scene
        assert shape is None or ours.shape == shape, (scene, ours.shape)
        assert metric(theirs, ours) < threshold, (scene, metric(theirs, ours))


def assert_rejected(
    theirs: np.ndarray,
    broken: Iterable[np.ndarray],
    metric: Callable[[np.ndarray, np.ndarray], float],
    threshold: float,
    scene: Any = None,
) -> None:
    """Every frame in ``broken`` is beyond ``threshold`` from Gymnasium's: the comparison would
    catch it."""
    for k, frame in enumerate(broken):
        assert metric(theirs, frame) > threshold, (scene, k, metric(theirs, frame))


def assert_frames_follow_gymnasium(
    env_id: str,
    actions: Iterable[Any],
    metric: Callable[[np.ndarray, np.ndarray], float],
    threshold: float,
    every: int,
) -> None:
    """Through ``make``, both envs are reset with seed 4 and stepped through ``actions``; their
    frames, drawn after the reset and after every ``every``-th step, stay within ``threshold``."""
    theirs = gym.make(env_id, render_mode="rgb_array")
    ours = fastgym.make(env_id, render_mode="rgb_array")
    theirs.reset(seed=4)
    ours.reset(seed=4)
    assert metric(theirs.render(), ours.render()) < threshold
    for k, a in enumerate(actions):
        theirs.step(a)
        ours.step(a)
        if k % every == every - 1:
            assert metric(theirs.render(), ours.render()) < threshold, k
    theirs.close()


def save_side_by_side(theirs: np.ndarray, ours: np.ndarray, path: Any, axis: int = 1) -> None:
    """Writes Gymnasium's frame and fastgym's next to each other (with a black gap) as a PNG,
    for a person to look at."""
    pygame = pytest.importorskip("pygame")
    gap_shape = list(theirs.shape)
    gap_shape[axis] = 8
    picture = np.concatenate([theirs, np.zeros(gap_shape, np.uint8), ours], axis=axis)
    pygame.image.save(pygame.surfarray.make_surface(np.ascontiguousarray(picture).transpose(1, 0, 2)), str(path))
    assert path.stat().st_size > 0


def assert_refused_single_and_batched(env_id: str, bad: Any, good: Any) -> None:
    """``bad`` raises ``InvalidAction`` from a made env's step, and from a batch of two's step as
    its first row beside ``good`` (both rows, as an object array, for a string)."""
    from fastgym.error import InvalidAction

    env = fastgym.make(env_id)
    env.reset(seed=0)
    with pytest.raises(InvalidAction):
        env.step(bad)
    vec = fastgym.make_vec(env_id, 2)
    vec.reset(seed=0)
    with pytest.raises(InvalidAction):
        vec.step(np.array([bad, bad], dtype=object) if isinstance(bad, str) else [bad, good])
