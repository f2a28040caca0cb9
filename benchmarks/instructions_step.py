"""Instructions per step through ``fastgym.make``, counted by valgrind's callgrind: independent
of the machine's load, unlike a timing.

For each env and each way of stepping it (``make``: the env as ``fastgym.make`` wraps it;
``unwrapped``: ``env.unwrapped.step``; ``floor``: ``_core.step_floor``, a call that only builds
Gymnasium's return value), the same loop runs 2,000 and 12,000 steps (alternating two actions,
resetting at each episode's end) under callgrind; the difference of the two counts divided by
10,000 is the cost of one step of the loop, start-up and imports cancelling out. The two
actions are 0 and 1 for a Discrete env, and for a Box env float32 arrays of zeros and of ones
(what ``action_space.sample()`` gives: the Box readers' fast path).

One count is not exact from run to run: the same build counted again moves by several hundred
instructions (address-space layout and the allocator), so ``--repeat N`` counts each cell N
times and prints the median with the spread (lowest..highest). A change smaller than that
spread is not shown by these counts.

    python benchmarks/instructions_step.py CartPole-v1 CliffWalking-v1
    python benchmarks/instructions_step.py --repeat 5 --modes unwrapped MountainCarContinuous-v0
"""

from __future__ import annotations

import argparse
import re
import shutil
import statistics
import subprocess
import sys

LOOP = """
import sys
import fastgym
from fastgym import _core
env = fastgym.make(sys.argv[1])
env.reset(seed=0)
step = {"make": env.step, "unwrapped": env.unwrapped.step, "floor": _core.step_floor}[sys.argv[2]]
shape = env.action_space.shape
if shape:  # a Box: float32 arrays, as action_space.sample() gives
    import numpy as np
    actions = (np.zeros(shape, np.float32), np.ones(shape, np.float32))
else:
    actions = (0, 1)
for i in range(int(sys.argv[3])):
    obs, r, term, trunc, info = step(actions[i & 1])
    if term or trunc:
        env.reset()
"""


MODES = ("make", "unwrapped", "floor")


def count(env_id: str, mode: str, steps: int) -> int:
    run = subprocess.run(
        [
            "valgrind",
            "--tool=callgrind",
            "--callgrind-out-file=/dev/null",
            sys.executable,
            "-c",
            LOOP,
            env_id,
            mode,
            str(steps),
        ],
        capture_output=True,
        text=True,
        check=True,
    )
    found = re.search(r"Collected : (\d+)", run.stderr)
    if found is None:
        raise RuntimeError(f"callgrind gave no count for {env_id} {mode}: {run.stderr[-500:]}")
    return int(found.group(1))


def per_step(env_id: str, mode: str) -> int:
    """One count of the instructions of one step of the loop."""
    return (count(env_id, mode, 12_000) - count(env_id, mode, 2_000)) // 10_000


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("env_ids", nargs="*", default=["CartPole-v1", "CliffWalking-v1"])
    ap.add_argument("--repeat", type=int, default=1, help="counts per cell: median and spread (1)")
    ap.add_argument("--modes", nargs="+", default=list(MODES), choices=MODES, help="ways of stepping (all)")
    args = ap.parse_args()
    if shutil.which("valgrind") is None:
        sys.exit("needs valgrind (apt-get install valgrind)")
    print(f"{'env':<26} {'mode':<10} {'median':>7}  runs")
    for env_id in args.env_ids:
        for mode in args.modes:
            runs = [per_step(env_id, mode) for _ in range(args.repeat)]
            spread = f"  ({min(runs)}..{max(runs)}, spread {max(runs) - min(runs)})" if len(runs) > 1 else ""
            print(f"{env_id:<26} {mode:<10} {statistics.median(runs):7.0f}  {runs}{spread}", flush=True)


if __name__ == "__main__":
    main()
