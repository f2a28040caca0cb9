"""A single ``env.step`` through ``make``, fastgym against Gymnasium, for every env.

Both envs are made the same way (``fastgym.make(id)`` / ``gymnasium.make(id)``: the same
wrappers, time limits included) and stepped with the same pre-drawn actions, resetting at
each episode end. The resets are timed on their own and left out of the step time, and
reported beside it. Prints a table and writes ``benchmarks/out/step.json``.

Two floors are timed in the same loop, just before each env: ``fastgym._core.noop()``, the cheapest call into the
extension, and ``fastgym._core.step_floor(action)``, a call that only builds Gymnasium's
return value (a fresh float32 array of 4, a float, two bools and an empty dict). Each env's
step is reported against both, and beside the step of the same fastgym env without its
wrappers (``env.unwrapped.step``), which shows what the wrappers add.

``--clock cpu`` times with the thread's CPU time instead of the wall clock: on a machine
shared with other jobs it leaves out the time the process waits for a core.

Run: ``python benchmarks/bench_step.py [--repeats 5] [--steps 100000] [--clock wall|cpu] [ids ...]``.
"""

from __future__ import annotations

import argparse
import time

import gymnasium as gym
from _common import ENV_IDS as IDS
from _common import median, save

import fastgym
from fastgym import _core


def actions_for(env, n: int) -> list:
    env.action_space.seed(0)
    return [env.action_space.sample() for _ in range(n)]


#: The clock every timing reads (``--clock``).
clock = time.perf_counter


def run(env, actions, step=None) -> tuple[float, float, int]:
    """Seconds spent in ``step`` (``env.step`` unless given), seconds spent in ``reset``,
    number of resets."""
    env.reset(seed=0)
    step, reset = step or env.step, env.reset
    in_reset = 0.0
    resets = 0
    start = clock()
    for a in actions:
        _, _, terminated, truncated, _ = step(a)
        if terminated or truncated:
            t = clock()
            reset()
            in_reset += clock() - t
            resets += 1
    total = clock() - start
    return total - in_reset, in_reset, resets


def floors(n: int, repeats: int) -> dict[str, float]:
    """Nanoseconds per iteration of the step loop of :func:`run` around the two floors."""
    noop, step_floor = _core.noop, _core.step_floor
    actions = [0] * n

    def noop_loop() -> float:
        start = clock()
        for _a in actions:
            noop()
        return clock() - start

    def floor_loop() -> float:
        start = clock()
        for a in actions:
            _, _, terminated, truncated, _ = step_floor(a)
            if terminated or truncated:
                pass
        return clock() - start

    return {
        "noop_ns": 1e9 * median([noop_loop() for _ in range(repeats)]) / n,
        "step_floor_ns": 1e9 * median([floor_loop() for _ in range(repeats)]) / n,
    }


def measure(env, actions, repeats: int, unwrapped: bool = False) -> tuple[list[float], list[float]]:
    """Steps per second and resets per second over ``repeats`` runs (stepping
    ``env.unwrapped`` directly if ``unwrapped``, resetting through the wrappers)."""
    steps, resets = [], []
    for _ in range(repeats):
        step_s, reset_s, n_resets = run(env, actions, env.unwrapped.step if unwrapped else None)
        steps.append(len(actions) / step_s)
        if n_resets:
            resets.append(n_resets / reset_s)
    return steps, resets


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("ids", nargs="*", default=IDS, help="env ids (default: all)")
    parser.add_argument("--repeats", type=int, default=5, help="runs per env (the median is reported)")
    parser.add_argument("--steps", type=int, default=100_000, help="fastgym steps per run (Gymnasium gets a tenth)")
    parser.add_argument("--clock", choices=["wall", "cpu"], default="wall", help="wall clock, or the thread's CPU time")
    args = parser.parse_args()
    global clock
    clock = time.perf_counter if args.clock == "wall" else time.thread_time
    rows = {}
    for env_id in args.ids:
        try:
            ours = fastgym.make(env_id)
        except Exception as e:  # an env not built yet
            print(f"{env_id:26s} skipped: {e}")
            continue
        theirs = gym.make(env_id)
        acts = actions_for(theirs, args.steps)
        # The floors just before this env's steps, so that both see the machine alike.
        floor = floors(args.steps, args.repeats)
        ours_step, ours_reset = measure(ours, acts, args.repeats)
        bare_step, _ = measure(ours, acts, args.repeats, unwrapped=True)
        theirs_step, theirs_reset = measure(theirs, acts[: args.steps // 10], args.repeats)
        rows[env_id] = r = {
            "fastgym_steps_per_s": median(ours_step),
            "gymnasium_steps_per_s": median(theirs_step),
            "ratio": median(ours_step) / median(theirs_step),
            "vs_noop": 1e9 / median(ours_step) / floor["noop_ns"],
            "vs_step_floor": 1e9 / median(ours_step) / floor["step_floor_ns"],
            "unwrapped_steps_per_s": median(bare_step),
            "vs_unwrapped": median(bare_step) / median(ours_step),
            "floor": floor,
            "fastgym_resets_per_s": median(ours_reset) if ours_reset else None,
            "gymnasium_resets_per_s": median(theirs_reset) if theirs_reset else None,
            "raw": {"fastgym": ours_step, "unwrapped": bare_step, "gymnasium": theirs_step},
        }
        reset_note = ""
        if r["fastgym_resets_per_s"] and r["gymnasium_resets_per_s"]:
            reset_note = (
                f"   reset {1e9 / r['fastgym_resets_per_s']:6.0f} vs {1e9 / r['gymnasium_resets_per_s']:6.0f} ns"
            )
        print(
            f"{env_id:26s} step: fastgym {1e9 / r['fastgym_steps_per_s']:6.0f} ns "
            f"({r['vs_noop']:4.1f}x noop {floor['noop_ns']:.0f} ns, {r['vs_step_floor']:4.2f}x step_floor "
            f"{floor['step_floor_ns']:.0f} ns; unwrapped {1e9 / r['unwrapped_steps_per_s']:6.0f} ns), "
            f"gymnasium {1e9 / r['gymnasium_steps_per_s']:6.0f} ns, {r['ratio']:5.1f}x{reset_note}"
        )
    print(f"wrote {save('step', {'repeats': args.repeats, 'clock': args.clock, 'envs': rows})}")


if __name__ == "__main__":
    main()
