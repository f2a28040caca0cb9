"""Vector-env throughput: sub-env steps per second against the number of sub-envs.

Compares fastgym's ``make_vec`` (the Rust core batch) with Gymnasium's NumPy
``CartPoleVectorEnv`` (its ``vector_entry_point``), Gymnasium's ``SyncVectorEnv`` (small N
only), and EnvPool and gymnax (CPU) when they import. Also measures the floor: the cheapest
call into the extension (a no-op pyfunction) and one step through ``fastgym.make``.

    python benchmarks/bench_vector.py [--ns 1,16,256] [--seconds 0.3] [--repeats 5]

Writes benchmarks/out/vector.json and benchmarks/out/vector.png.
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from dataclasses import dataclass, field
from pathlib import Path

import gymnasium
import numpy as np

import fastgym
from fastgym import _core

OUT = Path(__file__).parent / "out"


@dataclass
class Settings:
    #: Batch sizes measured.
    ns: list[int] = field(default_factory=lambda: [1, 16, 256, 1024, 4096, 16384, 65536])
    #: Rough seconds per measurement.
    seconds: float = 0.3
    #: Measurements per point; the median is reported.
    repeats: int = 5
    #: Largest N for Gymnasium's SyncVectorEnv (it is slow).
    sync_max: int = 256


def timed(step, n: int, seconds: float, repeats: int) -> float:
    """Median sub-env steps per second of ``step()`` (which steps ``n`` sub-envs)."""
    step()
    t0 = time.perf_counter()
    k = 0
    while time.perf_counter() - t0 < seconds / 4:
        step()
        k += 1
    calls = max(1, int(k * 4 / max(1, repeats) * 1.0) // 1)
    rates = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(calls):
            step()
        rates.append(calls * n / (time.perf_counter() - t0))
    return statistics.median(rates)


def gym_vector(make, n: int):
    env = make(n)
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 2, size=(64, n))
    i = [0]

    def step():
        env.step(actions[i[0] % 64])
        i[0] += 1

    return step


def bench_envpool(n):
    import envpool

    env = envpool.make_gymnasium("CartPole-v1", num_envs=n)
    env.reset()
    actions = np.random.default_rng(0).integers(0, 2, size=(64, n))
    i = [0]

    def step():
        env.step(actions[i[0] % 64])
        i[0] += 1

    return step


def bench_gymnax(n):
    import jax
    import gymnax

    env, params = gymnax.make("CartPole-v1")
    keys = jax.random.split(jax.random.PRNGKey(0), n)
    obs, state = jax.vmap(env.reset, in_axes=(0, None))(keys, params)
    vstep = jax.jit(jax.vmap(env.step, in_axes=(0, 0, 0, None)))
    acts = jax.numpy.zeros(n, dtype=jax.numpy.int32)
    box = [state]

    def step():
        _, box[0], _, _, _ = vstep(keys, box[0], acts, params)
        jax.block_until_ready(box[0])

    return step


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    s = Settings()
    p.add_argument("--ns", default=",".join(map(str, s.ns)))
    p.add_argument("--seconds", type=float, default=s.seconds)
    p.add_argument("--repeats", type=int, default=s.repeats)
    p.add_argument("--sync-max", type=int, default=s.sync_max)
    a = p.parse_args()
    s = Settings([int(x) for x in a.ns.split(",")], a.seconds, a.repeats, a.sync_max)

    results: dict = {"settings": s.__dict__, "series": {}, "skipped": {}}
    series = {
        "fastgym make_vec": lambda n: gym_vector(lambda k: fastgym.make_vec("CartPole-v1", k), n),
        "gymnasium vector_entry_point (NumPy)": lambda n: gym_vector(
            lambda k: gymnasium.make_vec("CartPole-v1", k, vectorization_mode="vector_entry_point"), n
        ),
        "gymnasium sync": lambda n: gym_vector(
            lambda k: gymnasium.make_vec("CartPole-v1", k, vectorization_mode="sync"), n
        ),
        "envpool": bench_envpool,
        "gymnax (jax, CPU)": bench_gymnax,
    }
    for name, make in series.items():
        points = {}
        for n in s.ns:
            if name == "gymnasium sync" and n > s.sync_max:
                continue
            try:
                step = make(n)
            except Exception as e:  # noqa: BLE001 - an optional competitor that is missing
                results["skipped"][name] = f"{type(e).__name__}: {e}"
                break
            points[n] = timed(step, n, s.seconds, s.repeats)
            print(f"{name:40s} N={n:6d} {points[n]:14,.0f} steps/s", flush=True)
        if points:
            results["series"][name] = points
    for name, why in results["skipped"].items():
        print(f"skipped {name}: {why}")

    # The floor: the cheapest call into the extension, and one step of fastgym.make.
    def per_call(fn, k=200_000):
        best = []
        for _ in range(s.repeats):
            t0 = time.perf_counter()
            for _ in range(k):
                fn()
            best.append((time.perf_counter() - t0) / k)
        return statistics.median(best)

    noop = _core.noop
    env = fastgym.make("CartPole-v1")
    env.reset(seed=0)
    st = env.step

    def one_step():
        if st(1)[2]:
            env.reset()

    floor = {"noop_call_s": per_call(noop), "make_step_s": per_call(one_step)}
    floor["ratio"] = floor["make_step_s"] / floor["noop_call_s"]
    results["floor"] = floor
    print(f"no-op call {floor['noop_call_s'] * 1e9:.0f} ns; fastgym.make step {floor['make_step_s'] * 1e9:.0f} ns; ratio {floor['ratio']:.1f}")

    OUT.mkdir(exist_ok=True)
    (OUT / "vector.json").write_text(json.dumps(results, indent=2))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(7, 4.5))
        for name, pts in results["series"].items():
            ns = sorted(pts)
            ax.plot(ns, [pts[n] for n in ns], marker="o", label=name)
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("number of sub-envs N")
        ax.set_ylabel("sub-env steps per second")
        ax.set_title("CartPole-v1 vector env throughput")
        ax.grid(True, which="both", alpha=0.3)
        ax.legend()
        fig.tight_layout()
        fig.savefig(OUT / "vector.png", dpi=120)
    except ImportError as e:
        print(f"no plot: {e}")
    print(f"wrote {OUT / 'vector.json'}")


if __name__ == "__main__":
    main()
