"""Helpers the tabular algorithms share (``fastgym.mc`` and ``fastgym.td``): the core's
layout of Blackjack's observations, seeds and generator states as the core takes them, the
search for a fastgym env under transparent wrappers, the epsilon-greedy draw and the
progress bar."""

from __future__ import annotations

import math
import numbers
from typing import Any

import numpy as np

from fastgym.error import ArgumentTypeError, InvalidArgument

#: Observations of Blackjack are laid out as ``(sum * 11 + dealer) * 2 + usable`` in the core.
_BJ_SUMS, _BJ_DEALER, _BJ_ACE = 32, 11, 2
_BJ_N_OBS = _BJ_SUMS * _BJ_DEALER * _BJ_ACE


def blackjack_index(obs: tuple[int, int, int]) -> int:
    """The core's index of a Blackjack observation ``(sum, dealer, usable)``."""
    s, d, u = obs
    return (s * _BJ_DEALER + d) * _BJ_ACE + u


def _bj_obs(index: int) -> tuple[int, int, int]:
    usable = index % _BJ_ACE
    rest = index // _BJ_ACE
    return (rest // _BJ_DEALER, rest % _BJ_DEALER, usable)


#: Every Blackjack observation, in the order of the core's index.
BJ_OBS = [_bj_obs(i) for i in range(_BJ_N_OBS)]


def check_seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise InvalidArgument(f"seed must be a non-negative int or None, got {seed!r}")
    return int(seed)


def check_episodes(num_of_episodes: Any) -> int:
    if isinstance(num_of_episodes, bool) or not isinstance(num_of_episodes, numbers.Integral) or num_of_episodes < 0:
        raise InvalidArgument(f"num_of_episodes must be a non-negative int, got {num_of_episodes!r}")
    return int(num_of_episodes)


def check_number(name: str, value: Any, lo: float, hi: float, lo_open: bool = False, hint: str = "") -> float:
    """``value`` as a float, if it is a real number (not a bool, not NaN) in ``[lo, hi]``
    (``(lo, hi]`` with ``lo_open``); otherwise an :class:`~fastgym.error.InvalidArgument`
    naming it and the interval."""
    ok = isinstance(value, numbers.Real) and not isinstance(value, bool) and value == value
    if ok:
        ok = (lo < value if lo_open else lo <= value) and value <= hi
    if not ok:
        interval = f"{'(' if lo_open else '['}{lo}, {hi}]"
        raise InvalidArgument(f"{name} must be a number in {interval}, got {value!r}{hint}")
    return float(value)


def check_initial(value: Any) -> float:
    """The value of an unseen pair, which must be a finite real number."""
    try:
        finite = not isinstance(value, bool) and isinstance(value, numbers.Real) and math.isfinite(float(value))
    except OverflowError:  # an int beyond float64
        finite = False
    if not finite:
        raise InvalidArgument(f"initial_value must be a finite number, got {value!r}")
    return float(value)


def check_flag(name: str, value: Any) -> bool:
    """``value`` as a bool if it is True or False (NumPy's too), else an
    :class:`~fastgym.error.ArgumentTypeError` naming it."""
    if not isinstance(value, (bool, np.bool_)):
        raise ArgumentTypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_callback(name: str, value: Any) -> None:
    if value is not None and not callable(value):
        raise ArgumentTypeError(f"{name} must be a callable (episodes_done, table) or None, got {value!r}")


def discrete_actions(env: Any, what: str) -> tuple[int, int]:
    """``(n, start)`` of ``env``'s ``Discrete`` action space, or an
    :class:`~fastgym.error.ArgumentTypeError` saying that ``what`` needs one."""
    import gymnasium as gym

    space = getattr(env, "action_space", None)
    if not isinstance(space, gym.spaces.Discrete):
        raise ArgumentTypeError(f"{what} needs an env with a Discrete action space, got {space}")
    return int(space.n), int(space.start)


def obs_shape(env: Any) -> tuple[int, ...] | None:
    """The shape of a policy array indexed by ``env``'s observations: ``(n,)`` for a
    ``Discrete(n)`` observation space starting at 0, ``(32, 11, 2)`` for Blackjack, else None."""
    import gymnasium as gym

    if is_blackjack(getattr(env, "unwrapped", env)):
        return (_BJ_SUMS, _BJ_DEALER, _BJ_ACE)
    space = getattr(env, "observation_space", None)
    if isinstance(space, gym.spaces.Discrete) and int(space.start) == 0:
        return (int(space.n),)
    return None


def is_blackjack(base: Any) -> bool:
    """Whether ``base`` (an unwrapped env) is Blackjack: fastgym's or Gymnasium's
    ``BlackjackEnv`` (or a subclass), or an env named Blackjack (by class or spec id) with
    Blackjack's ``natural`` and ``sab`` rules."""
    from gymnasium.envs.toy_text.blackjack import BlackjackEnv as GymBlackjack

    from fastgym.envs.toy_text.blackjack import BlackjackEnv

    if isinstance(base, (BlackjackEnv, GymBlackjack)):
        return True
    spec_id = str(getattr(getattr(base, "spec", None), "id", "") or "")
    named = "blackjack" in type(base).__name__.lower() or "blackjack" in spec_id.lower()
    return named and hasattr(base, "natural") and hasattr(base, "sab")


def rng_state(gen: np.random.Generator) -> tuple[int, int, bool, int]:
    s = gen.bit_generator.state
    return (s["state"]["state"], s["state"]["inc"], bool(s["has_uint32"]), s["uinteger"])


#: Wrappers that change nothing the algorithms see (checks, order, time limits).
_TRANSPARENT_WRAPPERS = ("PassiveEnvChecker", "OrderEnforcing", "TimeLimit", "LegacyEnv")


def native_env(env: Any, classes: tuple | None = None):
    """The fastgym env under ``env`` if only transparent wrappers sit on it, else None.
    ``classes`` are the fastgym envs the caller's native loop plays (default Blackjack)."""
    from fastgym.envs.toy_text.blackjack import BlackjackEnv

    classes = classes or (BlackjackEnv,)
    max_steps = None
    layer = env
    while True:
        if isinstance(layer, classes):
            return layer, max_steps
        name = type(layer).__name__
        if name not in _TRANSPARENT_WRAPPERS or not hasattr(layer, "env"):
            return None, None
        if name == "TimeLimit":
            limit = layer._max_episode_steps
            max_steps = limit if max_steps is None else min(max_steps, limit)
        layer = layer.env


def progress_bar(total: int, progress: bool, desc: str):
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="ep", unit_scale=True)


def epsilon_greedy(epsilon: float, n: int, q: np.ndarray, rng: np.random.Generator) -> int:
    """The lecture's epsilon-greedy draw: the action ``rng.choice(n, p=policy)`` picks, where
    ``policy = np.ones(n) * epsilon / n`` with ``1 - epsilon + (epsilon / n)`` on ``np.argmax(q)``."""
    return epsilon_greedy_with_prob(epsilon, n, q, rng)[0]


def epsilon_greedy_with_prob(epsilon: float, n: int, q: np.ndarray, rng: np.random.Generator) -> tuple[int, float]:
    """:func:`epsilon_greedy`'s action and its probability under the epsilon-greedy policy.

    For a Python float ``epsilon`` it reproduces ``Generator.choice(n, p=policy)`` without
    building arrays: the same one double from ``rng`` (``random()``), compared, as NumPy does,
    with the running sum of the probabilities in order divided by the sum's last entry, the
    first action whose share exceeds it chosen (NumPy's right-sided search of that cumulative
    sum). The sums and divisions are the same float64 operations, so the action is the same
    bit for bit; another type of ``epsilon`` (a NumPy scalar) takes NumPy's own call."""
    best = int(np.argmax(q))
    if type(epsilon) is not float:
        policy = np.ones(n) * epsilon / n
        policy[best] = 1 - epsilon + (epsilon / n)
        action = int(rng.choice(n, p=policy))
        return action, float(policy[action])
    low = epsilon / n
    high = 1 - epsilon + low
    cumulative: list[float] = []
    total = 0.0
    for a in range(n):
        total += high if a == best else low
        cumulative.append(total)
    u = rng.random()
    for a, c in enumerate(cumulative):
        if c / total > u:
            return a, high if a == best else low
    raise AssertionError("a uniform draw below 1 is always below the last share")  # pragma: no cover
