"""Exact dynamic programming for fastgym's environments: for now, Blackjack-v1.

Blackjack is played from an infinite deck, so every card is an independent draw and the
whole game can be solved exactly, with no sampling, by one backward pass over the player's
observations (``fastgym._core.blackjack_optimal`` / ``blackjack_evaluate``, in Rust).
This gives the ground truth that Monte Carlo estimates can be checked against::

    import gymnasium as gym
    from fastgym import dp

    best = dp.optimal(gym.make("Blackjack-v1", sab=True))   # or dp.optimal(sab=True)
    best.policy[(13, 2, 0)]          # 0: stick
    best.q[(16, 10, 0)]              # array([q(stick), q(hit)])
    best.start_value                 # expected return of one game under the optimal policy

    mine = dp.evaluate(None, lambda obs: 0 if obs[0] >= 20 else 1, sab=True)
    mine.v[(13, 2, 1)]               # about -0.277, as in Sutton & Barto's Example 5.4
    best.agreement(learned_policy)   # share of the book's 200 states where they agree

Observations are ``(player_sum, dealer_card, usable_ace)`` tuples of ints, as Gymnasium
emits them; ``usable_ace`` is 0 or 1 (``True``/``False`` keys work too, they hash equal).
The decision observations are hard sums 4-21 and soft sums 12-21 against dealer cards 1-10
(``DECISION_STATES``); the tables of a solution are keyed by those. ``BOOK_STATES`` are the
200 of Sutton & Barto's figures (sums 12-21), the default for the comparison helpers.

A natural (ace and ten as the first two cards) is observed as ``(21, d, 1)``, like a soft
21 reached by hitting, but under ``natural=True`` or ``sab=True`` it scores differently
when sticking. ``q``/``v`` at ``(21, d, 1)`` are those of the soft 21 reached by hitting;
the natural is accounted for in ``start_value`` (the policy's action at ``(21, d, 1)``
applies to it too).
"""

from __future__ import annotations

import math
import operator
from dataclasses import dataclass, field
from typing import Any, Callable, Mapping, NamedTuple, Union

import numpy as np

from fastgym import _core

__all__ = [
    "BOOK_STATES",
    "DECISION_STATES",
    "BlackjackSolution",
    "ValueErrorSummary",
    "evaluate",
    "optimal",
]

Obs = tuple[int, int, int]
#: A policy: a callable ``obs -> action`` (or ``obs -> probabilities``), a dict of either
#: (missing observations take action 0), or an array of actions shaped ``(32, 11, 2)`` or
#: of probabilities shaped ``(32, 11, 2, 2)``.
PolicyLike = Union[Callable[[Obs], Any], Mapping[Obs, Any], np.ndarray]

#: The shape of Blackjack's observation space, ``Tuple(Discrete(32), Discrete(11), Discrete(2))``.
OBS_SHAPE = (32, 11, 2)
N_ACTIONS = 2
STICK, HIT = 0, 1

#: Every observation the player can have to decide at: hard sums 4-21 and soft sums 12-21,
#: against dealer cards 1 (ace) to 10.
DECISION_STATES: tuple[Obs, ...] = tuple(
    (s, d, u)
    for u in (0, 1)
    for s in (range(4, 22) if u == 0 else range(12, 22))
    for d in range(1, 11)
)
#: The 200 observations of Sutton & Barto's Blackjack figures: player sum 12-21, dealer
#: card 1-10, usable ace 0/1. The default ``states`` of the comparison helpers.
BOOK_STATES: tuple[Obs, ...] = tuple(
    (s, d, u) for u in (0, 1) for s in range(12, 22) for d in range(1, 11)
)
_DECISION_SET = frozenset(DECISION_STATES)


class ValueErrorSummary(NamedTuple):
    """How far a value estimate is from the exact values, over some states."""

    rmse: float
    max_abs_error: float


# ----------------------------------------------------------------------------- inputs


def _env_name(env: Any) -> str:
    spec = getattr(env, "spec", None)
    spec_id = getattr(spec, "id", None)
    name = type(env).__name__
    return f"{name} ({spec_id})" if spec_id else name


def _is_blackjack(base: Any) -> bool:
    try:
        from gymnasium.envs.toy_text.blackjack import BlackjackEnv
    except ImportError:  # pragma: no cover - gymnasium is a dependency
        BlackjackEnv = ()
    if isinstance(base, BlackjackEnv):
        return True
    spec_id = str(getattr(getattr(base, "spec", None), "id", "") or "")
    named = "blackjack" in type(base).__name__.lower() or "blackjack" in spec_id.lower()
    return named and hasattr(base, "natural") and hasattr(base, "sab")


def _rules(env: Any, natural: bool | None, sab: bool | None) -> tuple[bool, bool]:
    """The ``(natural, sab)`` rules of ``env``, or of the keywords when ``env`` is None."""
    if env is None:
        return bool(natural), bool(sab)
    if natural is not None or sab is not None:
        raise TypeError(
            "give either an env or the natural=/sab= keywords, not both "
            f"(the env's own rules are used; got natural={natural!r}, sab={sab!r})"
        )
    base = getattr(env, "unwrapped", env)
    if not _is_blackjack(base):
        raise TypeError(
            f"fastgym.dp solves Blackjack only for now, got {_env_name(base)}"
        )
    return bool(base.natural), bool(base.sab)


def _check_obs(obs: Any) -> Obs:
    try:
        s, d, u = (operator.index(x) for x in obs)
    except (TypeError, ValueError):
        raise ValueError(
            f"an observation is a (player_sum, dealer_card, usable_ace) tuple of ints, got {obs!r}"
        ) from None
    key = (s, d, u)
    if key not in _DECISION_SET:
        raise ValueError(
            f"{key!r} is not a decision observation of Blackjack "
            "(hard sums 4-21 and soft sums 12-21, dealer cards 1-10, usable_ace 0 or 1)"
        )
    return key


def _probs(value: Any, obs: Obs, what: str = "policy") -> np.ndarray:
    """An action (0/1) or a length-2 probability vector as a length-2 float array."""
    if isinstance(value, (bool, np.bool_)):
        value = int(value)
    if np.ndim(value) == 0:
        try:
            action = operator.index(value)
        except TypeError:
            raise TypeError(
                f"{what} at {obs!r}: an action must be the int 0 (stick) or 1 (hit), "
                f"got {value!r} of type {type(value).__name__}"
            ) from None
        if action not in (STICK, HIT):
            raise ValueError(f"{what} at {obs!r}: an action must be 0 (stick) or 1 (hit), got {action}")
        row = np.zeros(N_ACTIONS)
        row[action] = 1.0
        return row
    try:
        row = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise TypeError(
            f"{what} at {obs!r}: expected an action or 2 action probabilities, got {value!r}"
        ) from None
    if row.shape != (N_ACTIONS,):
        raise ValueError(
            f"{what} at {obs!r}: action probabilities must have shape (2,), got shape {row.shape}"
        )
    return row


def _policy_array(policy: PolicyLike) -> np.ndarray:
    """Any accepted policy as the ``(32, 11, 2, 2)`` float64 probability table."""
    if isinstance(policy, np.ndarray):
        if policy.shape == OBS_SHAPE + (N_ACTIONS,):
            return np.ascontiguousarray(policy, dtype=np.float64)
        if policy.shape == OBS_SHAPE:
            if not np.issubdtype(policy.dtype, np.integer) and policy.dtype != np.bool_:
                raise ValueError(
                    f"a policy array shaped (32, 11, 2) holds actions and must be of integers, "
                    f"got dtype {policy.dtype}"
                )
            table = np.zeros(OBS_SHAPE + (N_ACTIONS,))
            for obs in DECISION_STATES:
                table[obs] = _probs(int(policy[obs]), obs)
            return table
        raise ValueError(
            "a policy array must have shape (32, 11, 2) (actions) or (32, 11, 2, 2) "
            f"(action probabilities), got {policy.shape}"
        )
    if isinstance(policy, Mapping):
        get = lambda obs: policy.get(obs, STICK)  # noqa: E731
    elif callable(policy):
        get = policy
    else:
        raise TypeError(
            "policy must be a callable obs -> action, a dict obs -> action (or probabilities), "
            f"or a numpy array, got {type(policy).__name__}"
        )
    table = np.zeros(OBS_SHAPE + (N_ACTIONS,))
    for obs in DECISION_STATES:
        table[obs] = _probs(get(obs), obs)
    return table


def _action_getter(policy: PolicyLike) -> Callable[[Obs], int]:
    """``obs -> action`` for any accepted policy; probabilities give their argmax (ties to stick)."""
    if isinstance(policy, np.ndarray):
        table = _policy_array(policy)
        return lambda obs: int(np.argmax(table[obs]))
    if isinstance(policy, Mapping):
        get = lambda obs: policy.get(obs, STICK)  # noqa: E731
    elif callable(policy):
        get = policy
    else:
        raise TypeError(
            "policy must be a callable obs -> action, a dict obs -> action (or probabilities), "
            f"or a numpy array, got {type(policy).__name__}"
        )
    return lambda obs: int(np.argmax(_probs(get(obs), obs)))


def _value_getter(V: Any) -> Callable[[Obs], float]:
    if isinstance(V, np.ndarray):
        if V.shape == (math.prod(OBS_SHAPE),):
            V = V.reshape(OBS_SHAPE)
        if V.shape != OBS_SHAPE:
            raise ValueError(
                f"a value array must have shape (32, 11, 2) or (704,), got {V.shape}"
            )
        return lambda obs: float(V[obs])
    if isinstance(V, Mapping):
        return lambda obs: float(V.get(obs, 0.0))
    if callable(V):
        return lambda obs: float(V(obs))
    raise TypeError(
        f"V must be a dict obs -> value, a callable or a (32, 11, 2) array, got {type(V).__name__}"
    )


# ----------------------------------------------------------------------------- results


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


@dataclass(frozen=True, eq=False)
class BlackjackSolution:
    """The exact values of a Blackjack policy (or of the optimal one).

    Attributes:
        q: ``q[obs]`` is ``array([q(stick), q(hit)])``, the expected return of each action
            at ``obs`` followed by the policy, for every decision observation.
        v: ``v[obs]``, the expected return of following the policy from ``obs``.
        policy: ``policy[obs]``, the greedy action of ``q`` (ties go to stick, 0). For
            :func:`optimal` this is an optimal policy.
        start_value: the expected return of a whole game from the deal, naturals included.
        natural, sab: the rules solved under (``sab`` overrides ``natural``).
        q_table: the same values as a read-only ``(32, 11, 2, 2)`` array indexed
            ``[player_sum, dealer_card, usable_ace, action]``; zero off the decision observations.

    At ``(21, d, 1)`` the tables describe a soft 21 reached by hitting, not a natural.
    """

    q: dict[Obs, np.ndarray]
    v: dict[Obs, float]
    policy: dict[Obs, int]
    start_value: float
    natural: bool
    sab: bool
    q_table: np.ndarray = field(repr=False)

    def __repr__(self) -> str:
        return (
            f"BlackjackSolution(natural={self.natural}, sab={self.sab}, "
            f"start_value={self.start_value:.6f}, states={len(self.q)})"
        )

    def _states(self, states: Any) -> list[Obs]:
        if states is None:
            return list(BOOK_STATES)
        return [_check_obs(obs) for obs in states]

    def margin(self, obs: Obs) -> float:
        """``|q(stick) - q(hit)|`` at ``obs``: how much the choice there matters."""
        q = self.q[_check_obs(obs)]
        return float(abs(q[STICK] - q[HIT]))

    def agreement(
        self, policy: PolicyLike, states: Any = None, exclude_ties_within: float = 0.0
    ) -> float:
        """The share of ``states`` where ``policy`` picks the same action as ``self.policy``.

        ``policy`` is a dict ``obs -> action`` (missing observations: 0), a dict of action
        probabilities (their argmax counts), a callable or an array (see ``PolicyLike``).
        ``states`` defaults to ``BOOK_STATES``. With ``exclude_ties_within > 0``, states whose
        margin ``|q(stick) - q(hit)|`` is below it are left out, so near-indifferent choices
        do not count either way. Raises ``ValueError`` if no state is left.
        """
        act = _action_getter(policy)
        kept = [obs for obs in self._states(states) if self.margin(obs) >= exclude_ties_within]
        if not kept:
            raise ValueError(
                f"no states left to compare (exclude_ties_within={exclude_ties_within})"
            )
        return sum(act(obs) == self.policy[obs] for obs in kept) / len(kept)

    def disagreements(
        self, policy: PolicyLike, states: Any = None, exclude_ties_within: float = 0.0
    ) -> list[Obs]:
        """The states (default ``BOOK_STATES``) where ``policy`` picks another action than
        ``self.policy``, in the order of ``states``; ties as in :meth:`agreement`."""
        act = _action_getter(policy)
        return [
            obs
            for obs in self._states(states)
            if self.margin(obs) >= exclude_ties_within and act(obs) != self.policy[obs]
        ]

    def value_error(self, V: Any, states: Any = None) -> ValueErrorSummary:
        """RMSE and largest absolute error of the estimate ``V`` against ``self.v``.

        ``V`` is a dict ``obs -> value`` (missing observations count as 0, as in a
        ``defaultdict(float)``), a callable, or an array shaped ``(32, 11, 2)``. ``states``
        defaults to ``BOOK_STATES``.
        """
        get = _value_getter(V)
        errors = np.array([get(obs) - self.v[obs] for obs in self._states(states)])
        if errors.size == 0:
            raise ValueError("no states to compare")
        return ValueErrorSummary(
            float(np.sqrt(np.mean(errors**2))), float(np.max(np.abs(errors)))
        )

    def ties(self, within: float, states: Any = None) -> list[tuple[Obs, float]]:
        """The states (default ``BOOK_STATES``) whose margin ``|q(stick) - q(hit)|`` is at
        most ``within``, as ``(obs, margin)`` pairs, smallest margin first."""
        found = [(obs, self.margin(obs)) for obs in self._states(states)]
        return sorted((pair for pair in found if pair[1] <= within), key=lambda p: p[1])


def _solution(q_table: np.ndarray, start_value: float, natural: bool, sab: bool,
              probs: np.ndarray | None) -> BlackjackSolution:
    q_table = _readonly(q_table)
    if probs is None:
        v_table = q_table.max(axis=-1)
    else:
        v_table = (probs * q_table).sum(axis=-1)
    q = {obs: q_table[obs] for obs in DECISION_STATES}
    v = {obs: float(v_table[obs]) for obs in DECISION_STATES}
    policy = {obs: int(np.argmax(q_table[obs])) for obs in DECISION_STATES}
    return BlackjackSolution(q, v, policy, float(start_value), natural, sab, q_table)


def optimal(env: Any = None, *, natural: bool | None = None, sab: bool | None = None) -> BlackjackSolution:
    """The optimal values and policy of Blackjack, solved exactly.

    ``env`` is a fastgym or Gymnasium Blackjack env (wrappers are looked through with
    ``env.unwrapped``); its ``natural`` and ``sab`` attributes give the rules. Without an
    env, give the rules as keywords, e.g. ``optimal(sab=True)`` (both default to False).
    Raises ``TypeError`` for an env that is not Blackjack.
    """
    natural, sab = _rules(env, natural, sab)
    q_table, start_value = _core.blackjack_optimal(natural, sab)
    return _solution(q_table, start_value, natural, sab, None)


def evaluate(
    env: Any = None,
    policy: PolicyLike | None = None,
    *,
    natural: bool | None = None,
    sab: bool | None = None,
) -> BlackjackSolution:
    """The exact values of ``policy`` in Blackjack.

    ``policy`` is a callable ``obs -> action``, a dict ``obs -> action`` (observations
    missing from it take action 0, as ``np.argmax`` of an all-zero row would), a dict
    ``obs -> [p(stick), p(hit)]``, or an array of actions ``(32, 11, 2)`` or probabilities
    ``(32, 11, 2, 2)``. Actions are 0 (stick) and 1 (hit). Only the decision observations
    are asked for. The rules come from ``env`` or the keywords, as in :func:`optimal`.
    """
    if policy is None:
        raise TypeError(
            "evaluate() needs a policy: evaluate(env, policy) or evaluate(policy=..., sab=...)"
        )
    natural, sab = _rules(env, natural, sab)
    probs = _policy_array(policy)
    q_table, start_value = _core.blackjack_evaluate(natural, sab, probs)
    return _solution(q_table, start_value, natural, sab, probs)
