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

**Solutions, one interface.** Both kinds of solution, :class:`BlackjackSolution` and
:class:`TabularSolution`, compare a policy or a value estimate with themselves the same way:
``agreement(policy, states=None, within=DEFAULT_WITHIN, exclude_ties_within=0.0)``,
``disagreements(...)`` with the same arguments, ``value_error(V, states=None)`` (a
:class:`ValueErrorSummary`), ``ties(within=DEFAULT_WITHIN, states=None)`` (``(state,
actions)`` pairs), ``optimal_actions(state, within)`` and ``margin(state)``. ``states``
defaults to the solution's ``default_states`` (Blackjack: the book's 200; otherwise every
state). Policies are read by :mod:`fastgym.policy`.

**What the values mean, at Blackjack's naturals.** A natural (ace and ten as the first two
cards) is observed as ``(21, d, 1)``, like a soft 21 reached by hitting, but under
``natural=True`` or ``sab=True`` it scores differently when sticking. ``q`` and ``v`` are,
at every observation, the values Monte Carlo estimates: the average return over every
visit to the observation (and action) under the policy, so at ``(21, d, 1)`` the natural's
and the soft 21's values weighted by how often the policy visits each (the weights are
exact: the deal distribution carried through the policy's own hits, in Rust; ``visits``).
The split stays available: ``q_natural``/``v_natural`` are a natural's values and
``q_non_natural``/``v_non_natural`` a non-natural hand's, at every observation. Under the
plain rules a natural is just 21 and all of them agree.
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
from fastgym._tabular import check_number, is_blackjack
from fastgym.error import ArgumentTypeError, InvalidArgument, NotConverged
from fastgym.policy import read_policy

__all__ = [
    "BOOK_STATES",
    "DECISION_STATES",
    "DEFAULT_WITHIN",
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
#: A policy: any form :mod:`fastgym.policy` reads (a callable, a dict, an array, a name, a
#: ``QTable``, a solution).
PolicyLike = Union[Callable[[Obs], Any], Mapping[Obs, Any], np.ndarray, str]  # noqa: UP007 (a runtime alias)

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
#: Where a natural is observed: ``(21, d, 1)`` for every dealer card ``d``.
NATURAL_STATES: tuple[Obs, ...] = tuple((21, d, 1) for d in range(1, 11))
_DECISION_SET = frozenset(DECISION_STATES)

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


#: Whether an unwrapped env is Blackjack (one test for the whole package).
_is_blackjack = is_blackjack


def _rules(env: Any, natural: bool | None, sab: bool | None) -> tuple[bool, bool]:
    """The ``(natural, sab)`` rules of ``env``, or of the keywords when ``env`` is None."""
    if env is None:
        return bool(natural), bool(sab)
    if natural is not None or sab is not None:
        raise ArgumentTypeError(
            "give either an env or the natural=/sab= keywords, not both "
            f"(the env's own rules are used; got natural={natural!r}, sab={sab!r})"
        )
    base = getattr(env, "unwrapped", env)
    if not _is_blackjack(base):
        raise ArgumentTypeError(f"natural= and sab= are Blackjack's rules, got {_env_name(base)}")
    return bool(base.natural), bool(base.sab)


def _check_obs(obs: Any) -> Obs:
    try:
        s, d, u = (operator.index(x) for x in obs)
    except (TypeError, ValueError):
        raise InvalidArgument(
            f"an observation is a (player_sum, dealer_card, usable_ace) tuple of ints, got {obs!r}"
        ) from None
    key = (s, d, u)
    if key not in _DECISION_SET:
        raise InvalidArgument(
            f"{key!r} is not a decision observation of Blackjack "
            "(hard sums 4-21 and soft sums 12-21, dealer cards 1-10, usable_ace 0 or 1)"
        )
    return key


def _policy_array(policy: Any) -> np.ndarray:
    """Any policy :mod:`fastgym.policy` reads, as Blackjack's ``(32, 11, 2, 2)`` float64
    table of action probabilities (zero off the decision observations)."""
    read = read_policy(policy, N_ACTIONS, obs_shape=OBS_SHAPE)
    table = np.zeros(OBS_SHAPE + (N_ACTIONS,))
    for obs in DECISION_STATES:
        table[obs] = read.row(obs)
    return table


def _value_getter(V: Any) -> Callable[[Obs], float]:
    if isinstance(V, BlackjackSolution):
        V = V.v
    if isinstance(V, np.ndarray):
        if V.shape == (math.prod(OBS_SHAPE),):
            V = V.reshape(OBS_SHAPE)
        if V.shape != OBS_SHAPE:
            raise InvalidArgument(f"a value array must have shape (32, 11, 2) or (704,), got {V.shape}")
        return lambda obs: float(V[obs])
    if isinstance(V, Mapping):
        return lambda obs: float(V.get(obs, 0.0))
    if callable(V):
        return lambda obs: float(V(obs))
    raise ArgumentTypeError(f"V must be a dict obs -> value, a callable or a (32, 11, 2) array, got {type(V).__name__}")


# ----------------------------------------------------------------------------- results


def _readonly(a: np.ndarray) -> np.ndarray:
    a.setflags(write=False)
    return a


def _check_within(name: str, value: Any) -> float:
    return check_number(name, value, 0.0, math.inf)


class _Comparisons:
    """The comparisons both kinds of solution make, with one meaning. A subclass says what
    its states are (``default_states``, ``_state``), how to read a policy (``_chooser``)
    and a value estimate (``_estimates``), and gives ``_q_row(state)`` and ``_v(state)``."""

    def _state(self, state: Any) -> Any:
        raise NotImplementedError

    def _q_row(self, state: Any) -> np.ndarray:
        raise NotImplementedError

    def _v(self, state: Any) -> float:
        raise NotImplementedError

    def _chooser(self, policy: Any) -> Callable[[Any], int]:
        raise NotImplementedError

    def _estimates(self, V: Any) -> Callable[[Any], float]:
        raise NotImplementedError

    @property
    def default_states(self) -> tuple:
        """The states the comparisons use when ``states`` is not given."""
        raise NotImplementedError

    def _states(self, states: Any) -> list:
        if states is None:
            return list(self.default_states)
        if isinstance(states, (str, bytes)) or not hasattr(states, "__iter__"):
            raise ArgumentTypeError(f"states must be a sequence of states, got {states!r}")
        return [self._state(s) for s in states]

    def optimal_actions(self, state: Any, within: float = DEFAULT_WITHIN) -> tuple[int, ...]:
        """The actions at ``state`` whose value is within ``within`` of the best, in order
        (for a policy evaluation: the greedy actions of its ``q``)."""
        within = _check_within("within", within)
        row = np.asarray(self._q_row(self._state(state)))
        return tuple(int(a) for a in np.flatnonzero(row >= row.max() - within))

    def margin(self, state: Any) -> float:
        """How much better the best action at ``state`` is than the next best (0 for a tie
        and for a single action); for Blackjack ``|q(stick) - q(hit)|``."""
        row = np.sort(np.asarray(self._q_row(self._state(state))))
        return float(row[-1] - row[-2]) if row.size > 1 else 0.0

    def _compared(self, policy: Any, states: Any, within: Any, exclude_ties_within: Any) -> list[tuple[Any, bool]]:
        within = _check_within("within", within)
        exclude = _check_within("exclude_ties_within", exclude_ties_within)
        choose = self._chooser(policy)
        out = []
        for s in self._states(states):
            if exclude > 0.0 and self.margin(s) < exclude:
                continue
            row = np.asarray(self._q_row(s))
            out.append((s, bool(row[choose(s)] >= row.max() - within)))
        return out

    def agreement(
        self, policy: Any, states: Any = None, within: float = DEFAULT_WITHIN, exclude_ties_within: float = 0.0
    ) -> float:
        """The share of ``states`` (default ``default_states``) where ``policy`` picks a best
        action: one whose value is within ``within`` of the best (where several actions are
        equally good, any of them agrees).

        ``policy`` is any form :mod:`fastgym.policy` reads, read for its greedy action: a
        row of action probabilities or of action values counts by its argmax, so a
        ``QTable``, a TD result's ``Q`` or another solution can be compared directly. With
        ``exclude_ties_within > 0``, states whose :meth:`margin` is below it are left out,
        so near-indifferent choices count neither way. Raises
        :class:`~fastgym.error.InvalidArgument` if no state is left.
        """
        compared = self._compared(policy, states, within, exclude_ties_within)
        if not compared:
            raise InvalidArgument(f"no states left to compare (exclude_ties_within={exclude_ties_within})")
        return sum(ok for _, ok in compared) / len(compared)

    def disagreements(
        self, policy: Any, states: Any = None, within: float = DEFAULT_WITHIN, exclude_ties_within: float = 0.0
    ) -> list:
        """The states (default ``default_states``) where ``policy`` picks an action worse
        than the best by more than ``within``, in the order of ``states``; arguments as in
        :meth:`agreement`."""
        return [s for s, ok in self._compared(policy, states, within, exclude_ties_within) if not ok]

    def value_error(self, V: Any, states: Any = None) -> ValueErrorSummary:
        """RMSE and largest absolute error of the estimate ``V`` against ``self.v`` over
        ``states`` (default ``default_states``). ``V`` is a dict ``state -> value`` (missing
        states count as 0, as in a ``defaultdict(float)``), a callable, an array indexed by
        state, or another solution."""
        get = self._estimates(V)
        kept = self._states(states)
        if not kept:
            raise InvalidArgument("no states to compare")
        errors = np.array([get(s) - self._v(s) for s in kept])
        return ValueErrorSummary(float(np.sqrt(np.mean(errors**2))), float(np.max(np.abs(errors))))

    def ties(self, within: float = DEFAULT_WITHIN, states: Any = None) -> list[tuple[Any, tuple[int, ...]]]:
        """The states (default ``default_states``) where more than one action is within
        ``within`` of the best (for two actions: whose :meth:`margin` is at most
        ``within``), as ``(state, actions)`` pairs in the order of ``states``."""
        found = [(s, self.optimal_actions(s, within)) for s in self._states(states)]
        return [pair for pair in found if len(pair[1]) > 1]


@dataclass(frozen=True, eq=False)
class BlackjackSolution(_Comparisons):
    """The exact values of a Blackjack policy (or of the optimal one).

    Attributes:
        q: ``q[obs]`` is ``array([q(stick), q(hit)])`` for every decision observation: the
            expected return of each action at ``obs``, followed by the policy, averaged
            over the policy's visits to ``obs``, which is what every-visit Monte Carlo
            estimates (see the module docstring for ``(21, d, 1)``).
        v: ``v[obs]``, the value of ``obs`` under the policy in the same sense.
        policy: ``policy[obs]``, the greedy action of ``q`` (ties go to stick, 0). For
            :func:`optimal` this is an optimal policy.
        start_value: the expected return of a whole game from the deal, naturals included.
        natural, sab: the rules solved under (``sab`` overrides ``natural``).
        q_table: ``q`` as a read-only ``(32, 11, 2, 2)`` array indexed
            ``[player_sum, dealer_card, usable_ace, action]``; zero off the decision observations.
        q_non_natural, v_non_natural: the values of a hand that is not a natural, at every
            decision observation (they differ from ``q``/``v`` only at ``(21, d, 1)``, a
            soft 21 reached by hitting).
        q_natural, v_natural: the values of a natural, at its observations ``(21, d, 1)``
            (``NATURAL_STATES``).
        visits: ``visits[obs]``, the expected visits to ``obs`` per game under the policy
            (no game visits an observation twice, so also the chance of visiting it).
        natural_visits: ``natural_visits[(21, d, 1)]``, the chance of being dealt a natural
            against ``d``; the weight of ``v_natural`` in ``v`` is ``natural_visits[obs] /
            visits[obs]``.

    The optimal policy maximises ``v_non_natural`` and ``v_natural`` (and ``v`` everywhere
    but ``(21, d, 1)``); at ``(21, d, 1)``, ``v`` mixes the two kinds of hand in proportions
    that depend on the policy, so another policy that reaches soft 21 less often by hitting
    (always sticking, say) can have a larger ``v`` there, though not a larger ``start_value``.
    """

    q: dict[Obs, np.ndarray]
    v: dict[Obs, float]
    policy: dict[Obs, int]
    start_value: float
    natural: bool
    sab: bool
    q_table: np.ndarray = field(repr=False)
    q_non_natural: dict[Obs, np.ndarray] = field(repr=False, default_factory=dict)
    v_non_natural: dict[Obs, float] = field(repr=False, default_factory=dict)
    q_natural: dict[Obs, np.ndarray] = field(repr=False, default_factory=dict)
    v_natural: dict[Obs, float] = field(repr=False, default_factory=dict)
    visits: dict[Obs, float] = field(repr=False, default_factory=dict)
    natural_visits: dict[Obs, float] = field(repr=False, default_factory=dict)

    def __repr__(self) -> str:
        return (
            f"BlackjackSolution(natural={self.natural}, sab={self.sab}, "
            f"start_value={self.start_value:.6f}, states={len(self.q)})"
        )

    @property
    def default_states(self) -> tuple[Obs, ...]:
        """``BOOK_STATES``, the 200 observations of the book's figures."""
        return BOOK_STATES

    def _state(self, state: Any) -> Obs:
        return _check_obs(state)

    def _q_row(self, state: Obs) -> np.ndarray:
        return self.q[state]

    def _v(self, state: Obs) -> float:
        return self.v[state]

    def _chooser(self, policy: Any) -> Callable[[Obs], int]:
        return read_policy(policy, N_ACTIONS, obs_shape=OBS_SHAPE, greedy=True).action

    def _estimates(self, V: Any) -> Callable[[Obs], float]:
        return _value_getter(V)


def _solution(out: tuple, natural: bool, sab: bool, probs: np.ndarray | None) -> BlackjackSolution:
    q_table, start_value, hand_q, natural_q, visits, natural_visits = out
    q_table = _readonly(q_table)

    def values(table: np.ndarray) -> np.ndarray:
        return table.max(axis=-1) if probs is None else (probs * table).sum(axis=-1)

    v_table, hand_v = values(q_table), values(hand_q)
    q = {obs: q_table[obs] for obs in DECISION_STATES}
    v = {obs: float(v_table[obs]) for obs in DECISION_STATES}
    policy = {obs: int(np.argmax(q_table[obs])) for obs in DECISION_STATES}
    q_nat = {obs: _readonly(natural_q[obs[1]].copy()) for obs in NATURAL_STATES}
    v_nat = {obs: float(row.max() if probs is None else probs[obs] @ row) for obs, row in q_nat.items()}
    return BlackjackSolution(
        q,
        v,
        policy,
        float(start_value),
        natural,
        sab,
        q_table,
        q_non_natural={obs: _readonly(hand_q[obs].copy()) for obs in DECISION_STATES},
        v_non_natural={obs: float(hand_v[obs]) for obs in DECISION_STATES},
        q_natural=q_nat,
        v_natural=v_nat,
        visits={obs: float(visits[obs]) for obs in DECISION_STATES},
        natural_visits={obs: float(natural_visits[obs[1]]) for obs in NATURAL_STATES},
    )


def _blackjack_optimal(env: Any, natural: bool | None, sab: bool | None) -> BlackjackSolution:
    natural, sab = _rules(env, natural, sab)
    return _solution(_core.blackjack_optimal(natural, sab), natural, sab, None)


def _blackjack_evaluate(env: Any, policy: Any, natural: bool | None, sab: bool | None) -> BlackjackSolution:
    natural, sab = _rules(env, natural, sab)
    probs = _policy_array(policy)
    return _solution(_core.blackjack_evaluate(natural, sab, probs), natural, sab, probs)


def _no_discount_for_blackjack(gamma: float | None, theta: float | None, max_iter: int | None) -> None:
    if gamma is not None and gamma != 1.0:
        raise InvalidArgument(f"Blackjack is solved exactly and undiscounted (gamma=1); got gamma={gamma!r}")
    if theta is not None or max_iter is not None:
        raise ArgumentTypeError("Blackjack is solved exactly, in one backward pass: theta and max_iter do not apply")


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
      ``env.unwrapped``): the exact backward pass, a :class:`BlackjackSolution` whose
      ``q``/``v`` are what Monte Carlo estimates under the optimal policy (naturals
      included, see the module docstring). Its ``natural`` and ``sab`` attributes give the
      rules; without an env, give the rules as keywords, e.g. ``optimal(sab=True)`` (both
      default to False).
    - Any env with a tabular model ``P`` (FrozenLake, Taxi, CliffWalking, fastgym's or
      Gymnasium's, or your own), a ``P`` itself or a :class:`TabularModel`:
      :func:`value_iteration` with ``gamma`` (default 1.0, the undiscounted return),
      ``theta`` and ``max_iter``, a :class:`TabularSolution`.

    Raises :class:`~fastgym.error.ArgumentTypeError` for an env that is neither.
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

    ``policy`` is any form :mod:`fastgym.policy` reads: a callable ``obs -> action`` (any
    integral or bool type) or ``obs -> probabilities``, a dict of either (observations
    missing from it take action 0), an array of actions or probabilities indexed by
    observation, ``"random"``, ``mc.StickAt(k)``, a ``QTable`` (its greedy policy) or a
    solution.

    For Blackjack, actions are 0 (stick) and 1 (hit), only the decision observations are
    asked for, and the rules come from ``env`` or the keywords, as in :func:`optimal`;
    ``q``/``v`` are what every-visit Monte Carlo estimates under the policy.

    For an env with a tabular model ``P``, this is :func:`policy_evaluation` (``gamma`` 1.0
    unless given).
    """
    if policy is None:
        raise ArgumentTypeError("evaluate() needs a policy: evaluate(env, policy) or evaluate(policy=..., sab=...)")
    if env is None or _is_blackjack(getattr(env, "unwrapped", env)):
        _no_discount_for_blackjack(gamma, theta, max_iter)
        return _blackjack_evaluate(env, policy, natural, sab)
    _no_rules(natural, sab)
    return policy_evaluation(env, policy, **_settings(gamma, theta, max_iter))


def _no_rules(natural: bool | None, sab: bool | None) -> None:
    if natural is not None or sab is not None:
        raise ArgumentTypeError("natural= and sab= are Blackjack's rules; this env is not Blackjack")


def _settings(gamma: float | None, theta: float | None, max_iter: int | None) -> dict:
    return dict(
        gamma=DEFAULT_GAMMA if gamma is None else gamma,
        theta=DEFAULT_THETA if theta is None else theta,
        max_iter=max_iter,
    )


# ----------------------------------------------------------------------------- any finite MDP


def _base(env_or_P: Any) -> Any:
    return getattr(env_or_P, "unwrapped", env_or_P)


def _model(P: Any) -> TabularModel:
    """The core's checked model of ``P``, its complaints as fastgym's argument errors."""
    try:
        return TabularModel(P)
    except TypeError as exc:
        raise ArgumentTypeError(str(exc)) from None
    except ValueError as exc:
        raise InvalidArgument(str(exc)) from None


def tabular_model(env_or_P: Any) -> TabularModel:
    """The checked tabular model of an env with ``P``, of a ``P`` itself (Gymnasium's
    ``P[s][a] = [(prob, next_state, reward, terminated), ...]``, dicts or lists), or a
    :class:`TabularModel` as it is.

    Raises :class:`~fastgym.error.ArgumentTypeError` (a ``TypeError``) if there is no
    model, :class:`~fastgym.error.InvalidArgument` (a ``ValueError``) naming the entry if the model
    is wrong: probabilities negative, not finite or not summing to 1, next states that are
    not states, rewards that are not finite; or if it disagrees with the env's spaces.
    """
    if isinstance(env_or_P, TabularModel):
        return env_or_P
    base = _base(env_or_P)
    if isinstance(base, (Mapping, list, tuple)):
        return _model(base)
    P = getattr(base, "P", None)
    if P is None:
        raise ArgumentTypeError(
            "fastgym.dp solves Blackjack and finite envs with a tabular model P "
            "(P[s][a] = [(prob, next_state, reward, terminated), ...]); "
            f"{_env_name(base)} has no P"
        )
    model = _model(P)
    for space, n, what in (
        (getattr(base, "observation_space", None), model.n_states, "states"),
        (getattr(base, "action_space", None), model.n_actions, "actions"),
    ):
        space_n = getattr(space, "n", None)
        if space_n is not None and int(space_n) != n:
            raise InvalidArgument(f"{_env_name(base)}'s P has {n} {what} but its space has {int(space_n)}")
    return model


def _initial_distribution(env_or_P: Any, n_states: int) -> np.ndarray | None:
    mu = getattr(_base(env_or_P), "initial_state_distrib", None)
    if mu is None:
        return None
    mu = np.asarray(mu, dtype=np.float64)
    return mu if mu.shape == (n_states,) else None


def _check_settings(gamma: Any, theta: Any, max_iter: Any) -> tuple[float, float, int | None]:
    gamma = check_number("gamma", gamma, 0.0, 1.0)
    theta = check_number("theta", theta, 0.0, math.inf)
    if max_iter is not None:
        if isinstance(max_iter, bool) or not isinstance(max_iter, numbers.Integral) or max_iter < 0:
            raise InvalidArgument(f"max_iter must be a whole number >= 0 or None, got {max_iter!r}")
        max_iter = int(max_iter)
    return gamma, theta, max_iter


def _probability_table(policy: Any, n_states: int, n_actions: int) -> np.ndarray:
    """Any policy :mod:`fastgym.policy` reads as an ``(S, A)`` float64 table of action
    probabilities."""
    return read_policy(policy, n_actions, obs_shape=(n_states,)).rows(range(n_states))


def _values(V: Any, n_states: int) -> np.ndarray:
    if isinstance(V, TabularSolution):
        V = V.v
    if isinstance(V, (np.ndarray, list, tuple)):
        array = np.asarray(V, dtype=np.float64)
        if array.shape != (n_states,):
            raise InvalidArgument(f"a value array must have shape ({n_states},), got {array.shape}")
        return array
    if isinstance(V, Mapping):
        return np.array([float(V.get(s, 0.0)) for s in range(n_states)])
    if callable(V):
        return np.array([float(V(s)) for s in range(n_states)])
    raise ArgumentTypeError(f"V must be an array, a dict state -> value or a callable, got {type(V).__name__}")


@dataclass(frozen=True, eq=False)
class TabularSolution(_Comparisons):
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

    @property
    def default_states(self) -> tuple[int, ...]:
        """Every state, ``0`` to ``n_states - 1``."""
        return tuple(range(self.n_states))

    def _state(self, state: Any) -> int:
        try:
            s = operator.index(state)
        except TypeError:
            raise ArgumentTypeError(f"a state is an int 0 to {self.n_states - 1}, got {state!r}") from None
        if not 0 <= s < self.n_states:
            raise InvalidArgument(f"{s} is not a state: expected 0 to {self.n_states - 1}")
        return s

    def _q_row(self, state: int) -> np.ndarray:
        return self.q[state]

    def _v(self, state: int) -> float:
        return float(self.v[state])

    def _chooser(self, policy: Any) -> Callable[[int], int]:
        return read_policy(policy, self.n_actions, obs_shape=(self.n_states,), greedy=True).action

    def _estimates(self, V: Any) -> Callable[[int], float]:
        values = _values(V, self.n_states)
        return lambda s: float(values[s])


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
