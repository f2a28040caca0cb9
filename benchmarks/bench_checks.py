"""CPU time of the native loops that look for Ctrl-C (issue 18.1), for comparing two builds.

The Ctrl-C checks sit in the batch step and reset (every 8,192 sub-envs), the DP sweeps
(every sweep and every 4,096 states) and the native MC and TD runs. Each measurement here
times one of those loops by the process's CPU time (``time.process_time``: every thread of
the process, so a parallel batch step counts all its threads' work), not the wall clock,
which the other jobs of a shared machine stretch.

Run it once per build, alternating, for instance with ``PYTHONPATH`` pointing at each build's
``python`` directory::

    for rep in 1 2 3 4 5; do
        for build in old new; do
            PYTHONPATH=$build/python python benchmarks/bench_checks.py --label $build >> checks.jsonl
        done
    done
    python benchmarks/bench_checks.py --summarize checks.jsonl

Each run prints one JSON line: the label, fastgym's path and each measurement's CPU time
per unit (nanoseconds per sub-env step or reset, milliseconds per DP solve, nanoseconds per
MC episode or TD step), the median of ``--repeats`` timings. ``--summarize`` prints each
measurement's median over the runs of each label (with the least and greatest run) and
the ratio of the two labels' medians.
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from collections import defaultdict
from collections.abc import Callable


def cpu(fn: Callable[[], int], repeats: int) -> float:
    """The median CPU seconds per unit of ``repeats`` calls of ``fn`` (which returns its units)."""
    fn()  # warm up: first allocations, lazy imports
    per_unit = []
    for _ in range(repeats):
        start = time.process_time()
        units = fn()
        per_unit.append((time.process_time() - start) / units)
    return statistics.median(per_unit)


def measurements() -> dict[str, tuple[Callable[[], int], float]]:
    """Each measurement: a function doing one timed run (returning its units) and the factor
    that turns seconds per unit into the unit printed."""
    import numpy as np

    import fastgym
    from fastgym import dp, mc, td

    out: dict[str, tuple[Callable[[], int], float]] = {}
    for env_id in ("CartPole-v1", "FrozenLake-v1"):
        for n in (1024, 65536):
            env = fastgym.make_vec(env_id, n)
            env.reset(seed=0)
            actions = [np.random.default_rng(k).integers(0, 2, n) for k in range(8)]
            steps = max(1, 2_000_000 // n)

            def step(env=env, actions=actions, steps=steps, n=n) -> int:
                for k in range(steps):
                    env.step(actions[k % 8])
                return steps * n

            out[f"vector step {env_id} N={n} (ns/sub-env step)"] = (step, 1e9)
        env = fastgym.make_vec(env_id, 65536)
        env.reset(seed=0)

        def reset(env=env) -> int:
            for _ in range(8):
                env.reset()  # unseeded: each sub-env draws from its generator, no seeding
            return 8 * 65536

        out[f"vector reset {env_id} N=65536 (ns/sub-env reset)"] = (reset, 1e9)
    for env_id in ("FrozenLake8x8-v1", "Taxi-v4"):
        model = dp.tabular_model(fastgym.make(env_id).unwrapped)

        def solve(model=model) -> int:
            dp.value_iteration(model, gamma=0.99, theta=1e-10)
            return 1

        out[f"value iteration {env_id} (ms/solve)"] = (solve, 1e3)
    model = dp.tabular_model(fastgym.make("FrozenLake8x8-v1").unwrapped)

    def evaluate(model=model) -> int:
        dp.policy_iteration(model, gamma=0.99, theta=1e-10)
        return 1

    out["policy iteration FrozenLake8x8-v1 (ms/solve)"] = (evaluate, 1e3)

    def q_learning() -> int:
        result = td.q_learning(fastgym.make("FrozenLake-v1"), 20_000, alpha=0.1, gamma=0.99, epsilon=0.1, seed=1)
        return int(result.lengths.sum())

    out["Q-learning FrozenLake-v1 (ns/step)"] = (q_learning, 1e9)

    def mc_control() -> int:
        mc.every_visit_mc_control(fastgym.make("Blackjack-v1"), 200_000, alpha=0.01, gamma=1.0, seed=2)
        return 200_000

    out["constant-alpha MC control Blackjack-v1 (ns/episode)"] = (mc_control, 1e9)
    return out


def summarize(path: str) -> None:
    runs: dict[str, dict[str, list[float]]] = defaultdict(lambda: defaultdict(list))
    with open(path) as f:
        for line in f:
            run = json.loads(line)
            for name, value in run["results"].items():
                runs[run["label"]][name].append(value)
    labels = list(runs)
    names = list(runs[labels[0]])
    print(
        "| measurement | " + " | ".join(f"{label} (median of {len(runs[label][names[0]])})" for label in labels), end=""
    )
    print(" | ratio |" if len(labels) == 2 else " |")
    print("|---|" + "---:|" * (len(labels) + (len(labels) == 2)))
    for name in names:
        medians = [statistics.median(runs[label][name]) for label in labels]
        cells = " | ".join(
            f"{m:,.3g} ({min(runs[label][name]):,.3g}-{max(runs[label][name]):,.3g})"
            for label, m in zip(labels, medians)
        )
        ratio = f" | {medians[1] / medians[0]:.3f}" if len(labels) == 2 else ""
        print(f"| {name} | {cells}{ratio} |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--label", default="build", help="the name of this build in the output")
    parser.add_argument("--repeats", type=int, default=3, help="timings of each measurement (the median is kept)")
    parser.add_argument("--summarize", metavar="JSONL", help="summarize the lines of earlier runs instead")
    args = parser.parse_args()
    if args.summarize:
        summarize(args.summarize)
        return
    import fastgym

    results = {name: cpu(fn, args.repeats) * scale for name, (fn, scale) in measurements().items()}
    json.dump({"label": args.label, "fastgym": fastgym.__file__, "results": results}, sys.stdout)
    print()


if __name__ == "__main__":
    main()
