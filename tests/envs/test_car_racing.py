"""CarRacing-v3's core against Gymnasium 1.4's (with pybox2d 2.3.10), value for value: the
tracks (``track``, ``road_poly`` with its colours, the generator after ``reset``), the
domain randomisation's colours, the car's bodies, wheels and joints, rewards, flags,
``tile_visited_count`` and the observation (the 96x96 ``state_pixels`` frame, byte for byte) over random continuous, random discrete and driven episodes, each seed
on a new env or all on one env reset again and again (Gymnasium keeps its Box2D world, so a
new episode's proxies take the nodes the last one freed, which orders the tiles' contacts).

CarRacing is not registered yet (its frame, the observation, is not drawn), so there is no
``fastgym.make`` to pair with Gymnasium's: the replay is the core's Rust test
``envs::car_racing::tests::replays_gymnasium`` (ignored by a plain ``cargo test``, which runs
no Python), run here in a real ``cargo test`` subprocess with this interpreter's Gymnasium on
``PATH``; it plays the episodes in Gymnasium, replays them in the core and asserts every value.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("Box2D")

ROOT = Path(__file__).resolve().parents[2]
TEST = "envs::car_racing::tests::replays_gymnasium"


def replay(seeds: int, steps: int, policy: str, dr: bool = False, kept: bool = False) -> str:
    """Runs the core's replay of ``seeds`` Gymnasium episodes of up to ``steps`` steps; returns
    cargo's output (the assertion that failed is in it if the run fails)."""
    cargo = shutil.which("cargo")
    assert cargo is not None, "cargo (the Rust toolchain that builds fastgym) is not on PATH"
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env["FASTGYM_CARRACING"] = f"{seeds},{steps},{int(dr)},{policy},{int(kept)}"
    # Optimised (the frames are many polygons on a 1000x800 surface), without the release
    # profile's link-time optimisation, which only slows the build.
    env["CARGO_PROFILE_RELEASE_LTO"] = "false"
    env["CARGO_PROFILE_RELEASE_CODEGEN_UNITS"] = "16"
    argv = [cargo, "test", "--release", "--quiet", "-p", "fastgym-core", "--lib", TEST, "--", "--ignored", "--exact"]
    result = subprocess.run(argv, cwd=ROOT, env=env, capture_output=True, text=True, timeout=3600)
    out = result.stdout + result.stderr
    assert result.returncode == 0, out
    assert "1 passed" in out, out  # the test ran (not filtered out)
    return out


def test_tracks_and_their_generators_equal_gymnasiums():
    replay(6, 0, "continuous")


def test_domain_randomized_tracks_equal_gymnasiums():
    replay(4, 0, "continuous", dr=True)


@pytest.mark.parametrize("policy", ["continuous", "discrete"])
def test_random_episodes_equal_gymnasiums(policy):
    replay(1, 100, policy)


def test_a_driven_lap_equals_gymnasiums():
    # A driver visits tiles in order, so the rewards and the tiles' contacts are exercised.
    replay(1, 150, "driver", dr=True)


def test_episodes_of_one_env_equal_gymnasiums():
    # One env reset with each seed: the broad phase keeps the freed nodes of the last episode.
    replay(3, 60, "driver", kept=True)


@pytest.mark.slow
def test_many_tracks_equal_gymnasiums():
    replay(60, 0, "continuous")
    replay(30, 0, "continuous", dr=True)


@pytest.mark.slow
@pytest.mark.parametrize("policy", ["continuous", "discrete", "driver"])
def test_long_episodes_equal_gymnasiums(policy):
    # The TimeLimit of Gymnasium's make is 1000 steps.
    replay(8, 1000, policy, kept=True)
