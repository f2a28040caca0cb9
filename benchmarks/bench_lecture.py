"""The pace of the lecture's first cell: 200 steps of ``MountainCar-v0`` through
``fastgym.legacy``, each shown in a human-mode window (``env.render()``).

Gymnasium's human mode ticks its window at the env's ``render_fps`` (30 for MountainCar), so
the cell should take about 199 / 30 = 6.6 s however fast the steps are: the clock waits. This
was a timing assertion in tests/test_lecture.py (no test asserts a duration: the machine may be
shared); here it is measured. The window is pygame's, headless with ``SDL_VIDEODRIVER=dummy``.

Run: ``python benchmarks/bench_lecture.py [--repeats 3]``. Prints the frames per second of each
run beside the env's ``render_fps`` and writes ``benchmarks/out/lecture.json``.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

from _common import median, save  # noqa: E402

import fastgym.legacy as gym  # noqa: E402


def lecture_cell() -> tuple[float, int]:
    """The lecture's cell as it is written (its import renamed); seconds and frames shown."""
    env = gym.make("MountainCar-v0")
    env.reset()
    start = time.perf_counter()
    for _ in range(200):
        env.step(env.action_space.sample())  # take a random action
        env.render()  # render the environment
    seconds = time.perf_counter() - start
    env.close()
    return seconds, 200


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--repeats", type=int, default=3, help="runs of the cell; the median is reported")
    args = parser.parse_args()
    fps = gym.make("MountainCar-v0").metadata["render_fps"]
    runs = [lecture_cell() for _ in range(args.repeats)]
    rates = [frames / seconds for seconds, frames in runs]
    print(
        f"MountainCar-v0 human mode: render_fps {fps}; the cell's 200 frames at " + ", ".join(f"{r:.1f}" for r in rates)
    )
    print(
        f"median {median(rates):.1f} frames/s ({median([s for s, _ in runs]):.2f} s for the cell; expected about {199 / fps:.2f} s)"
    )
    print(f"wrote {save('lecture', {'render_fps': fps, 'seconds': [s for s, _ in runs], 'frames_per_second': rates})}")


if __name__ == "__main__":
    main()
