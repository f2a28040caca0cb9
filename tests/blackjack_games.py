"""Many of Gymnasium's Blackjack games, played fast: the DP tests' Monte Carlo samples.

Gymnasium's Blackjack-v1 is pure Python (some 0.3 ms a game), so a sample large enough to
check fastgym.dp's values with power takes minutes. fastgym's Blackjack batch plays the same
games: sub-env ``i`` of a batch reset with ``seed`` is Gymnasium's env seeded ``seed + i``, game
for game (the env tests prove the env bit-identical; ``assert_traces_are_gymnasiums`` replays
some rows on Gymnasium's own env here too). ``play_batch`` plays a policy given as a table of
hit probabilities over the observation space, and sums what the tests estimate in NumPy
(independent of fastgym.mc and fastgym.dp): each game's return and, per observation, the
every-visit counts, return totals and squares."""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

import fastgym
from fastgym import dp

#: The observations, ``Tuple(Discrete(32), Discrete(11), Discrete(2))``, by flat index.
SIZE = int(np.prod(dp.OBS_SHAPE))
#: Decisions in a game at most: a hand past 21 ends it, so at most 11 hits and a stick.
LONGEST = 12


def hit_table(hit_probability: Callable[[Any], float]) -> np.ndarray:
    """``hit_probability(obs)`` at every observation the player decides at (``dp.DECISION_STATES``),
    0 (stick) elsewhere, as an array over the observation space. A deterministic policy gives 0
    or 1 (``int(policy(obs))``: 1 is hit)."""
    table = np.zeros(dp.OBS_SHAPE)
    for obs in dp.DECISION_STATES:
        table[obs] = float(hit_probability(obs))
    return table


@dataclass
class Sample:
    """What ``play_batch`` played: ``games`` returns, one per game; per flat observation index
    the every-visit ``count``, ``total`` and ``squares`` of the returns that followed a visit; and
    for each traced row its games as ``(observations, actions, reward)``."""

    returns: np.ndarray
    count: np.ndarray
    total: np.ndarray
    squares: np.ndarray
    traces: dict[int, list] = field(default_factory=dict)

    def every_visit(self) -> dict:
        """Per observation visited: the visits, the mean return that followed them and its
        standard error."""
        out = {}
        for i in np.nonzero(self.count)[0]:
            k = self.count[i]
            mean = self.total[i] / k
            var = max(self.squares[i] / k - mean * mean, 0.0)
            out[tuple(int(x) for x in np.unravel_index(i, dp.OBS_SHAPE))] = (int(k), mean, float(np.sqrt(var / k)))
        return out


def play_batch(table: np.ndarray, rows: int, games: int, seed: int, traced: Iterable[int] = (), **rules) -> Sample:
    """Plays ``games`` games on each of ``rows`` sub-envs of fastgym's Blackjack batch reset with
    ``seed``, hitting with ``table``'s probability at each observation (drawn from a generator
    seeded with ``seed``).

    Each row plays games back to back (the batch's default autoreset: the step after a game's
    last resets that row, its action unused) and stops counting at ``games``, so the sample is
    ``rows * games`` whole, independent games, none cut short."""
    env = fastgym.make_vec("Blackjack-v1", rows, **rules)
    obs, _ = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    flat = table.ravel()
    count, total, squares = np.zeros(SIZE), np.zeros(SIZE), np.zeros(SIZE)
    returns: list[np.ndarray] = []
    seen = np.zeros((rows, LONGEST), dtype=np.int64)  # the current game's observations, by index
    acted = np.zeros((rows, LONGEST), dtype=np.int64)  # and its actions
    length = np.zeros(rows, dtype=np.int64)
    played = np.zeros(rows, dtype=np.int64)
    resetting = np.zeros(rows, dtype=bool)
    traces: dict[int, list] = {row: [] for row in traced}
    while (played < games).any():
        index = np.ravel_multi_index(obs, dp.OBS_SHAPE)
        action = (rng.random(rows) < flat[index]).astype(np.int64)
        live = ~resetting & (played < games)
        seen[live, length[live]] = index[live]
        acted[live, length[live]] = action[live]
        length[live] += 1
        obs, reward, terminated, truncated, _ = env.step(action)
        ended = np.nonzero(live & (terminated | truncated))[0]
        paid = np.asarray(reward, dtype=np.float64)[ended]
        returns.append(paid)
        states = seen[ended][np.arange(LONGEST) < length[ended, None]]
        each = np.repeat(paid, length[ended])
        count += np.bincount(states, minlength=SIZE)
        total += np.bincount(states, weights=each, minlength=SIZE)
        squares += np.bincount(states, weights=each * each, minlength=SIZE)
        for row in traces.keys() & set(ended.tolist()):
            n = length[row]
            visited = zip(*(v.tolist() for v in np.unravel_index(seen[row, :n], dp.OBS_SHAPE)))
            traces[row].append((list(visited), acted[row, :n].tolist(), float(reward[row])))
        length[ended] = 0
        played[ended] += 1
        resetting = terminated | truncated
    env.close()
    return Sample(np.concatenate(returns), count, total, squares, traces)


def assert_traces_are_gymnasiums(sample: Sample, seed: int, games: int, **rules) -> None:
    """Each traced row of ``sample`` played Gymnasium's games: Gymnasium's own Blackjack-v1,
    seeded ``seed + row`` at its first reset only (as a sub-env is), stepped through the row's
    actions, shows the same observations, ends each game at its last action and pays the same."""
    assert sample.traces
    for row, played in sample.traces.items():
        assert len(played) == games, (row, len(played))
        env = gym.make("Blackjack-v1", **rules).unwrapped
        for k, (seen, actions, paid) in enumerate(played):
            obs, _ = env.reset(seed=seed + row if k == 0 else None)
            for t, action in enumerate(actions):
                assert tuple(int(x) for x in obs) == seen[t], (row, k, t, obs, seen[t])
                obs, reward, terminated, truncated, _ = env.step(action)
                assert (terminated or truncated) == (t == len(actions) - 1), (row, k, t)
            assert float(reward) == paid, (row, k, reward, paid)
