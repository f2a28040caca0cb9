"""Tabular Q-learning speed, native against plain Python, measured in one run.

For each of FrozenLake-v1, FrozenLake8x8-v1, Taxi-v4 and CliffWalking-v1:

1. fastgym's native Q-learning: ``fastgym.td.q_learning`` on ``fastgym.make(id)``, the whole
   run in Rust on one core;
2. a plain Python Q-learning loop, written below as one would write it for a course (a NumPy
   Q table, epsilon-greedy with ``np.random``), on Gymnasium's own ``gymnasium.make(id)``.

Both learn from scratch with the same settings (``--alpha``, ``--gamma``, ``--epsilon``) for
the same number of episodes (``--episodes``), so they play episodes of the same kind (long
ones early, shorter ones as they learn) and episodes/s compare like for like; steps/s too.
A native run is over in milliseconds, so one native measurement repeats the run (seeds 0,
1, ...) until ``--native-seconds`` have passed. Each figure is the median of ``--repeats``
measurements.

Run: ``python benchmarks/bench_td.py [--repeats 5] [--episodes 1000]``. Prints a table and
writes ``benchmarks/out/td.json``.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from _common import median, save

import fastgym
from fastgym import td

ENVS = ("FrozenLake-v1", "FrozenLake8x8-v1", "Taxi-v4", "CliffWalking-v1")


# -- the plain Python loop ----------------------------------------------------------------
def python_q_learning(env, num_of_episodes, alpha, gamma, epsilon):
    """Q-learning as a plain loop; returns the Q table and the number of steps played."""
    n_actions = env.action_space.n
    Q = np.zeros((env.observation_space.n, n_actions))
    steps = 0
    for _ in range(num_of_episodes):
        state, _ = env.reset()
        done = False
        while not done:
            if np.random.random() < epsilon:
                action = np.random.randint(n_actions)
            else:
                action = int(np.argmax(Q[state]))
            next_state, reward, terminated, truncated, _ = env.step(action)
            target = reward if terminated else reward + gamma * np.max(Q[next_state])
            Q[state, action] += alpha * (target - Q[state, action])
            state = next_state
            done = terminated or truncated
            steps += 1
    return Q, steps


# -- measurements -------------------------------------------------------------------------
def measure_python(env_id: str, episodes: int, settings: dict, seed: int) -> tuple[float, float]:
    """(episodes/s, steps/s) of one plain-Python run on Gymnasium's env."""
    env = gym.make(env_id)
    env.reset(seed=seed)
    np.random.seed(seed)
    start = time.perf_counter()
    _, steps = python_q_learning(env, episodes, **settings)
    seconds = time.perf_counter() - start
    return episodes / seconds, steps / seconds


def measure_native(
    env_id: str, episodes: int, settings: dict, min_seconds: float, first_seed: int
) -> tuple[float, float]:
    """(episodes/s, steps/s) of native runs of ``episodes`` each, repeated for ``min_seconds``."""
    done_episodes = done_steps = 0
    seed = first_seed
    start = time.perf_counter()
    while True:
        result = td.q_learning(fastgym.make(env_id), episodes, seed=seed, **settings)
        done_episodes += episodes
        done_steps += int(result.lengths.sum())
        seed += 1
        seconds = time.perf_counter() - start
        if seconds >= min_seconds:
            return done_episodes / seconds, done_steps / seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--repeats", type=int, default=5, help="measurements of each (the median is reported)")
    parser.add_argument("--episodes", type=int, default=1000, help="episodes per learning run, both ways")
    parser.add_argument("--native-seconds", type=float, default=0.25, help="least time of one native measurement")
    parser.add_argument("--alpha", type=float, default=0.1, help="step size (default 0.1)")
    parser.add_argument("--gamma", type=float, default=0.99, help="discount (default 0.99)")
    parser.add_argument("--epsilon", type=float, default=0.1, help="exploration (default 0.1)")
    parser.add_argument("--envs", default=",".join(ENVS), help=f"comma-separated env ids (default {','.join(ENVS)})")
    args = parser.parse_args()
    settings = {"alpha": args.alpha, "gamma": args.gamma, "epsilon": args.epsilon}

    results: dict = {"settings": {**settings, "episodes": args.episodes, "repeats": args.repeats}, "envs": {}}
    for env_id in (e.strip() for e in args.envs.split(",") if e.strip()):
        td.q_learning(fastgym.make(env_id), args.episodes, seed=0, **settings)  # warm up
        native = [
            measure_native(env_id, args.episodes, settings, args.native_seconds, 1000 * i) for i in range(args.repeats)
        ]
        python = [measure_python(env_id, args.episodes, settings, i) for i in range(args.repeats)]
        row = {
            "native_episodes_per_s": median([e for e, _ in native]),
            "native_steps_per_s": median([s for _, s in native]),
            "python_gymnasium_episodes_per_s": median([e for e, _ in python]),
            "python_gymnasium_steps_per_s": median([s for _, s in python]),
            "raw": {"native": native, "python_gymnasium": python},
        }
        row["ratio_episodes"] = row["native_episodes_per_s"] / row["python_gymnasium_episodes_per_s"]
        row["ratio_steps"] = row["native_steps_per_s"] / row["python_gymnasium_steps_per_s"]
        results["envs"][env_id] = row

    print(
        f"Q-learning, {args.episodes:,} episodes a run from scratch (alpha={args.alpha}, gamma={args.gamma}, "
        f"epsilon={args.epsilon}), median of {args.repeats} measurements"
    )
    head = f"{'env':<18} {'native ep/s':>12} {'native steps/s':>15} {'Python ep/s':>12} {'Python steps/s':>15} {'ratio':>8}"
    print(head)
    print("-" * len(head))
    for env_id, row in results["envs"].items():
        print(
            f"{env_id:<18} {row['native_episodes_per_s']:>12,.0f} {row['native_steps_per_s']:>15,.0f} "
            f"{row['python_gymnasium_episodes_per_s']:>12,.0f} {row['python_gymnasium_steps_per_s']:>15,.0f} "
            f"{row['ratio_steps']:>7.0f}x"
        )
    print(
        "native: fastgym.td.q_learning on fastgym.make(id); Python: the plain loop on gymnasium.make(id); "
        "ratio of steps/s"
    )
    print(f"wrote {save('td', results)}")


if __name__ == "__main__":
    main()
