"""Vector-env throughput: sub-env steps per second against the number of sub-envs N, for every
fastgym env with a vector form, against every peer, all measured in the same run.

For each env and each N the script times:

- fastgym: ``fastgym.make_vec(id, N)``, whatever class it gives (the core batch
  ``FastVectorEnv``, or Gymnasium's ``SyncVectorEnv`` over fastgym's envs where the core has
  no batch yet; the class is recorded and the figure dashes the fallback);
- Gymnasium's ``vector_entry_point`` (``gymnasium.make_vec(id, N,
  vectorization_mode="vector_entry_point")``), for the ids Gymnasium registers one for
  (in Gymnasium 1.4 only CartPole's NumPy ``CartPoleVectorEnv``);
- Gymnasium's ``SyncVectorEnv`` (``vectorization_mode="sync"``), up to ``--sync-max``;
- EnvPool: ``envpool.make_gymnasium(task, num_envs=N, batch_size=N, num_threads=1)``
  (synchronous: each step returns all N sub-envs), the same id except Taxi (EnvPool has
  Taxi-v3 only). One worker thread: on 2 cores EnvPool's calling thread keeps a core busy
  while it waits, and 2 workers measured slower than 1 at every N tried, from 1 to 65,536
  (``--envpool-threads 0`` gives min(N, cores));
- gymnax on CPU (jax, ``vmap`` + ``jit``) when it imports; it is skipped with the reason
  otherwise.

Every library gets the same pre-drawn random actions, sampled from the batched action space
(int64 for discrete actions, float32 for box actions), autoreset on (Gymnasium's default
NEXT_STEP mode; EnvPool also resets a sub-env on the step after its episode ends). Each env
is reset once before timing. Each point is the median of ``--repeats`` runs of about
``--seconds`` each. (A single step and its floors are ``bench_step.py``'s; where a vector
step's time goes is ``profile_vector.py``'s.)

It prints a Markdown table per env (M sub-env steps per second) and the ratios of fastgym to
Gymnasium's vector entry point and to EnvPool at N=1024, writes the raw runs to
``benchmarks/out/vector.json`` and draws ``benchmarks/vector.png``. The figures in
BENCHMARKS.md come from (the defaults; 8 to 10 minutes on 2 cores):

    python benchmarks/bench_vector.py --ns 1,4,16,64,256,1024,4096,16384,65536 --seconds 0.3 --repeats 5 --sync-max 1024

A quick check that everything runs: ``python benchmarks/bench_vector.py --seconds 0.05
--repeats 1 --ns 1,16,1024 --name vector-test`` (``--name`` keeps the real outputs).
"""

from __future__ import annotations

import argparse
import gc
import itertools
import os
import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
from _common import ENV_IDS as ENVS
from _common import machine, median, rate, save
from gymnasium.vector.utils import batch_space

import fastgym

NS = [1, 4, 16, 64, 256, 1024, 4096, 16384, 65536]

#: EnvPool's task for a fastgym id where the two differ; every other id is EnvPool's own.
ENVPOOL_IDS = {"Taxi-v4": "Taxi-v3"}
#: The ids gymnax has (its classic-control envs; it has no toy-text ones).
GYMNAX_IDS = {"CartPole-v1", "MountainCar-v0", "MountainCarContinuous-v0", "Acrobot-v1", "Pendulum-v1"}
GYMNAX_WHY = "gymnax needs jax, and installing it pins gymnasium<1.4"

#: The libraries in table and legend order, with their colors in the figure.
COLORS = {
    "fastgym": "tab:blue",
    "Gymnasium vector_entry_point": "tab:orange",
    "Gymnasium sync": "tab:green",
    "EnvPool": "tab:red",
    "gymnax (CPU)": "tab:purple",
}
FASTGYM, GYM_VECTOR, GYM_SYNC, ENVPOOL, GYMNAX = COLORS


@dataclass
class Settings:
    envs: list[str] = field(default_factory=lambda: list(ENVS))
    #: Batch sizes measured.
    ns: list[int] = field(default_factory=lambda: list(NS))
    #: Rough seconds per run.
    seconds: float = 0.3
    #: Runs per point; the median is reported.
    repeats: int = 5
    #: Largest N for Gymnasium's SyncVectorEnv (it is slow).
    sync_max: int = 1024
    #: EnvPool's num_threads; 0 means min(N, cores).
    envpool_threads: int = 1
    #: The N at which the ratios are given.
    ratio_n: int = 1024


class Skip(Exception):
    """A library that does not have this env (the message says why)."""


@dataclass
class Bench:
    """A made, reset vector env: ``step(actions[i])`` steps all its sub-envs once."""

    step: Callable[[Any], Any]
    actions: list
    info: dict
    close: Callable[[], Any] = lambda: None


def not_importable(module: str) -> str | None:
    """Why ``module`` does not import, or None if it does."""
    try:
        __import__(module)
    except Exception as e:  # noqa: BLE001 - any failure means the library is not there
        return f"{type(e).__name__}: {e}"
    return None


def draw_actions(env_id: str, n: int) -> list[np.ndarray]:
    """Random batches of actions for ``n`` sub-envs, from the batched action space."""
    space = batch_space(gymnasium.make(env_id).action_space, n)
    space.seed(0)
    k = max(8, min(64, 2**20 // n))
    return [space.sample() for _ in range(k)]


def gym_like(env, actions) -> Bench:
    env.reset(seed=0)
    return Bench(env.step, actions, {"class": type(env).__name__}, env.close)


def bench_fastgym(env_id: str, n: int, actions, s: Settings) -> Bench:
    return gym_like(fastgym.make_vec(env_id, n), actions)


def bench_gym_vector(env_id: str, n: int, actions, s: Settings) -> Bench:
    if gymnasium.spec(env_id).vector_entry_point is None:
        raise Skip(f"Gymnasium registers no vector_entry_point for {env_id}")
    return gym_like(gymnasium.make_vec(env_id, n, vectorization_mode="vector_entry_point"), actions)


def bench_gym_sync(env_id: str, n: int, actions, s: Settings) -> Bench:
    return gym_like(gymnasium.make_vec(env_id, n, vectorization_mode="sync"), actions)


def bench_envpool(env_id: str, n: int, actions, s: Settings) -> Bench:
    import envpool

    task = ENVPOOL_IDS.get(env_id, env_id)
    if task not in envpool.list_all_envs():
        raise Skip(f"EnvPool has no {task}")
    threads = s.envpool_threads or min(n, os.cpu_count() or 1)
    env = envpool.make_gymnasium(task, num_envs=n, batch_size=n, num_threads=threads, seed=0)
    env.reset()
    return Bench(env.step, actions, {"task": task, "num_threads": threads}, env.close)


def bench_gymnax(env_id: str, n: int, actions, s: Settings) -> Bench:
    # Not run on this machine (gymnax does not install here); written to gymnax's documented API.
    if env_id not in GYMNAX_IDS:
        raise Skip(f"gymnax has no {env_id}")
    import gymnax
    import jax

    env, params = gymnax.make(env_id)
    keys = jax.random.split(jax.random.PRNGKey(0), n)
    _, state = jax.vmap(env.reset, in_axes=(0, None))(keys, params)
    vstep = jax.jit(jax.vmap(env.step, in_axes=(0, 0, 0, None)))  # gymnax's step autoresets
    box = [state]

    def step(a):
        _, box[0], _, _, _ = vstep(keys, box[0], a, params)
        jax.block_until_ready(box[0])

    return Bench(step, [jax.numpy.asarray(a) for a in actions], {"backend": jax.default_backend()})


BENCHES = {
    FASTGYM: bench_fastgym,
    GYM_VECTOR: bench_gym_vector,
    GYM_SYNC: bench_gym_sync,
    ENVPOOL: bench_envpool,
    GYMNAX: bench_gymnax,
}


def steps_per_second(bench: Bench, n: int, seconds: float, repeats: int) -> list[float]:
    """Sub-env steps per second of ``repeats`` runs of about ``seconds`` each."""
    start = time.perf_counter()
    bench.step(bench.actions[0])  # the first step may allocate
    # Read the clock every 8 steps, or after every step if steps are slow (> 1 ms).
    chunk = 8 if time.perf_counter() - start < 1e-3 else 1
    chunks = [bench.actions[i : i + chunk] for i in range(0, len(bench.actions), chunk)]
    step, clock = bench.step, time.perf_counter

    def run() -> int:
        steps = 0
        end = clock() + seconds
        for actions in itertools.cycle(chunks):
            for a in actions:
                step(a)
            steps += len(actions)
            if clock() >= end:
                return steps * n

    return rate(run, repeats)


def measure_env(env_id: str, s: Settings, unavailable: dict[str, str]) -> dict:
    """Every library's runs on ``env_id``: {"libraries": {name: {N: point}}, "skipped": {name: why}}."""
    libraries: dict[str, dict] = {}
    skipped: dict[str, str] = {}
    for name, make in BENCHES.items():
        if name in unavailable:
            skipped[name] = unavailable[name]
            continue
        points: dict[int, dict] = {}
        for n in s.ns:
            if name == GYM_SYNC and n > s.sync_max:
                continue
            try:
                bench = make(env_id, n, draw_actions(env_id, n), s)
                runs = steps_per_second(bench, n, s.seconds, s.repeats)
                bench.close()
            except Skip as e:
                skipped[name] = str(e)
                break
            except Exception as e:  # noqa: BLE001 - report the failure and go on with the others
                skipped[name] = f"failed at N={n}: {type(e).__name__}: {e}"
                break
            points[n] = {"median": median(runs), "runs": runs, **bench.info}
            del bench
            gc.collect()
            extra = "".join(f" {k}={v}" for k, v in points[n].items() if k not in ("median", "runs"))
            print(f"{env_id:25s} {name:29s} N={n:6d} {median(runs) / 1e6:9.3f} M steps/s{extra}", flush=True)
        if points:
            libraries[name] = points
    return {"libraries": libraries, "skipped": skipped}


def mega(point: dict | None) -> str:
    """A point's median in M steps/s, to 3 significant figures; a dash if not measured."""
    if point is None:
        return "–"
    m = point["median"] / 1e6
    return f"{m:.0f}" if m >= 100 else f"{m:#.3g}"


def ratio(result: dict, a: str, b: str, n: int) -> float | None:
    libs = result["libraries"]
    if n in libs.get(a, {}) and n in libs.get(b, {}):
        return libs[a][n]["median"] / libs[b][n]["median"]
    return None


def fastgym_class(result: dict) -> str:
    classes = {p["class"] for p in result["libraries"].get(FASTGYM, {}).values()}
    return "/".join(sorted(classes)) or "–"


def column(name: str, env_id: str) -> str:
    if name == ENVPOOL and env_id in ENVPOOL_IDS:
        return f"{name} ({ENVPOOL_IDS[env_id]})"
    return name


def times(x: float | None) -> str:
    return "–" if x is None else f"{x:.1f}x"


def markdown(env_id: str, result: dict, s: Settings, unavailable: dict[str, str]) -> str:
    """The env's table (M sub-env steps per second), what was skipped here, and the ratios."""
    libs = [name for name in COLORS if name in result["libraries"]]
    lines = [
        f"### {env_id} (fastgym: {fastgym_class(result)}; M sub-env steps/s)",
        "",
        "| N | " + " | ".join(column(name, env_id) for name in libs) + " |",
        "|---:|" + "---:|" * len(libs),
    ]
    for n in s.ns:
        lines.append(f"| {n:,} | " + " | ".join(mega(result["libraries"][name].get(n)) for name in libs) + " |")
    lines.append("")
    for name, why in result["skipped"].items():
        if name not in unavailable:  # those are said once, above the tables
            lines.append(f"- {name}: skipped: {why}")
    ratios = [
        f"fastgym / {peer} {times(ratio(result, FASTGYM, peer, s.ratio_n))}"
        for peer in (GYM_VECTOR, ENVPOOL)
        if peer in result["libraries"]
    ]
    if ratios:
        lines.append(f"- at N={s.ratio_n:,}: " + ", ".join(ratios))
    return "\n".join(lines) + "\n"


def summary(results: dict, s: Settings) -> str:
    """The ratios at ``s.ratio_n`` for every env."""
    n = s.ratio_n
    lines = [
        f"### Ratios at N={n:,}",
        "",
        "| env | fastgym class | fastgym / Gymnasium vector_entry_point | fastgym / Gymnasium sync "
        "| fastgym / EnvPool |",
        "|---|---|---:|---:|---:|",
    ]
    for env_id, r in results.items():
        lines.append(
            f"| {env_id} | {fastgym_class(r)} | {times(ratio(r, FASTGYM, GYM_VECTOR, n))} | "
            f"{times(ratio(r, FASTGYM, GYM_SYNC, n))} | {times(ratio(r, FASTGYM, ENVPOOL, n))} |"
        )
    return "\n".join(lines) + "\n"


def n_label(n: int) -> str:
    return f"{n // 1024}k" if n >= 1024 and n % 1024 == 0 else f"{n:,}"


def plot(results: dict, s: Settings, path: Path, cpu: str, notes: list[str]) -> None:
    """One panel per env: throughput against N, both on log scales, one line per library."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    ncols = min(4, len(results))
    nrows = -(-len(results) // ncols)
    width = max(4.2 * ncols, 13)  # wide enough for the legend and the notes
    fig, axes = plt.subplots(nrows, ncols, figsize=(width, 3.4 * nrows + 1.6), sharey=True, squeeze=False)
    used = set()
    fallback = False
    for ax, (env_id, r) in zip(axes.flat, results.items()):
        for name, points in r["libraries"].items():
            ns = sorted(points)
            # fastgym's line is dashed where make_vec falls back to Gymnasium's SyncVectorEnv.
            dashed = name == FASTGYM and any(points[n]["class"] != "FastVectorEnv" for n in ns)
            fallback |= dashed
            ax.plot(
                ns,
                [points[n]["median"] for n in ns],
                color=COLORS[name],
                marker="o",
                markersize=3.5,
                linewidth=1.8,
                linestyle="--" if dashed else "-",
            )
            used.add(name)
        title = env_id if env_id not in ENVPOOL_IDS else f"{env_id} (EnvPool: {ENVPOOL_IDS[env_id]})"
        ax.set_title(title, fontsize=11)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xticks(s.ns, [n_label(n) for n in s.ns], fontsize=8)
        ax.minorticks_off()
        ax.grid(True, which="major", alpha=0.3)
        ax.tick_params(axis="y", labelleft=True, labelsize=8)
    for ax in axes.flat[len(results) :]:
        ax.axis("off")
    for ax in axes[:, 0]:
        ax.set_ylabel("sub-env steps / s")
    for ax in axes.flat[max(0, len(results) - ncols) : len(results)]:
        ax.set_xlabel("number of sub-envs N")
    handles = [Line2D([], [], color=COLORS[name], marker="o", label=name) for name in COLORS if name in used]
    if fallback:
        handles.append(
            Line2D([], [], color=COLORS[FASTGYM], linestyle="--", label="fastgym via SyncVectorEnv (no core batch yet)")
        )
    fig.suptitle(
        "Vector env throughput against the number of sub-envs (log-log; higher is better)\n"
        f"median of {s.repeats} runs of {s.seconds:g} s each; {cpu}",
        fontsize=13,
    )
    fig.legend(
        handles=handles,
        loc="upper center",
        ncol=len(handles),
        frameon=False,
        fontsize=10,
        bbox_to_anchor=(0.5, 1 - 0.75 / fig.get_figheight()),
    )
    fig.text(0.01, 0.01, "\n".join(notes), fontsize=8, va="bottom", ha="left")
    top = 1 - 0.55 / fig.get_figheight()
    bottom = (0.25 + 0.14 * len(notes)) / fig.get_figheight()
    fig.tight_layout(rect=(0, bottom, 1, top))
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    s = Settings()
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--envs", default=",".join(s.envs), help="comma-separated fastgym ids (default: all)")
    p.add_argument("--ns", default=",".join(map(str, s.ns)), help="comma-separated numbers of sub-envs")
    p.add_argument("--seconds", type=float, default=s.seconds, help="rough seconds per run")
    p.add_argument("--repeats", type=int, default=s.repeats, help="runs per point (the median is reported)")
    p.add_argument("--sync-max", type=int, default=s.sync_max, help="largest N for Gymnasium's SyncVectorEnv")
    p.add_argument(
        "--envpool-threads", type=int, default=s.envpool_threads, help="EnvPool's num_threads (0: min(N, cores))"
    )
    p.add_argument("--ratio-n", type=int, default=s.ratio_n, help="the N at which ratios are printed")
    p.add_argument("--name", default="vector", help="writes benchmarks/out/NAME.json and benchmarks/NAME.png")
    a = p.parse_args()
    s = Settings(
        a.envs.split(","),
        sorted({int(x) for x in a.ns.split(",")}),
        a.seconds,
        a.repeats,
        a.sync_max,
        a.envpool_threads,
        a.ratio_n,
    )
    warnings.filterwarnings("ignore", message=".*precision lowered by casting.*")  # EnvPool's Box spaces

    unavailable = {}
    if why := not_importable("envpool"):
        unavailable[ENVPOOL] = why
    if why := not_importable("gymnax"):
        unavailable[GYMNAX] = f"{why} ({GYMNAX_WHY}; this run has Gymnasium {gymnasium.__version__})"
    cores = os.cpu_count()
    threads = f"{s.envpool_threads}" if s.envpool_threads else f"min(N, {cores})"
    notes = [
        f"fastgym: fastgym.make_vec(id, N); its core batch splits large batches over the {cores} cores.",
        f"EnvPool: make_gymnasium(task, num_envs=N, batch_size=N, num_threads={threads}); "
        + ", ".join(f"{k} runs as {v}" for k, v in ENVPOOL_IDS.items())
        + ".",
        f"Gymnasium sync: make_vec(id, N, vectorization_mode='sync'), measured up to N={s.sync_max:,}.",
    ]
    notes += [f"{name}: not measured: {why}" for name, why in unavailable.items()]
    cpu = machine()
    print(f"machine: {cpu}")
    for note in notes:
        print(note)
    print(flush=True)

    results = {env_id: measure_env(env_id, s, unavailable) for env_id in s.envs}
    with_vector = [env_id for env_id, r in results.items() if GYM_VECTOR in r["libraries"]]
    notes.insert(
        2,
        f"Gymnasium vector_entry_point: make_vec(id, N, vectorization_mode='vector_entry_point'), "
        f"registered for {', '.join(with_vector) or 'none of these ids'} only.",
    )

    print()
    for name, why in unavailable.items():
        print(f"{name}: skipped for every env: {why}")
    print()
    for env_id, r in results.items():
        print(markdown(env_id, r, s, unavailable))
    print(summary(results, s))

    data = {
        "settings": s.__dict__,
        "envpool_ids": {env_id: ENVPOOL_IDS.get(env_id, env_id) for env_id in s.envs},
        "envpool_num_threads": threads,
        "envs": results,
    }
    print(f"wrote {save(a.name, data)}")
    png = Path(__file__).parent / f"{a.name}.png"
    plot(results, s, png, cpu.split(";")[0], notes)
    print(f"wrote {png}")


if __name__ == "__main__":
    main()
