"""Policies, read one way by every tabular algorithm (``fastgym.mc``, ``fastgym.td`` and
``fastgym.dp``).

Wherever an algorithm takes a policy (``policy=``, ``target_policy``, ``behavior_policy``,
``dp.evaluate``, a solution's ``agreement``), it accepts any of:

- ``"random"`` or :class:`RandomPolicy` (every action equally likely), ``"stick_at_20"`` or
  :class:`StickAt` (Blackjack's "stick on ``k`` or more");
- a callable ``obs -> action`` or ``obs -> action probabilities``; an action is any
  integral type, bools included (``lambda obs: obs[0] < 20`` hits below 20);
- a dict ``obs -> action`` or ``obs -> probabilities`` (an observation missing from it takes
  action 0, as ``np.argmax`` of an all-zero row would);
- an array indexed by observation, for envs whose observations index one: ``(n,)`` actions
  or ``(n, n_actions)`` probabilities for a ``Discrete(n)`` observation space, ``(32, 11,
  2)`` actions or ``(32, 11, 2, 2)`` probabilities for Blackjack;
- a :class:`~fastgym.mc.QTable` (or a TD control result), meaning its greedy policy, or a
  ``dp`` solution, meaning its policy.

A row of probabilities must hold ``n_actions`` finite, non-negative numbers summing to 1
(within ``PROB_TOLERANCE``). An action outside the action space raises
:class:`~fastgym.error.InvalidPolicyAction` naming the observation; anything else that
cannot be read raises :class:`~fastgym.error.InvalidPolicy` (both are
``fastgym.error.FastgymError``, ``ValueError`` and ``TypeError``).

How an algorithm *draws* from a policy is its own documented rule (e.g. TD's prediction
takes an action outright and draws ``rng.choice`` only for a row; off-policy Monte Carlo
draws ``rng.choice`` from every row of a behaviour policy); this module only reads.
"""

from __future__ import annotations

import numbers
import operator
from collections.abc import Callable, Mapping
from typing import Any

import numpy as np

from fastgym.error import InvalidPolicy, InvalidPolicyAction

__all__ = ["PROB_TOLERANCE", "Policy", "RandomPolicy", "StickAt", "read_policy"]

#: The tolerance on each row's sum of action probabilities.
PROB_TOLERANCE = 1e-9


class StickAt:
    """Blackjack's "stick on ``threshold`` or more, otherwise hit" (the book's Example 5.1
    uses 20). Runs natively on fastgym's Blackjack."""

    def __init__(self, threshold: int = 20):
        if isinstance(threshold, bool) or not isinstance(threshold, numbers.Integral):
            raise InvalidPolicy(f"StickAt's threshold must be an int, got {threshold!r}")
        self.threshold: int = int(threshold)

    def __call__(self, obs: Any) -> int:
        return 0 if obs[0] >= self.threshold else 1

    def __repr__(self) -> str:
        return f"StickAt({self.threshold})"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, StickAt) and other.threshold == self.threshold

    def __hash__(self) -> int:
        return hash(("StickAt", self.threshold))


class RandomPolicy:
    """Every action equally likely: the agent draws ``rng.integers(0, n_actions)``."""

    def __repr__(self) -> str:
        return "RandomPolicy()"

    def __eq__(self, other: object) -> bool:
        return isinstance(other, RandomPolicy)

    def __hash__(self) -> int:
        return hash("RandomPolicy")


#: The policies that can be named by a string.
NAMED: dict[str, Any] = {"random": RandomPolicy(), "stick_at_20": StickAt(20)}

_FORMS = (
    "'random', 'stick_at_20', RandomPolicy(), StickAt(k), a callable obs -> action (or probabilities), "
    "a dict obs -> action (or probabilities), an array indexed by observation, a QTable or a dp solution"
)


def _index(obs: Any) -> Any:
    """An observation as an index into a policy array: an int or a tuple of ints (bools in
    a tuple would be read by NumPy as masks)."""
    if isinstance(obs, tuple):
        return tuple(operator.index(x) for x in obs)
    return operator.index(obs)


class Policy:
    """A policy read for an env with ``n_actions`` actions (see the module docstring for
    the forms). Make one with :func:`read_policy`.

    Attributes:
        source: what was given (after names, solutions and Q tables are resolved).
        n_actions: the number of actions.
        random: whether it is the uniformly random policy (:class:`RandomPolicy`).
        tabulable: whether its answers depend on the observation alone and can be worked
            out ahead for a native loop (everything but an arbitrary callable, which is
            asked at each step).
    """

    def __init__(
        self,
        source: Any,
        n_actions: int,
        *,
        obs_shape: tuple[int, ...] | None = None,
        what: str = "policy",
        greedy: bool = False,
    ):
        self.n_actions = int(n_actions)
        self.what = what
        self.greedy = greedy
        self.random = False
        self._cache: dict[Any, Any] | None = {}
        source = _resolve(source)
        self.source = source
        self.tabulable = True
        if isinstance(source, RandomPolicy):
            self.random = True
            self._lookup: Callable[[Any], Any] = lambda obs: None
        elif isinstance(source, np.ndarray) or (isinstance(source, (list, tuple)) and obs_shape is not None):
            self._lookup = self._array_lookup(np.asarray(source), obs_shape)
        elif isinstance(source, Mapping):
            self._lookup = lambda obs: source.get(obs, 0)
        elif callable(source):
            self._lookup = source
            self.tabulable = isinstance(source, StickAt)
            if not self.tabulable:
                self._cache = None
        else:
            raise InvalidPolicy(f"{what} must be one of {_FORMS}; got {type(source).__name__} {source!r}")

    def __repr__(self) -> str:
        return f"Policy({self.source!r}, n_actions={self.n_actions})"

    def _array_lookup(self, array: np.ndarray, obs_shape: tuple[int, ...] | None) -> Callable[[Any], Any]:
        if obs_shape is None:
            raise InvalidPolicy(
                f"a {self.what} array needs an env whose observations index it (a Discrete observation "
                f"space, or Blackjack's (32, 11, 2)); give a dict or a callable instead"
            )
        rows = obs_shape + (self.n_actions,)
        if array.shape == obs_shape:
            if not (np.issubdtype(array.dtype, np.integer) or array.dtype == np.bool_):
                raise InvalidPolicy(
                    f"a {self.what} array shaped {obs_shape} holds actions and must be of integers, "
                    f"got dtype {array.dtype}"
                )
        elif array.shape != rows:
            raise InvalidPolicy(
                f"a {self.what} array must have shape {obs_shape} (an action per observation) or "
                f"{rows} (action probabilities), got {array.shape}"
            )

        def lookup(obs: Any) -> Any:
            try:
                return array[_index(obs)]
            except (TypeError, IndexError):
                raise InvalidPolicy(
                    f"{self.what}: observation {obs!r} does not index a policy array of shape {array.shape}"
                ) from None

        return lookup

    def answer(self, obs: Any) -> int | np.ndarray | None:
        """The policy's answer at ``obs``, checked: an action (an int), a float64 row of
        action probabilities, or None for the random policy. With ``greedy``, a row may
        be action values (not checked as probabilities)."""
        cache = self._cache
        if cache is not None:
            try:
                return cache[obs]
            except KeyError:
                pass
            except TypeError:  # an unhashable observation
                return self._check(self._lookup(obs), obs)
            out = cache[obs] = self._check(self._lookup(obs), obs)
            return out
        return self._check(self._lookup(obs), obs)

    def _check(self, value: Any, obs: Any) -> int | np.ndarray | None:
        if self.random:
            return None
        n = self.n_actions
        if isinstance(value, (bool, np.bool_)):
            value = int(value)
        if np.ndim(value) == 0:
            try:
                action = operator.index(value)
            except TypeError:
                raise InvalidPolicy(
                    f"{self.what} at observation {obs!r} gave {value!r} of type {type(value).__name__}: "
                    f"expected an action (an int 0 to {n - 1}) or {n} action probabilities"
                ) from None
            if not 0 <= action < n:
                raise InvalidPolicyAction(
                    f"{self.what} at observation {obs!r} gave action {action}, outside the action space "
                    f"(actions 0 to {n - 1})"
                )
            return int(action)
        try:
            row = np.array(value, dtype=np.float64)
        except (TypeError, ValueError):
            raise InvalidPolicy(
                f"{self.what} at observation {obs!r} gave {value!r}: expected an action or {n} action probabilities"
            ) from None
        if row.shape != (n,):
            raise InvalidPolicy(
                f"{self.what} at observation {obs!r}: action probabilities must have shape ({n},), "
                f"got shape {row.shape}"
            )
        if self.greedy:
            return row
        if not np.all(np.isfinite(row)) or np.any(row < 0):
            raise InvalidPolicy(
                f"{self.what} at observation {obs!r}: probabilities must be finite and non-negative, got {row.tolist()}"
            )
        total = sum(row.tolist())
        if abs(total - 1.0) > PROB_TOLERANCE:
            raise InvalidPolicy(
                f"{self.what} at observation {obs!r}: probabilities must sum to 1, they sum to {total!r}"
            )
        return row

    def row(self, obs: Any) -> np.ndarray:
        """``pi(.|obs)`` as a float64 row (an action is probability 1 on it)."""
        answer = self.answer(obs)
        if answer is None:
            return np.full(self.n_actions, 1.0 / self.n_actions)
        if isinstance(answer, np.ndarray):
            return answer
        row = np.zeros(self.n_actions)
        row[answer] = 1.0
        return row

    def action(self, obs: Any) -> int:
        """The greedy action at ``obs``: the action given, or the argmax of the row (ties to
        the lowest action, as ``np.argmax``); 0 for the random policy."""
        answer = self.answer(obs)
        if answer is None:
            return 0
        if isinstance(answer, np.ndarray):
            return int(np.argmax(answer))
        return answer

    def rows(self, observations: Any) -> np.ndarray:
        """The rows of ``observations``, stacked: ``(len, n_actions)`` float64."""
        return np.stack([self.row(o) for o in observations]) if len(observations) else np.zeros((0, self.n_actions))

    def actions(self, observations: Any) -> np.ndarray | None:
        """An int64 action per observation if the policy gives an action (not a row) at
        each of them, else None."""
        out = []
        for o in observations:
            answer = self.answer(o)
            if answer is None or isinstance(answer, np.ndarray):
                return None
            out.append(answer)
        return np.array(out, dtype=np.int64)


def _resolve(policy: Any) -> Any:
    """Names, Q tables and solutions as the policy they stand for."""
    if isinstance(policy, str):
        if policy not in NAMED:
            raise InvalidPolicy(f"unknown policy {policy!r}: the named policies are {sorted(NAMED)}")
        return NAMED[policy]
    greedy = getattr(policy, "greedy_policy", None)
    if callable(greedy) and not isinstance(policy, (StickAt, RandomPolicy)):
        return greedy()
    from fastgym import dp

    if isinstance(policy, (dp.BlackjackSolution, dp.TabularSolution)):
        return policy.policy
    return policy


def read_policy(
    policy: Any,
    n_actions: int,
    *,
    obs_shape: tuple[int, ...] | None = None,
    what: str = "policy",
    greedy: bool = False,
) -> Policy:
    """``policy`` (any form of the module docstring) read for ``n_actions`` actions.

    ``obs_shape`` is the shape a policy array indexed by observation must have (``(n,)``
    for ``Discrete(n)`` observations, ``(32, 11, 2)`` for Blackjack; None when the
    observations index no array). ``what`` names the policy in errors (``"target
    policy"``). With ``greedy``, only the greedy action matters, so rows may be action
    values. A :class:`Policy` is returned as it is."""
    if isinstance(policy, Policy):
        return policy
    if policy is None:
        raise InvalidPolicy(f"{what} is required: one of {_FORMS}")
    return Policy(policy, n_actions, obs_shape=obs_shape, what=what, greedy=greedy)
