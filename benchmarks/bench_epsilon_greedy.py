"""The epsilon-greedy draw of fastgym's Python paths, against the lecture's, measured in one run.

fastgym.mc and fastgym.td play Gymnasium's envs (and any env behind a wrapper they cannot see
through) in Python, one epsilon-greedy draw a step. The lecture writes that draw as
``np.ones(n) * epsilon / n``, the greedy share on ``argmax(Q[s])`` and
``np.random.choice(n, p=policy)``; fastgym's ``_tabular.epsilon_greedy`` draws the same action
from the same double of the generator without building arrays (tests/test_tabular.py proves
the two equal draw for draw). This times both on one generator each, for a few action counts,
then one whole Python-path run: ``mc.every_visit_mc_control`` (the lecture's alpha 0.01) on
Gymnasium's Blackjack.

Each figure is the median of ``--repeats`` runs. Run:
``python benchmarks/bench_epsilon_greedy.py [--repeats 5] [--draws 100000] [--episodes 20000]``.
Writes ``benchmarks/out/epsilon_greedy.json``.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
import numpy as np
from _common import median, save

from fastgym import _tabular, mc


def lecture_draw(epsilon: float, n: int, q: np.ndarray, rng: np.random.Generator) -> int:
    """The lecture's epsilon_greedy_action, drawing from ``rng``."""
    policy = np.ones(n) * epsilon / n
    policy[np.argmax(q)] = 1 - epsilon + (epsilon / n)
    return int(rng.choice(n, p=policy))


def per_draw(draw, n: int, draws: int) -> float:
    """CPU microseconds a draw, over ``draws`` draws on one generator."""
    rng = np.random.default_rng(0)
    q = np.linspace(0.0, 1.0, n)
    start = time.process_time()
    for _ in range(draws):
        draw(0.1, n, q, rng)
    return (time.process_time() - start) / draws * 1e6


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--draws", type=int, default=100_000)
    parser.add_argument("--episodes", type=int, default=20_000)
    args = parser.parse_args()
    results: dict = {"draw": {}, "control": {}}
    for n in (2, 4, 6):
        ours = [per_draw(_tabular.epsilon_greedy, n, args.draws) for _ in range(args.repeats)]
        theirs = [per_draw(lecture_draw, n, args.draws) for _ in range(args.repeats)]
        results["draw"][n] = {"fastgym_us": median(ours), "lecture_us": median(theirs)}
        print(
            f"draw, {n} actions: fastgym {median(ours):6.2f} µs  lecture {median(theirs):6.2f} µs  "
            f"{median(theirs) / median(ours):4.1f}x"
        )
    env = gym.make("Blackjack-v1", sab=True)
    times = []
    for seed in range(args.repeats):
        start = time.process_time()
        mc.every_visit_mc_control(env, args.episodes, alpha=0.01, seed=seed)
        times.append(time.process_time() - start)
    rate = args.episodes / median(times)
    results["control"] = {"episodes": args.episodes, "cpu_s": median(times), "episodes_per_s": rate}
    print(f"every_visit_mc_control on Gymnasium's Blackjack: {median(times):.2f} CPU s, {rate:,.0f} episodes/s")
    print("wrote", save("epsilon_greedy", results))


if __name__ == "__main__":
    main()
