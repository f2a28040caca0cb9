"""Sutton & Barto, Figure 5.2: the policy and state values Monte Carlo ES (exploring starts)
finds for Blackjack, beside the exact optimum, and how many episodes it took.

Monte Carlo ES starts every episode at a random state of the book's 200 with a random first
action, then follows the greedy policy of Q; returns are averaged (the book's Figure 5.2 box,
``fastgym.mc.exploring_starts_mc_control``, played natively). The exact optimal policy and
values come from ``fastgym.dp.optimal`` under the book's rules (``sab=True``).

Some states are near ties: sticking and hitting are worth almost the same, so a sample
estimate takes very long to settle on the right side. The script lists them with their exact
margins ``|q*(s, stick) - q*(s, hit)|`` (``dp.optimal(...).ties(within)``) and reports, for
each seed, the number of episodes from which the learned greedy policy agrees with the optimum
in every other state at every later checkpoint.

Each checkpoint is a fresh run of that many episodes with the same seed (the same episodes as
a longer run's first ones), on all cores.

    python examples/sutton_barto/figure_5_2.py                  # 5 million episodes, 3 seeds
    python examples/sutton_barto/figure_5_2.py --budget 0.01    # a smoke test

Writes ``figure_5_2.png`` into ``--out``.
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
    episodes: int = field(default=5_000_000, metadata={"help": "episodes of the longest run"})
    first_checkpoint: int = field(default=10_000, metadata={"help": "episodes of the shortest run"})
    checkpoints: int = field(default=30, metadata={"help": "runs per seed, their lengths evenly spaced in log scale"})
    budget: float = field(default=1.0, metadata={"help": "multiplies the episode counts (e.g. 0.01 for a quick run)"})
    seeds: int = field(default=3, metadata={"help": "independent runs (seeds 0, 1, ...); the picture shows seed 0"})
    ties_within: float = field(
        default=0.01, metadata={"help": "states whose two actions' exact values differ by at most this are near ties"}
    )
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


def main(settings: Settings) -> dict:
    import matplotlib.pyplot as plt
    import numpy as np
    from tqdm.auto import tqdm

    import fastgym
    from fastgym import dp, mc, plot

    best = dp.optimal(sab=True)
    ties = best.ties(settings.ties_within)
    near = {obs for obs, _ in ties}
    last = max(1, round(settings.episodes * settings.budget))
    first = max(1, min(last, round(settings.first_checkpoint * settings.budget)))
    lengths = sorted({int(n) for n in np.geomspace(first, last, settings.checkpoints).round()} | {last})

    def run(job: tuple[int, int]):
        seed, n = job
        Q = mc.exploring_starts_mc_control(fastgym.make("Blackjack-v1", sab=True), n, seed=seed)
        policy = Q.greedy_policy()
        return Q, len(best.disagreements(policy)), len([s for s in best.disagreements(policy) if s not in near])

    jobs = [(seed, n) for seed in range(settings.seeds) for n in lengths]
    results = {}
    # Progress as `fastgym learn` shows it: episodes played, over all runs (each run counts when it ends).
    total = sum(n for _, n in jobs)
    with (
        ThreadPoolExecutor(max_workers=max(1, settings.workers)) as pool,
        tqdm(total=total, desc="Monte Carlo ES runs", unit="ep", unit_scale=True) as bar,
    ):
        futures = {pool.submit(run, job): job for job in jobs}
        for future in as_completed(futures):
            results[futures[future]] = future.result()
            bar.update(futures[future][1])

    # Per seed: the first checkpoint from which no state outside the near ties disagrees.
    agreed_from: dict[int, int | None] = {}
    for seed in range(settings.seeds):
        off = [results[(seed, n)][2] for n in lengths]
        bad = [i for i, k in enumerate(off) if k > 0]
        agreed_from[seed] = lengths[0] if not bad else (lengths[bad[-1] + 1] if bad[-1] + 1 < len(lengths) else None)

    Q, _, _ = results[(0, last)]
    learned = Q.greedy_policy()
    V = Q.state_values()

    print("plotting ...", flush=True)
    fig = plt.figure(figsize=(20, 15), layout="constrained")
    top, bottom = fig.subfigures(2, 1, height_ratios=[2.3, 1])
    left, right = top.subfigures(1, 2, width_ratios=[1.15, 1])
    plot.plot_policy(
        learned,
        reference=best.policy,
        fig=left,
        title=f"Monte Carlo ES, {last:,} episodes (seed 0) vs the exact optimal policy",
    )
    # The values: learned max_a Q beside the exact v*, one row per ace (as the book's figure).
    axes = right.subplots(2, 2)
    for row, (usable, name) in enumerate(((1, "usable ace"), (0, "no usable ace"))):
        for col, (what, values) in enumerate((("Learned max_a Q", V), ("Exact v*", best.v))):
            grid = np.array([[values.get((s, d, usable), np.nan) for d in range(1, 11)] for s in range(12, 22)])
            image = axes[row, col].imshow(
                grid, origin="lower", cmap="RdBu", vmin=-1, vmax=1, extent=(0.5, 10.5, 11.5, 21.5), aspect="auto"
            )
            axes[row, col].set(
                title=f"{what}: {name}",
                xlabel="Dealer showing",
                ylabel="Player sum",
                xticks=range(1, 11),
                yticks=range(12, 22),
            )
            axes[row, col].set_xticklabels(plot.DEALER_LABELS)
    right.colorbar(image, ax=axes, shrink=0.6, label="State value")
    right.suptitle(f"Values: RMSE of the learned against v* {best.value_error(V).rmse:.4f}", fontsize=13)
    ax = bottom.subplots()
    for seed in range(settings.seeds):
        (line,) = ax.step(lengths, [results[(seed, n)][2] for n in lengths], where="post", label=f"seed {seed}")
        ax.step(
            lengths,
            [results[(seed, n)][1] for n in lengths],
            where="post",
            color=line.get_color(),
            linestyle=":",
            alpha=0.7,
        )
        if agreed_from[seed] is not None:
            ax.axvline(agreed_from[seed], color=line.get_color(), linestyle="--", linewidth=1)
    ax.set_xscale("log")
    ax.set_xlabel("Episodes")
    ax.set_ylabel("States that disagree")
    tie_text = ", ".join(f"{s} by {m:.4f}" for s, m in ties) or "none"
    ax.set_title(
        f"Disagreements with the optimum outside the near ties (solid; dotted: all 200 states); "
        f"dashed: agreed from then on. Near ties within {settings.ties_within}: {tie_text}"
    )
    ax.legend(frameon=False)
    ax.grid(True, alpha=0.3)

    settings.out.mkdir(parents=True, exist_ok=True)
    path = settings.out / "figure_5_2.png"
    fig.savefig(path, dpi=80)
    plt.close(fig)

    print(f"near ties of the optimum (margin <= {settings.ties_within}):")
    for s, m in ties:
        print(
            f"  {s}: |q*(stick) - q*(hit)| = {m:.5f}, optimal {'HIT' if best.policy[s] else 'STICK'}, "
            f"ES (seed 0) {'HIT' if learned.get(s, 0) else 'STICK'}"
        )
    for seed, n in agreed_from.items():
        when = f"from {n:,} episodes on" if n is not None else f"not by {last:,} episodes"
        print(f"seed {seed}: agrees with the optimum outside the near ties {when}")
    # ES starts at sums 12-21 only; below 12 the player hits, as the book's does automatically.
    complete = {obs: learned.get(obs, dp.HIT if obs[0] < 12 else dp.STICK) for obs in dp.DECISION_STATES}
    value = dp.evaluate(policy=complete, sab=True).start_value
    print(
        f"seed 0 after {last:,} episodes: {best.agreement(learned):.1%} of the 200 states agree; "
        f"exact return of its greedy policy (hitting below 12) {value:+.5f} (optimal {best.start_value:+.5f})"
    )
    print(f"wrote {path}")
    return {
        "path": path,
        "agreed_from": agreed_from,
        "ties": ties,
        "lengths": lengths,
        "agreement": best.agreement(learned),
        "greedy_return": value,
        "optimal_return": best.start_value,
    }


if __name__ == "__main__":
    main(parse_settings())
