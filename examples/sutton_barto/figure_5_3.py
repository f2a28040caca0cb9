"""Sutton & Barto, Figure 5.3: mean squared error of ordinary and weighted importance sampling
when estimating the value of a single Blackjack state off-policy.

The state: player sum 13 with a usable ace, dealer showing a 2. The target policy sticks on 20
or 21 and hits otherwise; the behaviour policy hits or sticks at random. Every episode starts
in the state (``env.reset(options={"state": ...})``), and after each episode both estimators
are compared with the true value. The book found it by simulation (-0.27726, a hundred million
episodes); here it is exact, from ``fastgym.dp.evaluate``. The estimates come from
``fastgym.mc.off_policy_state_value`` (natively), which records the estimate after every
episode; ordinary and weighted sampling from one seed see the same episodes, as in the book.

    python examples/sutton_barto/figure_5_3.py                  # 100 runs of 10,000 episodes
    python examples/sutton_barto/figure_5_3.py --runs 10 --episodes 1000    # a smoke test

Writes ``figure_5_3.png`` into ``--out``.
"""

from __future__ import annotations

import argparse
import dataclasses
import os
from dataclasses import dataclass, field
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")  # headless unless a backend is chosen


@dataclass
class Settings:
    runs: int = field(default=100, metadata={"help": "independent runs (seeds 0, 1, ...) the error is averaged over"})
    episodes: int = field(default=10_000, metadata={"help": "episodes per run"})
    budget: float = field(default=1.0, metadata={"help": "multiplies the number of episodes"})
    player_sum: int = field(default=13, metadata={"help": "the state's player sum"})
    dealer_card: int = field(default=2, metadata={"help": "the state's dealer card (1 is the ace)"})
    usable_ace: int = field(default=1, metadata={"help": "1 if the state holds a usable ace, else 0"})
    threshold: int = field(default=20, metadata={"help": "the target policy sticks on this sum or more"})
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

    import fastgym
    from fastgym import dp, mc

    env = fastgym.make("Blackjack-v1", sab=True)
    state = (settings.player_sum, settings.dealer_card, settings.usable_ace)
    target = mc.StickAt(settings.threshold)
    exact = dp.evaluate(env, target).v[state]
    n = max(1, round(settings.episodes * settings.budget))

    # One row per run: the estimate after each episode. Same seed, same episodes for both.
    estimates = {
        name: np.stack(
            [
                mc.off_policy_state_value(env, state, n, target, mc.RandomPolicy(), weighted=weighted, seed=seed)
                for seed in range(settings.runs)
            ]
        )
        for name, weighted in (("Ordinary importance sampling", False), ("Weighted importance sampling", True))
    }
    mse = {name: ((runs - exact) ** 2).mean(axis=0) for name, runs in estimates.items()}
    episodes = np.arange(1, n + 1)

    print("plotting ...", flush=True)
    fig, (ax, ax_runs) = plt.subplots(
        1, 2, figsize=(13, 4.8), layout="constrained", gridspec_kw={"width_ratios": [1.3, 1]}
    )
    colors = {"Ordinary importance sampling": "#c0392b", "Weighted importance sampling": "#2e86c1"}
    for name, curve in mse.items():
        ax.plot(episodes, curve, label=name, color=colors[name], linewidth=1.6)
    ax.set_xscale("log")
    ax.set_xlabel("Episodes (log scale)")
    ax.set_ylabel(f"Mean squared error\n(average over {settings.runs} runs)")
    ax.set_title(f"Figure 5.3: state {state}, exact value {exact:.5f} (fastgym.dp)")
    ax.set_ylim(bottom=0)
    ax.grid(True, alpha=0.3)
    ax.legend(frameon=False)
    for name, runs in estimates.items():
        ax_runs.plot(episodes, runs[0], color=colors[name], linewidth=1, label=f"{name.split()[0]}, run 0")
    ax_runs.axhline(exact, color="black", linestyle="--", linewidth=1, label=f"exact {exact:.5f}")
    ax_runs.set_xscale("log")
    ax_runs.set_xlabel("Episodes (log scale)")
    ax_runs.set_ylabel("Estimate of the value")
    ax_runs.set_title("One run's estimates")
    ax_runs.grid(True, alpha=0.3)
    ax_runs.legend(frameon=False)

    settings.out.mkdir(parents=True, exist_ok=True)
    path = settings.out / "figure_5_3.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)

    marks = [m for m in (1, 10, 100, 1000, 10_000, 100_000) if m <= n]
    print(f"exact value of {state} under stick-on-{settings.threshold}: {exact:.5f} (the book: -0.27726 by simulation)")
    print("mean squared error after " + ", ".join(f"{m:,}" for m in marks) + " episodes:")
    for name, curve in mse.items():
        print(f"  {name:<30}" + "  ".join(f"{curve[m - 1]:.4f}" for m in marks))
    print(f"wrote {path}")
    return {"path": path, "exact": exact, "mse": mse, "marks": marks}


if __name__ == "__main__":
    main(parse_settings())
