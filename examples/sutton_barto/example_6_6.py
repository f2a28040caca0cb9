"""Sutton & Barto, Example 6.6 (Cliff Walking): SARSA learns the safe path, Q-learning the
optimal one along the cliff, and so falls off more often while it explores.

The grid is 4 x 12; every step costs -1 and stepping onto the cliff (the bottom row between
start and goal) costs -100 and sends the agent back to the start. Both methods follow an
epsilon-greedy policy (epsilon 0.1, alpha 0.5, no discount). Q-learning learns the values of
the greedy policy, whose best path runs along the cliff edge (13 steps, return -13), but the
exploring agent that walks it falls off now and then; SARSA learns the values of the
epsilon-greedy policy it follows and so prefers a path further from the edge. The book's
figure: the sum of rewards per episode, averaged over runs (SARSA's above Q-learning's), and
the two paths. Each run is ``fastgym.td.sarsa`` / ``fastgym.td.q_learning`` on
``CliffWalking-v1``, played natively (about a millisecond a run); the optimum comes from
``fastgym.dp.value_iteration``.

    python examples/sutton_barto/example_6_6.py                      # 100 runs x 500 episodes
    python examples/sutton_barto/example_6_6.py --expected-sarsa     # add Expected SARSA (Fig. 6.3's)
    python examples/sutton_barto/example_6_6.py --budget 0.05        # a smoke test

Writes ``example_6_6.png`` (the learning curves) and ``example_6_6_paths.png`` (the greedy
path of each method, from its Q averaged over the runs, drawn on the grid) into ``--out``,
and prints each method's mean online sum of rewards and its path.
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
    runs: int = field(default=100, metadata={"help": "independent runs per method (seeds seed, seed+1, ...), averaged"})
    episodes: int = field(default=500, metadata={"help": "episodes per run (the book: 500)"})
    budget: float = field(default=1.0, metadata={"help": "multiplies the number of runs (e.g. 0.05 for a quick run)"})
    alpha: float = field(default=0.5, metadata={"help": "the step size (the book: 0.5)"})
    epsilon: float = field(
        default=0.1, metadata={"help": "the exploration rate of the epsilon-greedy policy (the book: 0.1)"}
    )
    gamma: float = field(default=1.0, metadata={"help": "the discount (the book: undiscounted, 1)"})
    smooth: int = field(
        default=10, metadata={"help": "episodes in the moving average drawn over the mean curve (1: none)"}
    )
    y_min: float = field(default=-100.0, metadata={"help": "the bottom of the reward axis (the book: -100)"})
    expected_sarsa: bool = field(default=False, metadata={"help": "also run Expected SARSA (section 6.6)"})
    seed: int = field(default=0, metadata={"help": "seed of the first run (run i uses seed + i)"})
    out: Path = field(default=Path("results/sutton_barto"), metadata={"help": "folder the pictures are written to"})


def parse_settings(argv: list[str] | None = None) -> Settings:
    """Every field of ``Settings`` as a command-line flag, with its help text."""
    parser = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0], formatter_class=argparse.ArgumentDefaultsHelpFormatter
    )
    for f in dataclasses.fields(Settings):
        flag, help_text = f"--{f.name.replace('_', '-')}", f.metadata["help"]
        if f.type == "bool":
            parser.add_argument(flag, action=argparse.BooleanOptionalAction, default=f.default, help=help_text)
        else:
            convert = {"int": lambda s: int(float(s)), "float": float, "Path": Path}[f.type]
            parser.add_argument(flag, type=convert, default=f.default, help=help_text)
    return Settings(**vars(parser.parse_args(argv)))


#: The grid, the start and the goal, as CliffWalking-v1 numbers its states (row * 12 + col).
N_ROWS, N_COLS = 4, 12
START, GOAL = 36, 47
#: Each action's (row, column) step: up, right, down, left.
MOVES = [(-1, 0), (0, 1), (1, 0), (0, -1)]


def greedy_path(env, policy) -> list[int]:
    """The states the greedy policy visits from the start (the grid is deterministic), up to
    the goal or the first repeated state (a policy that loops never gets there)."""
    P = env.unwrapped.P
    s, path = START, [START]
    while s != GOAL:
        s = int(P[s][int(policy[s])][0][1])
        if s in path:
            path.append(s)
            break
        path.append(s)
    return path


def path_return(path: list[int]) -> float:
    """The return of walking ``path`` (it reaches the goal, or falls into a loop)."""
    if path[-1] != GOAL:
        return float("-inf")
    cliff = {N_COLS * (N_ROWS - 1) + c for c in range(1, N_COLS - 1)}
    return float(-sum(100 if s in cliff else 1 for s in path[1:]))


def main(settings: Settings) -> dict:
    import matplotlib.pyplot as plt
    import numpy as np

    import fastgym
    from fastgym import dp, td

    env = fastgym.make("CliffWalking-v1")
    best = dp.value_iteration(env, gamma=settings.gamma)
    runs = max(1, round(settings.runs * settings.budget))
    methods = {"SARSA": td.sarsa, "Q-learning": td.q_learning}
    if settings.expected_sarsa:
        methods["Expected SARSA"] = td.expected_sarsa

    curves, mean_q, paths, online = {}, {}, {}, {}
    for name, learn in methods.items():
        returns, qs = [], []
        for i in range(runs):
            result = learn(
                env,
                settings.episodes,
                alpha=settings.alpha,
                gamma=settings.gamma,
                epsilon=settings.epsilon,
                seed=settings.seed + i,
            )
            returns.append(result.returns)
            qs.append(result.Q)
        curves[name] = np.mean(returns, axis=0)
        mean_q[name] = np.mean(qs, axis=0)  # the greedy path of the average Q: the typical one
        paths[name] = greedy_path(env, np.argmax(mean_q[name], axis=1))
        online[name] = float(curves[name].mean())

    # The learning curves: the sum of rewards in each episode, averaged over the runs.
    print("plotting ...", flush=True)
    fig, ax = plt.subplots(figsize=(7.5, 5), layout="constrained")
    window = max(1, min(settings.smooth, settings.episodes))
    episodes = np.arange(1, settings.episodes + 1)
    for name, curve in curves.items():
        (line,) = ax.plot(episodes, curve, alpha=0.25 if window > 1 else 1.0, lw=0.8)
        if window > 1:
            smooth = np.convolve(curve, np.ones(window) / window, mode="valid")
            ax.plot(
                episodes[window - 1 :], smooth, color=line.get_color(), lw=2, label=f"{name} (mean {online[name]:.1f})"
            )
        else:
            line.set_label(f"{name} (mean {online[name]:.1f})")
    ax.axhline(best.v[START], color="k", ls=":", lw=1, label=f"optimal return {best.v[START]:.0f}")
    ax.set_ylim(settings.y_min, max(-10.0, best.v[START] + 5))
    ax.set_xlabel("Episodes")
    ax.set_ylabel("Sum of rewards during episode")
    ax.set_title(f"Example 6.6: cliff walking, epsilon={settings.epsilon}, alpha={settings.alpha}, mean of {runs} runs")
    ax.legend(loc="lower right")
    settings.out.mkdir(parents=True, exist_ok=True)
    curve_path = settings.out / "example_6_6.png"
    fig.savefig(curve_path, dpi=110)
    plt.close(fig)

    # The paths on the grid: the cliff shaded, each method's greedy path as a line.
    fig, ax = plt.subplots(figsize=(9, 3.6), layout="constrained")
    for r in range(N_ROWS):
        for c in range(N_COLS):
            cliff = r == N_ROWS - 1 and 0 < c < N_COLS - 1
            ax.add_patch(
                plt.Rectangle(
                    (c - 0.5, r - 0.5), 1, 1, facecolor="#b0b0b0" if cliff else "white", edgecolor="#808080", lw=0.8
                )
            )
    ax.text(N_COLS / 2 - 0.5, N_ROWS - 1, "The Cliff", ha="center", va="center", fontsize=12)
    for s, label in ((START, "S"), (GOAL, "G")):
        ax.text(s % N_COLS, s // N_COLS, label, ha="center", va="center", fontsize=14, weight="bold")
    offsets = np.linspace(-0.15, 0.15, len(paths)) if len(paths) > 1 else [0.0]
    for (name, path), dy in zip(paths.items(), offsets):
        rows = np.array([s // N_COLS for s in path]) + dy
        cols = np.array([s % N_COLS for s in path])
        ax.plot(cols, rows, "-o", lw=2.5, ms=4, label=f"{name}: {len(path) - 1} steps, return {path_return(path):.0f}")
    ax.set_xlim(-0.5, N_COLS - 0.5)
    ax.set_ylim(N_ROWS - 0.5, -0.5)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.02), ncol=len(paths), frameon=False)
    ax.set_title(f"Greedy paths of the Q averaged over {runs} runs of {settings.episodes} episodes")
    grid_path = settings.out / "example_6_6_paths.png"
    fig.savefig(grid_path, dpi=110)
    plt.close(fig)

    for name in methods:
        print(
            f"{name:>14}: mean sum of rewards per episode {online[name]:7.2f}; "
            f"greedy path {len(paths[name]) - 1} steps, return {path_return(paths[name]):.0f}"
        )
    print(f"optimal return from the start (fastgym.dp): {best.v[START]:.0f}")
    print(f"wrote {curve_path} and {grid_path}")
    return {
        "path": curve_path,
        "paths_png": grid_path,
        "online": online,
        "paths": paths,
        "curves": curves,
        "runs": runs,
        "optimal": float(best.v[START]),
    }


if __name__ == "__main__":
    main(parse_settings())
