"""Sutton & Barto, Figure 5.4: ordinary importance sampling does not settle on the one-state
MDP of Example 5.5, where its estimates have infinite variance; weighted sampling does at once.

``InfiniteVariance-v0`` has one state ``s`` and two actions: *right* ends the episode with
reward 0; *left* returns to ``s`` with probability 0.9 and otherwise ends it with reward +1.
The target policy always goes left, so ``v(s) = 1``; the behaviour policy picks either action
with probability 1/2. Ten runs of first-visit ordinary importance sampling
(``fastgym.mc.off_policy_state_value(..., weighted=False)``, natively) wander for ever on a log
scale of episodes, while weighted importance sampling from the same episodes is exactly 1 after
the first episode that ends by going left. The exact value comes from ``fastgym.dp.evaluate``.

    python examples/sutton_barto/figure_5_4.py                  # 10 runs of 10 million episodes
    python examples/sutton_barto/figure_5_4.py --episodes 1e8   # the book's range (ten times as long)
    python examples/sutton_barto/figure_5_4.py --budget 0.001   # a smoke test

Writes ``figure_5_4.png`` into ``--out``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
from concurrent.futures import ThreadPoolExecutor, as_completed
from dataclasses import dataclass, field
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")  # headless unless a backend is chosen


@dataclass
class Settings:
    runs: int = field(default=10, metadata={"help": "independent runs (seeds 0, 1, ...), one line each"})
    episodes: int = field(default=10_000_000, metadata={"help": "episodes per run (the book shows 100 million)"})
    budget: float = field(default=1.0, metadata={"help": "multiplies the number of episodes"})
    points: int = field(default=400, metadata={"help": "checkpoints per run, evenly spaced in log scale"})
    workers: int = field(
        default=os.cpu_count() or 1,
        metadata={"help": "threads playing runs at once (the native runs release the interpreter lock)"},
    )
    out: Path = field(default=Path("results/sutton_barto"), metadata={"help": "folder the picture is written to"})


def parse_settings(argv: list[str] | None = None) -> Settings:
    """Every field of ``Settings`` as a command-line flag, with its help text."""
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    for f in dataclasses.fields(Settings):
        convert = {"int": lambda s: int(float(s)), "float": float, "Path": Path}[f.type]
        parser.add_argument(f"--{f.name.replace('_', '-')}", type=convert, default=f.default, help=f.metadata["help"])
    return Settings(**vars(parser.parse_args(argv)))


LEFT, RIGHT, S = 0, 1, 0
#: The target policy: always left (the terminal state's action never matters).
ALWAYS_LEFT = {0: LEFT, 1: LEFT}


def main(settings: Settings) -> dict:
    import matplotlib.pyplot as plt
    import numpy as np
    from tqdm.auto import tqdm

    import fastgym
    from fastgym import dp, mc

    exact = float(dp.evaluate(fastgym.make("InfiniteVariance-v0"), ALWAYS_LEFT).v[S])
    n = max(1, round(settings.episodes * settings.budget))
    at = np.unique(np.geomspace(1, n, settings.points).round().astype(np.int64))

    def run(job: tuple[int, bool]) -> np.ndarray:
        seed, weighted = job
        env = fastgym.make("InfiniteVariance-v0")
        return mc.off_policy_state_value(
            env, S, n, ALWAYS_LEFT, mc.RandomPolicy(), weighted=weighted, checkpoints=at, seed=seed
        )

    jobs = [(seed, weighted) for weighted in (False, True) for seed in range(settings.runs)]
    results = {}
    # Progress as `fastgym learn` shows it: the episodes of all runs (each counted when its run ends).
    with (
        ThreadPoolExecutor(max_workers=max(1, settings.workers)) as pool,
        tqdm(total=n * len(jobs), desc="importance-sampling runs", unit="ep", unit_scale=True) as bar,
    ):
        futures = {pool.submit(run, job): job for job in jobs}
        for future in as_completed(futures):
            results[futures[future]] = future.result()
            bar.update(n)
    ordinary = np.stack([results[(s, False)] for s in range(settings.runs)])
    weighted = np.stack([results[(s, True)] for s in range(settings.runs)])

    print("plotting ...", flush=True)
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.8), sharey=True, layout="constrained")
    for ax, runs, name in ((axes[0], ordinary, "Ordinary"), (axes[1], weighted, "Weighted")):
        for _seed, curve in enumerate(runs):
            ax.plot(at, curve, linewidth=1, alpha=0.85)
        ax.axhline(exact, color="black", linestyle="--", linewidth=1, label=f"v(s) = {exact:g} (fastgym.dp)")
        ax.set_xscale("log")
        ax.set_xlabel("Episodes (log scale)")
        ax.set_title(f"{name} importance sampling, {settings.runs} runs")
        ax.grid(True, alpha=0.3)
        ax.legend(frameon=False, loc="upper right")
    axes[0].set_ylabel("Monte Carlo estimate of v(s)\nunder the target policy")
    top = max(2.0, float(np.nanmax(ordinary)) * 1.05)
    axes[0].set_ylim(0, min(top, 3.0))
    fig.suptitle("Figure 5.4: the one-state MDP of Example 5.5 (InfiniteVariance-v0)")

    settings.out.mkdir(parents=True, exist_ok=True)
    path = settings.out / "figure_5_4.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)

    final_o, final_w = ordinary[:, -1], weighted[:, -1]
    print(f"exact v(s) = {exact:g}; after {n:,} episodes, over {settings.runs} runs:")
    print(
        f"  ordinary IS: estimates {np.min(final_o):.3f} .. {np.max(final_o):.3f} "
        f"(mean {final_o.mean():.3f}, spread sd {final_o.std():.3f})"
    )
    print(f"  weighted IS: estimates {np.min(final_w):.3f} .. {np.max(final_w):.3f}")
    print(f"wrote {path}")
    return {"path": path, "exact": exact, "episodes": n, "checkpoints": at, "ordinary": ordinary, "weighted": weighted}


if __name__ == "__main__":
    main(parse_settings())
