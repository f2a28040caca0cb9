"""Where the time of a vector step goes: fastgym's CartPole batch, layer by layer.

One ``FastVectorEnv.step`` of N CartPoles is split into what each layer adds, each measured
on its own in the same run:

1. the core's batch step, timed inside the extension in this process
   (``VecCore._time_core_steps``: the same actions stepped k times, no arrays in or out),
   and, for comparison, in a process of its own without Python (the Rust example
   ``vector_speed``, with one thread and with every thread);
2. the binding, ``VecCore.step``: the call itself (``VecCore.step`` of a batch of one) and
   the per-sub-env work of reading the actions and copying the results into fresh arrays
   (``VecCore.step`` of N, less the call and the core's step);
3. the Python layer, ``FastVectorEnv.step`` less ``VecCore.step``: the flags and infos.

It also times the floors a single step is measured against (the ``noop`` call and
``step_floor``, which only builds Gymnasium's return value) and prints the pieces of the
hardware estimate that ``vector_speed`` measures: libm's ``sin`` and ``cos`` of a pole angle
(one at a time, and eight lanes at a time, as the block step calls them; they must stay
glibc's for bit-identity), and the physics alone.

Run: ``python benchmarks/profile_vector.py [--n 1024] [--repeats 7]`` (it builds and runs
``cargo run --release -p fastgym-core --example vector_speed``). Writes
``benchmarks/out/profile_vector.json``.
"""

from __future__ import annotations

import argparse
import os
import re
import subprocess
import timeit
from pathlib import Path

import numpy as np
from _common import median, save

import fastgym
from fastgym import _core

ROOT = Path(__file__).resolve().parent.parent


def per_call_us(stmt: str, env: dict, number: int, repeats: int) -> float:
    return 1e6 * median(timeit.repeat(stmt, globals=env, number=number, repeat=repeats)) / number


def core_alone(n: int, repeats: int, threads: int | None) -> dict[str, float]:
    """ns per sub-env step of the core's batch of n, and the hardware pieces, from the Rust example."""
    env = dict(os.environ)
    if threads is not None:
        env["FASTGYM_NUM_THREADS"] = str(threads)
    cmd = [
        "cargo",
        "run",
        "--quiet",
        "--release",
        "-p",
        "fastgym-core",
        "--example",
        "vector_speed",
        "--",
        str(repeats),
    ]
    out = {}
    text = subprocess.run(cmd + [str(n)], cwd=ROOT, env=env, capture_output=True, text=True, check=True).stdout
    out["batch_ns"] = float(re.search(r"batch N=\s*\d+:\s*([\d.]+)", text).group(1))
    if threads == 1:
        pieces = subprocess.run(cmd, cwd=ROOT, env=env, capture_output=True, text=True, check=True).stdout
        out["physics_alone_ns"] = float(re.search(r"physics step alone:\s*([\d.]+)", pieces).group(1))
        out["sincos_ns"] = float(re.search(r"sin \+ cos of a small angle:\s*([\d.]+)", pieces).group(1))
        out["sincos_lanes_ns"] = float(re.search(r"sin \+ cos, 8 lanes, per angle[^:]*:\s*([\d.]+)", pieces).group(1))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--n", type=int, default=1024, help="sub-envs")
    parser.add_argument("--repeats", type=int, default=7, help="runs (the median is reported)")
    args = parser.parse_args()
    n, repeats = args.n, args.repeats

    one_thread = core_alone(n, repeats, threads=1)
    all_threads = core_alone(n, repeats, threads=None)

    rng = np.random.default_rng(0)
    small = fastgym.make_vec("CartPole-v1", 1)
    small.reset(seed=0)
    big = fastgym.make_vec("CartPole-v1", n)
    big.reset(seed=0)
    env = {
        "small": small._core,
        "a1": rng.integers(0, 2, 1),
        "big_core": big._core,
        "big": big,
        "a": rng.integers(0, 2, n),
        "_core": _core,
    }
    number = max(200, 2_000_000 // n)
    core_runs = [big._core._time_core_steps(env["a"], number) for _ in range(repeats)]
    core_us = 1e6 * median(core_runs) / number
    call_us = per_call_us("small.step(a1)", env, 20_000, repeats)
    binding_us = per_call_us("big_core.step(a)", env, number, repeats)
    python_us = per_call_us("big.step(a)", env, number, repeats)
    noop_ns = 1e3 * per_call_us("_core.noop()", env, 200_000, repeats)
    floor_ns = 1e3 * per_call_us("_core.step_floor(0)", env, 200_000, repeats)

    rows = [
        ("core batch step (in this process, all threads)", core_us),
        ("binding: the call", call_us),
        ("binding: actions in, arrays out", binding_us - call_us - core_us),
        ("Python layer (FastVectorEnv.step)", python_us - binding_us),
        ("total FastVectorEnv.step", python_us),
    ]
    print(f"CartPole-v1, N={n}, one step (median of {repeats}):")
    print("| layer | us per step | ns per sub-env |")
    print("|---|---:|---:|")
    for name, us in rows:
        print(f"| {name} | {us:.2f} | {1e3 * us / n:.2f} |")
    print()
    print(
        f"core in a Rust process of its own: one thread {one_thread['batch_ns']:.2f} ns per sub-env step, "
        f"all threads {all_threads['batch_ns']:.2f}"
    )
    print(
        f"hardware pieces (one thread): sin+cos {one_thread['sincos_ns']:.2f} ns, "
        f"8 lanes {one_thread['sincos_lanes_ns']:.2f} ns per angle, "
        f"the physics of one step as a dependent chain {one_thread['physics_alone_ns']:.2f} ns"
    )
    print(f"floors: noop() {noop_ns:.1f} ns, step_floor(action) {floor_ns:.1f} ns")
    print(
        f"wrote {save('profile_vector', {'n': n, 'repeats': repeats, 'rows': dict(rows), 'core_one_thread': one_thread, 'core_all_threads': all_threads, 'noop_ns': noop_ns, 'step_floor_ns': floor_ns})}"
    )


if __name__ == "__main__":
    main()
