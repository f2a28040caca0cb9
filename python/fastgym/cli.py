"""The ``fastgym`` command line.

    fastgym learn [ENV]      learn a tabular env (Blackjack-v1 by default: constant-alpha MC
                             control; Q-learning elsewhere; --algorithm chooses), compare
                             with the exact optimum, and write the plots
    fastgym solve [ENV]      print and plot the exact optimum of Blackjack or of any env
                             with a model P
    fastgym envs             list the registered environments
    fastgym experiment       run algorithms x hyperparameters x seeds on every core and
                             write learning curves (resumable)

``fastgym COMMAND --help`` lists every option.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING, cast

if TYPE_CHECKING:
    from fastgym import dp

#: ``fastgym learn``'s algorithms: the function in ``fastgym.mc`` or ``fastgym.td`` and its name in print.
ALGORITHMS = {
    "constant_alpha": ("mc", "every_visit_mc_control", "every-visit constant-alpha MC control"),
    "on_policy_mc": ("mc", "on_policy_mc_control", "on-policy first-visit MC control"),
    "exploring_starts": ("mc", "exploring_starts_mc_control", "Monte Carlo ES"),
    "q_learning": ("td", "q_learning", "Q-learning"),
    "sarsa": ("td", "sarsa", "SARSA"),
    "expected_sarsa": ("td", "expected_sarsa", "Expected SARSA"),
}

#: ``fastgym learn``'s defaults for every algorithm but constant-alpha MC control on Blackjack.
TD_DEFAULTS = {"episodes": 20_000, "alpha": 0.1, "epsilon": 0.1}

#: MC control's epsilon decay off Blackjack: from 1 to the floor in about 6,000 episodes.
MC_EPSILON_DECAY_ELSEWHERE = 0.9995

#: The main job's defaults: enough episodes, a small enough step size and a low enough
#: exploration floor that the greedy policy lands close to the exact optimum.
LEARN_DEFAULTS = {
    "episodes": 50_000_000,
    "alpha": 0.0005,
    "epsilon": 1.0,
    "epsilon_decay": 0.9999995,
    "epsilon_min": 0.05,
    "gamma": 1.0,
    "seed": 0,
}


def _positive_int(text: str) -> int:
    try:
        value = int(float(text)) if "e" in text.lower() else int(text.replace("_", ""))
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}")
    return value


def _number_in(text: str, lo_open: bool, what: str) -> float:
    """``text`` as a number in ``[0, 1]`` (``(0, 1]`` with ``lo_open``), one message for
    either side."""
    interval = "(0, 1]" if lo_open else "[0, 1]"
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what} in {interval}, got {text!r}") from None
    if not ((0.0 < value) if lo_open else (0.0 <= value)) or not value <= 1.0:
        hint = " (0 never learns)" if lo_open and value == 0.0 else ""
        raise argparse.ArgumentTypeError(f"expected {what} in {interval}{hint}, got {text!r}")
    return value


def _unit_float(text: str) -> float:
    return _number_in(text, False, "a number")


def _step_size(text: str) -> float:
    return _number_in(text, True, "a step size")


def _seed(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"expected a non-negative seed, got {text!r}")
    return value


def _rules(args: argparse.Namespace) -> dict:
    return {"sab": args.rules == "sab", "natural": args.rules == "natural"}


def _add_rules(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--rules",
        choices=["sab", "natural", "plain"],
        default="sab",
        help="Blackjack's scoring: 'sab' (Sutton & Barto, Blackjack-v1's default), "
        "'natural' (a winning natural pays 1.5) or 'plain' (a natural is just 21). Default: sab.",
    )


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="fastgym",
        description="fastgym: Gymnasium's environments, exact and fast, with tabular RL and its pictures.",
    )
    parser.add_argument("--version", action="version", version=f"fastgym {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    d = LEARN_DEFAULTS
    t = TD_DEFAULTS
    learn = sub.add_parser(
        "learn",
        help="learn a tabular env (Blackjack by default) and compare with the exact optimum",
        description="Learns a tabular env (default Blackjack-v1) and compares the result with the exact optimum: "
        "how often the learned greedy policy picks an optimal action, the learned policy's exact expected "
        "return beside the optimal one, the learned values' error, and plots. On Blackjack-v1 the default "
        "algorithm is the lecture's every-visit constant-alpha Monte Carlo control (natively, in Rust); on "
        "any other env with a model P (FrozenLake-v1, FrozenLake8x8-v1, Taxi-v4, CliffWalking-v1, ...) it is "
        "Q-learning. --algorithm chooses.",
    )
    learn.add_argument(
        "env", nargs="?", default="Blackjack-v1", help="the env id (default Blackjack-v1); `fastgym envs` lists them"
    )
    learn.add_argument(
        "--algorithm",
        choices=sorted(ALGORITHMS),
        default=None,
        help="constant_alpha (the lecture's MC control; Blackjack's default), q_learning (the default "
        "elsewhere), sarsa, expected_sarsa, on_policy_mc, exploring_starts (Blackjack only)",
    )
    options = [
        (
            "--episodes",
            _positive_int,
            f"episodes to play (default {d['episodes']:,} on Blackjack, {t['episodes']:,} otherwise)",
        ),
        (
            "--alpha",
            _step_size,
            f"step size in (0, 1] (default {d['alpha']} for MC control on Blackjack, {t['alpha']} otherwise)",
        ),
        ("--gamma", _unit_float, f"discount rate in [0, 1] (default {d['gamma']})"),
        (
            "--epsilon",
            _unit_float,
            f"initial epsilon (default {d['epsilon']} for constant_alpha, {t['epsilon']} otherwise, fixed)",
        ),
        (
            "--epsilon-decay",
            _unit_float,
            f"constant_alpha: epsilon is multiplied by this before each episode (default {d['epsilon_decay']})",
        ),
        ("--epsilon-min", _unit_float, f"constant_alpha: epsilon's floor (default {d['epsilon_min']})"),
    ]
    for flag, convert, text in options:
        learn.add_argument(flag, type=convert, default=None, help=text)
    learn.add_argument(
        "--seed", type=_seed, default=d["seed"], help=f"seed for the env and the agent (default {d['seed']})"
    )
    _add_rules(learn)
    learn.set_defaults(rules=None)  # Blackjack's rules, sab unless given; not for other envs
    learn.add_argument(
        "--out",
        type=Path,
        default=None,
        help="folder for the plots and summary (default results/blackjack, or results/<env id>)",
    )
    learn.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    learn.add_argument("--no-plots", action="store_true", help="skip the plots (no matplotlib needed)")

    solve = sub.add_parser(
        "solve",
        help="print and plot the exact optimum of Blackjack or of any env with a model P",
        description="Computes the exact optimal policy and values by dynamic programming: Blackjack-v1's by its "
        "exact backward pass, any other env's with a tabular model P (FrozenLake-v1, Taxi-v4, "
        "CliffWalking-v1, ...) by value iteration. Prints them and writes a plot.",
    )
    solve.add_argument("env", nargs="?", default="Blackjack-v1", help="the env id (default Blackjack-v1)")
    solve.add_argument(
        "--gamma", type=_unit_float, default=None, help="discount rate for envs other than Blackjack (default 1.0)"
    )
    _add_rules(solve)
    solve.set_defaults(rules=None)
    solve.add_argument("--out", type=Path, default=None, help="folder for the plot (default results/<env id>)")
    solve.add_argument("--no-plots", action="store_true", help="skip the plot (no matplotlib needed)")

    sub.add_parser(
        "envs", help="list the registered environments", description="Lists fastgym's registered environment ids."
    )
    _add_experiment_parser(sub)
    return parser


def _version() -> str:
    from fastgym import __version__

    return __version__


def _policy_chart(policy: dict, usable: int) -> str:
    """A text chart: rows are player sums 21..12, columns dealer A..10; S sticks, H hits."""
    head = "      " + " ".join(f"{'A' if d == 1 else d:>2}" for d in range(1, 11))
    rows = [head]
    for s in range(21, 11, -1):
        cells = " ".join(f"{'S' if policy.get((s, d, usable), 0) == 0 else 'H':>2}" for d in range(1, 11))
        rows.append(f"  {s:>2}  {cells}")
    return "\n".join(rows)


def _learn_blackjack(args: argparse.Namespace, env) -> int:
    """The main job: constant-alpha MC control on Blackjack, natively, compared with the exact optimum."""
    from fastgym import dp, mc

    rules = _rules(args)
    print(
        f"Learning Blackjack-v1 ({args.rules} rules) with every-visit constant-alpha MC control: "
        f"{args.episodes:,} episodes, alpha={args.alpha}, epsilon {args.epsilon} x {args.epsilon_decay} "
        f"per episode down to {args.epsilon_min}, seed {args.seed}"
    )
    start = time.perf_counter()
    Q = mc.every_visit_mc_control(
        env,
        args.episodes,
        alpha=args.alpha,
        gamma=args.gamma,
        epsilon=args.epsilon,
        epsilon_decay=args.epsilon_decay,
        epsilon_min=args.epsilon_min,
        seed=args.seed,
        progress=not args.no_progress,
    )
    seconds = time.perf_counter() - start
    best = cast("dp.BlackjackSolution", dp.optimal(env))  # env is Blackjack-v1
    learned = Q.greedy_policy()
    exact_of_learned = dp.evaluate(env, learned)
    agreement = best.agreement(learned)
    disagree = best.disagreements(learned)
    error = best.value_error(Q.state_values())

    print(
        f"\nplayed {args.episodes:,} episodes in {seconds:.2f} s ({args.episodes / seconds / 1e6:.1f} million per second)"
    )
    print(
        f"policy agreement with the exact optimal policy: {agreement:.1%} of the {len(dp.BOOK_STATES)} states of Figure 5.2"
    )
    if disagree:
        margins = {s: abs(float(best.q[s][0] - best.q[s][1])) for s in disagree}
        listed = ", ".join(f"{s} (margin {margins[s]:.4f})" for s in sorted(disagree, key=margins.__getitem__))
        print(f"  disagreements: {listed}")
    print(
        f"expected return per game, exact: learned policy {exact_of_learned.start_value:+.5f}, optimal policy {best.start_value:+.5f}"
    )
    print(f"learned state values vs exact optimal values: RMSE {error.rmse:.4f}, max error {error.max_abs_error:.4f}")

    for usable, name in ((0, "no usable ace"), (1, "usable ace")):
        print(f"\nlearned policy, {name} (S = stick, H = hit; rows: player sum, columns: dealer card)")
        print(_policy_chart(learned, usable))

    args.out.mkdir(parents=True, exist_ok=True)
    summary = {
        "env": "Blackjack-v1",
        **rules,
        "episodes": args.episodes,
        "alpha": args.alpha,
        "gamma": args.gamma,
        "epsilon": args.epsilon,
        "epsilon_decay": args.epsilon_decay,
        "epsilon_min": args.epsilon_min,
        "seed": args.seed,
        "seconds": seconds,
        "agreement": agreement,
        "disagreements": [list(s) for s in disagree],
        "learned_policy_value": exact_of_learned.start_value,
        "optimal_value": best.start_value,
        "value_rmse": error.rmse,
        "value_max_error": error.max_abs_error,
    }
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if not args.no_plots:
        print("\nplotting ...", flush=True)
        import matplotlib

        matplotlib.use("Agg")
        from fastgym import plot

        plot.plot_policy(learned, reference=best.policy).savefig(args.out / "policy.png", dpi=120, bbox_inches="tight")
        plot.plot_v(Q.state_values(), reference=best.v).savefig(args.out / "values.png", dpi=120, bbox_inches="tight")
        print(f"wrote {args.out / 'policy.png'}, {args.out / 'values.png'} and {args.out / 'summary.json'}")
    else:
        print(f"\nwrote {args.out / 'summary.json'}")
    return 0


def _make(args: argparse.Namespace, command: str):
    """The env of ``args.env`` (Blackjack with ``--rules``), or None after saying why not."""
    import fastgym
    from fastgym import dp
    from fastgym.error import FastgymError

    try:
        env = fastgym.make(args.env)
        if dp._is_blackjack(env.unwrapped):
            args.rules = args.rules or "sab"
            env = fastgym.make(args.env, **_rules(args))
    except (FastgymError, TypeError, ValueError) as exc:
        print(f"fastgym {command}: {exc}", file=sys.stderr)
        return None
    base = env.unwrapped
    if dp._is_blackjack(base):
        return env
    if args.rules is not None:
        print(f"fastgym {command}: --rules are Blackjack's, not {args.env}'s", file=sys.stderr)
        return None
    if getattr(base, "P", None) is None:
        print(
            f"fastgym {command}: {args.env} has no tabular model P to solve exactly; {command} takes Blackjack-v1 "
            "or an env with one (FrozenLake-v1, FrozenLake8x8-v1, Taxi-v4, CliffWalking-v1, ...)",
            file=sys.stderr,
        )
        return None
    return env


def _learn_settings(args: argparse.Namespace, algorithm: str, blackjack: bool) -> dict:
    """The algorithm's keyword arguments: what was given, else the defaults (the main job's
    for MC control on Blackjack; ``TD_DEFAULTS`` otherwise, with MC control's epsilon
    decaying from 1 over a few thousand episodes elsewhere)."""
    base = dict(LEARN_DEFAULTS)
    if algorithm != "constant_alpha":
        base.update(alpha=TD_DEFAULTS["alpha"], epsilon=TD_DEFAULTS["epsilon"])
    if not blackjack:
        base.update(episodes=TD_DEFAULTS["episodes"])
        if algorithm == "constant_alpha":
            base.update(alpha=TD_DEFAULTS["alpha"], epsilon_decay=MC_EPSILON_DECAY_ELSEWHERE)
    given = {k: getattr(args, k) for k in ("episodes", "alpha", "gamma", "epsilon", "epsilon_decay", "epsilon_min")}
    out = {k: (base[k] if v is None else v) for k, v in given.items()}
    if algorithm != "constant_alpha":
        del out["epsilon_decay"], out["epsilon_min"]
    if algorithm in ("on_policy_mc", "exploring_starts") and given["alpha"] is None:
        out["alpha"] = None  # sample averages, the book's rule
    if algorithm == "exploring_starts":
        del out["epsilon"]
    return out


def _run_algorithm(env, algorithm: str, settings: dict, seed: int, progress: bool):
    from fastgym import mc, td

    module, name, _ = ALGORITHMS[algorithm]
    function = getattr(mc if module == "mc" else td, name)
    kwargs = {k: v for k, v in settings.items() if k != "episodes"}
    return function(env, settings["episodes"], seed=seed, progress=progress, **kwargs)


def _learned(result, n_states: int | None):
    """``(Q, greedy policy, state values)`` of an algorithm's result, a QTable or a TD result."""
    import numpy as np

    Q = getattr(result, "Q", result)
    if isinstance(Q, np.ndarray):
        return Q, np.argmax(Q, axis=1), Q.max(axis=1)
    return Q, Q.greedy_policy(), Q.state_values()


def _exact_return(dp, env, policy, gamma: float):
    """The learned policy's exact expected return, or None with the reason."""
    from fastgym.error import NotConverged

    try:
        sol = dp.evaluate(env, policy) if dp._is_blackjack(env.unwrapped) else dp.evaluate(env, policy, gamma=gamma)
    except NotConverged:
        return None, "unbounded: the greedy policy never ends an episode from some states (try --gamma below 1)"
    return sol.start_value, None


def cmd_learn(args: argparse.Namespace) -> int:
    from fastgym import dp

    env = _make(args, "learn")
    if env is None:
        return 2
    blackjack = dp._is_blackjack(env.unwrapped)
    algorithm = args.algorithm or ("constant_alpha" if blackjack else "q_learning")
    if algorithm == "exploring_starts" and not blackjack:
        print(
            "fastgym learn: exploring_starts needs start states; fastgym learn runs it on Blackjack only",
            file=sys.stderr,
        )
        return 2
    if algorithm != "constant_alpha":
        unused = [f"--{k.replace('_', '-')}" for k in ("epsilon_decay", "epsilon_min") if getattr(args, k) is not None]
        if algorithm == "exploring_starts" and args.epsilon is not None:
            unused.append("--epsilon")
        if unused:
            print(f"fastgym learn: {', '.join(unused)} do not apply to --algorithm {algorithm}", file=sys.stderr)
            return 2
    settings = _learn_settings(args, algorithm, blackjack)
    if args.out is None:
        args.out = Path("results/blackjack" if blackjack else f"results/{_slug(args.env)}")
    if blackjack and algorithm == "constant_alpha":
        args.episodes, args.alpha, args.gamma = settings["episodes"], settings["alpha"], settings["gamma"]
        args.epsilon, args.epsilon_decay, args.epsilon_min = (
            settings["epsilon"],
            settings["epsilon_decay"],
            settings["epsilon_min"],
        )
        return _learn_blackjack(args, env)
    return _learn_any(args, env, algorithm, settings, blackjack)


def _slug(env_id: str) -> str:
    return env_id.replace("/", "_").lower()


def _learn_any(args: argparse.Namespace, env, algorithm: str, settings: dict, blackjack: bool) -> int:
    from fastgym import dp
    from fastgym.error import NotConverged

    title = ALGORITHMS[algorithm][2]
    shown = ", ".join(f"{k}={v}" for k, v in settings.items() if k not in ("episodes",) and v is not None)
    rules = f" ({args.rules} rules)" if blackjack else ""
    print(f"Learning {args.env}{rules} with {title}: {settings['episodes']:,} episodes, {shown}, seed {args.seed}")
    gamma = settings["gamma"]
    try:
        best = dp.optimal(env) if blackjack else dp.optimal(env, gamma=gamma)
    except NotConverged as exc:
        print(f"fastgym learn: the exact optimum of {args.env} with gamma={gamma}: {exc}", file=sys.stderr)
        return 2
    start = time.perf_counter()
    result = _run_algorithm(env, algorithm, settings, args.seed, not args.no_progress)
    seconds = time.perf_counter() - start
    Q, learned, V = _learned(result, None)
    agreement = best.agreement(learned)
    disagree = best.disagreements(learned)
    error = best.value_error(V)
    value, why = _exact_return(dp, env, learned, gamma)
    n = settings["episodes"]
    print(f"\nplayed {n:,} episodes in {seconds:.2f} s ({n / seconds / 1e6:.2f} million per second)")
    states = len(best.default_states)
    what = f"the {states} states of Figure 5.2" if blackjack else f"its {states} states"
    print(
        f"policy agreement with the exact optimal policy: {agreement:.1%} of {what} (an action as good as the best agrees)"
    )
    if disagree:
        listed = ", ".join(str(s) for s in disagree[:20]) + (", ..." if len(disagree) > 20 else "")
        print(f"  disagreements: {listed}")
    optimum = "" if best.start_value is None else f"{best.start_value:+.5f}"
    learned_value = why if value is None else f"{value:+.5f}"
    discount = "" if gamma == 1.0 or blackjack else f" (gamma={gamma})"
    print(
        f"expected return per episode{discount}, exact: learned greedy policy {learned_value}, optimal policy {optimum}"
    )
    print(f"learned state values vs exact optimal values: RMSE {error.rmse:.4f}, max error {error.max_abs_error:.4f}")
    if not blackjack:
        print(f"\nlearned greedy policy{_legend(env)}:")
        print(_tabular_chart(env, learned))

    args.out.mkdir(parents=True, exist_ok=True)
    summary = {
        "env": args.env,
        "algorithm": algorithm,
        **({"natural": env.unwrapped.natural, "sab": env.unwrapped.sab} if blackjack else {}),
        **settings,
        "seed": args.seed,
        "seconds": seconds,
        "agreement": agreement,
        "disagreements": [list(s) if isinstance(s, tuple) else int(s) for s in disagree],
        "learned_policy_value": value,
        "optimal_value": best.start_value,
        "value_rmse": error.rmse,
        "value_max_error": error.max_abs_error,
    }
    (args.out / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
    if args.no_plots:
        print(f"\nwrote {args.out / 'summary.json'}")
        return 0
    print("\nplotting ...", flush=True)
    if blackjack:
        import matplotlib

        matplotlib.use("Agg")
        from fastgym import plot

        bj = cast("dp.BlackjackSolution", best)
        plot.plot_policy(learned, reference=bj.policy).savefig(args.out / "policy.png", dpi=120, bbox_inches="tight")
        plot.plot_v(V, reference=bj.v).savefig(args.out / "values.png", dpi=120, bbox_inches="tight")
        print(f"wrote {args.out / 'policy.png'}, {args.out / 'values.png'} and {args.out / 'summary.json'}")
        return 0
    path = args.out / "learned.png"
    _plot_tabular(env, best, path, learned=(learned, V), title=f"{args.env}: {title} after {n:,} episodes")
    print(f"wrote {path} and {args.out / 'summary.json'}")
    return 0


# ------------------------------------------------------------------ tabular envs in text and pictures


def _grid(env) -> tuple[int, int] | None:
    """The rows and columns of a grid world's states (state = row * columns + column)."""
    base = env.unwrapped
    if hasattr(base, "nrow") and hasattr(base, "ncol"):
        return int(base.nrow), int(base.ncol)
    shape = getattr(base, "shape", None)
    if isinstance(shape, tuple) and len(shape) == 2:
        return int(shape[0]), int(shape[1])
    return None


def _arrows(env) -> dict[int, str] | None:
    """Each action's arrow, for the grid worlds whose actions are moves."""
    name = type(env.unwrapped).__name__.lower()
    if "frozenlake" in name:
        return {0: "<", 1: "v", 2: ">", 3: "^"}
    if "cliffwalking" in name:
        return {0: "^", 1: ">", 2: "v", 3: "<"}
    return None


def _legend(env) -> str:
    arrows = _arrows(env)
    if arrows is not None:
        return " (arrows: the move in each cell)"
    return " (the action in each state, 25 states to a line)"


def _tabular_chart(env, policy) -> str:
    import numpy as np

    from fastgym.policy import read_policy

    n_states = int(env.observation_space.n)
    read = read_policy(policy, int(env.action_space.n), obs_shape=(n_states,), greedy=True)
    actions = np.array([read.action(s) for s in range(n_states)])
    grid, arrows = _grid(env), _arrows(env)
    if grid is not None and arrows is not None and grid[0] * grid[1] == n_states:
        rows, cols = grid
        return "\n".join(
            "  " + " ".join(arrows[int(a)] for a in actions[r * cols : (r + 1) * cols]) for r in range(rows)
        )
    return "\n".join(f"  {i:>4}: " + " ".join(str(int(a)) for a in actions[i : i + 25]) for i in range(0, n_states, 25))


def _plot_tabular(env, best, path: Path, learned=None, title: str = "") -> None:
    """The exact optimal values and policy (and the learned ones beside them) as a picture:
    heatmaps with arrows for a grid world, values and actions by state otherwise."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from fastgym.policy import read_policy

    n_states, n_actions = best.n_states, best.n_actions
    panels = [("exact optimum", np.asarray(best.v), np.asarray(best.policy))]
    if learned is not None:
        policy, V = learned
        read = read_policy(policy, n_actions, obs_shape=(n_states,), greedy=True)
        values = (
            np.asarray(V, dtype=float)
            if not isinstance(V, dict)
            else np.array([V.get(s, 0.0) for s in range(n_states)])
        )
        panels.append(("learned", values, np.array([read.action(s) for s in range(n_states)])))
    grid, arrows = _grid(env), _arrows(env)
    fig, axes = plt.subplots(1, len(panels), figsize=(5.5 * len(panels), 4.5), squeeze=False)
    for ax, (name, v, actions) in zip(axes[0], panels):
        if grid is not None and arrows is not None and grid[0] * grid[1] == n_states:
            rows, cols = grid
            image = ax.imshow(v.reshape(rows, cols), cmap="viridis")
            moves = {"<": (-1, 0), ">": (1, 0), "^": (0, -1), "v": (0, 1)}
            for s, a in enumerate(actions):
                dx, dy = moves[arrows[int(a)]]
                ax.annotate(
                    "",
                    xy=(s % cols + 0.3 * dx, s // cols + 0.3 * dy),
                    xytext=(s % cols, s // cols),
                    arrowprops={"arrowstyle": "->", "color": "white"},
                )
            ax.set_xticks([])
            ax.set_yticks([])
        else:
            image = ax.scatter(np.arange(n_states), v, c=actions, cmap="tab10", s=8, vmin=0, vmax=9)
            ax.set_xlabel("state")
            ax.set_ylabel("value (colour: action)")
        fig.colorbar(image, ax=ax, shrink=0.8)
        ax.set_title(name)
    fig.suptitle(title)
    fig.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(fig)


def cmd_solve(args: argparse.Namespace) -> int:
    from fastgym import dp
    from fastgym.error import NotConverged

    env = _make(args, "solve")
    if env is None:
        return 2
    if dp._is_blackjack(env.unwrapped):
        if args.gamma not in (None, 1.0):
            print(
                "fastgym solve: Blackjack is solved exactly and undiscounted; --gamma does not apply", file=sys.stderr
            )
            return 2
        best = cast("dp.BlackjackSolution", dp.optimal(env))
        print(
            f"Blackjack-v1 ({args.rules} rules): exact optimal policy, expected return {best.start_value:+.5f} per game"
        )
        for usable, name in ((0, "no usable ace"), (1, "usable ace")):
            print(f"\n{name} (S = stick, H = hit)")
            print(_policy_chart(best.policy, usable))
        if not args.no_plots:
            out = args.out or Path("results/blackjack")
            out.mkdir(parents=True, exist_ok=True)
            import matplotlib

            matplotlib.use("Agg")
            from fastgym import plot

            print("\nplotting ...", flush=True)
            plot.plot_policy(best.policy).savefig(out / "optimal_policy.png", dpi=120, bbox_inches="tight")
            plot.plot_v(best.v).savefig(out / "optimal_values.png", dpi=120, bbox_inches="tight")
            print(f"wrote {out / 'optimal_policy.png'} and {out / 'optimal_values.png'}")
        return 0
    gamma = 1.0 if args.gamma is None else args.gamma
    try:
        solution = cast("dp.TabularSolution", dp.optimal(env, gamma=gamma))
    except NotConverged as exc:
        print(f"fastgym solve: {exc}", file=sys.stderr)
        return 2
    return _solve_tabular(args, env, solution, gamma)


def _solve_tabular(args: argparse.Namespace, env, best: dp.TabularSolution, gamma: float) -> int:
    start = "" if best.start_value is None else f", expected return {best.start_value:+.5f} per episode"
    print(f"{args.env}: exact optimal policy by value iteration (gamma={gamma}, {best.iterations} sweeps){start}")
    print(f"\noptimal policy{_legend(env)}:")
    print(_tabular_chart(env, best.policy))
    grid = _grid(env)
    if grid is not None and grid[0] * grid[1] == best.n_states:
        rows, cols = grid
        print("\noptimal state values:")
        for r in range(rows):
            print("  " + " ".join(f"{best.v[r * cols + c]:+8.3f}" for c in range(cols)))
    if not args.no_plots:
        out = args.out or Path(f"results/{_slug(args.env)}")
        out.mkdir(parents=True, exist_ok=True)
        print("\nplotting ...", flush=True)
        _plot_tabular(env, best, out / "optimal.png", title=f"{args.env}: exact optimum (gamma={gamma})")
        print(f"wrote {out / 'optimal.png'}")
    return 0


def _columns(names: list[str], width: int, columns: int = 3) -> list[str]:
    """``names`` in rows of ``columns``, each column ``width`` characters wide."""
    return ["".join(n.ljust(width) for n in names[i : i + columns]).rstrip() for i in range(0, len(names), columns)]


def cmd_envs(args: argparse.Namespace) -> int:
    """The registered ids by family (the module of the entry point), aligned in columns, then
    the Atari games (a summary: there are hundreds of ids)."""
    from fastgym import atari
    from fastgym.registration import registry

    families: dict[str, list[str]] = {}
    for env_id, env_spec in registry.items():
        if atari._is_atari_spec(env_spec):
            continue
        entry = env_spec.entry_point if isinstance(env_spec.entry_point, str) else ""
        parts = entry.split(":")[0].split(".")
        family = parts[-2] if entry.startswith("fastgym.envs.") and len(parts) >= 2 else "other"
        families.setdefault(family, []).append(env_id)
    width = max(len(env_id) for ids in families.values() for env_id in ids) + 2  # one grid for all
    for family, ids in families.items():
        print(f"{'=' * 5} {family} {'=' * 5}")
        print("\n".join(_columns(sorted(ids), width)))
    print(atari.pprint_section())
    return 0


def _comma_list(convert):
    def parse(text: str) -> list:
        items = [t.strip() for t in text.split(",") if t.strip()]
        if not items:
            raise argparse.ArgumentTypeError(f"expected a comma-separated list, got {text!r}")
        return [convert(t) for t in items]

    return parse


def _number(text: str):
    """An int if the text is a whole number without a point or exponent, else a float;
    ``none``, ``true`` and ``false`` (any case) are None, True and False; else the text."""
    words = {"none": None, "true": True, "false": False}
    if text.lower() in words:
        return words[text.lower()]
    try:
        return int(text.replace("_", ""))
    except ValueError:
        pass
    try:
        return float(text)
    except ValueError:
        return text


def _seeds(text: str) -> list[int]:
    """``0-9``, ``0,3,7`` or a mix (``0-4,10``)."""
    seeds: list[int] = []
    for part in (p.strip() for p in text.split(",")):
        try:
            if "-" in part:
                lo, hi = (int(x) for x in part.split("-", 1))
                if hi < lo:
                    raise ValueError
                seeds.extend(range(lo, hi + 1))
            elif part:
                seeds.append(int(part))
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected seeds such as 0-9 or 0,3,7, got {text!r}") from None
    if not seeds or min(seeds) < 0:
        raise argparse.ArgumentTypeError(f"expected non-negative seeds such as 0-9 or 0,3,7, got {text!r}")
    return seeds


def _add_experiment_parser(sub) -> None:
    from fastgym.experiment import ALGORITHMS

    exp = sub.add_parser(
        "experiment",
        help="run algorithms x hyperparameters x seeds and write learning curves",
        description="Runs every combination of the algorithms, their hyperparameter values and the seeds on "
        "an env (Blackjack-v1 by default; the TD algorithms also on FrozenLake-v1, FrozenLake8x8-v1, "
        "CliffWalking-v1 and Taxi-v4), on all cores, recording learning curves against the exact optimum "
        "(policy agreement, value RMSE, exact return of the greedy policy, mean return while learning, "
        "wall time). Writes OUT/config.json, OUT/units/*.csv "
        "(one file per finished unit), OUT/results.csv (the tidy table) and plots. An interrupted run "
        "continues with --resume, without running finished units again.",
    )
    names = ", ".join(f"{n} ({', '.join(a.params) or 'no hyperparameters'})" for n, a in ALGORITHMS.items())
    exp.add_argument(
        "--env",
        default="Blackjack-v1",
        help="the env id: Blackjack-v1 (default; every algorithm), or FrozenLake-v1, "
        "FrozenLake8x8-v1, CliffWalking-v1, Taxi-v4 (the TD algorithms: sarsa, q_learning, "
        "expected_sarsa)",
    )
    exp.add_argument(
        "--env-arg",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a keyword for fastgym.make, e.g. is_slippery=false or map_name=8x8 (repeatable)",
    )
    exp.add_argument(
        "--algorithms",
        type=_comma_list(str),
        default=["constant_alpha"],
        help=f"comma-separated algorithms, with the hyperparameters each takes: {names} (default constant_alpha)",
    )
    params: list[str] = []
    for algo in ALGORITHMS.values():
        params += [p for p in algo.params if p not in params]
    for name in params:
        defaults = {a.name: a.params[name] for a in ALGORITHMS.values() if name in a.params}
        shown = ", ".join(f"{v} for {k}" for k, v in defaults.items())
        exp.add_argument(
            f"--{name.replace('_', '-')}",
            dest=f"param_{name}",
            type=_comma_list(_number),
            default=None,
            metavar="V1,V2,...",
            help=f"values of {name} to try (default {shown})",
        )
    exp.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=V1,V2",
        help="values of a hyperparameter; ALGORITHM.KEYWORD=V1,V2 varies a keyword of one "
        "algorithm's function only, e.g. exploring_starts.alpha=0.01 (repeatable)",
    )
    exp.add_argument("--seeds", type=_seeds, default=list(range(5)), help="seeds, e.g. 0-9 or 0,3,7 (default 0-4)")
    exp.add_argument("--episodes", type=_positive_int, default=1_000_000, help="episodes per run (default 1e6)")
    exp.add_argument("--checkpoints", type=_positive_int, default=20, help="points per learning curve (default 20)")
    exp.add_argument(
        "--spacing", choices=["linear", "log"], default="linear", help="checkpoint spacing (default linear)"
    )
    exp.add_argument(
        "--ties-within",
        type=float,
        default=0.01,
        help="states whose two actions' exact values differ by less are near ties, left out of "
        "agreement_no_ties (default 0.01)",
    )
    _add_rules(exp)
    exp.set_defaults(rules=None)  # Blackjack's rules, sab unless given; not for other envs
    exp.add_argument("--workers", type=int, default=None, help="parallel worker processes (default: one per CPU)")
    exp.add_argument(
        "--backend",
        choices=["local", "ray"],
        default="local",
        help="where the runs go: this machine's cores (local, the default) or Ray tasks (ray: pip install "
        "'fastgym[experiments-ray]'); both write the same files, so --resume works across them",
    )
    exp.add_argument(
        "--address",
        default=None,
        help="with --backend ray: the Ray cluster to join (auto, HOST:PORT); default: a local Ray instance",
    )
    exp.add_argument(
        "--batch",
        type=int,
        default=None,
        help="with --backend ray: runs per Ray task (default: about four tasks per CPU)",
    )
    exp.add_argument(
        "--out", type=Path, default=Path("results/experiment"), help="output folder (default results/experiment)"
    )
    exp.add_argument("--resume", action="store_true", help="continue the experiment in --out, skipping finished runs")
    exp.add_argument(
        "--plots",
        type=_comma_list(str),
        default=["agreement", "value_rmse", "greedy_return"],
        help="metrics to plot, one PNG each (default agreement,value_rmse,greedy_return)",
    )
    exp.add_argument("--no-plots", action="store_true", help="skip the plots (no matplotlib needed)")
    exp.add_argument("--no-progress", action="store_true", help="hide the progress bar")


def cmd_experiment(args: argparse.Namespace) -> int:
    from fastgym import experiment as ex
    from fastgym.error import UnknownEnv

    params: dict[str, list] = {}
    for key, value in vars(args).items():
        if key.startswith("param_") and value is not None:
            params[key[len("param_") :]] = value
    for item in args.param:
        name, sep, values = item.partition("=")
        if not sep or not name.strip():
            print(f"fastgym experiment: --param expects NAME=V1,V2, got {item!r}", file=sys.stderr)
            return 2
        params[name.strip().replace("-", "_")] = _comma_list(_number)(values)
    if not args.no_plots:
        plottable = (*ex.METRICS, "wall_time")
        unknown = [m for m in args.plots if m not in plottable]
        if unknown:  # before the runs, not after them
            print(
                f"fastgym experiment: cannot plot {', '.join(map(repr, unknown))}: --plots takes "
                f"{', '.join(plottable)}",
                file=sys.stderr,
            )
            return 2
    env_kwargs: dict = {}
    if ex._is_blackjack_id(args.env):
        args.rules = args.rules or "sab"
        env_kwargs.update(_rules(args))
    elif args.rules is not None:
        print(f"fastgym experiment: --rules are Blackjack's, not {args.env}'s", file=sys.stderr)
        return 2
    for item in args.env_arg:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            print(f"fastgym experiment: --env-arg expects KEY=VALUE, got {item!r}", file=sys.stderr)
            return 2
        env_kwargs[key.strip()] = _number(value.strip())
    try:
        config = ex.ExperimentConfig(
            algorithms=args.algorithms,
            params=params,
            seeds=args.seeds,
            episodes=args.episodes,
            checkpoints=args.checkpoints,
            spacing=args.spacing,
            env=args.env,
            env_kwargs=env_kwargs,
            ties_within=args.ties_within,
        )
        done, pending = ex.plan(config, args.out) if args.resume else ([], config.units())
        print(
            f"experiment: {len(config.units())} runs ({len(done)} already done) of {args.episodes:,} episodes, "
            f"{args.checkpoints} checkpoints, output in {args.out}"
        )
        table = ex.run_experiment(
            config,
            args.out,
            workers=args.workers,
            resume=args.resume,
            progress=not args.no_progress,
            backend=args.backend,
            address=args.address,
            batch=args.batch,
        )
    except (ValueError, TypeError, FileExistsError, ImportError, ex.AlgorithmUnavailable, UnknownEnv) as exc:
        print(f"fastgym experiment: {exc}", file=sys.stderr)
        return 2

    last = table[table["episodes"] == args.episodes]
    shown = ["agreement", "value_rmse", "greedy_return", "online_return", "wall_time"]
    if last["online_return"].isna().all():
        shown.remove("online_return")
    summary = last.groupby("label", sort=False)[shown].mean()
    optimum = ", ".join(f"{v:+.5f}" for v in dict.fromkeys(table["optimal_return"]))
    print(
        f"\nat {args.episodes:,} episodes on {args.env}, mean over {len(args.seeds)} seeds (optimal return {optimum}):"
    )
    print(summary.to_string(float_format=lambda v: f"{v:.4f}"))
    written = [args.out / "results.csv", args.out / "config.json"]
    if not args.no_plots:
        print("\nplotting ...", flush=True)
        import matplotlib

        matplotlib.use("Agg")
        for metric in args.plots:
            try:
                fig = ex.plot_experiment(table, metric=metric)
            except ValueError as exc:
                print(f"fastgym experiment: cannot plot {metric!r}: {exc}", file=sys.stderr)
                return 2
            path = args.out / f"{metric}.png"
            fig.savefig(path, dpi=120, bbox_inches="tight")
            written.append(path)
    print("\nwrote " + ", ".join(str(p) for p in written))
    return 0


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def _refuse_unknown(parser: argparse.ArgumentParser, command: str | None, extra: list[str]) -> None:
    """Exits with the subcommand's usage, naming the arguments it does not take and the
    nearest options it does (``--epsiodes`` -> ``--episodes``)."""
    from fastgym.error import nearest

    target = _subparsers(parser).get(command or "", parser)
    options = [o for a in target._actions for o in a.option_strings if o.startswith("--")]
    hints = []
    for word in extra:
        if word.startswith("-"):
            close = nearest(word.split("=", 1)[0], options, n=1)
            if close:
                hints.append(f"{word}: did you mean {' or '.join(close)}?")
    message = f"unrecognized arguments: {' '.join(extra)}"
    if hints:
        message += " (" + "; ".join(hints) + ")"
    target.error(message)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:
        _refuse_unknown(parser, args.command, extra)
    if args.command is None:
        parser.print_help()
        return 0
    return {"learn": cmd_learn, "solve": cmd_solve, "envs": cmd_envs, "experiment": cmd_experiment}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
