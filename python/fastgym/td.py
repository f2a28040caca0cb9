"""Temporal-difference learning (Sutton & Barto, *Reinforcement Learning: An Introduction*,
2nd ed., chapter 6): TD(0) prediction, SARSA, Q-learning and Expected SARSA.

::

    import fastgym
    from fastgym import td

    env = fastgym.make("CliffWalking-v1")
    result = td.q_learning(env, 500, alpha=0.5, epsilon=0.1, seed=0)
    result.Q[36]             # the action values at the start, one per action
    result.returns           # the sum of rewards of each episode: the learning curve
    result.lengths           # the steps of each episode
    result.greedy_policy()   # argmax of each row (ties to the lowest action)

    Q, returns, lengths, counts = td.sarsa(env, 500, alpha=0.5, epsilon=0.1, seed=0)
    V = td.td0_prediction(fastgym.make("FrozenLake-v1"), 10_000, "random", alpha=0.05).V

**Native and generic, with the same numbers.** On fastgym's FrozenLake (any map,
FrozenLake8x8 too), CliffWalking (slippery too), Taxi, Blackjack and InfiniteVariance,
under wrappers that change nothing the algorithm sees (the env checker, order
enforcing, and ``TimeLimit``, whose limit the native loop applies itself), the whole run
happens in Rust with the interpreter free. On any other env with a ``Discrete`` action
space and hashable observations (Gymnasium's own ``FrozenLake-v1``, a wrapped env, your
own), the same algorithm runs in Python through ``env.reset`` / ``env.step``. Both draw the
same numbers in the same order and do the same floating-point operations in the same
order, so for the same ``seed`` they give the same Q, returns and lengths, bit for bit.

**Seeding**, as in :mod:`fastgym.mc`: ``seed=s`` seeds the env as ``env.reset(seed=s)``
does before the first episode, and the agent's draws come from
``np.random.default_rng(np.random.SeedSequence(s).spawn(1)[0])``, a stream independent of
the env's. Without a seed the env continues its stream and the agent draws fresh entropy.
The agent's draws: an epsilon-greedy choice is the lecture's ``epsilon_greedy_action``,
``rng.choice(n, p=...)`` with ``epsilon / n`` on every action and ``1 - epsilon + epsilon / n``
on ``argmax(Q[s])``; a :class:`~fastgym.mc.RandomPolicy` step is ``rng.integers(0, n)``; a
prediction policy's row of probabilities is ``rng.choice(n, p=row)``; an action given
outright draws nothing.

**The updates** (the book's boxes in sections 6.1, 6.4, 6.5 and 6.6). From ``S`` the agent
takes ``A``, sees ``R`` and ``S'``, and moves ``Q(S, A)`` (or ``V(S)``) by
``alpha * (target - Q(S, A))``, the target read before the update:

=============== ==============================================================
TD(0)           ``R + gamma * V(S')``, ``A`` from the policy being evaluated
SARSA           ``R + gamma * Q(S', A')``, ``A'`` chosen epsilon-greedily first
                (and then taken)
Q-learning      ``R + gamma * max_a Q(S', a)``
Expected SARSA  ``R + gamma * sum_a pi(a|S') Q(S', a)``, pi epsilon-greedy in Q
=============== ==============================================================

A step that terminates the episode has target ``R`` alone: a terminal state is worth 0,
whatever ``initial_value``. A step cut off by a time limit (truncated, not terminated)
still bootstraps from ``S'``, since the episode did not end there; SARSA chooses ``A'`` for
it (a draw) and then stops. Q-learning and Expected SARSA choose each next action after
the update.

**What comes back.** Each function returns a named tuple, so both ``result.Q`` and
``Q, returns, lengths, counts = ...`` work:

- for an env with a ``Discrete(n)`` observation space (FrozenLake, CliffWalking, Taxi),
  ``Q`` is a dense float64 array ``Q[s, a]`` of shape ``(n, n_actions)`` (``V`` of shape
  ``(n,)``) holding ``initial_value`` where nothing was learned, the layout of
  ``fastgym.dp``'s ``q`` (``dp.optimal(env).agreement(result.Q)`` compares them), and
  ``counts`` the number of updates of each entry, in the same shape;
- for any other observations (Blackjack's tuples), ``Q`` is a :class:`fastgym.mc.QTable`
  (a dict from observation to a row of action values, handing out ``initial_value`` rows
  for unseen observations) of the observations updated at least once, with
  ``Q.counts`` as ``counts``; ``V`` a dict of the updated observations.

``returns[i]`` is the sum of the (undiscounted) rewards of episode ``i`` and
``lengths[i]`` its number of steps, for learning curves.

**Endless episodes.** Without a time limit (``env.unwrapped``, or CliffWalking-v1, which
has none), a policy that never ends an episode runs for ever: greedy (``epsilon=0``) in a
table of zeros on FrozenLake walks left into the corner. Ctrl-C stops a native run too.
"""

from __future__ import annotations

import operator
from collections.abc import Callable
from typing import Any, Literal, NamedTuple, cast

import numpy as np

from fastgym import _core
from fastgym._tabular import (
    BJ_OBS,
    check_callback,
    check_episodes,
    check_initial,
    check_number,
    check_seed,
    discrete_actions,
    epsilon_greedy,
    native_env,
    obs_shape,
    progress_bar,
    rng_state,
)
from fastgym.error import ArgumentTypeError, InvalidArgument
from fastgym.mc import QTable, agent_rng
from fastgym.policy import Policy, read_policy

#: The TD control methods, as the core names them.
Method = Literal["sarsa", "q_learning", "expected_sarsa"]

__all__ = [
    "TDControlResult",
    "TDPredictionResult",
    "td0_prediction",
    "sarsa",
    "q_learning",
    "expected_sarsa",
]

Observation = Any


class TDControlResult(NamedTuple):
    """What a TD control run learned (see the module docstring for the types)."""

    #: Action values: ``Q[s, a]`` (dense array) or ``Q[obs][a]`` (:class:`~fastgym.mc.QTable`).
    Q: Any
    #: The sum of rewards of each episode, float64.
    returns: np.ndarray
    #: The number of steps of each episode, int64.
    lengths: np.ndarray
    #: How many updates each ``(s, a)`` had: an array like ``Q``, or ``Q.counts``.
    counts: Any

    def greedy_policy(self) -> Any:
        """``argmax_a Q(s, a)`` for every state (ties to the lowest action, as
        ``np.argmax``): an int64 array for a dense Q, else a dict."""
        if isinstance(self.Q, QTable):
            return self.Q.greedy_policy()
        return np.argmax(self.Q, axis=1)


class TDPredictionResult(NamedTuple):
    """What TD(0) prediction estimated."""

    #: State values: ``V[s]`` (dense array) or a dict of the updated observations.
    V: Any
    returns: np.ndarray
    lengths: np.ndarray
    #: How many updates each state had: an array like ``V``, or a dict.
    counts: Any


# -- checks ------------------------------------------------------------------------------
def _check_settings(num_of_episodes, alpha, gamma, initial_value, seed, on_chunk):
    n = check_episodes(num_of_episodes)
    alpha = check_number("alpha", alpha, 0.0, 1.0, lo_open=True, hint=" (the step size; 0 would never learn)")
    gamma = check_number("gamma", gamma, 0.0, 1.0)
    initial = check_initial(initial_value)
    if seed is not None:
        check_seed(seed)
    check_callback("on_chunk", on_chunk)
    return n, alpha, gamma, initial


def _action_space(env: Any) -> tuple[int, int]:
    """``(n, start)`` of the env's ``Discrete`` action space."""
    return discrete_actions(env, "tabular TD")


def _dense_size(env: Any) -> int | None:
    """The number of observations when they are the integers ``0..n-1`` (a ``Discrete(n)``
    observation space), else None."""
    shape = obs_shape(env)
    return shape[0] if shape is not None and len(shape) == 1 else None


def _native_classes() -> tuple:
    """The envs the native loops play: the toy-text family, every env of which is marked
    ``tabular`` in the registry (tests/test_td.py checks the two agree)."""
    from fastgym import envs

    return tuple(envs.declared("fastgym.envs.toy_text"))


# -- tables of the generic path ------------------------------------------------------------
class _Dense:
    """Values in a dense array indexed by the observation itself."""

    def __init__(self, n_obs: int, width: int | None, initial: float):
        shape = (n_obs,) if width is None else (n_obs, width)
        self.values = np.full(shape, initial, dtype=np.float64)
        self.counts = np.zeros(shape, dtype=np.float64)
        self.n_obs = n_obs

    def key(self, obs: Observation) -> int:
        try:
            i = operator.index(obs)
        except TypeError:
            raise ArgumentTypeError(
                f"the observation space is Discrete({self.n_obs}) but the env gave {obs!r}"
            ) from None
        if not 0 <= i < self.n_obs:
            raise InvalidArgument(f"observation {i} is outside the env's Discrete({self.n_obs}) observation space")
        return i

    def row(self, key: int) -> np.ndarray:
        return self.values[key]

    def writable(self, key: int) -> tuple[np.ndarray, np.ndarray]:
        return self.values[key], self.counts[key]


class _Sparse:
    """Values keyed by observation, a row made at its first update."""

    def __init__(self, width: int | None, initial: float):
        self.width, self.initial = width, initial
        self.values: dict[Observation, Any] = {}
        self.counts: dict[Observation, Any] = {}
        self._unseen = np.full(width, initial) if width is not None else None
        if self._unseen is not None:
            self._unseen.setflags(write=False)

    def key(self, obs: Observation) -> Observation:
        try:
            hash(obs)
        except TypeError:
            raise ArgumentTypeError(
                f"tabular TD keys its tables by observation and needs hashable observations (ints or "
                f"tuples), got {type(obs).__name__} {obs!r}"
            ) from None
        return obs

    def row(self, key: Observation) -> np.ndarray:
        # Only control reads rows, and its tables have a width, so ``_unseen`` is an array.
        return self.values.get(key, cast(np.ndarray, self._unseen))

    def writable(self, key: Observation) -> tuple[np.ndarray, np.ndarray]:
        row = self.values.get(key)
        if row is None:
            row = self.values[key] = np.full(self.width, self.initial)
            self.counts[key] = np.zeros(self.width)
        return row, self.counts[key]

    # V of the prediction: scalars in the dicts.
    def value(self, key: Observation) -> float:
        return self.values.get(key, self.initial)


def _expected_value(epsilon: float, n: int, row: np.ndarray) -> float:
    """``sum_a pi(a|s) Q(s, a)`` for the epsilon-greedy pi, added in action order (the
    core adds them in this order, so both give the same float)."""
    best = int(np.argmax(row))
    base = epsilon / n
    greedy = 1 - epsilon + base
    total = 0.0
    for a, q in enumerate(row.tolist()):
        total += (greedy if a == best else base) * q
    return total


# -- running --------------------------------------------------------------------------------
def _chunk_size(n: int, chunked: bool) -> int:
    """Episodes per chunk: about a hundred chunks when someone watches, else one."""
    return max(1, min(1 << 18, n // 100 or 1)) if chunked else max(n, 1)


def _in_chunks(n: int, progress: bool, desc: str, run: Callable[[int], None], on_chunk: Callable[[int], None] | None):
    bar = progress_bar(n, progress, desc)
    chunk = _chunk_size(n, bar is not None or on_chunk is not None)
    done = 0
    try:
        while done < n:
            k = min(chunk, n - done)
            run(k)
            done += k
            if bar is not None:
                bar.update(k)
            if on_chunk is not None:
                on_chunk(done)
    finally:
        if bar is not None:
            bar.close()


def _q_result(q: np.ndarray, counts: np.ndarray, returns, lengths, dense: bool, observations, n_actions, initial):
    returns = np.asarray(returns, dtype=np.float64)
    lengths = np.asarray(lengths, dtype=np.int64)
    if dense:
        return TDControlResult(q, returns, lengths, counts)
    table = QTable(n_actions, initial=initial)
    for i in np.flatnonzero(counts.sum(axis=1) > 0):
        obs = observations[i]
        table[obs] = q[i].copy()
        table.counts[obs] = counts[i].copy()
    return TDControlResult(table, returns, lengths, table.counts)


def _native_observations(native: Any, n_obs: int) -> list:
    from fastgym.envs.toy_text import BlackjackEnv

    return BJ_OBS if isinstance(native, BlackjackEnv) else list(range(n_obs))


def _control(method: Method, env, num_of_episodes, alpha, gamma, epsilon, initial_value, seed, progress, on_chunk):
    n, alpha, gamma, initial = _check_settings(num_of_episodes, alpha, gamma, initial_value, seed, on_chunk)
    epsilon = check_number("epsilon", epsilon, 0.0, 1.0)
    n_actions, first_action = _action_space(env)
    dense_n = _dense_size(env)
    rng = agent_rng(seed)
    desc = {"sarsa": "SARSA", "q_learning": "Q-learning", "expected_sarsa": "Expected SARSA"}[method]

    native, max_steps = native_env(env, _native_classes())
    if native is not None:
        native._seed(seed)
        algo = _core.TdControl(native._core, rng_state(rng), method, alpha, gamma, epsilon, initial, max_steps)
        dense = dense_n is not None
        observations = _native_observations(native, algo.q().shape[0])

        def native_snapshot() -> TDControlResult:
            return _q_result(algo.q(), algo.counts(), *algo.curves(), dense, observations, n_actions, initial)

        callback = None if on_chunk is None else (lambda done: on_chunk(done, native_snapshot().Q))
        try:
            _in_chunks(n, progress, desc, algo.run, callback)
        finally:
            native._core.set_rng_state(algo.env_rng_state())
        return native_snapshot()

    table = _Dense(dense_n, n_actions, initial) if dense_n is not None else _Sparse(n_actions, initial)
    returns: list[float] = []
    lengths: list[int] = []
    pending = [seed]

    def choose(row: np.ndarray) -> int:
        return epsilon_greedy(epsilon, n_actions, row, rng)

    def episode() -> None:
        obs, _ = env.reset(seed=pending[0])
        pending[0] = None
        s = table.key(obs)
        a = choose(table.row(s))
        total, steps = 0.0, 0
        while True:
            next_obs, r, terminated, truncated, _ = env.step(a + first_action)
            total += r
            steps += 1
            s2 = table.key(next_obs)
            next_row = table.row(s2)
            a2 = None
            if terminated:
                target = r
            elif method == "sarsa":
                a2 = choose(next_row)
                target = r + gamma * next_row[a2]
            elif method == "q_learning":
                target = r + gamma * next_row[int(np.argmax(next_row))]
            else:
                target = r + gamma * _expected_value(epsilon, n_actions, next_row)
            row, counts = table.writable(s)
            q = row[a]
            row[a] = q + alpha * (target - q)
            counts[a] += 1.0
            if terminated or truncated:
                break
            s = s2
            a = a2 if a2 is not None else choose(table.row(s))
        returns.append(total)
        lengths.append(steps)

    def run(k: int) -> None:
        for _ in range(k):
            episode()

    def snapshot() -> TDControlResult:
        r, n = np.array(returns, dtype=np.float64), np.array(lengths, dtype=np.int64)
        if isinstance(table, _Dense):
            return TDControlResult(table.values.copy(), r, n, table.counts.copy())
        out = QTable(n_actions, initial=initial)
        for key, row in table.values.items():
            out[key] = row.copy()
            out.counts[key] = table.counts[key].copy()
        return TDControlResult(out, r, n, out.counts)

    callback = None if on_chunk is None else (lambda done: on_chunk(done, snapshot().Q))
    _in_chunks(n, progress, desc, run, callback)
    return snapshot()


def sarsa(
    env,
    num_of_episodes: int,
    alpha: float = 0.1,
    gamma: float = 1.0,
    epsilon: float = 0.1,
    *,
    initial_value: float = 0.0,
    seed: int | None = None,
    progress: bool = False,
    on_chunk: Callable[[int, Any], None] | None = None,
) -> TDControlResult:
    """SARSA, on-policy TD control (Sutton & Barto, section 6.4).

    Follows the epsilon-greedy policy of Q; after each step ``S, A, R, S'`` it chooses
    ``A'`` from ``S'`` (epsilon-greedily, in the Q before the update) and moves
    ``Q(S, A) += alpha * (R + gamma * Q(S', A') - Q(S, A))``; then takes ``A'``. It learns
    the values of the epsilon-greedy policy itself, exploration included (on the cliff
    walk, Example 6.6, the safe path).

    Args:
        env: the environment: any env with a ``Discrete`` action space and hashable
            observations (fastgym's toy-text envs run natively; see the module docstring).
        num_of_episodes: how many episodes to play.
        alpha: the step size, in (0, 1] (Example 6.6 uses 0.5).
        gamma: the discount, in [0, 1].
        epsilon: the probability of a uniformly random action, in [0, 1] (fixed).
        initial_value: every ``Q(s, a)`` before its first update (terminal states count 0
            regardless); optimistic values (above any return) make a greedy agent explore.
        seed: seeds the env and the agent (see the module docstring).
        progress: show a progress bar.
        on_chunk: called as ``on_chunk(episodes_done, Q)`` about a hundred times during the
            run, with a copy of Q so far (for learning curves of the values).

    Returns:
        a :class:`TDControlResult` ``(Q, returns, lengths, counts)``.
    """
    return _control("sarsa", env, num_of_episodes, alpha, gamma, epsilon, initial_value, seed, progress, on_chunk)


def q_learning(
    env,
    num_of_episodes: int,
    alpha: float = 0.1,
    gamma: float = 1.0,
    epsilon: float = 0.1,
    *,
    initial_value: float = 0.0,
    seed: int | None = None,
    progress: bool = False,
    on_chunk: Callable[[int, Any], None] | None = None,
) -> TDControlResult:
    """Q-learning, off-policy TD control (Sutton & Barto, section 6.5).

    Follows the epsilon-greedy policy of Q; after each step ``S, A, R, S'`` it moves
    ``Q(S, A) += alpha * (R + gamma * max_a Q(S', a) - Q(S, A))`` (the max is
    ``Q(S', argmax)``), then chooses the next action in the updated Q. It learns the values
    of the greedy policy whatever the exploration (on the cliff walk, the optimal path
    along the edge), so ``epsilon=1`` (a uniformly random behaviour) works too.

    Takes the arguments of :func:`sarsa` and returns a :class:`TDControlResult`.
    """
    return _control("q_learning", env, num_of_episodes, alpha, gamma, epsilon, initial_value, seed, progress, on_chunk)


def expected_sarsa(
    env,
    num_of_episodes: int,
    alpha: float = 0.1,
    gamma: float = 1.0,
    epsilon: float = 0.1,
    *,
    initial_value: float = 0.0,
    seed: int | None = None,
    progress: bool = False,
    on_chunk: Callable[[int, Any], None] | None = None,
) -> TDControlResult:
    """Expected SARSA (Sutton & Barto, section 6.6): SARSA with the expectation over the
    next action instead of a sample of it,
    ``Q(S, A) += alpha * (R + gamma * sum_a pi(a|S') Q(S', a) - Q(S, A))``, pi the
    epsilon-greedy policy of Q (``1 - epsilon + epsilon / n`` on the greedy action,
    ``epsilon / n`` on each other), summed over the actions in order. Then it chooses
    the next action in the updated Q.

    Takes the arguments of :func:`sarsa` and returns a :class:`TDControlResult`.
    """
    return _control(
        "expected_sarsa", env, num_of_episodes, alpha, gamma, epsilon, initial_value, seed, progress, on_chunk
    )


# -- TD(0) prediction ---------------------------------------------------------------------
def _resolve_policy(policy: Any, env: Any, n_actions: int) -> Policy:
    if policy is None:
        raise ArgumentTypeError(
            "td0_prediction needs the policy to evaluate, e.g. 'random' or a callable obs -> action"
        )
    return read_policy(policy, n_actions, obs_shape=obs_shape(env))


def td0_prediction(
    env,
    num_of_episodes: int,
    policy: Any,
    alpha: float = 0.1,
    gamma: float = 1.0,
    *,
    initial_value: float = 0.0,
    seed: int | None = None,
    progress: bool = False,
    on_chunk: Callable[[int, Any], None] | None = None,
) -> TDPredictionResult:
    """Tabular TD(0) prediction of ``v_pi`` (Sutton & Barto, section 6.1): after each step
    ``S, A, R, S'`` under ``policy``, ``V(S) += alpha * (R + gamma * V(S') - V(S))``.

    Args:
        env: the environment (see :func:`sarsa`).
        num_of_episodes: how many episodes to play.
        policy: the policy to evaluate, in any form :mod:`fastgym.policy` reads:
            ``"random"`` / ``RandomPolicy()`` (each action equally likely,
            ``rng.integers(0, n)``); a callable ``obs -> action`` (any integral or bool
            type) or ``obs -> probabilities``; a dict of either (missing observations take
            action 0); an array of actions or probabilities indexed by observation
            (``(n,)``/``(n, n_actions)`` for ``Discrete(n)`` observations, ``(32, 11, 2)``/
            ``(32, 11, 2, 2)`` for Blackjack); ``StickAt(k)``; a ``QTable`` (its greedy
            policy). An action draws nothing, a row of probabilities draws
            ``rng.choice(n, p=row)``. Built-in policies, dicts and arrays run natively on
            fastgym's envs; other callables run in Python (called at every step).
        alpha: the step size, in (0, 1].
        gamma: the discount, in [0, 1].
        initial_value: every ``V(s)`` before its first update (terminal states count 0).
        seed, progress: as :func:`sarsa`.
        on_chunk: called as ``on_chunk(episodes_done, V)`` about a hundred times.

    Returns:
        a :class:`TDPredictionResult` ``(V, returns, lengths, counts)``.
    """
    n, alpha, gamma, initial = _check_settings(num_of_episodes, alpha, gamma, initial_value, seed, on_chunk)
    n_actions, first_action = _action_space(env)
    dense_n = _dense_size(env)
    read = _resolve_policy(policy, env, n_actions)
    rng = agent_rng(seed)
    desc = "TD(0) prediction"

    native, max_steps = native_env(env, _native_classes()) if read.tabulable else (None, None)
    if native is not None:
        from fastgym.envs.toy_text import BlackjackEnv

        n_obs = len(BJ_OBS) if isinstance(native, BlackjackEnv) else cast(int, dense_n)  # a toy-text env is dense
        observations = _native_observations(native, n_obs)
        actions = probs = None
        if not read.random:
            answers = [read.answer(o) for o in observations]
            actions = [-1 if isinstance(a, np.ndarray) else cast(int, a) for a in answers]
            if any(isinstance(a, np.ndarray) for a in answers):
                probs = np.stack([a if isinstance(a, np.ndarray) else np.zeros(n_actions) for a in answers])
        native._seed(seed)
        algo = _core.TdPrediction(native._core, rng_state(rng), actions, probs, alpha, gamma, initial, max_steps)

        def native_snapshot() -> TDPredictionResult:
            v, counts = algo.v(), algo.counts()
            returns, lengths = algo.curves()
            if dense_n is not None:
                return TDPredictionResult(v, returns, lengths, counts)
            seen = np.flatnonzero(counts > 0)
            return TDPredictionResult(
                {observations[i]: float(v[i]) for i in seen},
                returns,
                lengths,
                {observations[i]: float(counts[i]) for i in seen},
            )

        callback = None if on_chunk is None else (lambda done: on_chunk(done, native_snapshot().V))
        try:
            _in_chunks(n, progress, desc, algo.run, callback)
        finally:
            native._core.set_rng_state(algo.env_rng_state())
        return native_snapshot()

    table = _Dense(dense_n, None, initial) if dense_n is not None else _Sparse(None, initial)
    returns: list[float] = []
    lengths: list[int] = []
    pending = [seed]

    def act(obs: Observation) -> int:
        if read.random:
            return int(rng.integers(0, n_actions))
        answer = read.answer(obs)
        if isinstance(answer, np.ndarray):
            return int(rng.choice(n_actions, p=answer))
        return cast(int, answer)

    def value(key: Any) -> float:
        return table.values[key] if isinstance(table, _Dense) else table.value(key)

    def episode() -> None:
        obs, _ = env.reset(seed=pending[0])
        pending[0] = None
        s = table.key(obs)
        a = act(obs)
        total, steps = 0.0, 0
        while True:
            next_obs, r, terminated, truncated, _ = env.step(a + first_action)
            total += r
            steps += 1
            s2 = table.key(next_obs)
            target = r if terminated else r + gamma * value(s2)
            v = value(s)
            if isinstance(table, _Dense):
                table.values[s] = v + alpha * (target - v)
                table.counts[s] += 1.0
            else:
                table.values[s] = v + alpha * (target - v)
                table.counts[s] = table.counts.get(s, 0.0) + 1.0
            if terminated or truncated:
                break
            s, obs = s2, next_obs
            a = act(obs)
        returns.append(total)
        lengths.append(steps)

    def run(k: int) -> None:
        for _ in range(k):
            episode()

    def snapshot() -> TDPredictionResult:
        r, n = np.array(returns, dtype=np.float64), np.array(lengths, dtype=np.int64)
        if isinstance(table, _Dense):
            return TDPredictionResult(table.values.copy(), r, n, table.counts.copy())
        return TDPredictionResult({k: float(v) for k, v in table.values.items()}, r, n, dict(table.counts))

    callback = None if on_chunk is None else (lambda done: on_chunk(done, snapshot().V))
    _in_chunks(n, progress, desc, run, callback)
    return snapshot()
