"""Instructions per step through ``fastgym.make``, counted by valgrind's callgrind: exact and
independent of the machine's load, unlike a timing.

For each env and each way of stepping it (``make``: the env as ``fastgym.make`` wraps it;
``unwrapped``: ``env.unwrapped.step``; ``floor``: ``_core.step_floor``, a call that only builds
Gymnasium's return value), the same loop runs 2,000 and 12,000 steps (alternating actions 0 and
1, resetting at each episode's end) under callgrind; the difference of the two counts divided by
10,000 is the cost of one step of the loop, start-up and imports cancelling out.

    python benchmarks/instructions_step.py CartPole-v1 CliffWalking-v1
"""

from __future__ import annotations

import argparse
import re
import shutil
import subprocess
import sys

LOOP = """
import sys
import fastgym
from fastgym import _core
env = fastgym.make(sys.argv[1])
env.reset(seed=0)
step = {"make": env.step, "unwrapped": env.unwrapped.step, "floor": _core.step_floor}[sys.argv[2]]
for i in range(int(sys.argv[3])):
    obs, r, term, trunc, info = step(i & 1)
    if term or trunc:
        env.reset()
"""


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


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("env_ids", nargs="*", default=["CartPole-v1", "CliffWalking-v1"])
    args = ap.parse_args()
    if shutil.which("valgrind") is None:
        sys.exit("needs valgrind (apt-get install valgrind)")
    print(f"{'env':<20} {'make':>7} {'unwrapped':>10} {'floor':>7} {'make/floor':>11}")
    for env_id in args.env_ids:
        per = {
            m: (count(env_id, m, 12_000) - count(env_id, m, 2_000)) // 10_000 for m in ("make", "unwrapped", "floor")
        }
        print(
            f"{env_id:<20} {per['make']:7d} {per['unwrapped']:10d} {per['floor']:7d} {per['make'] / per['floor']:11.2f}"
        )


if __name__ == "__main__":
    main()
