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
action values that, like the lecture's ``defaultdict``, hands out a row of zeros for an
observation it has not seen.
"""

from __future__ import annotations

import numbers
from collections.abc import Callable, Iterable, Mapping
from typing import Any

import gymnasium as gym
import numpy as np

from fastgym import _core

Observation = Any
Episode = list  # [(state, action, reward), ...]

#: Observations of Blackjack are laid out as ``(sum * 11 + dealer) * 2 + usable`` in the core.
_BJ_SUMS, _BJ_DEALER, _BJ_ACE = 32, 11, 2
_BJ_N_OBS = _BJ_SUMS * _BJ_DEALER * _BJ_ACE


def _bj_obs(index: int) -> tuple[int, int, int]:
    usable = index % _BJ_ACE
    rest = index // _BJ_ACE
    return (rest // _BJ_DEALER, rest % _BJ_DEALER, usable)


_BJ_OBS = [_bj_obs(i) for i in range(_BJ_N_OBS)]


class QTable(dict):
    """Action values: ``Q[obs]`` is a NumPy array with one value per action.

    Reading an unseen observation inserts a row of zeros, as the lecture's
    ``defaultdict(lambda: np.zeros(env.action_space.n))`` does.
    """

    def __init__(self, n_actions: int, *args: Any, **kwargs: Any):
        super().__init__(*args, **kwargs)
        self.n_actions = int(n_actions)
        #: Visits of each (observation, action) when the algorithm counted them.
        self.counts: dict[Observation, np.ndarray] = {}

    def __missing__(self, key: Observation) -> np.ndarray:
        row = np.zeros(self.n_actions)
        self[key] = row
        return row

    def __reduce__(self):
        return (type(self), (self.n_actions, dict(self)), {"counts": self.counts})

    def greedy_policy(self) -> dict[Observation, int]:
        """``{obs: argmax_a Q[obs][a]}`` (ties go to the lowest action, as ``np.argmax``)."""
        return {k: int(np.argmax(v)) for k, v in self.items()}

    def state_values(self, policy: Callable[[Observation], int] | Mapping | None = None) -> dict[Observation, float]:
        """``V(s) = max_a Q(s, a)``, or ``Q(s, policy(s))`` for a given policy."""
        if policy is None:
            return {k: float(np.max(v)) for k, v in self.items()}
        act = policy.get if isinstance(policy, Mapping) else policy
        return {k: float(v[int(act(k))]) for k, v in self.items()}


# -- built-in policies ------------------------------------------------------------------
class StickAt:
    """Blackjack's "stick on ``threshold`` or more, otherwise hit" (the book's Example 5.1
    uses 20). Runs natively on fastgym's Blackjack."""

    def __init__(self, threshold: int = 20):
        if not isinstance(threshold, numbers.Integral):
            raise TypeError(f"threshold must be an int, got {threshold!r}")
        self.threshold = int(threshold)

    def __call__(self, obs: Observation) -> int:
        return 0 if obs[0] >= self.threshold else 1

    def __repr__(self) -> str:
        return f"StickAt({self.threshold})"


class RandomPolicy:
    """Every action equally likely: the agent draws ``rng.integers(0, n_actions)``."""

    def __repr__(self) -> str:
        return "RandomPolicy()"


_POLICY_NAMES = {"stick_at_20": StickAt(20), "random": RandomPolicy()}


def _resolve_policy(policy: Any) -> Any:
    if isinstance(policy, str):
        if policy not in _POLICY_NAMES:
            raise ValueError(f"unknown policy {policy!r}: expected one of {sorted(_POLICY_NAMES)} or a callable")
        return _POLICY_NAMES[policy]
    if not (callable(policy) or isinstance(policy, (Mapping, RandomPolicy))):
        raise TypeError(f"policy must be a callable obs -> action, a dict, or a built-in policy; got {policy!r}")
    return policy


# -- seeds and envs ---------------------------------------------------------------------
def agent_rng(seed: int | None) -> np.random.Generator:
    """The agent's generator for ``seed``: a child stream, independent of the env's."""
    if seed is None:
        return np.random.default_rng()
    return np.random.default_rng(np.random.SeedSequence(_check_seed(seed)).spawn(1)[0])


def _check_seed(seed: Any) -> int:
    if isinstance(seed, bool) or not isinstance(seed, numbers.Integral) or seed < 0:
        raise ValueError(f"seed must be a non-negative int or None, got {seed!r}")
    return int(seed)


def _rng_state(gen: np.random.Generator) -> tuple[int, int, bool, int]:
    s = gen.bit_generator.state
    return (s["state"]["state"], s["state"]["inc"], bool(s["has_uint32"]), s["uinteger"])


def _set_rng_state(gen: np.random.Generator, state: tuple[int, int, bool, int]) -> None:
    gen.bit_generator.state = {
        "bit_generator": "PCG64",
        "state": {"state": state[0], "inc": state[1]},
        "has_uint32": int(state[2]),
        "uinteger": state[3],
    }


#: Wrappers that change nothing the algorithms see (checks, order, time limits).
_TRANSPARENT_WRAPPERS = ("PassiveEnvChecker", "OrderEnforcing", "TimeLimit", "LegacyEnv")


def _native_env(env: Any):
    """The fastgym env under ``env`` if only transparent wrappers sit on it, else None."""
    from fastgym.envs.toy_text.blackjack import BlackjackEnv

    max_steps = None
    layer = env
    while True:
        if isinstance(layer, BlackjackEnv):
            return layer, max_steps
        name = type(layer).__name__
        if name not in _TRANSPARENT_WRAPPERS or not hasattr(layer, "env"):
            return None, None
        if name == "TimeLimit":
            limit = layer._max_episode_steps
            max_steps = limit if max_steps is None else min(max_steps, limit)
        layer = layer.env


def _n_actions(env: Any) -> int:
    space = env.action_space
    if not isinstance(space, gym.spaces.Discrete):
        raise TypeError(f"Monte Carlo control needs a Discrete action space, got {space}")
    return int(space.n)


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
    if isinstance(num_of_episodes, bool) or not isinstance(num_of_episodes, numbers.Integral) or num_of_episodes < 0:
        raise ValueError(f"num_of_episodes must be a non-negative int, got {num_of_episodes!r}")
    if not isinstance(gamma, numbers.Real) or not 0.0 <= gamma <= 1.0:
        raise ValueError(f"gamma must be a number in [0, 1], got {gamma!r}")
    return int(num_of_episodes)


def _returns(episode: Episode, gamma: float) -> list[float]:
    """``G_t = R_{t+1} + gamma * G_{t+1}``, computed backwards (as the core computes it)."""
    out = [0.0] * len(episode)
    g = 0.0
    for i in range(len(episode) - 1, -1, -1):
        g = episode[i][2] + gamma * g
        out[i] = g
    return out


def _progress(total: int, progress: bool, desc: str):
    if not progress:
        return None
    from tqdm.auto import tqdm

    return tqdm(total=total, desc=desc, unit="ep", unit_scale=True)


def _run_native(algo: Any, num_of_episodes: int, progress: bool, desc: str, on_chunk=None) -> None:
    bar = _progress(num_of_episodes, progress, desc)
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


def _q_from_native(n_actions: int, q: np.ndarray, counts: np.ndarray) -> QTable:
    table = QTable(n_actions)
    visited = np.flatnonzero(counts.sum(axis=1) > 0)
    for i in visited:
        obs = _BJ_OBS[i]
        table[obs] = q[i].copy()
        table.counts[obs] = counts[i].copy()
    return table


def _policy_table(policy: Any) -> np.ndarray | None:
    """The native form of a built-in policy: an action per observation index (None for
    the random policy), or False when the policy can only run in Python."""
    if isinstance(policy, RandomPolicy):
        return None
    if isinstance(policy, StickAt):
        return np.array([policy(o) for o in _BJ_OBS], dtype=np.int64)
    if isinstance(policy, Mapping):
        return np.array([int(policy.get(o, 0)) for o in _BJ_OBS], dtype=np.int64)
    return False


def _act(policy: Any, obs: Observation, n_actions: int, rng: np.random.Generator) -> int:
    if isinstance(policy, RandomPolicy):
        return int(rng.integers(0, n_actions))
    if isinstance(policy, Mapping):
        return int(policy.get(obs, 0))
    return policy(obs)


# -- the lecture's functions --------------------------------------------------------------
def epsilon_greedy_action(epsilon: float, number_of_actions: int, Q: Iterable[float], *, seed=None) -> int:
    """The lecture's epsilon-greedy choice: probability ``epsilon / n`` for every action and
    ``1 - epsilon + epsilon / n`` for ``argmax(Q)``.

    ``seed`` is an int (a fresh generator), a ``numpy.random.Generator`` to draw from, or
    None for fastgym's module-wide generator.
    """
    if not isinstance(epsilon, numbers.Real) or not 0.0 <= epsilon <= 1.0:
        raise ValueError(f"epsilon must be a number in [0, 1], got {epsilon!r}")
    if isinstance(number_of_actions, bool) or not isinstance(number_of_actions, numbers.Integral) or number_of_actions < 1:
        raise ValueError(f"number_of_actions must be a positive int, got {number_of_actions!r}")
    q = np.asarray(Q, dtype=float)
    if q.shape != (number_of_actions,):
        raise ValueError(f"Q must hold {number_of_actions} action values, got shape {q.shape}")
    if isinstance(seed, np.random.Generator):
        rng = seed
    elif seed is None:
        rng = _module_rng
    else:
        rng = np.random.default_rng(_check_seed(seed))
    return _epsilon_greedy(epsilon, number_of_actions, q, rng)


def _epsilon_greedy(epsilon: float, n: int, q: np.ndarray, rng: np.random.Generator) -> int:
    policy = np.ones(n) * epsilon / n
    policy[np.argmax(q)] = 1 - epsilon + (epsilon / n)
    return int(rng.choice(n, p=policy))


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
        policy: with no generator, the policy to follow: a callable ``obs -> action``, a
            dict, ``StickAt(20)`` / ``"stick_at_20"``, or ``RandomPolicy()`` / ``"random"``.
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
        _check_seed(seed)
    desc = "first-visit MC prediction" if first_visit else "every-visit MC prediction"
    if episode_generator is not None:
        if policy is not None:
            raise TypeError("give either episode_generator or policy=, not both")
        _seed_env(env, seed)
        return _generic_prediction(n, n_actions, lambda: episode_generator(env), gamma, first_visit, progress, desc)
    if policy is None:
        raise TypeError(
            "prediction needs an episode_generator (as in the lecture) or policy= "
            "(e.g. fastgym.mc.StickAt(20), 'random', or a callable obs -> action)"
        )
    policy = _resolve_policy(policy)
    rng = agent_rng(seed)
    native, max_steps = _native_env(env)
    table = _policy_table(policy) if native is not None else False
    if table is not False:
        native._seed(seed)
        algo = _core.BlackjackMcPrediction(native._core, _rng_state(rng), table, float(gamma), first_visit, max_steps)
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
    bar = _progress(n, progress, desc)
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
        raise TypeError("every_visit_mc_control needs alpha, the step size (the lecture uses 0.01)")
    for name, value, lo, hi in (
        ("alpha", alpha, 0.0, 1.0),
        ("epsilon", epsilon, 0.0, 1.0),
        ("epsilon_decay", epsilon_decay, 0.0, 1.0),
        ("epsilon_min", epsilon_min, 0.0, 1.0),
    ):
        if isinstance(value, bool) or not isinstance(value, numbers.Real) or not lo <= value <= hi or value != value:
            raise ValueError(f"{name} must be a number in [{lo}, {hi}], got {value!r}")
    if alpha == 0.0:
        raise ValueError("alpha must be greater than 0 (an alpha of 0 never learns)")
    n_actions = _n_actions(env)
    if seed is not None:
        _check_seed(seed)
    desc = "constant-alpha MC control"

    if episode_generator is not None:
        _seed_env(env, seed)
        Q = QTable(n_actions)
        bar = _progress(n, progress, desc)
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
    native, max_steps = _native_env(env)
    if native is not None:
        native._seed(seed)
        algo = _core.BlackjackConstantAlphaControl(
            native._core, _rng_state(rng), float(alpha), float(gamma), float(epsilon),
            float(epsilon_decay), float(epsilon_min), max_steps,
        )
        callback = None
        if on_chunk is not None:
            def callback(done: int) -> None:
                on_chunk(done, _q_from_native(n_actions, algo.q(), algo.counts()))
        _run_native(algo, n, progress, desc, callback)
        native._core.set_rng_state(algo.env_rng_state())
        return _q_from_native(n_actions, algo.q(), algo.counts())

    Q = QTable(n_actions)
    bar = _progress(n, progress, desc)
    first_seed = seed
    for _ in range(n):
        epsilon = max(epsilon * epsilon_decay, epsilon_min)
        eps = epsilon
        episode = _play(env, lambda obs: _epsilon_greedy(eps, n_actions, Q[obs], rng), first_seed)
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


__all__ = [
    "QTable",
    "StickAt",
    "RandomPolicy",
    "agent_rng",
    "epsilon_greedy_action",
    "every_visit_mc_prediction",
    "first_visit_mc_prediction",
    "every_visit_mc_control",
]
