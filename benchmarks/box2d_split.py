"""Where a Box2D env's step spends its instructions, counted by valgrind's callgrind (exact,
independent of the machine's load): Gymnasium's step against fastgym's, both through
``make``, over the same seeded episodes.

For each library and id the same loop (``reset(seed=0)``, the actions drawn beforehand from
``action_space.seed(0)``, a reset at each episode's end, resets included) runs ``--steps`` and
``--steps + --more`` steps under callgrind; each shared object's own (exclusive) instructions
in the second run less the first's, divided by ``--more``, is what one step of the loop costs
in that object. The objects are grouped: Box2D's C++ library (``_Box2D*.so``), fastgym's
extension (``_core*.so``), NumPy, the Python interpreter, the C library, the rest. fastgym's
extension is split further by the source file of the code (what is inlined counted in its
own file): the physics (``fastgym-core/src/box2d/``), the rest of the core (the env's code:
engines, observation, reward, the lidar's loop), the binding (``fastgym-py``, PyO3, the
numpy crate), and Rust's standard library inlined wherever it is used. That needs the
extension's line tables: build it with ``CARGO_PROFILE_RELEASE_DEBUG=line-tables-only
CARGO_PROFILE_RELEASE_STRIP=none`` (the same code; without them all of ``_core`` is
"unknown"), and put it first on ``PYTHONPATH``; ``--files N`` prints the N largest parts.

    python benchmarks/box2d_split.py LunarLander-v3 BipedalWalker-v3 --libs gymnasium fastgym

``--time R`` instead times the same loop without valgrind (thread CPU time, the median of R
runs): each library's whole step through ``make``, and for Gymnasium the part of it spent in
Box2D's ``world.Step`` (its C++ physics, timed call by call and less the cost of reading the
clock), so the time of the physics on its own can be set against the step's.
"""

from __future__ import annotations

import argparse
import collections
import os
import re
import subprocess
import sys
import tempfile
import time

from _common import median

LOOP = """
import sys
lib, env_id, steps, most = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
if lib == "fastgym":
    import fastgym as gym
else:
    import gymnasium as gym
env = gym.make(env_id)
env.action_space.seed(0)
actions = [env.action_space.sample() for _ in range(most)]
env.reset(seed=0)
step = env.step
for i in range(steps):
    obs, r, term, trunc, info = step(actions[i])
    if term or trunc:
        env.reset()
"""

NAME = re.compile(r"^\((\d+)\)(?: (.*))?$")


def group(obj: str) -> str:
    """The group a shared object's instructions are counted in."""
    base = os.path.basename(obj)
    if base.startswith("_Box2D"):
        return "Box2D C++"
    if base.startswith("_core"):
        return "fastgym _core"
    if "/numpy" in obj:
        return "NumPy"
    if base.startswith(("python", "libpython")) or "/lib-dynload/" in obj:
        return "Python"
    if base.startswith(("libc.", "libm.", "libc-", "libm-")):
        return "libc, libm"
    return "other"


def core_group(path: str) -> str:
    """The part of fastgym's extension a source file (of the code inlined there) belongs to."""
    if "fastgym-core/src/box2d/" in path:
        return "core: physics (box2d/" + path.split("fastgym-core/src/box2d/")[1] + ")"
    if "fastgym-core/src/" in path:
        return "core: " + path.split("fastgym-core/src/")[1]
    if "fastgym-py/src/" in path:
        return "binding: fastgym-py/" + path.split("fastgym-py/src/")[1]
    for crate in ("pyo3", "numpy"):
        if f"/{crate}-" in path:
            return f"binding: {crate} crate"
    if "/rustc/" in path or "/library/" in path:
        return "Rust std (inlined wherever)"
    return "unknown: " + path


# NumPy's OpenBLAS starts threads that spin while idle: what they count depends on how
# valgrind schedules them, not on the step, so their instructions (the function and what it
# calls) are left out; the loop also runs with OPENBLAS_NUM_THREADS=1.
IDLE = "blas_thread_server"


def parse(path: str) -> tuple[collections.Counter, collections.Counter]:
    """Exclusive instructions by shared object, and those of ``_core`` by the source file of
    the code (inlined code counted in its own file: needs the extension's line tables)."""
    by_obj: collections.Counter = collections.Counter()
    by_core_file: collections.Counter = collections.Counter()
    names: dict[str, dict[str, str]] = {"ob": {}, "fn": {}, "fl": {}}
    ob = fl = cur = fn = ""
    call_ob = ""
    in_call = False

    def name(kind: str, value: str) -> str:
        m = NAME.match(value)
        if m is None:
            return value
        if m.group(2) is not None:
            names[kind][m.group(1)] = m.group(2)
        return names[kind].get(m.group(1), value)

    with open(path) as f:
        for line in f:
            c = line[:1]
            if c.isdigit() or c in "+-*":
                parts = line.split()
                if len(parts) < 2:
                    continue
                ir = int(parts[1])
                if in_call:  # a call's inclusive cost, not this function's own
                    in_call = False
                    if fn == IDLE:  # what the idle thread called is left out of its callee
                        by_obj[call_ob] -= ir
                    call_ob = ob
                    continue
                if fn == IDLE:
                    continue
                by_obj[ob] += ir
                if os.path.basename(ob).startswith("_core"):
                    by_core_file[cur] += ir
            elif line.startswith("ob="):
                ob = call_ob = name("ob", line[3:].strip())
            elif line.startswith("fl="):
                fl = cur = name("fl", line[3:].strip())
            elif line.startswith(("fi=", "fe=")):
                cur = name("fl", line[3:].strip())
            elif line.startswith("fn="):
                fn = name("fn", line[3:].strip())
                cur = fl
                call_ob = ob
            elif line.startswith("cob="):
                call_ob = name("ob", line[4:].strip())
            elif line.startswith(("cfi=", "cfl=")):
                name("fl", line[4:].strip())
            elif line.startswith("cfn="):
                name("fn", line[4:].strip())
            elif line.startswith("calls="):
                in_call = True
    return by_obj, by_core_file


def run(
    lib: str, env_id: str, steps: int, most: int, keep: str | None
) -> tuple[collections.Counter, collections.Counter]:
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(keep or tmp, f"callgrind.{lib}.{env_id}.{steps}")
        subprocess.run(
            ["valgrind", "--tool=callgrind", f"--callgrind-out-file={out}", sys.executable, "-c", LOOP]
            + [lib, env_id, str(steps), str(most)],
            capture_output=True,
            text=True,
            check=True,
            env={**os.environ, "OPENBLAS_NUM_THREADS": "1"},
        )
        return parse(out)


def timed(lib: str, env_id: str, steps: int) -> tuple[float, float]:
    """Seconds of thread CPU per step of the loop (resets not timed), and for Gymnasium those
    spent in ``world.Step``."""
    if lib == "fastgym":
        import fastgym as gym
    else:
        import gymnasium as gym
    env = gym.make(env_id)
    env.action_space.seed(0)
    actions = [env.action_space.sample() for _ in range(steps)]
    clock = time.thread_time
    inside = [0.0]

    def patch() -> None:
        if lib == "fastgym":
            return
        world = env.unwrapped.world
        if getattr(world.Step, "timed", False):  # a world kept across resets (BipedalWalker's)
            return
        physics = world.Step

        def step_timed(*a: object) -> None:
            t = clock()
            physics(*a)
            inside[0] += clock() - t

        step_timed.timed = True  # type: ignore[attr-defined]
        world.Step = step_timed

    t0 = clock()
    for _ in range(1000):
        clock() - clock()
    reading = (clock() - t0) / 1000  # two clock reads and a subtraction
    env.reset(seed=0)
    patch()
    total = 0.0
    step = env.step
    for a in actions:
        t = clock()
        obs, r, term, trunc, info = step(a)
        total += clock() - t
        if term or trunc:
            env.reset()
            patch()
    physics = inside[0] - reading * steps if lib == "gymnasium" else float("nan")
    return total / steps - reading, physics / steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("env_ids", nargs="+")
    ap.add_argument("--libs", nargs="+", default=["gymnasium", "fastgym"], choices=["gymnasium", "fastgym"])
    ap.add_argument("--steps", type=int, default=100, help="steps of the shorter run (100)")
    ap.add_argument("--more", type=int, default=500, help="steps the longer run adds (500)")
    ap.add_argument("--keep", help="a directory to keep callgrind's output files in")
    ap.add_argument("--files", type=int, default=16, help="largest parts of _core shown (16)")
    ap.add_argument("--parse", help="only read the files --keep kept in this directory")
    ap.add_argument("--time", type=int, default=0, help="time R runs instead of counting (0: count)")
    args = ap.parse_args()
    if args.time:
        for env_id in args.env_ids:
            for lib in args.libs:
                runs = [timed(lib, env_id, args.steps + args.more) for _ in range(args.time)]
                step = median([r[0] for r in runs]) * 1e6
                physics = median([r[1] for r in runs]) * 1e6
                print(f"{env_id} {lib}: step {step:.1f} us, world.Step {physics:.1f} us (thread CPU)", flush=True)
        return
    most = args.steps + args.more
    for env_id in args.env_ids:
        for lib in args.libs:
            if args.parse:
                obj0, fn0 = parse(os.path.join(args.parse, f"callgrind.{lib}.{env_id}.{args.steps}"))
                obj1, fn1 = parse(os.path.join(args.parse, f"callgrind.{lib}.{env_id}.{most}"))
            else:
                obj0, fn0 = run(lib, env_id, args.steps, most, args.keep)
                obj1, fn1 = run(lib, env_id, most, most, args.keep)
            groups: collections.Counter = collections.Counter()
            for ob in set(obj0) | set(obj1):
                groups[group(ob)] += obj1[ob] - obj0[ob]
            total = sum(groups.values())
            print(f"{env_id} {lib}: {total / args.more:,.0f} instructions a step (resets included)")
            for g, n in groups.most_common():
                print(f"  {g:<40} {n / args.more:>10,.0f}  {100 * n / total:5.1f}%")
            if lib == "fastgym":
                parts: collections.Counter = collections.Counter()
                for f in set(fn0) | set(fn1):
                    parts[core_group(f)] += fn1[f] - fn0[f]
                for g, n in parts.most_common(args.files):
                    print(f"    {g:<48} {n / args.more:>10,.0f}  {100 * n / total:5.1f}%")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
