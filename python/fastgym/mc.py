"""Monte Carlo prediction and control, with the lecture's names, parameters and defaults.

The lecture's code runs as written::

    Q = every_visit_mc_prediction(env, 10000, play_single_episode)
    Q = every_visit_mc_control(env, 10000, play_single_episode, alpha, gamma, epsilon,
                               epsilon_decay, epsilon_min)

where ``play_single_episode`` is the lecture's own episode generator. Leave the generator
out and fastgym plays the episodes itself: prediction follows ``policy=`` and control its
own epsilon-greedy policy. On a fastgym env with a built-in policy (``StickAt``,
``RandomPolicy`` or a dict) or epsilon-greedy control, the whole run happens in Rust;
with a Python env or policy the same algorithm runs in Python, drawing the same numbers,
so for the same ``seed`` both give the same Q, bit for bit.

Seeding: ``seed=s`` seeds the env as ``env.reset(seed=s)`` does before the first episode,
and the agent's own draws (epsilon-greedy choices, random actions) come from
``np.random.default_rng(np.random.SeedSequence(s).spawn(1)[0])``, a stream independent of
the env's. Without a seed the env continues its stream and the agent draws fresh entropy.

Every function returns a :class:`QTable`: a dict from observation to a NumPy array of
action values that, like the lecture's ``defaultdict``, hands out a row of zeros (or of the
algorithm's ``initial_value``) for an observation it has not seen.

The book's chapter 5 (Sutton & Barto, *Reinforcement Learning: An Introduction*, 2nd ed.)
beyond the lecture, with the options a reader of the book looks for (``gamma``, first or
every visit, sample averages or a constant ``alpha``, ``initial_value``) and ``seed=``,
``progress=``::

    Q = exploring_starts_mc_control(env, 5_000_000)               # Monte Carlo ES, Figure 5.2
    Q = on_policy_mc_control(env, 1_000_000, epsilon=0.1)          # epsilon-soft, section 5.4
    Q = off_policy_mc_prediction(env, 1_000_000, StickAt(20))      # importance sampling, 5.6
    Q = off_policy_mc_control(env, 1_000_000)                      # weighted IS control, 5.7
    v = off_policy_state_value(env, (13, 2, 1), 10_000, StickAt(20), weighted=False)  # Fig. 5.3
    v = off_policy_state_value(fastgym.make("InfiniteVariance-v0"), 0, 10**6, {0: 0},
                               weighted=False, checkpoints=...)    # Figure 5.4

They process each episode backwards as the book's boxes do, and "first visit" there is the
first visit of the *pair* (state, action), as the boxes check it. They run natively on
fastgym's Blackjack and InfiniteVariance (with built-in or dict policies) and in Python on
any env with a ``Discrete`` action space and hashable observations, with the same result for
the same seed. The agent's draws, which the Python path makes from the agent's generator in
the same order: an exploring start is ``rng.integers(0, len(start_states))`` then
``rng.integers(0, n_actions)``; an epsilon-greedy step is ``rng.choice(n, p=...)`` as in
``epsilon_greedy_action``; a ``RandomPolicy`` step is ``rng.integers(0, n)``; a step of any
other behaviour policy is ``rng.choice(n, p=b(.|s))``; greedy and target policies draw
nothing. Episodes that start at a chosen state do so with ``env.reset(options={"state":
s})`` (Blackjack's option draws the dealer's hidden card, the face-up card's suit and, for a
ten, its picture; see ``BlackjackEnv``); on Gymnasium's own Blackjack, which takes no reset
options, the Python path sets the hands itself with those same draws.

Ctrl-C stops a native run within a fraction of a second with ``KeyboardInterrupt``; the env
is then as before the call (its generator untouched: a native run hands the generator back
only when it completes).
"""

from __future__ import annotations

import numbers
import operator
from collections.abc import Callable, Iterable
from typing import Any, Literal, cast

import numpy as np

from fastgym import _core
from fastgym._tabular import (
    BJ_OBS,
    blackjack_index,
    check_episodes,
    check_flag,
    check_initial,
    check_number,
    check_seed,
    discrete_actions,
    epsilon_greedy,
    epsilon_greedy_with_prob,
    is_blackjack,
    native_env,
    obs_shape,
    progress_bar,
    rng_state,
)
from fastgym.error import ArgumentTypeError, InvalidArgument
from fastgym.policy import Policy, RandomPolicy, StickAt, read_policy

Observation = Any
Episode = list  # [(state, action, reward), ...]


class QTable(dict):
    """Action values: ``Q[obs]`` is a NumPy array with one value per action.

    Reading an unseen observation inserts a row of zeros, as the lecture's
    ``defaultdict(lambda: np.zeros(env.action_space.n))`` does.
    """

    def __init__(self, n_actions: int, *args: Any, initial: float = 0.0, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.n_actions = int(n_actions)
        #: The value of an unseen pair (the algorithm's ``initial_value``).
        self.initial = float(initial)
        #: Visits of each (observation, action) when the algorithm counted them: the number
        #: of returns averaged into each estimate.
        self.counts: dict[Observation, np.ndarray] = {}
        #: ``C(s, a)``, the cumulative importance-sampling weights, for the weighted
        #: off-policy methods (empty otherwise).
        self.weights: dict[Observation, np.ndarray] = {}

    def __missing__(self, key: Observation) -> np.ndarray:
        row = np.full(self.n_actions, self.initial)
        self[key] = row
        return row

    def __reduce__(self):
        state = {"counts": self.counts, "weights": self.weights, "initial": self.initial}
        return (type(self), (self.n_actions, dict(self)), state)

    def greedy_policy(self) -> dict[Observation, int]:
        """``{obs: argmax_a Q[obs][a]}`` (ties go to the lowest action, as ``np.argmax``)."""
        return {k: int(np.argmax(v)) for k, v in self.items()}

    def state_values(self, policy: Any = None) -> dict[Observation, float]:
        """``V(s) = max_a Q(s, a)``, or, for a given policy (any form
        :mod:`fastgym.policy` reads), ``V(s) = sum_a pi(a|s) Q(s, a)``: ``Q(s, policy(s))``
        for a deterministic one (observations a dict policy lacks take action 0)."""
        if policy is None:
            return {k: float(np.max(v)) for k, v in self.items()}
        read = read_policy(policy, self.n_actions)
        return {k: float(read.row(k) @ v) for k, v in self.items()}


# -- policies ---------------------------------------------------------------------------
# StickAt and RandomPolicy live in fastgym.policy, which reads every policy; they are
# imported above and stay importable from here.


def _read(policy: Any, env: Any, n_actions: int, what: str = "policy") -> Policy:
    return read_policy(policy, n_actions, obs_shape=obs_shape(env), what=what)


# -- seeds and envs ---------------------------------------------------------------------
def agent_rng(seed: int | None) -> np.random.Generator:
    """The agent's generator for ``seed``: a child stream, independent of the env's."""
    if seed is None:
        return np.random.default_rng()
    return np.random.default_rng(np.random.SeedSequence(check_seed(seed)).spawn(1)[0])


def _n_actions(env: Any) -> int:
    return discrete_actions(env, "tabular Monte Carlo")[0]


def _seed_env(env: Any, seed: int | None) -> None:
    """Seeds ``env`` before the first episode of a caller's generator, as the seeding half of
    ``env.reset(seed=seed)`` does, without dealing an episode the generator would not see."""
    if seed is None:
        return
    base = env.unwrapped
    if hasattr(base, "_seed"):
        base._seed(seed)
    else:
        from gymnasium.utils import seeding

        base._np_random, base._np_random_seed = seeding.np_random(seed)


def _check_common(num_of_episodes: Any, gamma: Any) -> int:
    n = check_episodes(num_of_episodes)
    check_number("gamma", gamma, 0.0, 1.0)
    return n


def _returns(episode: Episode, gamma: float) -> list[float]:
    """``G_t = R_{t+1} + gamma * G_{t+1}``, computed backwards (as the core computes it)."""
    out = [0.0] * len(episode)
    g = 0.0
    for i in range(len(episode) - 1, -1, -1):
        g = episode[i][2] + gamma * g
        out[i] = g
    return out


def _run_native(algo: Any, num_of_episodes: int, progress: bool, desc: str, on_chunk=None) -> None:
    bar = progress_bar(num_of_episodes, progress, desc)
    chunk = max(1, min(1 << 18, num_of_episodes // 100 or 1)) if bar or on_chunk else num_of_episodes
    done = 0
    while done < num_of_episodes:
        n = min(chunk, num_of_episodes - done)
        algo.run(n)
        done += n
        if bar is not None:
            if hasattr(algo, "epsilon"):
                bar.set_postfix(epsilon=f"{algo.epsilon:.3f}", refresh=False)
            bar.update(n)
        if on_chunk is not None:
            on_chunk(done)
    if bar is not None:
        bar.close()


def _q_from_native(
    n_actions: int,
    q: np.ndarray,
    counts: np.ndarray,
    observations: list = BJ_OBS,
    weights: np.ndarray | None = None,
    initial: float = 0.0,
) -> QTable:
    table = QTable(n_actions, initial=initial)
    visited = np.flatnonzero(counts.sum(axis=1) > 0)
    for i in visited:
        obs = observations[i]
        table[obs] = q[i].copy()
        table.counts[obs] = counts[i].copy()
        if weights is not None:
            table.weights[obs] = weights[i].copy()
    return table


def _policy_table(policy: Policy) -> np.ndarray | None | Literal[False]:
    """The native form of a policy on Blackjack: an action per observation index (None
    for the random policy), or False when it can only run in Python (a callable that is
    not built in, or rows of probabilities)."""
    if policy.random:
        return None
    if not policy.tabulable:
        return False
    actions = policy.actions(BJ_OBS)
    return False if actions is None else actions


def _act(policy: Policy, obs: Observation, n_actions: int, rng: np.random.Generator) -> int:
    """Prediction's draw: ``rng.integers(0, n)`` for the random policy, ``rng.choice(n,
    p=row)`` for a row of probabilities, nothing for an action."""
    if policy.random:
        return int(rng.integers(0, n_actions))
    answer = policy.answer(obs)
    if isinstance(answer, np.ndarray):
        return int(rng.choice(n_actions, p=answer))
    return cast(int, answer)


# -- the lecture's functions --------------------------------------------------------------
def epsilon_greedy_action(epsilon: float, number_of_actions: int, Q: Iterable[float], *, seed=None) -> int:
    """The lecture's epsilon-greedy choice: probability ``epsilon / n`` for every action and
    ``1 - epsilon + epsilon / n`` for ``argmax(Q)``.

    ``seed`` is an int (a fresh generator), a ``numpy.random.Generator`` to draw from, or
    None for fastgym's module-wide generator.
    """
    check_number("epsilon", epsilon, 0.0, 1.0)
    if (
        isinstance(number_of_actions, bool)
        or not isinstance(number_of_actions, numbers.Integral)
        or number_of_actions < 1
    ):
        raise InvalidArgument(f"number_of_actions must be a positive int, got {number_of_actions!r}")
    q = np.asarray(Q, dtype=float)
    if q.shape != (number_of_actions,):
        raise InvalidArgument(f"Q must hold {number_of_actions} action values, got shape {q.shape}")
    if isinstance(seed, np.random.Generator):
        rng = seed
    elif seed is None:
        rng = _module_rng
    else:
        rng = np.random.default_rng(check_seed(seed))
    return epsilon_greedy(epsilon, number_of_actions, q, rng)


_module_rng = np.random.default_rng()


def every_visit_mc_prediction(
    env,
    num_of_episodes: int,
    episode_generator: Callable[[Any], Episode] | None = None,
    gamma: float = 1.0,
    *,
    policy: Any = None,
    seed: int | None = None,
    progress: bool = False,
) -> QTable:
    """Every-visit Monte Carlo prediction of action values: ``Q(s, a)`` is the average of
    the returns that followed every visit to ``(s, a)``.

    Args:
        env: the environment (a fastgym env runs natively with a built-in policy).
        num_of_episodes: how many episodes to play.
        episode_generator: the lecture's ``play_single_episode(env)``, returning
            ``[(state, action, reward), ...]``; or None to play ``policy``.
        gamma: discount rate.
        policy: with no generator, the policy to follow, in any form
            :mod:`fastgym.policy` reads: a callable ``obs -> action`` (any integral or bool
            type) or ``obs -> probabilities``, a dict, an array, ``StickAt(20)`` /
            ``"stick_at_20"``, ``RandomPolicy()`` / ``"random"`` or a ``QTable`` (its greedy
            policy). A row of probabilities draws ``rng.choice(n, p=row)``.
        seed: seeds the env and the agent (see the module docstring).
        progress: show a progress bar.
    """
    return _prediction(env, num_of_episodes, episode_generator, gamma, policy, seed, progress, first_visit=False)


def first_visit_mc_prediction(
    env,
    num_of_episodes: int,
    episode_generator: Callable[[Any], Episode] | None = None,
    gamma: float = 1.0,
    *,
    policy: Any = None,
    seed: int | None = None,
    progress: bool = False,
) -> QTable:
    """First-visit Monte Carlo prediction: as :func:`every_visit_mc_prediction`, but only
    the first visit to each *state* in an episode counts (the lecture's rule)."""
    return _prediction(env, num_of_episodes, episode_generator, gamma, policy, seed, progress, first_visit=True)


def _prediction(env, num_of_episodes, episode_generator, gamma, policy, seed, progress, first_visit) -> QTable:
    n = _check_common(num_of_episodes, gamma)
    n_actions = _n_actions(env)
    if seed is not None:
        check_seed(seed)
    desc = "first-visit MC prediction" if first_visit else "every-visit MC prediction"
    if episode_generator is not None:
        if policy is not None:
            raise ArgumentTypeError("give either episode_generator or policy=, not both")
        _seed_env(env, seed)
        return _generic_prediction(n, n_actions, lambda: episode_generator(env), gamma, first_visit, progress, desc)
    if policy is None:
        raise ArgumentTypeError(
            "prediction needs an episode_generator (as in the lecture) or policy= "
            "(e.g. fastgym.mc.StickAt(20), 'random', or a callable obs -> action)"
        )
    policy = _read(policy, env, n_actions)
    rng = agent_rng(seed)
    native, max_steps = native_env(env)
    table = _policy_table(policy) if native is not None else False
    if table is not False:
        native._seed(seed)
        algo = _core.McPrediction(native._core, rng_state(rng), table, float(gamma), first_visit, max_steps)
        _run_native(algo, n, progress, desc)
        native._core.set_rng_state(algo.env_rng_state())
        return _q_from_native(n_actions, algo.q(), algo.counts())

    pending_seed = [seed]

    def play() -> Episode:
        episode = _play(env, lambda obs: _act(policy, obs, n_actions, rng), pending_seed[0])
        pending_seed[0] = None
        return episode

    return _generic_prediction(n, n_actions, play, gamma, first_visit, progress, desc)


def _play(env, choose: Callable[[Observation], int], seed: int | None) -> Episode:
    """One episode through ``env.reset`` / ``env.step``: ``[(state, action, reward), ...]``."""
    state, _ = env.reset(seed=seed)
    episode = []
    while True:
        action = choose(state)
        next_state, reward, terminated, truncated, _ = env.step(action)
        episode.append((state, action, reward))
        state = next_state
        if terminated or truncated:
            return episode


def _generic_prediction(n, n_actions, next_episode, gamma, first_visit, progress, desc) -> QTable:
    returns: dict[Observation, np.ndarray] = {}
    counts: dict[Observation, np.ndarray] = {}
    bar = progress_bar(n, progress, desc)
    for _ in range(n):
        episode = next_episode()
        seen = set()
        for (s, a, _r), g in zip(episode, _returns(episode, gamma)):
            if first_visit:
                if s in seen:
                    continue
                seen.add(s)
            if s not in returns:
                returns[s] = np.zeros(n_actions)
                counts[s] = np.zeros(n_actions)
            returns[s][a] += g
            counts[s][a] += 1.0
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    q = QTable(n_actions)
    for s, total in returns.items():
        with np.errstate(invalid="ignore", divide="ignore"):
            q[s] = np.where(counts[s] > 0, total / np.where(counts[s] > 0, counts[s], 1.0), 0.0)
        q.counts[s] = counts[s]
    return q


def every_visit_mc_control(
    env,
    num_of_episodes: int,
    episode_generator: Callable[[Any, QTable, float], Episode] | None = None,
    alpha: float | None = None,
    gamma: float = 1.0,
    epsilon: float = 1.0,
    epsilon_decay: float = 0.99999,
    epsilon_min: float = 0.05,
    *,
    seed: int | None = None,
    progress: bool = False,
    on_chunk: Callable[[int, QTable], None] | None = None,
) -> QTable:
    """Every-visit constant-alpha Monte Carlo control (the lecture's algorithm).

    Before each episode ``epsilon = max(epsilon * epsilon_decay, epsilon_min)``; the episode
    follows the epsilon-greedy policy of Q, and every visited pair moves towards its return:
    ``Q(s, a) += alpha * (G - Q(s, a))``.

    Args:
        env: the environment (a fastgym env runs natively when no generator is given).
        num_of_episodes: how many episodes to play.
        episode_generator: the lecture's ``play_single_episode(env, Q, epsilon)``; or None
            for fastgym's own epsilon-greedy episodes.
        alpha: the step size (required).
        gamma, epsilon, epsilon_decay, epsilon_min: as in the lecture.
        seed: seeds the env and the agent (see the module docstring).
        progress: show a progress bar.
        on_chunk: called as ``on_chunk(episodes_done, Q)`` about a hundred times on the
            native path (for learning curves); ignored elsewhere.
    """
    n = _check_common(num_of_episodes, gamma)
    if alpha is None:
        raise ArgumentTypeError("every_visit_mc_control needs alpha, the step size (the lecture uses 0.01)")
    alpha = check_number("alpha", alpha, 0.0, 1.0, lo_open=True, hint=" (the step size; 0 would never learn)")
    for name, value in (("epsilon", epsilon), ("epsilon_decay", epsilon_decay), ("epsilon_min", epsilon_min)):
        check_number(name, value, 0.0, 1.0)
    n_actions = _n_actions(env)
    if seed is not None:
        check_seed(seed)
    desc = "constant-alpha MC control"

    if episode_generator is not None:
        _seed_env(env, seed)
        Q = QTable(n_actions)
        bar = progress_bar(n, progress, desc)
        for _ in range(n):
            epsilon = max(epsilon * epsilon_decay, epsilon_min)
            episode = episode_generator(env, Q, epsilon)
            _update_constant_alpha(Q, episode, gamma, alpha)
            if bar is not None:
                bar.update(1)
        if bar is not None:
            bar.close()
        return Q

    rng = agent_rng(seed)
    native, max_steps = native_env(env)
    if native is not None:
        native._seed(seed)
        algo = _core.ConstantAlphaControl(
            native._core,
            rng_state(rng),
            float(alpha),
            float(gamma),
            float(epsilon),
            float(epsilon_decay),
            float(epsilon_min),
            max_steps,
        )
        callback = None
        if on_chunk is not None:

            def callback(done: int) -> None:
                on_chunk(done, _q_from_native(n_actions, algo.q(), algo.counts()))

        _run_native(algo, n, progress, desc, callback)
        native._core.set_rng_state(algo.env_rng_state())
        return _q_from_native(n_actions, algo.q(), algo.counts())

    Q = QTable(n_actions)
    bar = progress_bar(n, progress, desc)
    first_seed = seed
    for _ in range(n):
        epsilon = max(epsilon * epsilon_decay, epsilon_min)
        eps = epsilon
        episode = _play(env, lambda obs: epsilon_greedy(eps, n_actions, Q[obs], rng), first_seed)
        first_seed = None
        _update_constant_alpha(Q, episode, gamma, alpha)
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()
    return Q


def _update_constant_alpha(Q: QTable, episode: Episode, gamma: float, alpha: float) -> None:
    for (s, a, _r), g in zip(episode, _returns(episode, gamma)):
        row = Q[s]
        row[a] = row[a] + alpha * (g - row[a])
        counts = Q.counts.get(s)
        if counts is None:
            counts = Q.counts[s] = np.zeros(Q.n_actions)
        counts[a] += 1.0


# -- the book's chapter 5: exploring starts, epsilon-soft control, importance sampling --------
#
# Each function below runs in Rust on fastgym's Blackjack (and InfiniteVariance) when its
# policies are built-in (StickAt, RandomPolicy, a dict), and otherwise plays the same
# algorithm in Python through ``env.reset`` / ``env.step`` on any env with a Discrete action
# space and hashable observations, drawing the same numbers in the same order, so for the
# same seed both give the same result, bit for bit. The episodes are processed backwards as
# in the book's boxes, ``G <- gamma * G + R_{t+1}`` for ``t = T-1, ..., 0``, and "first
# visit" means the first visit of the *pair* ``(S_t, A_t)`` in the episode, as the boxes
# check it (Blackjack never revisits a state, so there both rules agree).


#: Whether an unwrapped env is Blackjack (one test for the whole package).
_is_blackjack = is_blackjack


def _is_gymnasium_blackjack(base: Any) -> bool:
    from gymnasium.envs.toy_text.blackjack import BlackjackEnv as GymBlackjack

    return isinstance(base, GymBlackjack)


def _env_name(env: Any) -> str:
    spec = getattr(env, "spec", None)
    return getattr(spec, "id", None) or type(getattr(env, "unwrapped", env)).__name__


def _chapter_native(env: Any):
    """``(fastgym env, max_steps, observations by core index)`` when the chapter's native
    loops can play ``env``, else ``(None, None, None)``."""
    from fastgym.envs.toy_text.blackjack import BlackjackEnv
    from fastgym.envs.toy_text.infinite_variance import InfiniteVarianceEnv

    native, max_steps = native_env(env, (BlackjackEnv, InfiniteVarianceEnv))
    if native is None:
        return None, None, None
    return native, max_steps, (BJ_OBS if isinstance(native, BlackjackEnv) else [0, 1])


def _core_index(native: Any, obs: Any) -> int:
    """The core's index of an observation already checked as a start state."""
    from fastgym.envs.toy_text.blackjack import BlackjackEnv

    if isinstance(native, BlackjackEnv):
        return blackjack_index(obs)
    if isinstance(obs, bool) or not isinstance(obs, numbers.Integral) or obs < 0:
        raise InvalidArgument(f"{obs!r} is not an observation of {type(native).__name__}: expected an int")
    return int(obs)


def _check_alpha(alpha: Any) -> float | None:
    if alpha is None:
        return None
    return check_number("alpha (the constant step size; None for sample averages)", alpha, 0.0, 1.0, lo_open=True)


_check_flag = check_flag


def _check_hashable(obs: Any) -> None:
    try:
        hash(obs)
    except TypeError:
        raise ArgumentTypeError(
            f"tabular Monte Carlo keys its tables by observation and needs hashable observations "
            f"(ints or tuples), got {type(obs).__name__} {obs!r}"
        ) from None


def _same_obs(a: Any, b: Any) -> bool:
    try:
        return bool(a == b)
    except (TypeError, ValueError):
        return False


def _behaviour_act(policy: Policy, obs: Observation, rng: np.random.Generator) -> tuple[int, float]:
    """A behaviour policy's draw: ``integers(0, n)`` if uniform, else ``choice(n, p=row)``
    (an action given outright counts as a row with probability 1 on it)."""
    n = policy.n_actions
    if policy.random:
        return int(rng.integers(0, n)), 1.0 / n
    row = policy.row(obs)
    a = int(rng.choice(n, p=row))
    return a, float(row[a])


def _blackjack_state(state: Any) -> tuple[int, int, int]:
    from fastgym.envs.toy_text.blackjack import start_state

    return cast(tuple[int, int, int], start_state({"state": state}))  # a state option gives a state


def _start_states(env: Any, start_states: Any) -> list:
    base = env.unwrapped
    if start_states is None:
        if not _is_blackjack(base):
            raise ArgumentTypeError(
                f"exploring starts on {_env_name(env)} need start_states=[...]: the states an episode may "
                "start from, each reached by env.reset(options={'state': s}) (Blackjack's default is the "
                "book's 200 states)"
            )
        from fastgym.dp import BOOK_STATES

        return list(BOOK_STATES)
    try:
        states = list(start_states)
    except TypeError:
        raise ArgumentTypeError(f"start_states must be a sequence of states, got {start_states!r}") from None
    if not states:
        raise InvalidArgument("start_states is empty: exploring starts need at least one state to start from")
    if _is_blackjack(base):
        return [_blackjack_state(s) for s in states]
    for s in states:
        _check_hashable(s)
    return states


#: Gymnasium's deck and picture names, for starting Gymnasium's own Blackjack at a state.
_GYM_DECK = [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 10, 10, 10]


def _start_gymnasium_blackjack(env: Any, state: tuple[int, int, int], seed: int | None) -> Observation:
    """Starts Gymnasium's Blackjack (whose reset takes no options) at ``state`` with the
    draws of fastgym's ``options={"state": ...}``: the env is reset through its wrappers (so
    they see a reset), the generator rewound past that deal, then the hidden card, suit and
    picture drawn and the hands set."""
    from fastgym.envs.toy_text.blackjack import start_hand

    base = env.unwrapped
    _seed_env(env, seed)
    rng = base.np_random
    saved = rng.bit_generator.state
    env.reset()
    rng = base.np_random
    rng.bit_generator.state = saved
    player_sum, dealer_card, usable = state
    base.dealer = [dealer_card, int(rng.choice(_GYM_DECK))]
    base.player = start_hand(player_sum, usable)
    base.dealer_top_card_suit = rng.choice(["C", "D", "H", "S"])
    if dealer_card == 1:
        base.dealer_top_card_value_str = "A"
    elif dealer_card == 10:
        base.dealer_top_card_value_str = rng.choice(["J", "Q", "K"])
    else:
        base.dealer_top_card_value_str = str(dealer_card)
    return base._get_obs()


def _start(env: Any, state: Any, seed: int | None) -> Observation:
    """Starts an episode of ``env`` at ``state``: ``env.reset(seed=seed, options={"state":
    state})``, or the same draws on Gymnasium's own Blackjack."""
    if _is_gymnasium_blackjack(env.unwrapped):
        return _start_gymnasium_blackjack(env, state, seed)
    obs, _ = env.reset(seed=seed, options={"state": state})
    if not _same_obs(obs, state):
        raise InvalidArgument(
            f"{_env_name(env)} reset to {obs!r} when asked to start at {state!r}: this needs an env "
            "whose reset(options={'state': s}) starts the episode at s"
        )
    _check_hashable(obs)
    return obs


def _reset(env: Any, seed: int | None) -> Observation:
    obs, _ = env.reset(seed=seed)
    _check_hashable(obs)
    return obs


def _play_steps(env: Any, obs: Observation, choose: Callable[[int, Observation], tuple[int, float]]) -> list:
    """Plays from ``obs`` to the end: ``[(obs, action, reward, b(action|obs)), ...]``."""
    episode: list = []
    while True:
        action, prob = choose(len(episode), obs)
        next_obs, reward, terminated, truncated, _ = env.step(action)
        episode.append((obs, action, reward, prob))
        obs = next_obs
        if terminated or truncated:
            return episode


def _first_flags(episode: list) -> list[bool]:
    seen = set()
    flags = []
    for step in episode:
        pair = (step[0], step[1])
        flags.append(pair not in seen)
        seen.add(pair)
    return flags


class _Values:
    """The generic path's tables, keyed by observation, a row made at its first update."""

    def __init__(self, n: int, initial: float):
        self.n, self.initial = n, initial
        self.q: dict[Observation, np.ndarray] = {}
        self.returns: dict[Observation, np.ndarray] = {}
        self.counts: dict[Observation, np.ndarray] = {}
        self.weights: dict[Observation, np.ndarray] = {}
        self._unseen = np.full(n, initial)
        self._unseen.setflags(write=False)

    def row(self, obs: Observation) -> np.ndarray:
        return self.q.get(obs, self._unseen)

    def rows(self, obs: Observation):
        q = self.q.get(obs)
        if q is None:
            q = self.q[obs] = np.full(self.n, self.initial)
            self.returns[obs] = np.zeros(self.n)
            self.counts[obs] = np.zeros(self.n)
            self.weights[obs] = np.zeros(self.n)
        return q, self.returns[obs], self.counts[obs], self.weights[obs]

    def learn_returns(self, episode: list, gamma: float, first_visit: bool, alpha: float | None) -> None:
        """The on-policy backward pass: each (first) visit's estimate moves towards ``G``."""
        flags = _first_flags(episode) if first_visit else None
        g = 0.0
        for t in range(len(episode) - 1, -1, -1):
            obs, a, r = episode[t][0], episode[t][1], episode[t][2]
            g = gamma * g + r
            if flags is None or flags[t]:
                q, returns, counts, _ = self.rows(obs)
                counts[a] += 1.0
                if alpha is None:
                    returns[a] += g
                    q[a] = returns[a] / counts[a]
                else:
                    q[a] = q[a] + alpha * (g - q[a])

    def learn_off_policy(self, episode, gamma, first_visit, weighted, alpha, target: Policy | None) -> None:
        """The off-policy backward pass (greedy target when ``target`` is None)."""
        flags = _first_flags(episode) if first_visit else None
        g = 0.0
        w = 1.0
        for t in range(len(episode) - 1, -1, -1):
            obs, a, r, b = episode[t]
            g = gamma * g + r
            if flags is None or flags[t]:
                q, _, counts, c = self.rows(obs)
                counts[a] += 1.0
                if weighted:
                    c[a] += w
                    q[a] = q[a] + (w / c[a]) * (g - q[a])
                else:
                    step = 1.0 / counts[a] if alpha is None else alpha
                    q[a] = q[a] + step * (w * g - q[a])
            if target is None:
                pi = 1.0 if int(np.argmax(self.row(obs))) == a else 0.0
            else:
                pi = target.row(obs)[a]
            w = w * (pi / b)
            if w == 0.0 and weighted:
                break

    def table(self, with_weights: bool) -> QTable:
        out = QTable(self.n, initial=self.initial)
        for obs, q in self.q.items():
            out[obs] = q
            out.counts[obs] = self.counts[obs]
            if with_weights:
                out.weights[obs] = self.weights[obs]
        return out


def _finish_native(native: Any, algo: Any) -> None:
    native._core.set_rng_state(algo.env_rng_state())


def _loop(n: int, progress: bool, desc: str, body: Callable[[], None]) -> None:
    bar = progress_bar(n, progress, desc)
    for _ in range(n):
        body()
        if bar is not None:
            bar.update(1)
    if bar is not None:
        bar.close()


def exploring_starts_mc_control(
    env,
    num_of_episodes: int,
    gamma: float = 1.0,
    *,
    first_visit: bool = True,
    alpha: float | None = None,
    initial_value: float = 0.0,
    start_states: Iterable | None = None,
    seed: int | None = None,
    progress: bool = False,
) -> QTable:
    """Monte Carlo ES, Monte Carlo control with exploring starts (Sutton & Barto's Figure
    5.2 box; Figure 5.2 shows its result on Blackjack).

    Each episode starts at a random state with a random action, the only exploration; from
    there it follows the greedy policy of Q (``np.argmax``, ties to the lowest action). Each
    first visit of a pair (or every visit) moves ``Q(s, a)`` to the average of its returns,
    ``Q = sum of returns / N`` (or, with ``alpha``, ``Q <- Q + alpha (G - Q)``).

    The exploring start is two draws from the agent's generator, in this order:
    ``i = rng.integers(0, len(start_states))`` and ``a = rng.integers(0, n_actions)``; the
    episode starts with ``env.reset(options={"state": start_states[i]})`` and action ``a``.
    (On Gymnasium's own Blackjack, which takes no reset options, fastgym sets the hands
    itself with the draws fastgym's option makes, so both give the same episodes.)

    Args:
        env: the environment; its reset must take ``options={"state": s}`` (fastgym's
            Blackjack does; Gymnasium's is handled as said above).
        num_of_episodes: how many episodes to play.
        gamma: discount rate.
        first_visit: only the first visit of each pair in an episode counts (the book's
            rule); False for every visit.
        alpha: a constant step size in (0, 1]; None (default) for sample averages.
        initial_value: Q of every pair before its first update (it decides the greedy
            action of a pair not yet tried).
        start_states: the states to start from; Blackjack's default is the book's 200
            (``fastgym.dp.BOOK_STATES``: sums 12-21, dealer 1-10, usable ace 0/1), required
            for other envs.
        seed: seeds the env and the agent (see the module docstring).
        progress: show a progress bar.

    Returns:
        a :class:`QTable` of the visited states, with ``counts``.
    """
    n = _check_common(num_of_episodes, gamma)
    gamma = float(gamma)
    first_visit = _check_flag("first_visit", first_visit)
    alpha = _check_alpha(alpha)
    initial = check_initial(initial_value)
    n_actions = _n_actions(env)
    if seed is not None:
        check_seed(seed)
    starts = _start_states(env, start_states)
    rng = agent_rng(seed)
    desc = "Monte Carlo ES"
    native, max_steps, observations = _chapter_native(env)
    if native is not None:
        native._seed(seed)
        indices = [_core_index(native, s) for s in starts]
        algo = _core.ExploringStarts(
            native._core, rng_state(rng), indices, gamma, first_visit, alpha, initial, max_steps
        )
        _run_native(algo, n, progress, desc)
        _finish_native(native, algo)
        return _q_from_native(n_actions, algo.q(), algo.counts(), observations, initial=initial)

    values = _Values(n_actions, initial)
    pending = [seed]

    def episode() -> None:
        start = starts[int(rng.integers(0, len(starts)))]
        first_action = int(rng.integers(0, n_actions))
        obs = _start(env, start, pending[0])
        pending[0] = None
        steps = _play_steps(
            env, obs, lambda t, o: (first_action, 1.0) if t == 0 else (int(np.argmax(values.row(o))), 1.0)
        )
        values.learn_returns(steps, gamma, first_visit, alpha)

    _loop(n, progress, desc, episode)
    return values.table(with_weights=False)


def on_policy_mc_control(
    env,
    num_of_episodes: int,
    epsilon: float = 0.1,
    gamma: float = 1.0,
    *,
    first_visit: bool = True,
    alpha: float | None = None,
    initial_value: float = 0.0,
    seed: int | None = None,
    progress: bool = False,
) -> QTable:
    """On-policy first-visit Monte Carlo control for epsilon-soft policies (Sutton & Barto,
    section 5.4).

    Episodes start from the env's own reset and follow the epsilon-greedy policy of Q with
    a fixed ``epsilon`` (the lecture's ``epsilon_greedy_action``: one
    ``rng.choice(n, p=...)`` per step). Each first visit of a pair (or every visit) moves
    ``Q(s, a)`` to the average of its returns (or, with ``alpha``, by a constant step).

    Args:
        env: the environment (fastgym's Blackjack runs natively).
        num_of_episodes: how many episodes to play.
        epsilon: the probability mass spread evenly over all actions, in [0, 1].
        gamma: discount rate.
        first_visit: first visit of each pair (the book's rule) or, if False, every visit.
        alpha: a constant step size in (0, 1]; None (default) for sample averages.
        initial_value: Q of every pair before its first update.
        seed: seeds the env and the agent (see the module docstring).
        progress: show a progress bar.

    Returns:
        a :class:`QTable` with ``counts``; its greedy policy is the learned one (the
        epsilon-soft policy is epsilon-greedy in it).
    """
    n = _check_common(num_of_episodes, gamma)
    gamma = float(gamma)
    epsilon = check_number("epsilon", epsilon, 0.0, 1.0)
    first_visit = _check_flag("first_visit", first_visit)
    alpha = _check_alpha(alpha)
    initial = check_initial(initial_value)
    n_actions = _n_actions(env)
    if seed is not None:
        check_seed(seed)
    rng = agent_rng(seed)
    desc = "on-policy MC control"
    native, max_steps, observations = _chapter_native(env)
    if native is not None:
        native._seed(seed)
        algo = _core.OnPolicyControl(
            native._core, rng_state(rng), epsilon, gamma, first_visit, alpha, initial, max_steps
        )
        _run_native(algo, n, progress, desc)
        _finish_native(native, algo)
        return _q_from_native(n_actions, algo.q(), algo.counts(), observations, initial=initial)

    values = _Values(n_actions, initial)
    pending = [seed]

    def episode() -> None:
        obs = _reset(env, pending[0])
        pending[0] = None
        steps = _play_steps(env, obs, lambda t, o: (epsilon_greedy(epsilon, n_actions, values.row(o), rng), 1.0))
        values.learn_returns(steps, gamma, first_visit, alpha)

    _loop(n, progress, desc, episode)
    return values.table(with_weights=False)


def _check_weighting(weighted: Any, alpha: Any) -> tuple[bool, float | None]:
    weighted = _check_flag("weighted", weighted)
    alpha = _check_alpha(alpha)
    if weighted and alpha is not None:
        raise InvalidArgument(
            "alpha applies to ordinary importance sampling (weighted=False); weighted importance "
            "sampling steps by W / C, the book's incremental rule"
        )
    return weighted, alpha


def off_policy_mc_prediction(
    env,
    num_of_episodes: int,
    target_policy: Any,
    behavior_policy: Any = None,
    gamma: float = 1.0,
    *,
    weighted: bool = True,
    first_visit: bool = False,
    alpha: float | None = None,
    initial_value: float = 0.0,
    seed: int | None = None,
    progress: bool = False,
) -> QTable:
    """Off-policy Monte Carlo prediction of ``q_pi`` by importance sampling, incremental as
    Sutton & Barto's section 5.6 box writes it.

    Episodes follow ``behavior_policy`` b. Backwards through each, with ``W = 1`` at the
    end: ``G <- gamma G + R``; then weighted sampling (default) does ``C(s, a) += W``,
    ``Q(s, a) += W / C(s, a) * (G - Q(s, a))``; then ``W *= pi(a|s) / b(a|s)``, stopping at
    ``W = 0`` (where every earlier weight is 0 too and would change nothing). Ordinary
    sampling (``weighted=False``) averages the scaled returns ``W G`` as chapter 2 averages
    rewards, ``N += 1``, ``Q += (W G - Q) / N`` (``alpha`` for a constant step instead), and
    cannot stop at ``W = 0``: the earlier visits each add a zero to their average.

    Policies are any form :mod:`fastgym.policy` reads: a callable ``obs -> action`` or
    ``obs -> probabilities``, a dict of either (missing observations: action 0), an array,
    ``StickAt(20)`` / ``"stick_at_20"``, ``RandomPolicy()`` / ``"random"``, a ``QTable``;
    built-in ones, dicts and arrays run natively on fastgym's envs. The behaviour draws ``rng.integers(0, n)`` when it is ``RandomPolicy`` (the
    default) and ``rng.choice(n, p=b(.|s))`` otherwise (an action counts as probability 1).
    The behaviour must give every action the target may take a positive probability
    (coverage); this is not checked.

    Args:
        env: the environment.
        num_of_episodes: how many episodes to play.
        target_policy: pi, the policy to evaluate.
        behavior_policy: b, the policy followed (default: uniformly random).
        gamma: discount rate.
        weighted: weighted importance sampling (default) or, if False, ordinary.
        first_visit: update only at the first visit of each pair (default: every visit,
            as the book's box).
        alpha: ordinary sampling only: a constant step size instead of ``1 / N``.
        initial_value: Q of every pair before its first update.
        seed: seeds the env and the agent (see the module docstring).
        progress: show a progress bar.

    Returns:
        a :class:`QTable` of the updated pairs' rows, with ``counts`` (returns averaged in)
        and, for weighted sampling, ``weights`` (``C``). ``Q.state_values(target_policy)``
        gives ``V`` where the target is deterministic; for one state's value from episodes
        starting there, see :func:`off_policy_state_value`.
    """
    if target_policy is None:
        read_policy(None, 1, what="target_policy")  # raises, naming what a policy can be
    return _off_policy(
        env,
        num_of_episodes,
        target_policy,
        behavior_policy,
        None,
        gamma,
        weighted,
        first_visit,
        alpha,
        initial_value,
        seed,
        progress,
        "off-policy MC prediction",
    )


def off_policy_mc_control(
    env,
    num_of_episodes: int,
    gamma: float = 1.0,
    *,
    behavior_policy: Any = "epsilon_greedy",
    epsilon: float | None = None,
    weighted: bool = True,
    first_visit: bool = False,
    alpha: float | None = None,
    initial_value: float = 0.0,
    seed: int | None = None,
    progress: bool = False,
) -> QTable:
    """Off-policy Monte Carlo control (Sutton & Barto's section 5.7 box): the target policy
    is greedy in Q, the episodes follow a soft behaviour policy.

    Backwards through each episode: ``G <- gamma G + R``, ``C(s, a) += W``,
    ``Q(s, a) += W / C(s, a) * (G - Q(s, a))``, ``pi(s) = argmax_a Q(s, a)`` (ties to the
    lowest action); if the action taken is not ``pi(s)`` the episode is done, else
    ``W *= 1 / b(a|s)``, with ``b(a|s)`` the probability in force when it was taken.

    Args:
        env: the environment.
        num_of_episodes: how many episodes to play.
        gamma: discount rate.
        behavior_policy: ``"epsilon_greedy"`` (default): epsilon-greedy in the current Q,
            as ``epsilon_greedy_action`` draws it; ``"random"`` / ``RandomPolicy()``: uniform;
            or any fixed soft policy as :func:`off_policy_mc_prediction` takes.
        epsilon: the epsilon-greedy behaviour's epsilon (default 0.1).
        weighted: weighted importance sampling (default, the book's) or ordinary.
        first_visit: update only the first visit of each pair (default: every visit).
        alpha: ordinary sampling only: a constant step size instead of ``1 / N``.
        initial_value: Q of every pair before its first update.
        seed: seeds the env and the agent (see the module docstring).
        progress: show a progress bar.

    Returns:
        a :class:`QTable` with ``counts`` and (weighted) ``weights``; its
        ``greedy_policy()`` is the learned target policy.
    """
    if isinstance(behavior_policy, str) and behavior_policy == "epsilon_greedy":
        eps = check_number("epsilon", 0.1 if epsilon is None else epsilon, 0.0, 1.0)
        behavior = None
    else:
        if epsilon is not None:
            raise ArgumentTypeError('epsilon applies to behavior_policy="epsilon_greedy" only')
        eps = None
        behavior = behavior_policy
    return _off_policy(
        env,
        num_of_episodes,
        None,
        behavior,
        eps,
        gamma,
        weighted,
        first_visit,
        alpha,
        initial_value,
        seed,
        progress,
        "off-policy MC control",
    )


def _off_policy(
    env,
    num_of_episodes,
    target,
    behavior,
    epsilon,
    gamma,
    weighted,
    first_visit,
    alpha,
    initial_value,
    seed,
    progress,
    desc,
) -> QTable:
    n = _check_common(num_of_episodes, gamma)
    gamma = float(gamma)
    weighted, alpha = _check_weighting(weighted, alpha)
    first_visit = _check_flag("first_visit", first_visit)
    initial = check_initial(initial_value)
    n_actions = _n_actions(env)
    if seed is not None:
        check_seed(seed)
    if target is not None:
        target = _read(target, env, n_actions, "target policy")
    if epsilon is None:
        behavior = _read(RandomPolicy() if behavior is None else behavior, env, n_actions, "behaviour policy")
    rng = agent_rng(seed)
    native, max_steps, observations = _chapter_native(env)
    policies = [p for p in (target, behavior) if isinstance(p, Policy)]
    if native is not None and all(p.tabulable for p in policies):
        native._seed(seed)
        algo = _core.OffPolicyMc(
            native._core,
            rng_state(rng),
            None if target is None else target.rows(observations),
            None if behavior is None or behavior.random else behavior.rows(observations),
            epsilon,
            weighted,
            gamma,
            first_visit,
            alpha,
            initial,
            max_steps,
        )
        _run_native(algo, n, progress, desc)
        _finish_native(native, algo)
        return _q_from_native(
            n_actions, algo.q(), algo.counts(), observations, algo.weights() if weighted else None, initial
        )

    values = _Values(n_actions, initial)
    pending = [seed]
    if epsilon is None:
        choose = lambda t, o: _behaviour_act(behavior, o, rng)  # noqa: E731
    else:
        choose = lambda t, o: epsilon_greedy_with_prob(epsilon, n_actions, values.row(o), rng)  # noqa: E731

    def episode() -> None:
        obs = _reset(env, pending[0])
        pending[0] = None
        values.learn_off_policy(_play_steps(env, obs, choose), gamma, first_visit, weighted, alpha, target)

    _loop(n, progress, desc, episode)
    return values.table(with_weights=weighted)


def off_policy_state_value(
    env,
    state: Any,
    num_of_episodes: int,
    target_policy: Any,
    behavior_policy: Any = None,
    gamma: float = 1.0,
    *,
    weighted: bool = True,
    first_visit: bool = True,
    alpha: float | None = None,
    initial_value: float = 0.0,
    checkpoints: Iterable[int] | None = None,
    seed: int | None = None,
    progress: bool = False,
) -> np.ndarray:
    """The value of one state under ``target_policy``, estimated off-policy from episodes
    that all start there, after each episode: Sutton & Barto's Figure 5.3 (Blackjack, the
    state ``(13, 2, 1)``, stick on 20 or 21, exact value -0.27720) and Figure 5.4 (the
    one-state ``InfiniteVariance-v0``, always left, exact value 1).

    Each episode starts with ``env.reset(options={"state": state})`` (as exploring starts
    do, but drawing nothing from the agent) and follows ``behavior_policy``. The return
    ``G_t`` is weighted by ``rho_{t:T-1}``, the product of ``pi(A_k|S_k) / b(A_k|S_k)`` over
    the rest of the episode, the first action included. First visit (default) uses the
    return from the start; every visit also those of later returns to ``state``. Weighted
    sampling: ``V += W / C (G - V)`` with ``C`` the sum of the weights (an estimate stays
    at ``initial_value`` until a return of nonzero weight); ordinary:
    ``V += (W G - V) / N`` (or by ``alpha``).

    The same seed plays the same episodes whatever the estimator, so ordinary and weighted
    estimates from one seed are from the same data, as in the book's figures. A figure of
    mean squared error over 100 runs::

        exact = fastgym.dp.evaluate(env, mc.StickAt(20)).v[(13, 2, 1)]
        runs = np.stack([mc.off_policy_state_value(env, (13, 2, 1), 10_000, mc.StickAt(20),
                                                   weighted=w, seed=s) for s in range(100)])
        mse = ((runs - exact) ** 2).mean(axis=0)     # one value per episode

    Args:
        env: the environment; its reset must take ``options={"state": s}``.
        state: the state whose value is estimated.
        num_of_episodes: how many episodes to play.
        target_policy, behavior_policy: pi and b, as :func:`off_policy_mc_prediction`
            takes them (b defaults to uniformly random).
        gamma: discount rate.
        weighted: weighted importance sampling (default) or ordinary.
        first_visit: only the return from the start (default) or every visit of ``state``.
        alpha: ordinary sampling only: a constant step size instead of ``1 / N``.
        initial_value: the estimate before any return counts.
        checkpoints: increasing episode numbers (from 1, at most ``num_of_episodes``) after
            which to record the estimate, e.g. ``np.unique(np.logspace(0, 8, 100).astype(int))``
            for a log-scale figure of 10^8 episodes; default every episode.
        seed: seeds the env and the agent (see the module docstring).
        progress: show a progress bar.

    Returns:
        a float64 array of the estimates after each episode (or each checkpoint).
    """
    n = _check_common(num_of_episodes, gamma)
    gamma = float(gamma)
    weighted, alpha = _check_weighting(weighted, alpha)
    first_visit = _check_flag("first_visit", first_visit)
    initial = check_initial(initial_value)
    n_actions = _n_actions(env)
    if seed is not None:
        check_seed(seed)
    at = _check_checkpoints(checkpoints, n)
    if _is_blackjack(env.unwrapped):
        state = _blackjack_state(state)
    _check_hashable(state)
    target = _read(target_policy, env, n_actions, "target policy")
    behavior = _read(RandomPolicy() if behavior_policy is None else behavior_policy, env, n_actions, "behaviour policy")
    rng = agent_rng(seed)
    desc = "off-policy state value"
    native, max_steps, observations = _chapter_native(env)
    if native is not None and target.tabulable and behavior.tabulable:
        native._seed(seed)
        algo = _core.OffPolicyStateValue(
            native._core,
            rng_state(rng),
            _core_index(native, state),
            target.rows(observations),
            None if behavior.random else behavior.rows(observations),
            weighted,
            gamma,
            first_visit,
            alpha,
            initial,
            at,
            max_steps,
        )
        _run_native(algo, n, progress, desc)
        _finish_native(native, algo)
        return algo.trajectory()

    totals = {"v": initial, "c": 0.0, "n": 0.0}
    out: list[float] = []
    pending = [seed]
    done = [0]
    next_at = [0]

    def episode() -> None:
        obs = _start(env, state, pending[0])
        pending[0] = None
        steps = _play_steps(env, obs, lambda t, o: _behaviour_act(behavior, o, rng))
        v, c, count = totals["v"], totals["c"], totals["n"]
        g = 0.0
        w = 1.0
        for t in range(len(steps) - 1, -1, -1):
            s, a, r, b = steps[t]
            g = gamma * g + r
            w = w * (target.row(s)[a] / b)
            if (t == 0 or not first_visit) and _same_obs(s, state):
                if weighted:
                    if w != 0.0:
                        count += 1.0
                        c += w
                        v = v + (w / c) * (g - v)
                else:
                    count += 1.0
                    step = 1.0 / count if alpha is None else alpha
                    v = v + step * (w * g - v)
            if w == 0.0 and weighted:
                break
        totals.update(v=v, c=c, n=count)
        done[0] += 1
        if at is None:
            out.append(float(v))
        elif next_at[0] < len(at) and at[next_at[0]] == done[0]:
            out.append(float(v))
            next_at[0] += 1

    _loop(n, progress, desc, episode)
    return np.array(out, dtype=np.float64)


def _check_checkpoints(checkpoints: Any, n: int) -> list[int] | None:
    if checkpoints is None:
        return None
    try:
        at = [operator.index(x) for x in np.asarray(checkpoints).ravel().tolist()]
    except TypeError:
        raise ArgumentTypeError(f"checkpoints must be episode numbers (ints), got {checkpoints!r}") from None
    if any(x < 1 or x > n for x in at) or any(a >= b for a, b in zip(at, at[1:])):
        raise InvalidArgument(
            f"checkpoints must be increasing episode numbers from 1 to num_of_episodes ({n}), got {at[:10]}"
            + ("..." if len(at) > 10 else "")
        )
    return at


__all__ = [
    "QTable",
    "StickAt",
    "RandomPolicy",
    "agent_rng",
    "epsilon_greedy_action",
    "every_visit_mc_prediction",
    "first_visit_mc_prediction",
    "every_visit_mc_control",
    "exploring_starts_mc_control",
    "on_policy_mc_control",
    "off_policy_mc_prediction",
    "off_policy_mc_control",
    "off_policy_state_value",
]
