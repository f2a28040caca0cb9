"""The Box2D envs' step benchmark: BipedalWalker-v3 and BipedalWalkerHardcore-v3 by default
(or the ids given: ``CarRacing-v3``, whose steps each draw the 96x96 observation), in one run: a single step through ``make``
(fastgym against Gymnasium, the same pre-drawn random actions, resets timed apart, and
EnvPool's ``num_envs=1`` env where it is installed), then batches of N sub-envs (fastgym's
``make_vec`` against Gymnasium's ``SyncVectorEnv``, and EnvPool's where it is installed and
has the id). LunarLander's ids work too.

EnvPool steps on its own worker thread while the calling thread waits (its episode ends are
not timed apart: it resets a sub-env on the step after the episode ends, inside that step).
With ``--clock cpu`` its single step is the process's CPU time less the calling thread's (its
worker's work), and the batches of every library are also timed on the process's CPU clock
(all threads: fastgym's pool, EnvPool's worker and its caller's waiting), which a loaded
machine's waits for a core do not inflate; ``--clock wall`` times everything on the wall clock.

The two sides of each comparison are measured back to back, interleaved run by run, so that
both see the same load; each figure is the median of ``--repeats`` runs. ``--clock cpu``
times a single step with the thread's CPU time (the batches run threads, so they are timed
on the wall clock). Writes ``benchmarks/out/<--out>.json`` (``bipedal`` by default).

Run: ``python benchmarks/bench_bipedal.py [ids] [--repeats 3] [--steps 3000] [--ns 64,1024] [--seconds 1 | --batch-steps K] [--out name]``.
"""

from __future__ import annotations

import argparse
import time

import bench_step
import bench_vector
import gymnasium as gym
import numpy as np
from _common import median, save

import fastgym

IDS = ["BipedalWalker-v3", "BipedalWalkerHardcore-v3"]


def envpool_single(env_id: str):
    """A run of EnvPool's one-sub-env ``env_id`` over the given actions (seconds per step: its
    worker thread's CPU with ``--clock cpu``, else the wall clock), or None without EnvPool or
    the id."""
    if bench_vector.not_importable("envpool") is not None:
        return None
    import envpool

    task = bench_vector.ENVPOOL_IDS.get(env_id, env_id)
    if task not in envpool.list_all_envs():
        return None
    env = envpool.make_gymnasium(task, num_envs=1, batch_size=1, num_threads=1, seed=0)

    def run(actions: list) -> float:
        env.reset()
        batched = [np.asarray([a]) for a in actions]
        step = env.step
        wall, process, caller = time.perf_counter(), time.process_time(), time.thread_time()
        for a in batched:
            step(a)
        if bench_step.clock is time.thread_time:  # the worker's CPU: the process's less the caller's
            return ((time.process_time() - process) - (time.thread_time() - caller)) / len(batched)
        return (time.perf_counter() - wall) / len(batched)

    return run


def single(env_id: str, steps: int, repeats: int) -> dict:
    ours, theirs = fastgym.make(env_id), gym.make(env_id)
    actions = bench_step.actions_for(theirs, steps)
    runs: dict[str, list[float]] = {"fastgym": [], "gymnasium": []}
    peer = envpool_single(env_id)
    if peer is not None:
        runs["envpool"] = []
    for _ in range(repeats):  # interleaved: each run of one side sees the machine the others see
        for name, env in (("fastgym", ours), ("gymnasium", theirs)):
            step_s, _, _ = bench_step.run(env, actions)
            runs[name].append(step_s / len(actions))
        if peer is not None:
            runs["envpool"].append(peer(actions))
    out = {name: median(r) for name, r in runs.items()}
    ours_s, theirs_s = out["fastgym"], out["gymnasium"]
    print(
        f"{env_id:26s} step: fastgym {ours_s * 1e6:8.1f} µs  Gymnasium {theirs_s * 1e6:8.1f} µs  {theirs_s / ours_s:5.1f}x"
        + (f"  EnvPool {out['envpool'] * 1e6:8.1f} µs" if "envpool" in out else "")
    )
    return {
        "fastgym_s": ours_s,
        "gymnasium_s": theirs_s,
        "envpool_s": out.get("envpool"),
        "ratio": theirs_s / ours_s,
        "runs": runs,
    }


def rates(bench: bench_vector.Bench, n: int, seconds: float, steps: int | None = None) -> tuple[float, float]:
    """Sub-env steps per second of a run (after a first step, which may allocate): per wall
    second, and per CPU second of the whole process. The run is ``steps`` batch steps when
    given (every library then covers the same steps of its sub-envs' episodes, run after run),
    else about ``seconds``."""
    bench.step(bench.actions[0])
    step, actions = bench.step, bench.actions
    done = 0
    wall, process = time.perf_counter(), time.process_time()
    end = wall + seconds
    while True:
        step(actions[done % len(actions)])
        done += 1
        if (done >= steps) if steps is not None else (time.perf_counter() >= end):
            break
    return done * n / (time.perf_counter() - wall), done * n / (time.process_time() - process)


def batch(env_id: str, n: int, seconds: float, repeats: int, steps: int | None = None) -> dict:
    s = bench_vector.Settings(envs=[env_id], ns=[n], seconds=seconds, repeats=1)
    actions = bench_vector.draw_actions(env_id, n)
    makers = {"fastgym": bench_vector.bench_fastgym, "gymnasium_sync": bench_vector.bench_gym_sync}
    if bench_vector.not_importable("envpool") is None:
        makers["envpool"] = bench_vector.bench_envpool
    benches = {}
    for name, make in makers.items():
        try:
            benches[name] = make(env_id, n, actions, s)
        except bench_vector.Skip as e:
            print(f"{env_id:26s} N={n}: {name} skipped: {e}")
    runs: dict[str, list[float]] = {name: [] for name in benches}
    cpu_runs: dict[str, list[float]] = {name: [] for name in benches}
    for _ in range(repeats):
        for name, bench in benches.items():
            wall, cpu_rate = rates(bench, n, seconds, steps)
            runs[name].append(wall)
            cpu_runs[name].append(cpu_rate)
    for bench in benches.values():
        bench.close()
    out = {name: median(r) for name, r in runs.items()}
    cpu = {name: median(r) for name, r in cpu_runs.items()}
    ratio = out["fastgym"] / out["gymnasium_sync"]
    print(
        f"{env_id:26s} N={n:5d}: fastgym {out['fastgym'] / 1e3:8.1f} k steps/s  SyncVectorEnv "
        f"{out['gymnasium_sync'] / 1e3:7.2f} k steps/s  {ratio:5.1f}x"
        + (f"  EnvPool {out['envpool'] / 1e3:8.1f} k" if "envpool" in out else "")
        + "  per CPU second: "
        + "  ".join(f"{name} {v / 1e3:.1f} k" for name, v in cpu.items())
    )
    return {"steps_per_s": out, "steps_per_cpu_s": cpu, "ratio": ratio, "runs": runs, "cpu_runs": cpu_runs}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("ids", nargs="*", default=IDS)
    p.add_argument("--repeats", type=int, default=3, help="runs per figure (the median is reported)")
    p.add_argument("--steps", type=int, default=3000, help="single steps per run, on each side")
    p.add_argument("--ns", default="64,1024", help="comma-separated numbers of sub-envs")
    p.add_argument("--seconds", type=float, default=1.0, help="rough seconds per batch run")
    p.add_argument(
        "--batch-steps",
        type=int,
        default=None,
        help="batch steps per run instead of --seconds: every library then times the same steps of its "
        "sub-envs' episodes (with --seconds a large batch is timed over its first, costlier steps)",
    )
    p.add_argument("--clock", choices=["wall", "cpu"], default="wall", help="clock of the single steps")
    p.add_argument("--out", default="bipedal", help="the name of the JSON file written in benchmarks/out/")
    args = p.parse_args()
    if args.clock == "cpu":
        bench_step.clock = time.thread_time
    results = {}
    for env_id in args.ids:
        results[env_id] = {"single": single(env_id, args.steps, args.repeats)}
        for n in map(int, args.ns.split(",")):
            results[env_id][f"N={n}"] = batch(env_id, n, args.seconds, args.repeats, args.batch_steps)
    save(args.out, {"settings": vars(args), "results": results})


if __name__ == "__main__":
    main()
