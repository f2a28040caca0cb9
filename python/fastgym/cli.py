"""The ``fastgym`` command line.

    fastgym learn            learn Blackjack with constant-alpha MC control, compare with the
                             exact optimum, and write the plots
    fastgym solve            print Blackjack's exact optimal policy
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
from typing import cast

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


def _unit_float(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not 0.0 <= value <= 1.0:
        raise argparse.ArgumentTypeError(f"expected a number in [0, 1], got {text!r}")
    return value


def _step_size(text: str) -> float:
    value = _unit_float(text)
    if value == 0.0:
        raise argparse.ArgumentTypeError(f"expected a step size in (0, 1] (0 never learns), got {text!r}")
    return value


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
    learn = sub.add_parser(
        "learn",
        help="learn Blackjack with constant-alpha MC control and compare with the exact optimum",
        description="Learns Blackjack-v1 with the lecture's every-visit constant-alpha Monte Carlo control "
        "(natively, in Rust), then prints how often the learned policy agrees with the exact optimal "
        "policy, the learned policy's exact value beside the optimal value, and writes plots.",
    )
    learn.add_argument(
        "--episodes", type=_positive_int, default=d["episodes"], help=f"episodes to play (default {d['episodes']:,})"
    )
    learn.add_argument(
        "--alpha", type=_step_size, default=d["alpha"], help=f"step size in (0, 1] (default {d['alpha']})"
    )
    learn.add_argument("--gamma", type=_unit_float, default=d["gamma"], help=f"discount rate (default {d['gamma']})")
    learn.add_argument(
        "--epsilon", type=_unit_float, default=d["epsilon"], help=f"initial epsilon (default {d['epsilon']})"
    )
    learn.add_argument(
        "--epsilon-decay",
        type=_unit_float,
        default=d["epsilon_decay"],
        help=f"epsilon is multiplied by this before each episode (default {d['epsilon_decay']})",
    )
    learn.add_argument(
        "--epsilon-min",
        type=_unit_float,
        default=d["epsilon_min"],
        help=f"epsilon's floor (default {d['epsilon_min']})",
    )
    learn.add_argument(
        "--seed", type=_seed, default=d["seed"], help=f"seed for the env and the agent (default {d['seed']})"
    )
    _add_rules(learn)
    learn.add_argument(
        "--out",
        type=Path,
        default=Path("results/blackjack"),
        help="folder for the plots and summary (default results/blackjack)",
    )
    learn.add_argument("--no-progress", action="store_true", help="hide the progress bar")
    learn.add_argument("--no-plots", action="store_true", help="skip the plots (no matplotlib needed)")

    solve = sub.add_parser(
        "solve",
        help="print Blackjack's exact optimal policy",
        description="Prints the exact optimal policy of Blackjack-v1 computed by dynamic programming.",
    )
    _add_rules(solve)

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


def cmd_learn(args: argparse.Namespace) -> int:
    import fastgym
    from fastgym import dp, mc

    rules = _rules(args)
    env = fastgym.make("Blackjack-v1", **rules)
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
        print(f"\nwrote {args.out / 'policy.png'}, {args.out / 'values.png'} and {args.out / 'summary.json'}")
    else:
        print(f"\nwrote {args.out / 'summary.json'}")
    return 0


def cmd_solve(args: argparse.Namespace) -> int:
    from fastgym import dp

    best = cast("dp.BlackjackSolution", dp.optimal(**_rules(args)))  # no env: Blackjack
    print(f"Blackjack-v1 ({args.rules} rules): exact optimal policy, expected return {best.start_value:+.5f} per game")
    for usable, name in ((0, "no usable ace"), (1, "usable ace")):
        print(f"\n{name} (S = stick, H = hit)")
        print(_policy_chart(best.policy, usable))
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
            config, args.out, workers=args.workers, resume=args.resume, progress=not args.no_progress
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


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 0
    return {"learn": cmd_learn, "solve": cmd_solve, "envs": cmd_envs, "experiment": cmd_experiment}[args.command](args)


if __name__ == "__main__":
    sys.exit(main())
