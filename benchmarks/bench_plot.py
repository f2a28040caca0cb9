"""How long fastgym.plot takes to draw the lecture's pictures, against seaborn's heatmaps.

Three jobs, each in a fresh Python process (as ``fastgym learn`` runs it), each timed from the
first call to the last ``savefig``, and apart from that the imports before it (``matplotlib``
with the Agg backend, ``matplotlib.pyplot`` and ``fastgym.plot``: a cost a user pays once per
process, whatever is drawn):

- ``plot_v``: ``plot_v(V, reference=exact)`` (6 annotated heatmaps) and ``savefig``;
- ``plot_policy``: ``plot_policy(policy, reference=optimal)`` (4 heatmaps) and ``savefig``;
- ``learn``: the main job's plotting, both figures saved as ``fastgym learn`` saves them
  (``dpi=120, bbox_inches="tight"``, the policy first).

The peer, measured in the same run: the same figures with every panel drawn by
``seaborn.heatmap`` (how fastgym.plot drew them before; seaborn draws the whole figure once per
heatmap to check its tick labels). ``V`` is the exact optimal values plus a little noise, the
policy the exact optimum with two states flipped, as after a long ``learn``.

Also, each round: a bare ``import matplotlib.pyplot`` in a fresh process (CPU seconds of the
import alone), what any matplotlib user pays; and at the end ``import fastgym`` beside ``import
gymnasium`` (which it imports first), medians of ``--repeats`` fresh processes.

The baseline, measured in the same minutes: the same jobs drawn by ``fastgym/plot.py`` as it is
at git revision ``--baseline`` (default ``main``; ``none`` to skip), loaded from that revision's
file in place of ``fastgym.plot``. Its runs alternate with this tree's, one of each per round,
so both see the same load.

Each figure is the median of ``--repeats`` runs, wall-clock and CPU seconds (``process_time``).
The machine may be shared: the load average is printed with the results, and only figures of
one run compare. Each round also times a plain ``sum(range(10**7))`` in a fresh process (about
0.15 CPU seconds on this machine idle): its median over the run divided by 0.15 is the machine's
CPU inflation, and the estimate columns divide CPU seconds by it, a crude estimate of the
figure on a quiet machine.

Run: ``python benchmarks/bench_plot.py [--repeats 5] [--peer/--no-peer] [--peer-repeats N] [--baseline REV]``.
Prints a table and writes ``benchmarks/out/plot.json``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from _common import median, save

#: One job in a fresh process; prints {"wall": s, "cpu": s, "import_wall": s, "import_cpu": s}:
#: the drawing and saving, and before it importing matplotlib, pyplot and fastgym.plot. Its
#: arguments: the job, the peer, and optionally the file to load as fastgym.plot (the baseline).
JOB = r"""
import importlib.util, json, sys, tempfile, time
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
import matplotlib.pyplot
if len(sys.argv) > 3:  # the baseline: another revision's fastgym/plot.py
    spec = importlib.util.spec_from_file_location("fastgym_plot_baseline", sys.argv[3])
    plot = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = plot
    spec.loader.exec_module(plot)
else:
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
imported = {"import_wall": time.perf_counter() - wall, "import_cpu": time.process_time() - cpu}
wall, cpu = time.perf_counter(), time.process_time()
out = tempfile.mkdtemp()
if job in ("plot_policy", "learn"):  # fastgym learn draws the policy first
    plot.plot_policy(policy, reference=best.policy).savefig(f"{out}/p.png", dpi=120, bbox_inches="tight")
if job in ("plot_v", "learn"):
    plot.plot_v(V, reference=best.v).savefig(f"{out}/v.png", dpi=120, bbox_inches="tight")
print(json.dumps({"wall": time.perf_counter() - wall, "cpu": time.process_time() - cpu, **imported}))
"""

JOBS = ("plot_v", "plot_policy", "learn")
#: CPU seconds of CALIBRATION in a fresh process on this machine when it is idle.
IDLE_CALIBRATION = 0.15
CALIBRATION = "import time; c = time.process_time(); sum(range(10**7)); print(time.process_time() - c)"
BARE_PYPLOT = "import time; c = time.process_time(); import matplotlib.pyplot; print(time.process_time() - c)"


def run_job(job: str, peer: str, plot_file: str | None = None) -> dict:
    env = {**os.environ, "MPLBACKEND": "Agg"}
    argv = [sys.executable, "-c", JOB, job, peer] + ([plot_file] if plot_file else [])
    out = subprocess.run(argv, capture_output=True, text=True, env=env, check=True, timeout=3600)
    return json.loads(out.stdout.strip().splitlines()[-1])


def cpu_seconds(code: str) -> float:
    """What ``code`` (which prints its own CPU seconds) prints, run in a fresh process."""
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    return float(out.stdout.strip())


def import_seconds(module: str) -> float:
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", f"import {module}"], check=True)
    return time.perf_counter() - start


def baseline_file(revision: str, directory: str) -> str:
    """``python/fastgym/plot.py`` as it is at git ``revision``, written into ``directory``."""
    root = Path(__file__).resolve().parent.parent
    text = subprocess.run(
        ["git", "-C", str(root), "show", f"{revision}:python/fastgym/plot.py"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    path = Path(directory) / "plot_baseline.py"
    path.write_text(text)
    return str(path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=5, help="runs per figure; medians are reported")
    parser.add_argument("--peer", action=argparse.BooleanOptionalAction, default=True, help="also time seaborn")
    parser.add_argument("--peer-repeats", type=int, default=None, help="runs of the seaborn peer (default --repeats)")
    parser.add_argument(
        "--baseline", default="main", help="git revision whose fastgym/plot.py to time alternately ('none': skip)"
    )
    args = parser.parse_args()

    with tempfile.TemporaryDirectory() as scratch:
        baseline = None if args.baseline == "none" else baseline_file(args.baseline, scratch)
        drawers = {"fastgym": ("fastgym", None)}
        if baseline:
            drawers[f"baseline {args.baseline}"] = ("fastgym", baseline)
        peer_repeats = args.repeats if args.peer_repeats is None else args.peer_repeats
        results: dict = {
            "load_before": os.getloadavg(),
            "baseline": args.baseline,
            "jobs": {},
            "calibration": [],
            "bare_pyplot_import_cpu": [],
        }
        print(f"load average before: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
        rows = []
        for job in JOBS:
            runs: dict[str, list[dict]] = {name: [] for name in drawers}
            for _ in range(args.repeats):  # one run of each per round: the same load for both
                results["calibration"].append(cpu_seconds(CALIBRATION))
                results["bare_pyplot_import_cpu"].append(cpu_seconds(BARE_PYPLOT))
                for name, (peer, plot_file) in drawers.items():
                    runs[name].append(run_job(job, peer, plot_file))
            if args.peer:
                runs["seaborn"] = [run_job(job, "seaborn") for _ in range(peer_repeats)]
            for name, done in runs.items():
                results["jobs"][f"{job}/{name}"] = {key: [r[key] for r in done] for key in done[0]}
                rows.append((job, name, done))
                cpus = [r["cpu"] for r in done]
                imports = [r["import_cpu"] for r in done]
                print(f"{job:<12} {name:<14} cpu {median(cpus):6.2f}  imports cpu {median(imports):6.2f}", flush=True)
        for module in ("fastgym", "gymnasium"):  # gymnasium: what importing fastgym imports first
            imports = [import_seconds(module) for _ in range(args.repeats)]
            results[f"import_{module}"] = imports
            print(f"import {module}: median {median(imports):.2f} s ({' '.join(f'{s:.2f}' for s in imports)})")
    results["load_after"] = os.getloadavg()
    calibration = results["calibration"]
    inflation = median(calibration) / IDLE_CALIBRATION
    results["inflation"] = inflation
    print(f"load average after: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    shown = " ".join(f"{c:.2f}" for c in calibration)
    print(f"sum(range(10**7)): median {median(calibration):.2f} CPU s ({shown}); idle {IDLE_CALIBRATION}")
    print(f"CPU inflation: {inflation:.1f}x")
    bare = results["bare_pyplot_import_cpu"]
    print(
        f"bare import matplotlib.pyplot: median {median(bare):.2f} CPU s "
        f"({' '.join(f'{c:.2f}' for c in bare)}), estimate {median(bare) / inflation:.2f}\n"
    )
    print(
        f"{'job':<12} {'drawn by':<14} {'wall s':>7} {'cpu s':>6} {'estimate':>8} "
        f"{'imports cpu':>11} {'estimate':>8}   runs (cpu)"
    )
    for job, name, done in rows:
        wall, cpu, imports = (median([r[key] for r in done]) for key in ("wall", "cpu", "import_cpu"))
        runs_shown = " ".join(f"{r['cpu']:.2f}" for r in done)
        print(
            f"{job:<12} {name:<14} {wall:>7.2f} {cpu:>6.2f} {cpu / inflation:>8.2f} "
            f"{imports:>11.2f} {imports / inflation:>8.2f}   {runs_shown}"
        )
    print(f"wrote {save('plot', results)}")


if __name__ == "__main__":
    main()
