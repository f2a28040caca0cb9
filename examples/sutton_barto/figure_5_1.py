"""Sutton & Barto, Figure 5.1: the values of "stick on 20 or 21" learned by first-visit Monte
Carlo prediction after 10,000 and 500,000 episodes, beside the exact values.

The book estimates the state-value function of the policy that sticks on 20 or 21 and hits
otherwise (Example 5.1) and shows it after 10,000 episodes (noisy, especially with a usable
ace, which is rare) and after 500,000 (smooth). Here the episodes are played natively
(``fastgym.mc.first_visit_mc_prediction`` with the built-in ``StickAt(20)`` policy, a few
milliseconds), and a third column shows the exact values from ``fastgym.dp.evaluate``, which
the book could only approximate. They are exactly what Monte Carlo estimates, naturals
included: at ``(21, d, 1)`` a natural and a soft 21 reached by hitting, weighted by how often
the policy visits each. So the estimates' RMSE against them falls towards zero as episodes
grow, on all 200 states; a second picture shows it falling as ``1/sqrt(episodes)``, beside
the RMSE against the values of non-natural hands alone, which stops at a floor.

    python examples/sutton_barto/figure_5_1.py                 # the book's budget
    python examples/sutton_barto/figure_5_1.py --budget 0.01   # a smoke test

Writes ``figure_5_1.png`` and ``figure_5_1_rmse.png`` into ``--out`` and prints each
estimate's RMSE against the exact values.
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
    episodes: tuple[int, ...] = field(
        default=(10_000, 500_000),
        metadata={"help": "episode counts to show, one column each (the book: 10,000 and 500,000)"},
    )
    budget: float = field(default=1.0, metadata={"help": "multiplies every episode count (e.g. 0.01 for a quick run)"})
    rmse_episodes: tuple[int, ...] = field(
        default=(1_000, 10_000, 100_000, 1_000_000, 10_000_000),
        metadata={"help": "episode counts of the RMSE curve against the exact values"},
    )
    threshold: int = field(default=20, metadata={"help": "the policy sticks on this sum or more and hits below it"})
    seed: int = field(default=0, metadata={"help": "seed of the env and the agent"})
    sab: bool = field(
        default=True, metadata={"help": "Sutton & Barto's rules (Blackjack-v1's default); --no-sab for Gym's old ones"}
    )
    out: Path = field(default=Path("results/sutton_barto"), metadata={"help": "folder the picture is written to"})


def parse_settings(argv: list[str] | None = None) -> Settings:
    """Every field of ``Settings`` as a command-line flag, with its help text."""
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    for f in dataclasses.fields(Settings):
        flag, kind, help_text = f"--{f.name.replace('_', '-')}", f.type, f.metadata["help"]
        if kind == "bool":
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=f.default, help=help_text)
        elif kind.startswith("tuple"):
            parser.add_argument(
                flag,
                type=lambda s: tuple(int(float(x)) for x in s.split(",")),
                default=f.default,
                help=help_text + " (comma-separated)",
            )
        else:
            parser.add_argument(
                flag, type={"int": int, "float": float, "Path": Path}[kind], default=f.default, help=help_text
            )
    return Settings(**vars(parser.parse_args(argv)))


def main(settings: Settings) -> dict:
    import matplotlib.pyplot as plt
    import numpy as np

    import fastgym
    from fastgym import dp, mc
    from fastgym.plot import DEALER_LABELS

    env = fastgym.make("Blackjack-v1", sab=settings.sab)
    policy = mc.StickAt(settings.threshold)
    exact = dp.evaluate(env, policy)  # the true v_pi, by dynamic programming
    counts = [max(1, round(n * settings.budget)) for n in settings.episodes]

    # First-visit MC prediction of Q under the policy; V(s) = Q(s, policy(s)).
    estimates = {}
    for n in counts:
        Q = mc.first_visit_mc_prediction(env, n, policy=policy, seed=settings.seed)
        estimates[n] = Q.state_values(policy)

    print("plotting ...", flush=True)
    # Layout as the book: one column per budget (and the exact values), a row per ace.
    columns = [(f"After {n:,} episodes", estimates[n]) for n in counts] + [("Exact (fastgym.dp)", exact.v)]
    fig, axes = plt.subplots(
        2, len(columns), figsize=(3.6 * len(columns) + 1, 7.2), layout="constrained", squeeze=False
    )
    sums = np.arange(12, 22)
    rmse = {}
    for col, (title, V) in enumerate(columns):
        if V is not exact.v:
            rmse[title] = exact.value_error(V).rmse
        for row, (usable, name) in enumerate(((1, "Usable ace"), (0, "No usable ace"))):
            grid = np.array([[V.get((s, d, usable), np.nan) for d in range(1, 11)] for s in sums])
            ax = axes[row, col]
            image = ax.imshow(
                grid, origin="lower", cmap="RdBu", vmin=-1, vmax=1, extent=(0.5, 10.5, 11.5, 21.5), aspect="auto"
            )
            ax.set_xticks(range(1, 11), DEALER_LABELS)
            ax.set_yticks(sums)
            ax.set_xlabel("Dealer showing")
            if col == 0:
                ax.set_ylabel(f"{name}\nPlayer sum")
            if row == 0:
                ax.set_title(title if title not in rmse else f"{title}\nRMSE vs exact {rmse[title]:.3f}")
    fig.colorbar(image, ax=axes, shrink=0.6, label="State value under the policy")
    fig.suptitle(
        f"Figure 5.1: first-visit MC prediction of the stick-on-{settings.threshold} policy (seed {settings.seed})"
    )

    settings.out.mkdir(parents=True, exist_ok=True)
    path = settings.out / "figure_5_1.png"
    fig.savefig(path, dpi=110)
    plt.close(fig)
    for title, value in rmse.items():
        print(f"{title}: RMSE {value:.4f} against the exact values over the book's 200 states")

    # The RMSE against the truth as episodes grow, and against non-natural hands alone.
    curve_counts = [max(1, round(n * settings.budget)) for n in settings.rmse_episodes]
    curve, floor = [], []
    for n in curve_counts:
        V = mc.every_visit_mc_prediction(env, n, policy=policy, seed=settings.seed).state_values(policy)
        curve.append(exact.value_error(V).rmse)
        floor.append(_rmse(V, exact.v_non_natural))
    print("plotting ...", flush=True)
    fig, ax = plt.subplots(figsize=(6.4, 4.4), layout="constrained")
    ax.loglog(curve_counts, curve, "o-", label="against the exact values (naturals included)")
    ax.loglog(curve_counts, floor, "s--", label="against non-natural hands' values alone")
    ax.loglog(
        curve_counts, [curve[0] * (curve_counts[0] / n) ** 0.5 for n in curve_counts], ":", label="1/sqrt(episodes)"
    )
    ax.set_xlabel("episodes")
    ax.set_ylabel("RMSE over the 200 states")
    ax.set_title(f"Every-visit MC prediction of stick-on-{settings.threshold}")
    ax.legend()
    rmse_path = settings.out / "figure_5_1_rmse.png"
    fig.savefig(rmse_path, dpi=110)
    plt.close(fig)
    print("every-visit MC prediction, RMSE over the 200 states against the exact values (and non-natural hands alone):")
    for n, r, f in zip(curve_counts, curve, floor):
        print(f"  {n:>12,} episodes: {r:.5f}  ({f:.5f})")
    print(f"exact value of a whole game under this policy: {exact.start_value:+.5f}")
    print(f"wrote {path} and {rmse_path}")
    return {
        "path": path,
        "rmse_path": rmse_path,
        "rmse": rmse,
        "episodes": counts,
        "rmse_curve": dict(zip(curve_counts, curve)),
        "rmse_non_natural": dict(zip(curve_counts, floor)),
        "start_value": exact.start_value,
    }


def _rmse(V: dict, truth: dict) -> float:
    from fastgym import dp

    errors = [V.get(obs, 0.0) - truth[obs] for obs in dp.BOOK_STATES]
    return (sum(e * e for e in errors) / len(errors)) ** 0.5


if __name__ == "__main__":
    main(parse_settings())
