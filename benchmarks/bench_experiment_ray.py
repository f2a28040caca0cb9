"""An experiment grid on the local backend against the same grid on Ray, on this machine.

A grid of many short runs is the common case (the native algorithms play a run of 20,000
Blackjack episodes in milliseconds), so what matters is the per-run overhead each backend adds
to the runs' own time. For each backend the grid is run ``--repeats`` times into fresh folders;
the figures are medians. Ray is started once, as a local instance with ``--workers`` CPUs (the
start-up time is reported on its own), and the Ray runs use the default batching (about four
tasks per CPU) and, for comparison, one run per task (``batch=1``).

    python benchmarks/bench_experiment_ray.py --runs 200 --repeats 3
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))

from _common import machine, save  # noqa: E402

from fastgym import experiment as ex  # noqa: E402


def grid(runs: int, episodes: int) -> ex.ExperimentConfig:
    alphas = [0.02, 0.01, 0.005, 0.002]
    seeds = range(max(1, runs // len(alphas)))
    return ex.ExperimentConfig(
        algorithms=["constant_alpha"], params={"alpha": alphas}, seeds=seeds, episodes=episodes, checkpoints=2
    )


def timed(fn) -> float:
    start = time.perf_counter()
    fn()
    return time.perf_counter() - start


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", type=int, default=200)
    ap.add_argument("--episodes", type=int, default=20_000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--workers", type=int, default=2)
    args = ap.parse_args()
    import ray

    config = grid(args.runs, args.episodes)
    n = len(config.units())
    results: dict[str, list[float]] = {"serial": [], "local": [], "ray": [], "ray_batch1": []}
    start = time.perf_counter()
    ray.init(num_cpus=args.workers, include_dashboard=False, log_to_driver=False)
    ray_start = time.perf_counter() - start
    try:
        for _ in range(args.repeats):
            with tempfile.TemporaryDirectory() as tmp:
                out = Path(tmp)
                results["serial"].append(timed(lambda: ex.run_experiment(config, out / "s", workers=0, progress=False)))
                results["local"].append(
                    timed(lambda: ex.run_experiment(config, out / "l", workers=args.workers, progress=False))
                )
                results["ray"].append(
                    timed(lambda: ex.run_experiment(config, out / "r", backend="ray", progress=False))
                )
                results["ray_batch1"].append(
                    timed(lambda: ex.run_experiment(config, out / "r1", backend="ray", batch=1, progress=False))
                )
    finally:
        ray.shutdown()
    medians = {k: statistics.median(v) for k, v in results.items()}
    serial = medians["serial"]
    print(
        f"{n} runs of {args.episodes:,} episodes; {args.workers} workers; {args.repeats} repeats; Ray start {ray_start:.1f} s"
    )
    print(f"{'backend':<12} {'wall s':>8} {'per run ms':>11} {'overhead/run ms':>16}")
    for k, v in medians.items():
        # overhead: the wall time beyond the serial run's, with the workers' parallelism counted
        ideal = serial if k == "serial" else serial / args.workers
        print(f"{k:<12} {v:8.2f} {1000 * v / n:11.2f} {1000 * (v - ideal) / n:16.2f}")
    save(
        "experiment_ray",
        {"machine": machine(), "runs": n, "episodes": args.episodes, "ray_start": ray_start, "results": results},
    )


if __name__ == "__main__":
    main()
