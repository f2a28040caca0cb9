"""Exact dynamic programming for fastgym's environments: Blackjack-v1 solved exactly, and
policy evaluation, policy iteration and value iteration for any finite MDP.

**Any env with a tabular model.** FrozenLake, Taxi and CliffWalking (fastgym's or
Gymnasium's), or an env of your own, expose Gymnasium's model
``P[s][a] = [(prob, next_state, reward, terminated), ...]``; the algorithms of Sutton &
Barto's chapter 4 run on it in Rust (milliseconds for Taxi's 500 states)::

    import fastgym
    from fastgym import dp

    env = fastgym.make("Taxi-v4")
    best = dp.optimal(env)               # value iteration, gamma=1.0 (undiscounted)
    best.v[s], best.q[s, a], best.policy[s]
    best.start_value                     # 7.93: the best expected return of an episode
    dp.policy_iteration(env, gamma=0.9)  # or dp.value_iteration(env.unwrapped.P, ...)
    dp.evaluate(env, random_policy)      # = dp.policy_evaluation(env, policy)
    best.agreement(learned_policy)       # share of states where it picks a best action

They return a :class:`TabularSolution`. Terminal transitions add no future value. The
default ``gamma`` is 1.0, the return an episodic env's reward threshold measures; with it,
a policy that can go on forever while earning rewards has no finite value, and
:class:`NotConverged` says where.

**Blackjack** is played from an infinite deck, so every card is an independent draw and the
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
import numbers
import operator
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from typing import Any, NamedTuple, Union

import numpy as np

from fastgym import _core

__all__ = [
    "BOOK_STATES",
    "DECISION_STATES",
    "BlackjackSolution",
    "NotConverged",
    "TabularModel",
    "TabularSolution",
    "ValueErrorSummary",
    "evaluate",
    "optimal",
    "policy_evaluation",
    "policy_iteration",
    "tabular_model",
    "value_iteration",
]

Obs = tuple[int, int, int]
#: A policy: a callable ``obs -> action`` (or ``obs -> probabilities``), a dict of either
#: (missing observations take action 0), or an array of actions shaped ``(32, 11, 2)`` or
#: of probabilities shaped ``(32, 11, 2, 2)``.
PolicyLike = Union[Callable[[Obs], Any], Mapping[Obs, Any], np.ndarray]  # noqa: UP007 (a runtime alias)

#: The shape of Blackjack's observation space, ``Tuple(Discrete(32), Discrete(11), Discrete(2))``.
OBS_SHAPE = (32, 11, 2)
N_ACTIONS = 2
STICK, HIT = 0, 1

#: Every observation the player can have to decide at: hard sums 4-21 and soft sums 12-21,
#: against dealer cards 1 (ace) to 10.
DECISION_STATES: tuple[Obs, ...] = tuple(
    (s, d, u) for u in (0, 1) for s in (range(4, 22) if u == 0 else range(12, 22)) for d in range(1, 11)
)
#: The 200 observations of Sutton & Barto's Blackjack figures: player sum 12-21, dealer
#: card 1-10, usable ace 0/1. The default ``states`` of the comparison helpers.
BOOK_STATES: tuple[Obs, ...] = tuple((s, d, u) for u in (0, 1) for s in range(12, 22) for d in range(1, 11))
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
        BlackjackEnv = ()  # type: ignore[assignment, misc]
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
        raise TypeError(f"natural= and sab= are Blackjack's rules, got {_env_name(base)}")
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
        raise TypeError(f"{what} at {obs!r}: expected an action or 2 action probabilities, got {value!r}") from None
    if row.shape != (N_ACTIONS,):
        raise ValueError(f"{what} at {obs!r}: action probabilities must have shape (2,), got shape {row.shape}")
    return row


def _policy_array(policy: PolicyLike) -> np.ndarray:
    """Any accepted policy as the ``(32, 11, 2, 2)`` float64 probability table."""
    if isinstance(policy, np.ndarray):
        if policy.shape == OBS_SHAPE + (N_ACTIONS,):
            return np.ascontiguousarray(policy, dtype=np.float64)
        if policy.shape == OBS_SHAPE:
            if not np.issubdtype(policy.dtype, np.integer) and policy.dtype != np.bool_:
                raise ValueError(
                    f"a policy array shaped (32, 11, 2) holds actions and must be of integers, got dtype {policy.dtype}"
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
            raise ValueError(f"a value array must have shape (32, 11, 2) or (704,), got {V.shape}")
        return lambda obs: float(V[obs])
    if isinstance(V, Mapping):
        return lambda obs: float(V.get(obs, 0.0))
    if callable(V):
        return lambda obs: float(V(obs))
    raise TypeError(f"V must be a dict obs -> value, a callable or a (32, 11, 2) array, got {type(V).__name__}")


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

    def agreement(self, policy: PolicyLike, states: Any = None, exclude_ties_within: float = 0.0) -> float:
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
            raise ValueError(f"no states left to compare (exclude_ties_within={exclude_ties_within})")
        return sum(act(obs) == self.policy[obs] for obs in kept) / len(kept)

    def disagreements(self, policy: PolicyLike, states: Any = None, exclude_ties_within: float = 0.0) -> list[Obs]:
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
        return ValueErrorSummary(float(np.sqrt(np.mean(errors**2))), float(np.max(np.abs(errors))))

    def ties(self, within: float, states: Any = None) -> list[tuple[Obs, float]]:
        """The states (default ``BOOK_STATES``) whose margin ``|q(stick) - q(hit)|`` is at
        most ``within``, as ``(obs, margin)`` pairs, smallest margin first."""
        found = [(obs, self.margin(obs)) for obs in self._states(states)]
        return sorted((pair for pair in found if pair[1] <= within), key=lambda p: p[1])


def _solution(
    q_table: np.ndarray, start_value: float, natural: bool, sab: bool, probs: np.ndarray | None
) -> BlackjackSolution:
    q_table = _readonly(q_table)
    if probs is None:
        v_table = q_table.max(axis=-1)
    else:
        v_table = (probs * q_table).sum(axis=-1)
    q = {obs: q_table[obs] for obs in DECISION_STATES}
    v = {obs: float(v_table[obs]) for obs in DECISION_STATES}
    policy = {obs: int(np.argmax(q_table[obs])) for obs in DECISION_STATES}
    return BlackjackSolution(q, v, policy, float(start_value), natural, sab, q_table)


def _blackjack_optimal(env: Any, natural: bool | None, sab: bool | None) -> BlackjackSolution:
    natural, sab = _rules(env, natural, sab)
    q_table, start_value = _core.blackjack_optimal(natural, sab)
    return _solution(q_table, start_value, natural, sab, None)


def _blackjack_evaluate(env: Any, policy: PolicyLike, natural: bool | None, sab: bool | None) -> BlackjackSolution:
    natural, sab = _rules(env, natural, sab)
    probs = _policy_array(policy)
    q_table, start_value = _core.blackjack_evaluate(natural, sab, probs)
    return _solution(q_table, start_value, natural, sab, probs)


def _no_discount_for_blackjack(gamma: float | None, theta: float | None, max_iter: int | None) -> None:
    if gamma is not None and gamma != 1.0:
        raise ValueError(f"Blackjack is solved exactly and undiscounted (gamma=1); got gamma={gamma!r}")
    if theta is not None or max_iter is not None:
        raise TypeError("Blackjack is solved exactly, in one backward pass: theta and max_iter do not apply")


def optimal(
    env: Any = None,
    *,
    natural: bool | None = None,
    sab: bool | None = None,
    gamma: float | None = None,
    theta: float | None = None,
    max_iter: int | None = None,
) -> BlackjackSolution | TabularSolution:
    """The optimal values and policy of ``env``, solved exactly.

    - Blackjack (fastgym's or Gymnasium's; wrappers are looked through with
      ``env.unwrapped``): the exact backward pass, a :class:`BlackjackSolution`. Its
      ``natural`` and ``sab`` attributes give the rules; without an env, give the rules as
      keywords, e.g. ``optimal(sab=True)`` (both default to False).
    - Any env with a tabular model ``P`` (FrozenLake, Taxi, CliffWalking, fastgym's or
      Gymnasium's, or your own), a ``P`` itself or a :class:`TabularModel`:
      :func:`value_iteration` with ``gamma`` (default 1.0, the undiscounted return),
      ``theta`` and ``max_iter``, a :class:`TabularSolution`.

    Raises ``TypeError`` for an env that is neither.
    """
    if env is None or _is_blackjack(getattr(env, "unwrapped", env)):
        _no_discount_for_blackjack(gamma, theta, max_iter)
        return _blackjack_optimal(env, natural, sab)
    _no_rules(natural, sab)
    return value_iteration(env, **_settings(gamma, theta, max_iter))


def evaluate(
    env: Any = None,
    policy: Any = None,
    *,
    natural: bool | None = None,
    sab: bool | None = None,
    gamma: float | None = None,
    theta: float | None = None,
    max_iter: int | None = None,
) -> BlackjackSolution | TabularSolution:
    """The exact values of ``policy`` in ``env``.

    For Blackjack, ``policy`` is a callable ``obs -> action``, a dict ``obs -> action``
    (observations missing from it take action 0, as ``np.argmax`` of an all-zero row
    would), a dict ``obs -> [p(stick), p(hit)]``, or an array of actions ``(32, 11, 2)`` or
    probabilities ``(32, 11, 2, 2)``. Actions are 0 (stick) and 1 (hit). Only the decision
    observations are asked for. The rules come from ``env`` or the keywords, as in
    :func:`optimal`.

    For an env with a tabular model ``P``, this is :func:`policy_evaluation` (``policy`` as
    it takes it, ``gamma`` 1.0 unless given).
    """
    if policy is None:
        raise TypeError("evaluate() needs a policy: evaluate(env, policy) or evaluate(policy=..., sab=...)")
    if env is None or _is_blackjack(getattr(env, "unwrapped", env)):
        _no_discount_for_blackjack(gamma, theta, max_iter)
        return _blackjack_evaluate(env, policy, natural, sab)
    _no_rules(natural, sab)
    return policy_evaluation(env, policy, **_settings(gamma, theta, max_iter))


def _no_rules(natural: bool | None, sab: bool | None) -> None:
    if natural is not None or sab is not None:
        raise TypeError("natural= and sab= are Blackjack's rules; this env is not Blackjack")


def _settings(gamma: float | None, theta: float | None, max_iter: int | None) -> dict:
    return dict(
        gamma=DEFAULT_GAMMA if gamma is None else gamma,
        theta=DEFAULT_THETA if theta is None else theta,
        max_iter=max_iter,
    )


# ----------------------------------------------------------------------------- any finite MDP

#: The default discount: 1.0, the undiscounted return (what an episodic env's reward
#: threshold measures, and what Sutton & Barto's episodic examples use).
DEFAULT_GAMMA = 1.0
#: The default tolerance: sweeps stop once none changes a value by this much.
DEFAULT_THETA = 1e-10
#: Sweeps (of value iteration or one policy evaluation) before giving up, when
#: ``max_iter`` is not given.
DEFAULT_MAX_SWEEPS = 100_000
#: Evaluations of policy iteration before giving up, when ``max_iter`` is not given.
DEFAULT_MAX_ROUNDS = 10_000
#: How close to the best an action's value must be to count as a best action, by default.
DEFAULT_WITHIN = 1e-6

TabularModel = _core.TabularModel


class NotConverged(RuntimeError):
    """Dynamic programming ran out of sweeps without converging: usually returns that are
    unbounded (``gamma=1`` with states that never end an episode)."""


def _base(env_or_P: Any) -> Any:
    return getattr(env_or_P, "unwrapped", env_or_P)


def tabular_model(env_or_P: Any) -> TabularModel:
    """The checked tabular model of an env with ``P``, of a ``P`` itself (Gymnasium's
    ``P[s][a] = [(prob, next_state, reward, terminated), ...]``, dicts or lists), or a
    :class:`TabularModel` as it is.

    Raises ``TypeError`` if there is no model, ``ValueError`` naming the entry if the model
    is wrong: probabilities negative, not finite or not summing to 1, next states that are
    not states, rewards that are not finite; or if it disagrees with the env's spaces.
    """
    if isinstance(env_or_P, TabularModel):
        return env_or_P
    base = _base(env_or_P)
    if isinstance(base, (Mapping, list, tuple)):
        return TabularModel(base)
    P = getattr(base, "P", None)
    if P is None:
        raise TypeError(
            "fastgym.dp solves Blackjack and finite envs with a tabular model P "
            "(P[s][a] = [(prob, next_state, reward, terminated), ...]); "
            f"{_env_name(base)} has no P"
        )
    model = TabularModel(P)
    for space, n, what in (
        (getattr(base, "observation_space", None), model.n_states, "states"),
        (getattr(base, "action_space", None), model.n_actions, "actions"),
    ):
        space_n = getattr(space, "n", None)
        if space_n is not None and int(space_n) != n:
            raise ValueError(f"{_env_name(base)}'s P has {n} {what} but its space has {int(space_n)}")
    return model


def _initial_distribution(env_or_P: Any, n_states: int) -> np.ndarray | None:
    mu = getattr(_base(env_or_P), "initial_state_distrib", None)
    if mu is None:
        return None
    mu = np.asarray(mu, dtype=np.float64)
    return mu if mu.shape == (n_states,) else None


def _check_settings(gamma: Any, theta: Any, max_iter: Any) -> tuple[float, float, int | None]:
    for name, value in (("gamma", gamma), ("theta", theta)):
        if isinstance(value, bool) or not isinstance(value, numbers.Real):
            raise TypeError(f"{name} must be a number, got {value!r}")
    if max_iter is not None:
        if isinstance(max_iter, bool) or not isinstance(max_iter, numbers.Integral) or max_iter < 0:
            raise ValueError(f"max_iter must be a whole number >= 0 or None, got {max_iter!r}")
        max_iter = int(max_iter)
    return float(gamma), float(theta), max_iter


def _row(value: Any, s: int, n_actions: int) -> np.ndarray:
    """An action or a row of action probabilities as a row of probabilities."""
    if isinstance(value, (bool, np.bool_)):
        raise TypeError(f"policy at state {s}: an action is an int, got {value!r}")
    if np.ndim(value) == 0:
        try:
            a = operator.index(value)
        except TypeError:
            raise TypeError(f"policy at state {s}: an action is an int 0 to {n_actions - 1}, got {value!r}") from None
        if not 0 <= a < n_actions:
            raise ValueError(f"policy at state {s}: action {a} is not an action (expected 0 to {n_actions - 1})")
        row = np.zeros(n_actions)
        row[a] = 1.0
        return row
    row = np.asarray(value, dtype=np.float64)
    if row.shape != (n_actions,):
        raise ValueError(f"policy at state {s}: action probabilities must have shape ({n_actions},), got {row.shape}")
    return row


def _probability_table(policy: Any, n_states: int, n_actions: int) -> np.ndarray:
    """Any accepted policy as an ``(S, A)`` float64 table of action probabilities."""
    if isinstance(policy, TabularSolution):
        policy = policy.policy
    if isinstance(policy, (np.ndarray, list, tuple)):
        array = np.asarray(policy)
        if array.shape == (n_states,):
            if not np.issubdtype(array.dtype, np.integer):
                raise ValueError(
                    f"a policy array of shape ({n_states},) holds actions and must be of integers, got dtype {array.dtype}"
                )
            if array.size and (array.min() < 0 or array.max() >= n_actions):
                s = int(np.flatnonzero((array < 0) | (array >= n_actions))[0])
                raise ValueError(
                    f"policy at state {s}: action {array[s]} is not an action (expected 0 to {n_actions - 1})"
                )
            table = np.zeros((n_states, n_actions))
            table[np.arange(n_states), array] = 1.0
            return table
        if array.shape == (n_states, n_actions):
            return np.ascontiguousarray(array, dtype=np.float64)
        raise ValueError(
            f"a policy array must have shape ({n_states},) (actions) or ({n_states}, {n_actions}) "
            f"(action probabilities), got {array.shape}"
        )
    if isinstance(policy, Mapping):
        get = lambda s: policy.get(s, 0)  # noqa: E731
    elif callable(policy):
        get = policy
    else:
        raise TypeError(
            "policy must be an array of actions (S,) or of action probabilities (S, A), a dict "
            f"state -> action, a callable state -> action, or a TabularSolution; got {type(policy).__name__}"
        )
    return np.stack([_row(get(s), s, n_actions) for s in range(n_states)])


def _actions(policy: Any, n_states: int, n_actions: int) -> np.ndarray:
    """Any accepted policy (or an (S, A) table of values) as one action per state: the
    argmax of each row of probabilities or values."""
    if isinstance(policy, (np.ndarray, list, tuple)) and np.ndim(policy) == 2:
        table = np.asarray(policy, dtype=np.float64)
        if table.shape != (n_states, n_actions):
            raise ValueError(f"a policy table must have shape ({n_states}, {n_actions}), got {table.shape}")
        return np.argmax(table, axis=1)
    return np.argmax(_probability_table(policy, n_states, n_actions), axis=1)


def _values(V: Any, n_states: int) -> np.ndarray:
    if isinstance(V, TabularSolution):
        V = V.v
    if isinstance(V, (np.ndarray, list, tuple)):
        array = np.asarray(V, dtype=np.float64)
        if array.shape != (n_states,):
            raise ValueError(f"a value array must have shape ({n_states},), got {array.shape}")
        return array
    if isinstance(V, Mapping):
        return np.array([float(V.get(s, 0.0)) for s in range(n_states)])
    if callable(V):
        return np.array([float(V(s)) for s in range(n_states)])
    raise TypeError(f"V must be an array, a dict state -> value or a callable, got {type(V).__name__}")


@dataclass(frozen=True, eq=False)
class TabularSolution:
    """What dynamic programming found for a finite MDP.

    Attributes:
        v: ``v[s]``, the value of each state (read-only float64 array).
        q: ``q[s, a]``, the value of each action (read-only float64 array, states x actions),
            computed from ``v`` by one backup.
        policy: ``policy[s]``, the greedy action of ``q`` (read-only int64 array; ties go to
            the lowest action, as ``np.argmax``). After value or policy iteration, an optimal
            policy.
        gamma, theta: the discount and the tolerance solved with.
        algorithm: ``"value_iteration"``, ``"policy_iteration"`` or ``"policy_evaluation"``.
        iterations: sweeps (value iteration, policy evaluation) or policy evaluations
            (policy iteration).
        sweeps: sweeps over the states in all.
        converged: whether it stopped by the tolerance (and, for policy iteration, a stable
            policy) rather than by ``max_iter``.
        start_value: ``sum(mu[s] * v[s])`` over the env's initial state distribution ``mu``
            (its ``initial_state_distrib``), the expected return of an episode; None when
            the model came without one.
    """

    v: np.ndarray
    q: np.ndarray
    policy: np.ndarray
    gamma: float
    theta: float
    algorithm: str
    iterations: int
    sweeps: int
    converged: bool
    start_value: float | None = None

    def __repr__(self) -> str:
        start = "" if self.start_value is None else f", start_value={self.start_value:.6f}"
        return (
            f"TabularSolution({self.algorithm}, states={self.n_states}, actions={self.n_actions}, "
            f"gamma={self.gamma}, iterations={self.iterations}, converged={self.converged}{start})"
        )

    @property
    def n_states(self) -> int:
        return self.q.shape[0]

    @property
    def n_actions(self) -> int:
        return self.q.shape[1]

    def _states(self, states: Any) -> np.ndarray:
        if states is None:
            return np.arange(self.n_states)
        out = np.array([operator.index(s) for s in states], dtype=np.int64)
        bad = out[(out < 0) | (out >= self.n_states)]
        if bad.size:
            raise ValueError(f"{int(bad[0])} is not a state: expected 0 to {self.n_states - 1}")
        return out

    def optimal_actions(self, state: int, within: float = DEFAULT_WITHIN) -> tuple[int, ...]:
        """The actions at ``state`` whose value is within ``within`` of the best, in order
        (for a policy evaluation: the greedy actions of its ``q``)."""
        (s,) = self._states([state])
        row = self.q[s]
        return tuple(int(a) for a in np.flatnonzero(row >= row.max() - within))

    def margin(self, state: int) -> float:
        """How much better the best action at ``state`` is than the next best (0 for a tie,
        and for a single action)."""
        (s,) = self._states([state])
        row = np.sort(self.q[s])
        return float(row[-1] - row[-2]) if row.size > 1 else 0.0

    def _agrees(self, policy: Any, states: Any, within: float) -> tuple[np.ndarray, np.ndarray]:
        chosen = _actions(policy, self.n_states, self.n_actions)
        kept = self._states(states)
        best = self.q[kept].max(axis=1)
        return kept, self.q[kept, chosen[kept]] >= best - within

    def agreement(self, policy: Any, states: Any = None, within: float = DEFAULT_WITHIN) -> float:
        """The share of ``states`` (default: all) where ``policy`` picks a best action, one
        whose value is within ``within`` of the best: where several actions are equally
        good, any of them agrees.

        ``policy`` is an array of actions ``(S,)``, an array ``(S, A)`` of action
        probabilities or action values (its argmax counts), a dict ``state -> action``
        (missing states: 0), a callable or another :class:`TabularSolution`.
        """
        kept, ok = self._agrees(policy, states, within)
        if kept.size == 0:
            raise ValueError("no states to compare")
        return float(ok.mean())

    def disagreements(self, policy: Any, states: Any = None, within: float = DEFAULT_WITHIN) -> list[int]:
        """The states (default: all) where ``policy`` picks an action worse than the best by
        more than ``within``, in order."""
        kept, ok = self._agrees(policy, states, within)
        return [int(s) for s in kept[~ok]]

    def value_error(self, V: Any, states: Any = None) -> ValueErrorSummary:
        """RMSE and largest absolute error of the estimate ``V`` against ``self.v`` over
        ``states`` (default: all). ``V`` is an array ``(S,)``, a dict ``state -> value``
        (missing states count as 0), a callable or another :class:`TabularSolution`."""
        kept = self._states(states)
        if kept.size == 0:
            raise ValueError("no states to compare")
        errors = _values(V, self.n_states)[kept] - self.v[kept]
        return ValueErrorSummary(float(np.sqrt(np.mean(errors**2))), float(np.max(np.abs(errors))))

    def ties(self, within: float = DEFAULT_WITHIN, states: Any = None) -> list[tuple[int, tuple[int, ...]]]:
        """The states (default: all) where more than one action is within ``within`` of the
        best, as ``(state, actions)`` pairs."""
        found = [(int(s), self.optimal_actions(int(s), within)) for s in self._states(states)]
        return [pair for pair in found if len(pair[1]) > 1]


def _tabular_solution(
    env_or_P: Any, model: TabularModel, out: tuple, gamma: float, theta: float, algorithm: str
) -> TabularSolution:
    v, q, policy, iterations, sweeps, converged, _delta = out
    mu = _initial_distribution(env_or_P, model.n_states)
    start = None if mu is None else float(mu @ v)
    return TabularSolution(
        _readonly(v),
        _readonly(q),
        _readonly(policy),
        gamma,
        theta,
        algorithm,
        int(iterations),
        int(sweeps),
        bool(converged),
        start,
    )


def _not_converged(
    what: str, model: TabularModel, out: tuple, gamma: float, policy_table: np.ndarray | None
) -> NotConverged:
    v, q, policy, iterations, sweeps, converged, delta = out
    message = f"{what} did not converge in {sweeps} sweeps (the last changed a value by {delta:.3g})"
    if gamma == 1.0:
        table = policy_table
        if table is None:
            table = np.zeros((model.n_states, model.n_actions))
            table[np.arange(model.n_states), policy] = 1.0
        stuck = _core.tabular_never_ending_states(model, table)
        message += ": with gamma=1 the returns are unbounded where episodes can go on forever"
        if stuck:
            shown = ", ".join(str(s) for s in stuck[:8]) + (", ..." if len(stuck) > 8 else "")
            message += f" (the policy never ends an episode from states {shown})"
        message += "; use gamma < 1"
    else:
        message += "; raise max_iter or theta"
    return NotConverged(message)


def value_iteration(
    env_or_P: Any,
    gamma: float = DEFAULT_GAMMA,
    theta: float = DEFAULT_THETA,
    max_iter: int | None = None,
) -> TabularSolution:
    """Value iteration (Sutton & Barto, section 4.4): the optimal values, action values and
    an optimal policy of a finite MDP.

    ``env_or_P`` is an env with a tabular model ``P`` (wrappers are looked through), a ``P``
    in Gymnasium's format ``P[s][a] = [(prob, next_state, reward, terminated), ...]`` or a
    :class:`TabularModel`. Sweeps ``V[s] = max_a sum(prob * (reward + gamma * V[next]))``
    in place from ``V = 0``, with no future value after a terminal entry, until a sweep
    changes no value by ``theta`` or more.

    ``P`` has no time limit (``make``'s ``TimeLimit`` is not part of it), so these are the
    values of episodes that run until they end: FrozenLake's best success rate is 14/17
    (0.82), not the 0.74 Gymnasium quotes for 100 steps.

    ``gamma`` defaults to 1.0 (undiscounted). ``max_iter`` bounds the sweeps: when given,
    the values after at most that many are returned (``converged`` says whether they
    settled); when not, :class:`NotConverged` is raised after
    ``DEFAULT_MAX_SWEEPS`` (returns that do not settle are usually unbounded: use
    ``gamma < 1``). Runs in Rust without the GIL.
    """
    gamma, theta, max_iter = _check_settings(gamma, theta, max_iter)
    model = tabular_model(env_or_P)
    out = _core.tabular_value_iteration(model, gamma, theta, DEFAULT_MAX_SWEEPS if max_iter is None else max_iter)
    if max_iter is None and not out[5]:
        raise _not_converged("value iteration", model, out, gamma, None)
    return _tabular_solution(env_or_P, model, out, gamma, theta, "value_iteration")


def policy_iteration(
    env_or_P: Any,
    gamma: float = DEFAULT_GAMMA,
    theta: float = DEFAULT_THETA,
    max_iter: int | None = None,
) -> TabularSolution:
    """Policy iteration (Sutton & Barto, section 4.3): evaluate the policy, make it greedy,
    repeat until no action changes.

    Takes ``env_or_P``, ``gamma`` and ``theta`` as :func:`value_iteration`. Each evaluation
    sweeps in place (starting from the last one's values) until no value changes by
    ``theta``. It starts from a policy that ends the episode from every state that can end
    it, so that with ``gamma=1`` its values are finite, and changes an action only for one
    better by more than ``theta``, so it cannot cycle between equally good policies. The
    returned ``policy`` is greedy in the final ``q`` (ties to the lowest action), so it is
    the policy value iteration returns, up to ties.

    ``max_iter`` bounds the evaluations (``converged`` says whether the policy was stable);
    without it, :class:`NotConverged` is raised after ``DEFAULT_MAX_ROUNDS``. An evaluation
    that does not settle in ``DEFAULT_MAX_SWEEPS`` sweeps always raises it.
    """
    gamma, theta, max_iter = _check_settings(gamma, theta, max_iter)
    model = tabular_model(env_or_P)
    rounds = DEFAULT_MAX_ROUNDS if max_iter is None else max_iter
    out = _core.tabular_policy_iteration(model, gamma, theta, DEFAULT_MAX_SWEEPS, rounds)
    converged, delta = out[5], out[6]
    # Stopped with the last evaluation unsettled (an error whatever max_iter), or out of rounds.
    evaluation_stalled = not (delta < theta or delta == 0.0)
    if not converged and (evaluation_stalled or max_iter is None):
        raise _not_converged("policy iteration", model, out, gamma, None)
    return _tabular_solution(env_or_P, model, out, gamma, theta, "policy_iteration")


def policy_evaluation(
    env_or_P: Any,
    policy: Any,
    gamma: float = DEFAULT_GAMMA,
    theta: float = DEFAULT_THETA,
    max_iter: int | None = None,
) -> TabularSolution:
    """Iterative policy evaluation (Sutton & Barto, section 4.1): the values of ``policy``.

    ``policy`` is an array of actions ``(S,)``, an array ``(S, A)`` of action
    probabilities (each row summing to 1), a dict ``state -> action`` or ``state ->
    probabilities`` (missing states take action 0), a callable ``state -> action`` (or
    probabilities), or a :class:`TabularSolution` (its policy). Sweeps
    ``V[s] = sum_a pi(a|s) sum(prob * (reward + gamma * V[next]))`` in place from ``V = 0``
    until no value changes by ``theta``. The solution's ``q`` holds the policy's action
    values and its ``policy`` the greedy policy of those (one step of policy improvement).

    ``gamma``, ``theta`` and ``max_iter`` (sweeps) work as in :func:`value_iteration`: with
    ``gamma=1``, a policy that can go on forever from a state where it earns rewards has
    no finite value there, and :class:`NotConverged` names such states.
    """
    gamma, theta, max_iter = _check_settings(gamma, theta, max_iter)
    model = tabular_model(env_or_P)
    table = _probability_table(policy, model.n_states, model.n_actions)
    out = _core.tabular_policy_evaluation(
        model, table, gamma, theta, DEFAULT_MAX_SWEEPS if max_iter is None else max_iter
    )
    if max_iter is None and not out[5]:
        raise _not_converged("policy evaluation", model, out, gamma, table)
    return _tabular_solution(env_or_P, model, out, gamma, theta, "policy_evaluation")
