"""How long fastgym.plot takes to draw the lecture's pictures, against seaborn's heatmaps.

Three jobs, each in a fresh Python process (as ``fastgym learn`` runs it: importing matplotlib
is part of the cost), each timed from the call to the last ``savefig``:

- ``plot_v``: ``plot_v(V, reference=exact)`` (6 annotated heatmaps) and ``savefig``;
- ``plot_policy``: ``plot_policy(policy, reference=optimal)`` (4 heatmaps) and ``savefig``;
- ``learn``: the main job's plotting, both figures saved as ``fastgym learn`` saves them
  (``dpi=120, bbox_inches="tight"``).

The peer, measured in the same run: the same figures with every panel drawn by
``seaborn.heatmap`` (how fastgym.plot drew them before; seaborn draws the whole figure once per
heatmap to check its tick labels). ``V`` is the exact optimal values plus a little noise, the
policy the exact optimum with two states flipped, as after a long ``learn``.

Also: ``import fastgym`` beside ``import gymnasium`` (which it imports first), medians of
``--repeats`` fresh processes: the submodules are attributes imported on first use, so the bare
import costs what it did before they were.

Each figure is the median of ``--repeats`` runs, wall-clock and CPU seconds. The machine may be
shared: the load average is printed with the results, and only figures of one run compare.

Run: ``python benchmarks/bench_plot.py [--repeats 5] [--peer/--no-peer] [--peer-repeats N]``. Prints a table and
writes ``benchmarks/out/plot.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from _common import median, save

#: One job in a fresh process; prints {"wall": s, "cpu": s} for the drawing and saving.
JOB = r"""
import json, sys, tempfile, time
job, peer = sys.argv[1], sys.argv[2] == "seaborn"
import numpy as np
import fastgym
from fastgym import dp

best = dp.optimal(fastgym.make("Blackjack-v1"))
rng = np.random.default_rng(0)
V = {s: v + rng.normal(0, 0.02) for s, v in best.v.items()}
policy = dict(best.policy)
for s in ((12, 4, 0), (16, 10, 0)):
    policy[s] = 1 - policy[s]
wall, cpu = time.perf_counter(), time.process_time()
import matplotlib
matplotlib.use("Agg")
from fastgym import plot
if peer:
    import seaborn as sns

    def seaborn_heatmap(ax, data, sums, *, cmap, vmin, vmax, annot, fmt, title):
        sns.heatmap(data, ax=ax, cmap=cmap, vmin=vmin, vmax=vmax, annot=annot, fmt=fmt,
                    annot_kws={"fontsize": 7.5}, cbar=False, square=True, linewidths=0.5,
                    linecolor="white", xticklabels=plot.DEALER_LABELS, yticklabels=sums)
        ax.invert_yaxis()
        ax.set_title(title, fontsize=11)
        return ax.collections[0]

    plot._heatmap = seaborn_heatmap
out = tempfile.mkdtemp()
if job in ("plot_v", "learn"):
    plot.plot_v(V, reference=best.v).savefig(f"{out}/v.png", dpi=120, bbox_inches="tight")
if job in ("plot_policy", "learn"):
    plot.plot_policy(policy, reference=best.policy).savefig(f"{out}/p.png", dpi=120, bbox_inches="tight")
print(json.dumps({"wall": time.perf_counter() - wall, "cpu": time.process_time() - cpu}))
"""

JOBS = ("plot_v", "plot_policy", "learn")


def run_job(job: str, peer: str) -> dict:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = subprocess.run(
        [sys.executable, "-c", JOB, job, peer], capture_output=True, text=True, env=env, check=True, timeout=3600
    )
    return json.loads(out.stdout.strip().splitlines()[-1])


def import_seconds(module: str) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", f"import {module}"], check=True)
    return time.perf_counter() - start


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs per figure; medians are reported")
    parser.add_argument("--peer", action=argparse.BooleanOptionalAction, default=True, help="also time seaborn")
    parser.add_argument("--peer-repeats", type=int, default=None, help="runs of the seaborn peer (default --repeats)")
    args = parser.parse_args()

    peers = ["fastgym", "seaborn"] if args.peer else ["fastgym"]
    results: dict = {"load_before": os.getloadavg(), "jobs": {}}
    print(f"load average before: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"{'job':<12} {'drawn by':<9} {'wall s (median)':>16} {'cpu s (median)':>15}   runs (wall)")
    for job in JOBS:
        for peer in peers:
            repeats = args.repeats if peer == "fastgym" or args.peer_repeats is None else args.peer_repeats
            runs = [run_job(job, peer) for _ in range(repeats)]
            walls, cpus = [r["wall"] for r in runs], [r["cpu"] for r in runs]
            results["jobs"][f"{job}/{peer}"] = {"wall": walls, "cpu": cpus}
            shown = " ".join(f"{w:.2f}" for w in walls)
            print(f"{job:<12} {peer:<9} {median(walls):>16.2f} {median(cpus):>15.2f}   {shown}", flush=True)
    for module in ("fastgym", "gymnasium"):  # gymnasium: what importing fastgym imports first
        imports = [import_seconds(module) for _ in range(args.repeats)]
        results[f"import_{module}"] = imports
        print(f"import {module}: median {median(imports):.2f} s ({' '.join(f'{s:.2f}' for s in imports)})")
    results["load_after"] = os.getloadavg()
    print(f"load average after: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"wrote {save('plot', results)}")


if __name__ == "__main__":
    main()
