"""The runs that the docs build (docs/gen_pages.py) and the tests both read, made once per
state of what they run: ``examples/lecture.ipynb`` executed in a Jupyter kernel (the lecture
page; tests/test_notebook.py), and a Sutton & Barto script run with given arguments (the
examples' pages; tests/test_examples.py).

The notebook's kernel is this interpreter (``sys.executable``), started from a kernelspec written into a
temporary ``JUPYTER_PATH`` (no installed kernelspec is needed or changed); figures use the
notebook's inline backend, so they appear as PNG outputs. A script runs in its own process
with ``MPLBACKEND=Agg``; its exit status, output and the PNGs it wrote are kept.

Each run is kept in ``target/run-cache/`` (or ``FASTGYM_RUN_CACHE``) under a key that hashes
everything it depends on: the notebook or the examples folder and the arguments, every file
of the package as installed here (the built extension included), this Python and the version
of every installed distribution. Whichever reader comes first runs it, under a file lock,
and the other reads what it wrote, so a run of the whole suite makes each run once; any
change to those inputs makes a new key and a fresh run. ``FASTGYM_RUN_CACHE=off`` runs every
time and keeps nothing.
"""

from __future__ import annotations

import contextlib
import hashlib
import importlib.metadata
import json
import os
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "examples" / "lecture.ipynb"
EXAMPLES = ROOT / "examples" / "sutton_barto"
KEEP = 3  # runs kept per name: the newest by use


def input_key(inputs: list[Path], extra: str = "") -> str:
    """The hash of everything a run reading ``inputs`` (files or folders) with ``extra`` (its
    arguments) depends on."""
    import fastgym

    digest = hashlib.sha256(f"{sys.version}\0{sys.executable}\0{extra}\0".encode())
    for path in [*inputs, Path(fastgym.__file__).resolve().parent]:
        for f in [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file()):
            if "__pycache__" not in f.parts and f.suffix != ".pyc":
                digest.update(f.as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    versions = sorted({f"{d.metadata['Name']}=={d.version}" for d in importlib.metadata.distributions()})
    digest.update("\n".join(versions).encode())
    return digest.hexdigest()[:16]


def execute(notebook: Path = NOTEBOOK, timeout: float = 600):
    """``notebook`` run top to bottom in a fresh kernel of this interpreter: the notebook node,
    with its outputs."""
    import nbclient
    import nbformat

    nb = nbformat.read(notebook, as_version=4)
    saved = {k: os.environ.get(k) for k in ("JUPYTER_PATH", "MPLBACKEND")}
    with tempfile.TemporaryDirectory() as kernels:
        spec_dir = Path(kernels) / "kernels" / "python3"
        spec_dir.mkdir(parents=True)
        (spec_dir / "kernel.json").write_text(
            json.dumps({"argv": [sys.executable, "-m", "ipykernel_launcher", "-f", "{connection_file}"],
                        "display_name": "Python 3 (fastgym)", "language": "python"})
        )  # fmt: skip
        os.environ["JUPYTER_PATH"] = kernels
        os.environ["MPLBACKEND"] = "module://matplotlib_inline.backend_inline"
        try:
            client = nbclient.NotebookClient(
                nb, kernel_name="python3", timeout=timeout, resources={"metadata": {"path": str(notebook.parent)}}
            )
            client.execute()
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
    return nb


@contextlib.contextmanager
def _locked(path: Path):
    try:
        import fcntl
    except ImportError:  # no flock (Windows): the readers may both execute, which is only slower
        yield
        return
    with open(path, "a") as handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


def _uncached() -> bool:
    return os.environ.get("FASTGYM_RUN_CACHE", "") == "off"


def cached_run(name: str, key: str, make: Callable[[Path], None]) -> Path:
    """The folder holding run ``name`` for ``key``: made by ``make(folder)`` under a lock the
    first time, read as it is after that."""
    if _uncached():  # a temporary folder, which the reader removes
        folder = Path(tempfile.mkdtemp(prefix=f"{name}-"))
        make(folder)
        return folder
    cache = Path(os.environ.get("FASTGYM_RUN_CACHE") or ROOT / "target" / "run-cache")
    cache.mkdir(parents=True, exist_ok=True)
    folder = cache / f"{name}-{key}"
    with _locked(cache / f"{folder.name}.lock"):
        if folder.is_dir():
            os.utime(folder)
            return folder
        partial = cache / f"{folder.name}.partial"
        shutil.rmtree(partial, ignore_errors=True)
        partial.mkdir()
        make(partial)
        partial.rename(folder)
    for old in sorted((p for p in cache.glob(f"{name}-*") if p.is_dir() and not p.name.endswith(".partial")), key=lambda p: p.stat().st_mtime)[:-KEEP]:  # fmt: skip
        shutil.rmtree(old, ignore_errors=True)
        Path(f"{old}.lock").unlink(missing_ok=True)
    return folder


def executed(notebook: Path = NOTEBOOK, timeout: float = 600):
    """``notebook`` executed (``execute``), or the execution a reader with the same inputs
    already made, read from the cache."""
    import nbformat

    def make(folder: Path) -> None:
        nbformat.write(execute(notebook, timeout), folder / notebook.name)

    folder = cached_run(notebook.stem, input_key([notebook]), make)
    nb = nbformat.read(folder / notebook.name, as_version=4)
    if _uncached():
        shutil.rmtree(folder, ignore_errors=True)
    return nb


@dataclass
class ScriptRun:
    """What a script run gave: its exit status, its output and the PNGs it wrote (by name)."""

    returncode: int
    stdout: str
    stderr: str
    figures: dict[str, bytes]


def script_run(script: Path, args: list[str], timeout: float = 900) -> ScriptRun:
    """``python script *args --out DIR`` with ``MPLBACKEND=Agg``, run in its own process (or
    the run of the same script, arguments and inputs that a reader already made)."""
    args = [str(a) for a in args]

    def make(folder: Path) -> None:
        out = folder / "out"
        out.mkdir()
        env = dict(os.environ, MPLBACKEND="Agg")
        run = subprocess.run(
            [sys.executable, str(script), *args, "--out", str(out)],
            capture_output=True, text=True, cwd=ROOT, timeout=timeout, env=env,
        )  # fmt: skip
        (folder / "run.json").write_text(json.dumps({"returncode": run.returncode, "stdout": run.stdout, "stderr": run.stderr}))  # fmt: skip

    folder = cached_run(script.stem, input_key([script.parent], json.dumps(args)), make)
    run = json.loads((folder / "run.json").read_text())
    figures = {p.name: p.read_bytes() for p in sorted((folder / "out").rglob("*.png"))}
    if run["returncode"] != 0 or _uncached():  # a failure is reported, not kept: the next reader runs it again
        shutil.rmtree(folder, ignore_errors=True)
    return ScriptRun(run["returncode"], run["stdout"], run["stderr"], figures)
