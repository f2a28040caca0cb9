"""Experiments: algorithms x hyperparameters x seeds, on every core, resumable.

An experiment is a grid. Every combination of an algorithm, its hyperparameters and a seed is
one *unit*; a unit plays ``episodes`` episodes and records a learning curve at checkpoints,
measured against the exact solution from :mod:`fastgym.dp`::

    from fastgym import experiment as ex

    config = ex.ExperimentConfig(
        algorithms=["constant_alpha", "exploring_starts"],
        params={"alpha": [0.01, 0.001]},       # constant_alpha's step size (ES averages)
        seeds=range(10),
        episodes=1_000_000,
        checkpoints=20,
    )
    table = ex.run_experiment(config, "results/exp1")      # a pandas DataFrame
    ex.plot_experiment(table, metric="agreement").savefig("agreement.png")

The algorithms (:data:`ALGORITHMS`): the control methods of :mod:`fastgym.mc`, on
Blackjack-v1 only: ``constant_alpha`` (the lecture's every-visit constant-alpha control),
``exploring_starts`` (Monte Carlo ES), ``on_policy`` (first-visit epsilon-soft control) and
``off_policy`` (weighted importance-sampling control); and the TD control methods of
:mod:`fastgym.td`, ``sarsa``, ``q_learning`` and ``expected_sarsa`` (hyperparameters
``alpha``, ``gamma``, ``epsilon``, ``initial_value``), on Blackjack-v1 and on any env with a
tabular model: FrozenLake-v1, FrozenLake8x8-v1, CliffWalking-v1, Taxi-v4 (``env=``). (TD(0)
is prediction, with no policy to compare, so it is not among them.) Or from the command line::

    fastgym experiment --algorithms constant_alpha,exploring_starts --alpha 0.01,0.001 \\
        --seeds 0-9 --episodes 1e6 --checkpoints 20 --out results/exp1
    fastgym experiment --env CliffWalking-v1 --algorithms sarsa,q_learning --alpha 0.5 \\
        --epsilon 0.1 --seeds 0-4 --episodes 500 --checkpoints 10 --out results/cliff

The exact reference: on Blackjack, the exact solution of :func:`fastgym.dp.optimal`
(undiscounted); on a tabular env, :func:`fastgym.dp.value_iteration` with the unit's
``gamma``. Neither knows the env's time limit (see :func:`fastgym.dp.value_iteration`).

The table is tidy: one row per (unit, checkpoint), with the columns

==================  ===================================================================
``algorithm``       the algorithm's name (a key of :data:`ALGORITHMS`)
``label``           algorithm and the hyperparameters the grid varies, e.g.
                    ``constant_alpha(alpha=0.01)``:
                    the curves to compare (seeds are the runs behind one curve)
one column each     the hyperparameters of the grid (``alpha``, ``epsilon``, ...); empty
                    (NaN) where an algorithm does not take that hyperparameter
``seed``            the unit's seed (env and agent, see :mod:`fastgym.mc`)
``episodes``        episodes played at the checkpoint
``wall_time``       seconds of learning up to the checkpoint (measuring is not counted)
``agreement``       share of the states where the greedy policy of Q picks an exact
                    optimal action: on Blackjack the 200 states of Sutton & Barto's
                    Figure 5.2; on a tabular env the states the agent acts in (the
                    start states and those non-terminal transitions reach), where any of
                    several equally good actions agrees (``argmax`` ties go to the
                    lowest action)
``agreement_no_ties``  the same without the near ties, states whose best two actions'
                    exact values differ by less than ``ties_within``
``value_rmse``      RMSE of ``max_a Q(s, a)`` against the exact optimal values ``v*(s)``
                    over those states (unvisited states count as 0, or ``initial_value``)
``value_max_error`` the largest absolute error of the same
``greedy_return``   the exact expected return of an episode under the greedy policy of Q
                    (``dp.evaluate(env, policy).start_value``), from the env's start
                    distribution. Blackjack: naturals included; states Q never saw stick,
                    but sums below 12 hit (see :func:`greedy_policy`). Tabular, with
                    ``gamma=1``: ``-inf`` if the policy can fall into a loop that never
                    ends the episode while paying penalties (the early greedy policies on
                    CliffWalking and Taxi walk into a wall for ever); a mean over seeds
                    is then ``-inf`` too
``online_return``   the mean (undiscounted) return per episode of the episodes since the
                    previous checkpoint, as the agent played them, exploration included
                    (TD algorithms; NaN for the Monte Carlo ones, which do not report it)
``optimal_return``  the exact return of the optimal policy, the ceiling of ``greedy_return``
==================  ===================================================================

Files in the output folder:

- ``config.json``: the configuration, the list of units and the exact optimal return (a
  dict by ``gamma`` when the units' discounts give different ones);
- ``units/<unit>.csv``: the learning curve of one unit, written atomically (to a temporary
  file, then renamed) when the unit finishes;
- ``results.csv``: all units' rows, rewritten at the end of every run.

An interrupted run loses only the units that were running: run it again with
``resume=True`` (``--resume``) and the units whose file exists are read back, not run again.
The grid may grow on resume (more seeds, more values); what every unit's curve depends on
(``episodes``, ``checkpoints``, the env, ...) must stay the same.

On a Ray cluster (the extra ``experiments-ray``), the same grid runs as Ray tasks:
``run_experiment(config, out, backend="ray", address="HOST:PORT")`` (``fastgym experiment
--backend ray --address HOST:PORT``; no address starts a local Ray instance for the run). Each
task runs a batch of units (``batch``, by default about four tasks per CPU of the cluster, so
that a grid of many short runs does not pay Ray's per-task cost per run) and returns their rows
to the driver, which writes the same unit files as the local backend: the workers need no
shared file system, the two backends' folders are interchangeable (``resume`` works across
them), and the tables are equal value for value, ``wall_time`` aside. A task whose worker
process dies is run again by Ray (up to :data:`RAY_MAX_RETRIES` times); as its units are
written only when it returns, no row is lost or written twice. A driver that dies loses the
units in flight: ``resume=True`` runs only the missing ones.

Checkpoints are the same for every algorithm, so that all curves share their x values
(:meth:`ExperimentConfig.checkpoint_episodes`). An algorithm with ``on_chunk`` (constant-alpha
control, see :func:`fastgym.mc.every_visit_mc_control`, and the TD algorithms) plays one run
and reports progress in chunks of about a hundredth of it (:func:`chunk_size`): each
checkpoint is moved up to the next chunk boundary, so ``episodes`` may be a little above the
requested point and at most about a hundred distinct checkpoints are recorded. Checkpoints
before the first boundary (log spacing), and every checkpoint of an algorithm without
``on_chunk``, are runs afresh of that many episodes with the same seed: the same episodes a
longer run begins with, as each run is reproducible, at the cost of playing them again; their
``wall_time`` is the time of that run.
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import inspect
import itertools
import json
import numbers
import os
import re
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

import numpy as np

from fastgym.error import FastgymError

if TYPE_CHECKING:
    from fastgym import dp

__all__ = [
    "ALGORITHMS",
    "METRICS",
    "Algorithm",
    "AlgorithmUnavailable",
    "ExperimentConfig",
    "Unit",
    "available_algorithms",
    "chunk_size",
    "greedy_policy",
    "load_results",
    "plan",
    "plot_experiment",
    "run_experiment",
    "run_unit",
]

#: The metric columns of the table, and what each measures (see the module docstring).
METRICS: dict[str, str] = {
    "agreement": "policy agreement with the exact optimum",
    "agreement_no_ties": "policy agreement with the exact optimum, near ties left out",
    "value_rmse": "RMSE of max_a Q against the exact optimal values",
    "value_max_error": "largest error of max_a Q against the exact optimal values",
    "greedy_return": "exact expected return of the greedy policy",
    "online_return": "mean return per episode while learning",
}
_ROW_COLUMNS = ("episodes", "wall_time", *METRICS, "optimal_return")


class AlgorithmUnavailable(FastgymError, RuntimeError):
    """An algorithm of :data:`ALGORITHMS` whose function this build of fastgym.mc lacks."""


# ------------------------------------------------------------------------------ algorithms


@dataclasses.dataclass(frozen=True)
class Algorithm:
    """A control algorithm of :mod:`fastgym.mc` or :mod:`fastgym.td` as the experiments run it.

    ``function`` names the function in ``fastgym.<module>``, called as
    ``function(env, episodes, seed=seed, **params)`` (plus ``on_chunk=`` where it has it) and
    returning a :class:`fastgym.mc.QTable` (Monte Carlo) or a
    :class:`fastgym.td.TDControlResult` (TD, whose ``returns`` give ``online_return``).
    ``params`` are the hyperparameters a grid may vary, with their defaults; ``fixed`` are
    keywords always passed. ``blackjack_only``: the algorithm runs on Blackjack only.
    """

    name: str
    function: str
    params: Mapping[str, Any]
    description: str
    fixed: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    module: str = "mc"
    blackjack_only: bool = True

    def resolve(self) -> Callable[..., Any]:
        """The function in ``fastgym.<module>``; :class:`AlgorithmUnavailable` if it is missing."""
        import importlib

        fn = getattr(importlib.import_module(f"fastgym.{self.module}"), self.function, None)
        if fn is None:
            raise AlgorithmUnavailable(
                f"algorithm {self.name!r} needs fastgym.{self.module}.{self.function}, which this build of "
                f"fastgym does not have (available: {', '.join(available_algorithms())})"
            )
        return fn

    @property
    def available(self) -> bool:
        try:
            self.resolve()
        except AlgorithmUnavailable:
            return False
        return True


#: The hyperparameters of the TD control algorithms and their defaults (those of fastgym.td).
_TD_PARAMS = {"alpha": 0.1, "gamma": 1.0, "epsilon": 0.1, "initial_value": 0.0}

#: The algorithms by name. Each takes the hyperparameters listed, with these defaults; any
#: other keyword of its function can be varied as ``"<algorithm>.<keyword>"`` (e.g.
#: ``"exploring_starts.alpha"`` for a constant step size instead of sample averages).
ALGORITHMS: dict[str, Algorithm] = {
    a.name: a
    for a in (
        Algorithm(
            "constant_alpha",
            "every_visit_mc_control",
            {"alpha": 0.01, "gamma": 1.0, "epsilon": 1.0, "epsilon_decay": 0.99999, "epsilon_min": 0.05},
            "the lecture's every-visit constant-alpha MC control, epsilon-greedy with decay",
        ),
        Algorithm(
            "exploring_starts",
            "exploring_starts_mc_control",
            {"gamma": 1.0, "first_visit": True, "initial_value": 0.0},
            "Monte Carlo ES: exploring starts, greedy episodes, sample averages (Figure 5.2)",
        ),
        Algorithm(
            "on_policy",
            "on_policy_mc_control",
            {"epsilon": 0.1, "gamma": 1.0, "first_visit": True, "initial_value": 0.0},
            "on-policy first-visit MC control of an epsilon-soft policy, sample averages (section 5.4)",
        ),
        Algorithm(
            "off_policy",
            "off_policy_mc_control",
            {"epsilon": 0.1, "gamma": 1.0, "weighted": True, "first_visit": False, "initial_value": 0.0},
            "off-policy MC control by weighted importance sampling, epsilon-greedy behaviour (section 5.7)",
        ),
        *(
            Algorithm(name, name, dict(_TD_PARAMS), description, module="td", blackjack_only=False)
            for name, description in (
                ("sarsa", "SARSA, on-policy TD control, fixed epsilon-greedy (section 6.4)"),
                ("q_learning", "Q-learning, off-policy TD control, fixed epsilon-greedy behaviour (section 6.5)"),
                ("expected_sarsa", "Expected SARSA, TD control on the expectation over the next action (section 6.6)"),
            )
        ),
    )
}

#: Keywords of the algorithms' functions that an experiment sets itself.
_RESERVED = frozenset({"env", "num_of_episodes", "seed", "on_chunk", "progress", "episode_generator"})


def available_algorithms() -> list[str]:
    """The names in :data:`ALGORITHMS` that this build of fastgym can run."""
    return [name for name, algo in ALGORITHMS.items() if algo.available]


def _algorithm(name: str) -> Algorithm:
    if name not in ALGORITHMS:
        raise ValueError(f"unknown algorithm {name!r}: expected one of {', '.join(ALGORITHMS)}")
    return ALGORITHMS[name]


# ------------------------------------------------------------------------------ configuration


@dataclasses.dataclass
class ExperimentConfig:
    """What to run. Every field is saved in ``config.json``.

    Attributes:
        algorithms: names from :data:`ALGORITHMS`.
        params: hyperparameter name -> the values to try. Each algorithm gets the product of
            the values of the hyperparameters it takes (others keep its defaults); a name no
            chosen algorithm takes is an error. ``"<algorithm>.<keyword>"`` varies a keyword
            of that algorithm's function only, e.g. ``{"exploring_starts.alpha": [0.01]}``.
            Values are numbers, strings, booleans or None.
        seeds: the seeds; every (algorithm, hyperparameters) runs once per seed.
        episodes: episodes per unit.
        checkpoints: how many points of each learning curve to record.
        spacing: ``"linear"`` (evenly spaced checkpoints) or ``"log"`` (evenly spaced in log
            scale, from ``episodes / 1000``).
        env: the env id: Blackjack-v1 (every algorithm), or an env with a tabular model ``P``
            (FrozenLake-v1, FrozenLake8x8-v1, CliffWalking-v1, Taxi-v4: the TD algorithms).
        env_kwargs: keywords for ``fastgym.make`` (e.g. ``{"sab": False, "natural": True}``,
            ``{"is_slippery": False}``).
        ties_within: states where the exact values of the best two actions differ by less
            than this are near ties, left out of ``agreement_no_ties``.
    """

    algorithms: Sequence[str] = ("constant_alpha",)
    params: Mapping[str, Sequence[Any]] = dataclasses.field(default_factory=dict)
    seeds: Sequence[int] = (0,)
    episodes: int = 1_000_000
    checkpoints: int = 20
    spacing: str = "linear"
    env: str = "Blackjack-v1"
    env_kwargs: Mapping[str, Any] = dataclasses.field(default_factory=dict)
    ties_within: float = 0.01

    def __post_init__(self) -> None:
        self.algorithms = [str(a) for a in self.algorithms]
        if not self.algorithms:
            raise ValueError("algorithms must name at least one algorithm")
        for name in self.algorithms:
            _algorithm(name)
        if len(set(self.algorithms)) != len(self.algorithms):
            raise ValueError(f"algorithms must be distinct, got {self.algorithms}")
        self.params = {str(k): _values(k, v) for k, v in dict(self.params).items()}
        taken = {p for name in self.algorithms for p in ALGORITHMS[name].params}
        for key in self.params:
            algo_name, dot, param = key.rpartition(".")
            if dot:
                if algo_name not in self.algorithms:
                    raise ValueError(
                        f"hyperparameter {key!r} names the algorithm {algo_name!r}, which is not among "
                        f"the chosen ones ({', '.join(self.algorithms)})"
                    )
                _check_keyword(ALGORITHMS[algo_name], param, key)
            elif key not in taken:
                raise ValueError(
                    f"no chosen algorithm takes the hyperparameter {key!r} "
                    f"(they take: {', '.join(sorted(taken)) or 'none'}; for another keyword of one "
                    f"algorithm's function write '<algorithm>.{key}')"
                )
        self.seeds = [_seed(s) for s in self.seeds]
        if not self.seeds:
            raise ValueError("seeds must hold at least one seed")
        if len(set(self.seeds)) != len(self.seeds):
            raise ValueError(f"seeds must be distinct, got {self.seeds}")
        if isinstance(self.episodes, float) and cast(float, self.episodes).is_integer():  # episodes=1e6
            self.episodes = int(self.episodes)
        if isinstance(self.episodes, bool) or not isinstance(self.episodes, numbers.Integral) or self.episodes < 1:
            raise ValueError(f"episodes must be a positive int, got {self.episodes!r}")
        self.episodes = int(self.episodes)
        if (
            isinstance(self.checkpoints, bool)
            or not isinstance(self.checkpoints, numbers.Integral)
            or self.checkpoints < 1
        ):
            raise ValueError(f"checkpoints must be a positive int, got {self.checkpoints!r}")
        self.checkpoints = int(self.checkpoints)
        if self.spacing not in ("linear", "log"):
            raise ValueError(f"spacing must be 'linear' or 'log', got {self.spacing!r}")
        self.env = str(self.env)
        self.env_kwargs = dict(self.env_kwargs)
        self.ties_within = float(self.ties_within)
        from fastgym import registration

        registration.spec(self.env)  # an unknown id is that, with the nearest one suggested
        if not _is_blackjack_id(self.env):
            only = [name for name in self.algorithms if ALGORITHMS[name].blackjack_only]
            if only:
                raise ValueError(
                    f"{', '.join(only)} run on Blackjack-v1 only, not {self.env}; the algorithms for "
                    f"other envs are {', '.join(n for n, a in ALGORITHMS.items() if not a.blackjack_only)}"
                )

    def checkpoint_episodes(self) -> list[int]:
        """The episode counts at which every unit's learning curve is recorded, the same for
        every algorithm: evenly spaced (or log-spaced) points, each at or after its place
        rounded up to the next boundary of the chunks in which the algorithms report progress
        (:func:`chunk_size`), except the points before the first boundary, kept as they are."""
        n, k = self.episodes, self.checkpoints
        if self.spacing == "linear":
            points = [round(n * (i + 1) / k) for i in range(k)]
        else:
            low = max(1.0, n / 1000.0)
            points = [round(x) for x in np.geomspace(low, n, k)] if k > 1 else [n]
        chunk = chunk_size(n)
        aligned = {p if p < chunk else -(-p // chunk) * chunk for p in (max(1, min(n, int(p))) for p in points)}
        return sorted({min(n, p) for p in aligned} | {n})

    def units(self) -> list[Unit]:
        """Every unit of the grid, in a fixed order (algorithm, hyperparameters, seed)."""
        out = []
        for name in self.algorithms:
            grid = self._grid(name)
            for combo in itertools.product(*grid.values()):
                params = dict(ALGORITHMS[name].params)
                params.update(zip(grid, combo))
                for seed in self.seeds:
                    out.append(Unit(name, tuple(params.items()), seed))
        return out

    def _grid(self, name: str) -> dict[str, Sequence[Any]]:
        """The values each varied keyword of algorithm ``name`` takes: its hyperparameters
        named plainly in ``params``, then its own ``"<name>.<keyword>"`` entries."""
        grid = {k: self.params[k] for k in ALGORITHMS[name].params if k in self.params}
        for key, values in self.params.items():
            algo_name, dot, param = key.rpartition(".")
            if dot and algo_name == name:
                grid[param] = values
        return grid

    def varied(self) -> set[str]:
        """The keywords some algorithm varies (what the labels show)."""
        return {key.rpartition(".")[2] for key in self.params}

    def to_json(self) -> dict[str, Any]:
        return {
            "algorithms": list(self.algorithms),
            "params": {k: list(v) for k, v in self.params.items()},
            "seeds": list(self.seeds),
            "episodes": self.episodes,
            "checkpoints": self.checkpoints,
            "spacing": self.spacing,
            "env": self.env,
            "env_kwargs": dict(self.env_kwargs),
            "ties_within": self.ties_within,
        }

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> ExperimentConfig:
        fields = {f.name for f in dataclasses.fields(cls)}
        return cls(**{k: v for k, v in data.items() if k in fields})

    def _curve_settings(self) -> dict[str, Any]:
        """What every unit's curve depends on besides its own algorithm, params and seed."""
        data = self.to_json()
        return {k: data[k] for k in ("episodes", "checkpoints", "spacing", "env", "env_kwargs", "ties_within")}


def chunk_size(episodes: int) -> int:
    """Episodes per chunk of a run of ``episodes`` that reports progress (``on_chunk``): about a
    hundredth of it, as :mod:`fastgym.mc` and :mod:`fastgym.td` chunk their native runs. A
    checkpoint that is not a chunk boundary is recorded by a run afresh (see :func:`run_unit`)."""
    return max(1, min(1 << 18, episodes // 100 or 1))


def _is_blackjack_id(env_id: str) -> bool:
    return env_id.split("/")[-1].split("-")[0] == "Blackjack"


def _check_keyword(algo: Algorithm, param: str, key: str) -> None:
    if param in _RESERVED:
        raise ValueError(f"{key!r}: the experiment sets {param!r} itself")
    if param in algo.params:
        return
    try:
        fn = algo.resolve()
    except AlgorithmUnavailable:
        return  # the run will say so
    names = inspect.signature(fn).parameters
    if param not in names:
        keywords = ", ".join(n for n in names if n not in _RESERVED)
        raise ValueError(
            f"{key!r}: fastgym.{algo.module}.{algo.function} has no keyword {param!r} (it takes {keywords})"
        )


def _values(key: str, values: Any) -> list[Any]:
    if isinstance(values, (str, bytes)) or not isinstance(values, Iterable):
        values = [values]
    out = []
    for v in values:
        if isinstance(v, np.generic):
            v = v.item()
        if not isinstance(v, (bool, int, float, str)) and v is not None:
            raise TypeError(f"values of {key!r} must be numbers or strings, got {v!r}")
        out.append(v)
    if not out:
        raise ValueError(f"params[{key!r}] must hold at least one value")
    if len(set(map(repr, out))) != len(out):
        raise ValueError(f"values of {key!r} must be distinct, got {out}")
    return out


def _fmt(value: Any) -> str:
    if isinstance(value, float):
        return f"{value:g}"
    return repr(value) if isinstance(value, str) else str(value)


def _seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"a seed must be a non-negative int, got {seed!r}")
    return int(seed)


@dataclasses.dataclass(frozen=True)
class Unit:
    """One run: an algorithm with all its hyperparameters, and a seed."""

    algorithm: str
    params: tuple[tuple[str, Any], ...]
    seed: int

    def label(self, shown: Iterable[str] | None = None) -> str:
        """``algorithm(p=v, ...)`` with the hyperparameters named in ``shown`` (default: all),
        e.g. ``constant_alpha(alpha=0.01)``."""
        shown = None if shown is None else set(shown)
        inner = ", ".join(f"{k}={_fmt(v)}" for k, v in self.params if shown is None or k in shown)
        return f"{self.algorithm}({inner})" if inner else self.algorithm

    @property
    def key(self) -> str:
        """The file name of the unit's results (without ``.csv``): readable and unique."""
        parts = [self.algorithm] + [f"{k}={v!r}" for k, v in self.params] + [f"seed={self.seed}"]
        return re.sub(r"[^A-Za-z0-9_.=+-]", "_", "__".join(parts))


# ------------------------------------------------------------------------------ one unit


def greedy_policy(Q: Any) -> dict:
    """The greedy policy of ``Q`` over every decision state of Blackjack. A state Q never
    saw sticks (``argmax`` of a row of zeros), except that a sum below 12 hits, as the book's
    player does automatically: exploring starts begin at sums 12-21 only and never see them."""
    from fastgym import dp

    policy = Q.greedy_policy()
    for obs in dp.DECISION_STATES:
        if obs not in policy:
            policy[obs] = dp.HIT if obs[0] < 12 else dp.STICK
    return policy


class _Judge:
    """Measures a Blackjack Q table against the exact solution (undiscounted, whatever the
    unit's gamma: Blackjack is solved exactly with gamma=1)."""

    def __init__(self, env: Any, ties_within: float):
        from fastgym import dp

        self.dp = dp
        self.env = env
        self.best = cast("dp.BlackjackSolution", dp.optimal(env))  # _judge checked it is Blackjack
        self.ties_within = ties_within

    @property
    def optimal_return(self) -> float:
        return self.best.start_value

    def __call__(self, Q: Any) -> dict[str, float]:
        policy = greedy_policy(Q)
        error = self.best.value_error(Q.state_values())
        return {
            "agreement": self.best.agreement(policy),
            "agreement_no_ties": self.best.agreement(policy, exclude_ties_within=self.ties_within),
            "value_rmse": error.rmse,
            "value_max_error": error.max_abs_error,
            "greedy_return": cast("dp.BlackjackSolution", self.dp.evaluate(self.env, policy)).start_value,
            "optimal_return": self.best.start_value,
        }


class _TabularJudge:
    """Measures a dense ``Q[s, a]`` against value iteration with the unit's ``gamma``.

    The states compared are those the agent acts in: the states of the initial
    distribution and every state a non-terminal transition can lead to from them, by any
    action (so FrozenLake's holes and goal, entered only by ending the episode, and
    CliffWalking's cliff cells, never occupied, are left out). A best action counts
    whichever of several equally good ones the greedy policy picks (``dp``'s default
    tolerance of 1e-6).
    """

    def __init__(self, env: Any, ties_within: float, gamma: float):
        from fastgym import dp

        self.dp = dp
        self.env = env
        self.gamma = float(gamma)
        self.best = dp.value_iteration(env, gamma=self.gamma)
        self.model = dp.tabular_model(env)
        base = env.unwrapped
        self.P = base.P
        self.n_states, self.n_actions = self.model.n_states, self.model.n_actions
        self.mu = np.asarray(base.initial_state_distrib, dtype=np.float64)
        # successors[s][a]: the states a non-terminal transition of (s, a) can lead to
        self.successors = [
            [
                sorted({int(nxt) for p, nxt, _r, done in self.P[s][a] if p > 0 and not done})
                for a in range(self.n_actions)
            ]
            for s in range(self.n_states)
        ]
        self.states = np.flatnonzero(self._reachable(None))
        self.clear = [int(s) for s in self.states if self.best.margin(int(s)) >= ties_within]

    @property
    def optimal_return(self) -> float | None:
        return self.best.start_value

    def _reachable(self, policy: np.ndarray | None) -> np.ndarray:
        """The states reachable from the start by ``policy`` (by any action if None)."""
        seen = self.mu > 0
        stack = [int(s) for s in np.flatnonzero(seen)]
        while stack:
            s = stack.pop()
            actions = range(self.n_actions) if policy is None else (int(policy[s]),)
            for a in actions:
                for t in self.successors[s][a]:
                    if not seen[t]:
                        seen[t] = True
                        stack.append(t)
        return seen

    def greedy_return(self, policy: np.ndarray) -> float:
        """The exact expected return of ``policy`` from the initial distribution
        (``dp.policy_evaluation(...).start_value``). With ``gamma=1`` a policy that, from
        the start, can reach states where it never ends an episode has no finite value
        if it earns rewards there: ``-inf`` when they are all penalties (a greedy policy
        walking into a wall for ever on CliffWalking or Taxi), ``+inf`` when all gains,
        NaN when mixed. States the policy never reaches do not change the value: there
        the optimal actions are evaluated instead, so that the evaluation converges."""
        dp = self.dp
        if self.gamma < 1.0:
            return float(dp.policy_evaluation(self.env, policy, gamma=self.gamma).start_value)
        reach = self._reachable(policy)
        mixed = np.where(reach, policy, self.best.policy).astype(np.int64)
        table = np.zeros((self.n_states, self.n_actions))
        table[np.arange(self.n_states), mixed] = 1.0
        from fastgym import _core

        stuck = [s for s in _core.tabular_never_ending_states(self.model, table) if reach[s]]
        rewards = [float(r) for s in stuck for p, _n, r, _d in self.P[s][int(mixed[s])] if p > 0]
        if any(r != 0.0 for r in rewards):
            if all(r <= 0.0 for r in rewards):
                return -np.inf
            return np.inf if all(r >= 0.0 for r in rewards) else np.nan
        try:
            return float(dp.policy_evaluation(self.env, mixed, gamma=self.gamma).start_value)
        except dp.NotConverged:
            return np.nan

    def __call__(self, Q: Any) -> dict[str, float | None]:
        Q = np.asarray(Q, dtype=np.float64)
        policy = np.argmax(Q, axis=1)
        error = self.best.value_error(Q.max(axis=1), self.states)
        return {
            "agreement": self.best.agreement(policy, self.states),
            "agreement_no_ties": self.best.agreement(policy, self.clear) if self.clear else np.nan,
            "value_rmse": error.rmse,
            "value_max_error": error.max_abs_error,
            "greedy_return": self.greedy_return(policy),
            "optimal_return": self.best.start_value,
        }


def _judge(env: Any, ties_within: float, gamma: float) -> _Judge | _TabularJudge:
    """The judge for ``env``: Blackjack's exact solution, or value iteration with ``gamma``."""
    from fastgym import dp

    if dp._is_blackjack(env.unwrapped):
        return _Judge(env, ties_within)
    return _TabularJudge(env, ties_within, gamma)


def _split(result: Any) -> tuple[Any, np.ndarray | None]:
    """``(Q, returns)`` of what an algorithm returned: a TD result carries the returns of
    its episodes, a Monte Carlo ``QTable`` does not."""
    returns = getattr(result, "returns", None)
    if returns is not None and hasattr(result, "Q"):
        return result.Q, np.asarray(returns, dtype=np.float64)
    return result, None


def run_unit(unit: Unit, config: ExperimentConfig) -> list[dict[str, Any]]:
    """Runs one unit and returns its learning curve: one dict per checkpoint with the
    columns ``episodes``, ``wall_time``, the :data:`METRICS` and ``optimal_return``."""
    import fastgym

    algo = _algorithm(unit.algorithm)
    fn = algo.resolve()
    params = {**dict(unit.params), **dict(algo.fixed)}
    targets = config.checkpoint_episodes()
    env = fastgym.make(config.env, **config.env_kwargs)
    judge = _judge(env, config.ties_within, float(params.get("gamma", 1.0)))
    rows: list[dict[str, Any]] = []

    def afresh(n: int) -> tuple[dict[str, Any], np.ndarray | None]:
        """A run of ``n`` episodes from the start: the same episodes a longer run begins with."""
        start = time.perf_counter()
        Q, returns = _split(fn(fastgym.make(config.env, **config.env_kwargs), n, seed=unit.seed, **params))
        return {"episodes": n, "wall_time": time.perf_counter() - start, **judge(Q)}, returns

    if "on_chunk" not in inspect.signature(fn).parameters:
        runs = [afresh(n) for n in targets]
        return _with_online_returns([row for row, _ in runs], runs[-1][1])

    pending = list(targets)
    missed: list[int] = []  # checkpoints between chunk boundaries: run afresh below
    measuring = [0.0]
    start = time.perf_counter()

    def on_chunk(done: int, Q: Any) -> None:
        while pending and pending[0] < done:
            missed.append(pending.pop(0))
        if not pending or done != pending[0]:
            return
        t0 = time.perf_counter()
        pending.pop(0)
        rows.append({"episodes": int(done), "wall_time": t0 - start - measuring[0], **judge(Q)})
        measuring[0] += time.perf_counter() - t0

    Q, returns = _split(fn(env, config.episodes, seed=unit.seed, on_chunk=on_chunk, **params))
    if not rows or rows[-1]["episodes"] != config.episodes:
        rows.append({"episodes": config.episodes, "wall_time": time.perf_counter() - start - measuring[0], **judge(Q)})
    # Checkpoints that are not chunk boundaries (those before the first one, with log spacing) are
    # recorded by runs afresh, so that every algorithm's curve has exactly the same x values.
    if missed:
        rows = sorted(rows + [afresh(n)[0] for n in missed], key=lambda row: row["episodes"])
    return _with_online_returns(rows, returns)


def _with_online_returns(rows: list[dict[str, Any]], returns: np.ndarray | None) -> list[dict[str, Any]]:
    """Adds ``online_return``, the mean return of the episodes since the previous checkpoint
    (those of the full run: a run afresh plays the same first episodes); NaN without returns."""
    previous = 0
    for row in rows:
        n = row["episodes"]
        row["online_return"] = float(np.mean(returns[previous:n])) if returns is not None and n > previous else np.nan
        previous = n
    return rows


_PANDAS_HINT = (
    'fastgym.experiment needs pandas, in the optional "experiments" extra: pip install "fastgym[experiments]"'
)


def _pandas():
    """pandas, or an ImportError that names the extra to install."""
    try:
        import pandas
    except ImportError as exc:
        raise ImportError(f"{_PANDAS_HINT} ({exc})") from exc
    return pandas


def _unit_frame(unit: Unit, rows: list[dict[str, Any]], param_names: Sequence[str]):
    pd = _pandas()

    frame = pd.DataFrame(rows, columns=list(_ROW_COLUMNS))
    params = dict(unit.params)
    frame.insert(0, "seed", unit.seed)
    for i, name in enumerate(param_names):
        frame.insert(i, name, params.get(name, np.nan))
    frame.insert(0, "algorithm", unit.algorithm)
    return frame


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text)
    os.replace(tmp, path)


def _unit_csv(unit: Unit, config_json: dict[str, Any]) -> str:
    """Runs ``unit`` and returns its rows as the text of its CSV file."""
    config = ExperimentConfig.from_json(config_json)
    rows = run_unit(unit, config)
    return _unit_frame(unit, rows, [k for k, _ in unit.params]).to_csv(index=False)


def _worker(unit: Unit, config_json: dict[str, Any], units_dir: str) -> str:
    """Runs ``unit`` and writes its rows to ``units_dir/<key>.csv``, atomically."""
    _write_atomic(Path(units_dir) / f"{unit.key}.csv", _unit_csv(unit, config_json))
    return unit.key


def _run_batch(units: list[Unit], config_json: dict[str, Any]) -> list[tuple[str, str]]:
    """A Ray task: runs ``units`` one after another and returns each one's ``(key, CSV
    text)``, for the driver to write (so the workers need no shared file system)."""
    return [(unit.key, _unit_csv(unit, config_json)) for unit in units]


def _ray():
    try:
        import ray
    except ImportError as exc:  # pragma: no cover - depends on the installed extras
        raise ImportError(
            "backend='ray' needs Ray: pip install 'fastgym[experiments-ray]' (or pip install ray)"
        ) from exc
    return ray


#: Ray retries a task whose worker process died this many times before the run fails.
RAY_MAX_RETRIES = 3


def _batches(pending: list[Unit], cpus: int, batch: int | None) -> list[list[Unit]]:
    """``pending`` cut into Ray tasks of ``batch`` units (default: about four tasks per CPU,
    so that a grid of many short runs does not pay Ray's per-task cost per run, while the
    tasks stay small enough to balance across the workers)."""
    if batch is None:
        batch = max(1, -(-len(pending) // (4 * max(1, cpus))))
    if batch < 1:
        raise ValueError(f"batch must be a positive number of runs per Ray task, got {batch}")
    return [pending[i : i + batch] for i in range(0, len(pending), batch)]


def _run_on_ray(
    pending: list[Unit],
    cfg: dict[str, Any],
    units_dir: Path,
    *,
    address: str | None,
    workers: int | None,
    batch: int | None,
    bar: Any,
) -> None:
    """Runs ``pending`` as Ray tasks and writes each unit's file as its task's result
    arrives. With no ``address`` (and no Ray already initialised in this process) a local Ray
    instance with ``workers`` CPUs is started and stopped again; with one, the driver joins
    that cluster (``"auto"``, ``"HOST:PORT"`` or ``"ray://HOST:PORT"``)."""
    ray = _ray()
    started = False
    if not ray.is_initialized():
        if address is None:
            ray.init(num_cpus=workers or None, include_dashboard=False, log_to_driver=False)
        else:
            ray.init(address=address, log_to_driver=False)
        started = True
    refs: dict[Any, list[Unit]] = {}
    try:
        cpus = int(ray.cluster_resources().get("CPU", 1))
        task = ray.remote(max_retries=RAY_MAX_RETRIES)(_run_batch)
        refs = {task.remote(units, cfg): units for units in _batches(pending, cpus, batch)}
        while refs:
            ready, _ = ray.wait(list(refs), num_returns=1)
            for ref in ready:
                refs.pop(ref)
                for key, text in ray.get(ref):
                    _write_atomic(units_dir / f"{key}.csv", text)
                    if bar is not None:
                        bar.update(1)
    finally:
        for ref in refs:
            ray.cancel(ref, force=True)
        if started:
            ray.shutdown()


# ------------------------------------------------------------------------------ the grid


def _param_columns(config: ExperimentConfig) -> list[str]:
    """Every hyperparameter of the chosen algorithms, in a stable order."""
    names: list[str] = []
    for name in config.algorithms:
        for p in [*ALGORITHMS[name].params, *config._grid(name)]:
            if p not in names:
                names.append(p)
    return names


def plan(config: ExperimentConfig, out: str | os.PathLike) -> tuple[list[Unit], list[Unit]]:
    """``(done, pending)``: the units of ``config`` whose results are in ``out``, and the rest."""
    units_dir = Path(out) / "units"
    done: list[Unit] = []
    pending: list[Unit] = []
    for unit in config.units():
        (done if (units_dir / f"{unit.key}.csv").is_file() else pending).append(unit)
    return done, pending


def _check_resume(config: ExperimentConfig, out: Path, resume: bool) -> None:
    saved_path = out / "config.json"
    if not saved_path.is_file():
        if (out / "units").is_dir() and any((out / "units").glob("*.csv")) and not resume:
            raise FileExistsError(f"{out} holds results of another run: pass resume=True (--resume) or another folder")
        return
    if not resume:
        raise FileExistsError(
            f"{out} already holds an experiment (config.json): pass resume=True (--resume) to "
            "continue it, or choose another output folder"
        )
    saved = json.loads(saved_path.read_text())
    old = ExperimentConfig.from_json(saved["config"])._curve_settings()
    new = config._curve_settings()
    changed = {k: (old[k], new[k]) for k in new if old[k] != new[k]}
    if changed:
        listed = ", ".join(f"{k}: {a!r} -> {b!r}" for k, (a, b) in changed.items())
        raise ValueError(
            f"cannot resume {out}: the saved curves were recorded with other settings ({listed}); "
            "use another output folder"
        )


def _check_arguments(config: ExperimentConfig) -> None:
    """Calls every algorithm of the grid once with each of its hyperparameter combinations on
    a one-episode run (on a tabular env, an episode cut to one step), so that the functions'
    own argument checks refuse a bad value (``--alpha abc``, ``--epsilon 2``) before anything is
    written. Raises ValueError naming the run and what its function said."""
    import fastgym
    from fastgym.error import FastgymError

    limit = {} if _is_blackjack_id(config.env) else {"max_episode_steps": 1}
    seen: set[tuple[str, tuple]] = set()
    for unit in config.units():
        if (unit.algorithm, unit.params) in seen:
            continue
        seen.add((unit.algorithm, unit.params))
        algo = _algorithm(unit.algorithm)
        params = {**dict(unit.params), **dict(algo.fixed)}
        try:
            algo.resolve()(fastgym.make(config.env, **{**config.env_kwargs, **limit}), 1, seed=unit.seed, **params)
        except (ValueError, TypeError, OverflowError, FastgymError) as exc:
            raise ValueError(f"{unit.label()}: {exc}") from exc


def run_experiment(
    config: ExperimentConfig,
    out: str | os.PathLike,
    *,
    workers: int | None = None,
    resume: bool = False,
    progress: bool = True,
    executor: str = "process",
    backend: str = "local",
    address: str | None = None,
    batch: int | None = None,
):
    """Runs every unit of ``config`` not yet in ``out`` and returns the whole tidy table.

    Args:
        config: the grid.
        out: the output folder (made if missing): ``config.json``, ``units/``, ``results.csv``.
        workers: parallel workers (default: the CPUs this process may use); ``0`` or ``1``
            runs the units one after another in this process.
        resume: continue the experiment already in ``out``: units with a result file are
            skipped. Without it, a folder that holds an experiment is an error.
        progress: show a progress bar over the units.
        executor: ``"process"`` (a process pool) or ``"thread"`` (a thread pool: the native
            algorithms release the interpreter lock while they play); local backend only.
        backend: ``"local"`` (this machine's cores) or ``"ray"`` (Ray tasks: the extra
            ``experiments-ray``). Both write the same files and give the same table, value
            for value (``wall_time`` aside), so ``resume`` works across them.
        address: with ``backend="ray"``, the cluster to join (``"auto"``, ``"HOST:PORT"``,
            ``"ray://HOST:PORT"``); None starts a local Ray instance with ``workers`` CPUs
            for this run. The workers must be able to import fastgym (the same version).
        batch: with ``backend="ray"``, runs per Ray task (default: about four tasks per CPU
            of the cluster). A task whose worker dies is run again, up to
            :data:`RAY_MAX_RETRIES` times; its units are written once, when it finishes.

    Returns:
        A :class:`pandas.DataFrame`, one row per (unit, checkpoint) (see the module docstring),
        also saved as ``out/results.csv``.
    """
    _pandas()  # fail early, naming the extra, if pandas is missing

    out = Path(out)
    if executor not in ("process", "thread"):
        raise ValueError(f"executor must be 'process' or 'thread', got {executor!r}")
    if backend not in ("local", "ray"):
        raise ValueError(f"backend must be 'local' or 'ray', got {backend!r}")
    if backend == "ray":
        _ray()  # fail early, naming the extra, if Ray is missing
    elif address is not None or batch is not None:
        raise ValueError("address and batch are for backend='ray'")
    for name in config.algorithms:
        ALGORITHMS[name].resolve()
    _check_resume(config, out, resume)
    import fastgym

    # the env and its exact solutions first: an env without one fails before anything is written
    env = fastgym.make(config.env, **config.env_kwargs)
    gammas = sorted({float(dict(u.params).get("gamma", 1.0)) for u in config.units()})
    optimal = {g: _judge(env, config.ties_within, g).optimal_return for g in gammas}
    _check_arguments(config)  # bad hyperparameter values fail here, before config.json is written
    units_dir = out / "units"
    units_dir.mkdir(parents=True, exist_ok=True)
    for stale in units_dir.glob(".*.tmp-*"):  # a unit interrupted while being written
        stale.unlink(missing_ok=True)

    done, pending = plan(config, out)
    meta = {
        "config": config.to_json(),
        "checkpoint_episodes": config.checkpoint_episodes(),
        # the exact optimal return of the units' discount (one number when they share it)
        "optimal_return": optimal[gammas[0]]
        if len(set(optimal.values())) == 1
        else {repr(g): v for g, v in optimal.items()},
        "units": [u.key for u in config.units()],
        "fastgym": fastgym.__version__,
    }
    _write_atomic(out / "config.json", json.dumps(meta, indent=2) + "\n")

    if workers is None:
        workers = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)
    workers = max(0, int(workers))
    bar = None
    if progress and pending:
        from tqdm.auto import tqdm

        bar = tqdm(total=len(pending), desc="experiment units", unit="unit")
    cfg = config.to_json()
    try:
        if backend == "ray":
            if pending:
                _run_on_ray(pending, cfg, units_dir, address=address, workers=workers or None, batch=batch, bar=bar)
        elif workers <= 1 or len(pending) <= 1:
            for unit in pending:
                _worker(unit, cfg, str(units_dir))
                if bar is not None:
                    bar.update(1)
        else:
            pool_cls = (
                concurrent.futures.ProcessPoolExecutor
                if executor == "process"
                else concurrent.futures.ThreadPoolExecutor
            )
            with pool_cls(max_workers=min(workers, len(pending))) as pool:
                futures = [pool.submit(_worker, unit, cfg, str(units_dir)) for unit in pending]
                try:
                    for future in concurrent.futures.as_completed(futures):
                        future.result()
                        if bar is not None:
                            bar.update(1)
                except BaseException:
                    for f in futures:
                        f.cancel()
                    raise
    finally:
        if bar is not None:
            bar.close()

    table = load_results(out, config)
    _write_atomic(out / "results.csv", table.to_csv(index=False))
    table.attrs["ran"] = [u.key for u in pending]
    table.attrs["skipped"] = [u.key for u in done]
    return table


def load_results(out: str | os.PathLike, config: ExperimentConfig | None = None):
    """The tidy table of the units in ``out`` (of ``config``'s grid, by default the saved
    configuration's), read from their files; units not run yet are simply absent."""
    pd = _pandas()

    out = Path(out)
    if config is None:
        config = ExperimentConfig.from_json(json.loads((out / "config.json").read_text())["config"])
    columns = _param_columns(config)
    frames = []
    for unit in config.units():
        path = out / "units" / f"{unit.key}.csv"
        if path.is_file():
            frame = pd.read_csv(path)
            frame.insert(1, "label", unit.label(config.varied()))
            frames.append(frame)
    head = ["algorithm", "label", *columns, "seed"]
    if not frames:
        return pd.DataFrame(columns=head + list(_ROW_COLUMNS))
    table = pd.concat(frames, ignore_index=True)
    for name in columns:
        if name not in table:
            table[name] = np.nan
    return table[head + list(_ROW_COLUMNS)]


# ------------------------------------------------------------------------------ pictures


#: The range each metric cannot leave (greedy_return: at most the optimal return, per curve).
_FEASIBLE: dict[str, tuple[float | None, float | None]] = {
    "agreement": (0.0, 1.0),
    "agreement_no_ties": (0.0, 1.0),
    "value_rmse": (0.0, None),
    "value_max_error": (0.0, None),
    "wall_time": (0.0, None),
}


def band_label(seeds: int, clip: tuple[float | None, float | None] | None, metric: str | None = None) -> str:
    """The legend entry of :func:`plot_experiment`'s default band: what interval it is, and
    where it was cut to the metric's feasible range."""
    from fastgym import plot

    text = f"95% CI of the mean over {seeds} seeds (Student's t)"
    if clip is None:
        return text
    if metric == "greedy_return":
        return text + ", cut at the optimal return"
    return text + f", cut to {plot._interval(*clip)}"


def plot_experiment(
    table,
    metric: str = "agreement",
    *,
    x: str = "episodes",
    by: str = "label",
    ax=None,
    band: Any = None,
    logx: bool | None = None,
    title: str | None = None,
):
    """Learning curves from an experiment's table: one line per ``by`` group (default: each
    algorithm with its hyperparameters), the mean over seeds with a band, by default the 95%
    confidence interval of that mean (Student's t), labelled in the legend and cut to what
    the metric can be: agreement in [0, 1], errors and wall time at least 0, the greedy
    return at most the optimal return (:func:`fastgym.plot.plot_learning_curve`).

    Args:
        table: the DataFrame of :func:`run_experiment` / :func:`load_results`.
        metric: a column, e.g. ``"agreement"``, ``"value_rmse"``, ``"greedy_return"``,
            ``"wall_time"``.
        x: the x-axis column, ``"episodes"`` or ``"wall_time"`` (then each curve's x is the
            mean wall time over seeds at each checkpoint).
        by: the column that names the curves.
        ax: draw into these axes; a new figure otherwise.
        band: as in ``plot_learning_curve`` (default: a 95% CI with two or more seeds).
        logx: log x-axis (default: when the checkpoints span more than two decades).
        title: the axes' title.

    Returns:
        The :class:`matplotlib.figure.Figure`. For ``greedy_return`` the exact optimal return
        is drawn as a dashed line.
    """
    from fastgym import plot

    for col in (metric, x, by, "seed", "episodes"):
        if col not in table.columns:
            raise ValueError(f"the table has no column {col!r} (columns: {', '.join(map(str, table.columns))})")
    if len(table) == 0:
        raise ValueError("the table is empty: no unit has finished yet")
    fig = None
    for name, group in table.groupby(by, sort=False, dropna=False):
        wide = group.pivot_table(index="seed", columns="episodes", values=metric, aggfunc="mean")
        if x == "episodes":
            xs = wide.columns.to_numpy(dtype=float)
        else:
            xs = (
                group.pivot_table(index="seed", columns="episodes", values=x, aggfunc="mean")
                .mean(axis=0)
                .to_numpy(dtype=float)
            )
        clip = _FEASIBLE.get(metric)
        if metric == "greedy_return" and "optimal_return" in group:
            clip = (None, float(group["optimal_return"].max()))  # no policy does better than the optimum
        with np.errstate(invalid="ignore"):  # -inf greedy returns: no point drawn there
            fig = plot.plot_learning_curve(
                xs,
                wide.to_numpy(dtype=float),
                label=str(name),
                ax=ax,
                band=band,
                xlabel="Episodes" if x == "episodes" else "Wall time (s)" if x == "wall_time" else x,
                ylabel=METRICS.get(metric, metric).capitalize(),
                clip=clip,
                band_label=band_label(len(wide), clip, metric) if band is None and len(wide) > 1 else None,
            )
        ax = fig.axes[0] if ax is None else ax
    if metric == "greedy_return" and "optimal_return" in table:
        ax.axhline(
            float(table["optimal_return"].iloc[0]),
            color="black",
            linestyle="--",
            linewidth=1,
            label="optimal policy (exact)",
        )
        plot._legend(ax)
    xs_all = table[x].to_numpy(dtype=float)
    positive = xs_all[xs_all > 0]
    if logx is None:
        logx = positive.size > 0 and positive.max() / positive.min() > 100
    if logx:
        ax.set_xscale("log")
    if title:
        ax.set_title(title)
    return fig
