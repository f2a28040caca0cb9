"""Shared helpers for the benchmarks: timing with medians of repeated runs, the machine's
description, and writing results."""

from __future__ import annotations

import json
import os
import platform
import statistics
import subprocess
import sys
import time
from pathlib import Path
from typing import Callable

OUT = Path(__file__).parent / "out"


def rate(fn: Callable[[], int], repeats: int) -> list[float]:
    """Runs ``fn`` (which returns how many units it did) ``repeats`` times; units per second."""
    rates = []
    for _ in range(repeats):
        start = time.perf_counter()
        units = fn()
        rates.append(units / (time.perf_counter() - start))
    return rates


def median(values: list[float]) -> float:
    return statistics.median(values)


def machine() -> str:
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    import numpy
    import gymnasium

    rustc = subprocess.run(["rustc", "--version"], capture_output=True, text=True).stdout.strip()
    return (
        f"{cpu}, {os.cpu_count()} cores; Python {platform.python_version()}, NumPy {numpy.__version__}, "
        f"Gymnasium {gymnasium.__version__}, {rustc}"
    )


def save(name: str, data: dict) -> Path:
    OUT.mkdir(exist_ok=True)
    path = OUT / f"{name}.json"
    data = {"machine": machine(), "command": " ".join([Path(sys.executable).name] + sys.argv), **data}
    path.write_text(json.dumps(data, indent=2) + "\n")
    return path
