"""The slow static checks of scripts/lint, run in the suite beside the other tests: clippy over
the workspace, mypy over the package and stubtest of the extension's stub. Each fails on the
first warning or error it reports. They write the caches scripts/lint reads (cargo's target/,
.mypy_cache/ and scripts/stubtest.py's stamp), so the lint after a test run takes seconds."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("mypy")

ROOT = Path(__file__).resolve().parent.parent


def run(argv: list[str]) -> None:
    result = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True, timeout=1800)
    assert result.returncode == 0, f"{' '.join(argv)} failed:\n{result.stdout}\n{result.stderr}"


def test_clippy_finds_nothing_to_warn_of():
    cargo = shutil.which("cargo")
    if cargo is None:
        pytest.skip("cargo is not on PATH")
    run([cargo, "clippy", "--quiet", "--workspace", "--all-targets", "--", "-D", "warnings"])


def test_mypy_passes_over_the_package():
    run([sys.executable, "-m", "mypy", "--config-file", "pyproject.toml"])


def test_stubtest_passes_on_the_extensions_stub():
    run([sys.executable, "scripts/stubtest.py"])
