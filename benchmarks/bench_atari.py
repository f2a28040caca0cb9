"""Atari frames per second: fastgym.make against ale-py used directly, and batched.

Four rows, each the median of ``runs`` timed runs of seeded random actions (resetting when an
episode ends), in emulator frames per second (agent steps times the frameskip):

- ``single fastgym.make``: ``fastgym.make("ALE/Pong-v5")``, ale-py's AtariEnv with fastgym's
  action check, under Gymnasium's make wrappers.
- ``single gymnasium.make``: ``gymnasium.make("ALE/Pong-v5")`` with ale-py, the reference.
- ``batched ale-py AtariVectorEnv``: ale-py's C++ batch (``ale_py.vector_env.AtariVectorEnv``,
  in ale-py >= 0.10), ``num_envs`` envs, its built-in preprocessing (84x84 grayscale, 4
  stacked frames, frameskip 4 with max-pooling, no-op starts).
- ``batched envpool``: EnvPool's ``Pong-v5`` (``env_type="gymnasium"``), the same
  preprocessing by default. Skipped, with the reason in the output, if envpool does not
  import (here ``pip install envpool`` installed envpool 1.2.5, which imports and runs).

The two batches do the same work per step (emulation + resize + stack); the single envs
return full 210x160 RGB frames. Writes ``benchmarks/out/atari.json`` and prints a table::

    python benchmarks/bench_atari.py            # a few seconds per row
    python benchmarks/bench_atari.py --quick    # smoke test
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import platform
import statistics
import time
from pathlib import Path

import numpy as np


@dataclasses.dataclass
class Settings:
    game: str = "pong"
    """The ROM (snake_case); the single envs use ``ALE/{Game}-v5``."""
    single_steps: int = 3000
    """Agent steps per timed run of a single env (4 frames each)."""
    batch_steps: int = 1000
    """Batch steps per timed run (``num_envs`` agent steps, 4 frames each)."""
    num_envs: int = 8
    """Envs in a batch."""
    num_threads: int = 0
    """Threads of the batches (0: one per env, up to the cores)."""
    runs: int = 5
    """Timed runs per row; the median is reported."""
    seed: int = 0
    out: str = str(Path(__file__).parent / "out" / "atari.json")


FRAMESKIP = 4


def _time(fn, runs: int) -> list[float]:
    fn()  # warm-up (the env checker's first step, thread start-up)
    times = []
    for _ in range(runs):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return times


def bench_single(make, s: Settings) -> list[float]:
    env = make()
    n = env.action_space.n
    actions = np.random.default_rng(s.seed).integers(n, size=s.single_steps).tolist()
    env.reset(seed=s.seed)

    def run():
        step, reset = env.step, env.reset
        for a in actions:
            _, _, terminated, truncated, _ = step(a)
            if terminated or truncated:
                reset()

    fps = [s.single_steps * FRAMESKIP / t for t in _time(run, s.runs)]
    env.close()
    return fps


def bench_batch(env, n_actions: int, s: Settings) -> list[float]:
    rng = np.random.default_rng(s.seed)
    actions = rng.integers(n_actions, size=(s.batch_steps, s.num_envs)).astype(np.int32)
    env.reset(seed=s.seed)

    def run():
        for a in actions:
            env.step(a)  # both batches reset finished envs themselves

    fps = [s.batch_steps * s.num_envs * FRAMESKIP / t for t in _time(run, s.runs)]
    env.close()
    return fps


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="a tiny budget, for smoke tests")
    parser.add_argument("--num-envs", type=int, default=Settings.num_envs)
    parser.add_argument("--out", default=Settings.out)
    args = parser.parse_args(argv)
    s = Settings(num_envs=args.num_envs, out=args.out)
    if args.quick:
        s.single_steps, s.batch_steps, s.runs = 50, 10, 1

    import ale_py
    import gymnasium

    import fastgym

    env_id = f"ALE/{ale_py.registration.rom_id_to_name(s.game)}-v5"
    rows: list[dict] = []

    def add(name, fps=None, note=""):
        row = {"name": name, "fps_median": statistics.median(fps) if fps else None, "fps_runs": fps, "note": note}
        rows.append(row)

    add("single fastgym.make", bench_single(lambda: fastgym.make(env_id), s), env_id)
    add("single gymnasium.make (ale-py)", bench_single(lambda: gymnasium.make(env_id), s), env_id)

    vector = getattr(ale_py, "AtariVectorEnv", None)
    if vector is None:
        add("batched ale-py AtariVectorEnv", note=f"ale-py {ale_py.__version__} has no AtariVectorEnv")
    else:
        env = vector(game=s.game, num_envs=s.num_envs, num_threads=s.num_threads)
        n = int(env.single_action_space.n)
        add("batched ale-py AtariVectorEnv", bench_batch(env, n, s), f"{s.num_envs} envs, 84x84x4 gray")

    try:
        import envpool
    except Exception as e:  # noqa: BLE001 - any failure to import is the finding
        add("batched envpool", note=f"envpool does not import: {type(e).__name__}: {e}")
    else:
        name = ale_py.registration.rom_id_to_name(s.game) + "-v5"
        env = envpool.make(
            name, env_type="gymnasium", num_envs=s.num_envs, num_threads=s.num_threads or s.num_envs, seed=s.seed
        )
        n = int(env.action_space.n)
        # envpool's reset takes no seed keyword: it was seeded at make.
        env.reset = lambda seed=None, _reset=env.reset: _reset()
        add("batched envpool", bench_batch(env, n, s), f"envpool {envpool.__version__} {name}, {s.num_envs} envs")

    result = {
        "settings": dataclasses.asdict(s),
        "ale_py": ale_py.__version__,
        "fastgym": fastgym.__version__,
        "python": platform.python_version(),
        "machine": platform.machine(),
        "cpus": os.cpu_count(),
        "rows": rows,
    }
    Path(s.out).parent.mkdir(parents=True, exist_ok=True)
    Path(s.out).write_text(json.dumps(result, indent=2) + "\n")

    print(f"{'':34}{'frames/s (median)':>18}  note")
    for row in rows:
        fps = f"{row['fps_median']:>18,.0f}" if row["fps_median"] else f"{'--':>18}"
        print(f"{row['name']:34}{fps}  {row['note']}")
    print(f"wrote {s.out}")
    return result


if __name__ == "__main__":
    main()
