"""The distributions: one abi3 wheel (cp310-abi3) that every CPython from 3.10 on installs
without Rust, and an sdist that holds everything a build needs.

``scripts/wheel`` builds both once per source state: the fixture keeps them in
``target/dist-cache/<hash of the sources>/`` and builds only when that folder is missing, so
a rerun on the same sources packs nothing. The install test makes a fresh virtualenv with
``python -m venv --without-pip`` (that interpreter's own pip, run inside it, installs: see
``venv_without_pip``), takes every directory holding ``cargo`` or ``rustc`` off ``PATH``,
installs the wheel from the file with pip and runs the README's tour and the lecture's import
lines in it: once with this interpreter and once with another CPython version when one is
installed here (pyenv's or ``python3.X`` on ``PATH``). pip takes the wheel's dependencies, with
no index, from the wheels scripts/bootstrap.sh downloaded once into ``.venv/wheelhouse/<X.Y>/``
(scripts/wheelhouse), or from PyPI where that folder is missing or stale.
"""

from __future__ import annotations

import ast
import glob
import hashlib
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
import tarfile
import zipfile
from importlib.machinery import SourceFileLoader
from pathlib import Path

import pytest

import fastgym

try:
    import tomllib
except ImportError:  # Python 3.10
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
SOURCES = ["Cargo.toml", "Cargo.lock", "pyproject.toml", "README.md", "crates", "python"]
pytestmark = pytest.mark.slow


def source_hash() -> str:
    digest = hashlib.sha256()
    for name in SOURCES:
        path = ROOT / name
        files = [path] if path.is_file() else sorted(p for p in path.rglob("*") if p.is_file())
        for f in files:
            if "__pycache__" in f.parts or f.suffix in (".so", ".pyd", ".pyc"):
                continue
            digest.update(f.relative_to(ROOT).as_posix().encode() + b"\0" + f.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


@pytest.fixture(scope="session")
def dist() -> Path:
    out = ROOT / "target" / "dist-cache" / source_hash()
    if not (list(out.glob("*.whl")) and list(out.glob("*.tar.gz"))):
        partial = out.with_name(out.name + ".partial")
        shutil.rmtree(partial, ignore_errors=True)
        result = subprocess.run(
            ["bash", str(ROOT / "scripts" / "wheel"), "--no-bootstrap", "--out", str(partial)],
            capture_output=True,
            text=True,
            timeout=1800,
            env=dict(os.environ, PATH=os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])),
        )
        assert result.returncode == 0, f"scripts/wheel failed:\n{result.stdout[-2000:]}\n{result.stderr[-4000:]}"
        shutil.rmtree(out, ignore_errors=True)
        partial.rename(out)
    return out


def cargo_version() -> str:
    return tomllib.loads((ROOT / "Cargo.toml").read_text())["workspace"]["package"]["version"]


def only(paths: list[Path]) -> Path:
    assert len(paths) == 1, paths
    return paths[0]


def test_one_abi3_wheel_with_the_single_sourced_version(dist):
    version = cargo_version()
    assert fastgym.__version__ == version
    wheel = only(list(dist.glob("*.whl")))
    assert re.fullmatch(rf"fastgym-{re.escape(version)}-cp310-abi3-[a-z0-9_.]+\.whl", wheel.name), wheel.name
    with zipfile.ZipFile(wheel) as z:
        names = z.namelist()
        metadata = z.read(f"fastgym-{version}.dist-info/METADATA").decode()
        tags = z.read(f"fastgym-{version}.dist-info/WHEEL").decode()
    assert [n for n in names if re.fullmatch(r"fastgym/_core\.abi3\.so|fastgym/_core\.pyd", n)], names
    for needed in (
        "fastgym/__init__.py",
        "fastgym/_core.pyi",
        "fastgym/py.typed",
        "fastgym/envs/toy_text/blackjack.py",
    ):
        assert needed in names
    assert "Tag: cp310-abi3-" in tags
    assert f"Version: {version}" in metadata and "Requires-Python: >=3.10" in metadata
    extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]["optional-dependencies"]
    for extra in extras:
        assert f"Provides-Extra: {extra}" in metadata


def target_dir() -> Path:
    return Path(os.environ.get("CARGO_TARGET_DIR", ROOT / "target"))


def built_sources() -> list[Path]:
    """The tree's files that the extension's release build read, from cargo's dep-info of it
    (``target/release/<lib>.d``, written by the build scripts/bootstrap.sh ran): every source
    of the two crates, each file an ``include!`` or a build script reads, the manifests' build
    scripts themselves; not what the build wrote into the target folder."""
    (dep_info,) = glob.glob(str(target_dir() / "release" / "*_core.d"))
    _, _, listed = Path(dep_info).read_text().partition(": ")
    paths = [Path(p.replace("\\ ", " ")) for p in re.split(r"(?<!\\)\s+", listed.strip()) if p]
    return [p for p in paths if p.is_relative_to(ROOT) and not p.is_relative_to(target_dir())]


def resolved(workspace: Path) -> dict:
    """``cargo metadata --offline --locked`` of ``workspace``: each package of the resolved graph
    (path packages without their path) with its enabled features and its dependencies."""
    result = subprocess.run(
        ["cargo", "metadata", "--offline", "--locked", "--format-version", "1"],
        cwd=workspace,
        capture_output=True,
        text=True,
        timeout=300,
        env=dict(os.environ, CARGO_TARGET_DIR=str(target_dir())),
    )
    assert result.returncode == 0, result.stderr[-4000:]
    meta = json.loads(result.stdout)
    name = {p["id"]: (p["name"], p["version"], p["source"]) for p in meta["packages"]}
    graph = {
        name[node["id"]]: (sorted(node["features"]), sorted(name[d["pkg"]] for d in node["deps"]))
        for node in meta["resolve"]["nodes"]
    }
    return {"members": sorted(name[m] for m in meta["workspace_members"]), "graph": graph}


def test_the_sdist_holds_every_file_the_build_reads_and_resolves_locked(dist, tmp_path):
    """The sdist builds as the tree does: it holds, byte for byte, every file of the tree that
    the extension's release build read (cargo's dep-info of the build scripts/bootstrap.sh
    made), and its manifests with its lock file resolve offline, without changing the lock, to
    the tree's very packages, features and dependency edges. Together that is what a build of
    the unpacked sdist reads; compiling it again here would check pyo3 and the rest from
    scratch (no check of them is cached before scripts/lint's clippy)."""
    version = cargo_version()
    sdist = only(list(dist.glob("*.tar.gz")))
    assert sdist.name == f"fastgym-{version}.tar.gz"
    unpacked = tmp_path / "sdist"  # this test's own: two runs on one tree share nothing here
    with tarfile.open(sdist) as tar:
        tar.extractall(unpacked, filter="data")
    src = unpacked / f"fastgym-{version}"
    for needed in ("pyproject.toml", "Cargo.toml", "Cargo.lock", "README.md", "python/fastgym/__init__.py"):
        assert (src / needed).is_file(), needed
    for crate in ("fastgym-core", "fastgym-py"):
        assert (src / "crates" / crate / "Cargo.toml").is_file() and (src / "crates" / crate / "src").is_dir()
    read = built_sources()
    assert (
        ROOT / "crates" / "fastgym-py" / "src" / "lib.rs" in read
        and ROOT / "crates" / "fastgym-core" / "build.rs" in read
    )
    assert len(read) > 20, read
    for path in read:
        rel = path.relative_to(ROOT)
        if path.is_dir():  # a folder a build script watches (and lists): the same files in it
            files = sorted(p.relative_to(path) for p in path.rglob("*") if p.is_file())
            assert files and sorted(p.relative_to(src / rel) for p in (src / rel).rglob("*") if p.is_file()) == files, (
                rel
            )
            continue
        assert (src / rel).is_file(), f"the build reads {rel}, which the sdist lacks"
        assert (src / rel).read_bytes() == path.read_bytes(), f"{rel} differs in the sdist"
    ours, tree = resolved(src), resolved(ROOT)
    assert ours["members"] == tree["members"]
    assert ours["graph"] == tree["graph"]


def wheelhouse():
    """scripts/wheelhouse, which also picks the other CPython (``other_python``) and knows
    the folder of downloaded dependencies it filled for each version (``fresh``)."""
    path = str(ROOT / "scripts" / "wheelhouse")  # (no .py: the loader is named)
    spec = importlib.util.spec_from_file_location(
        "fastgym_wheelhouse", path, loader=SourceFileLoader("fastgym_wheelhouse", path)
    )
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def without_rust() -> dict[str, str]:
    """This environment with no directory on PATH that holds cargo or rustc, and no Rust variables."""
    path = [d for d in os.environ.get("PATH", "").split(os.pathsep) if d and not any(os.path.exists(os.path.join(d, t)) for t in ("cargo", "rustc"))]  # fmt: skip
    env = {
        k: v
        for k, v in os.environ.items()
        if not k.startswith(("CARGO", "RUSTUP", "RUSTC", "VIRTUAL_ENV", "PYTHONPATH"))
    }
    env["PATH"] = os.pathsep.join(path)
    return env


def lecture_import_lines() -> list[str]:
    """The fastgym import lines that replace the lecture's (``IMPORTS`` in tests/test_lecture.py)."""
    for node in ast.parse((ROOT / "tests" / "test_lecture.py").read_text()).body:
        if isinstance(node, ast.Assign) and any(getattr(t, "id", None) == "IMPORTS" for t in node.targets):
            return list(ast.literal_eval(node.value).values())
    raise AssertionError("tests/test_lecture.py has no IMPORTS table")


def venv_without_pip(python: str, venv: Path, env: dict[str, str]) -> tuple[str, dict[str, str]]:
    """A fresh virtualenv of ``python`` made without ensurepip (which installs pip into it from
    its bundled wheel, the slow part of ``python -m venv``), and the environment that runs
    ``python``'s own pip inside it: ``PYTHONPATH`` names a folder holding only the ``pip``
    package (a link), so that pip, run by the venv's interpreter, installs into the venv and
    sees nothing else installed there. Where ``python`` has no pip, the venv gets its own."""
    subprocess.run([python, "-m", "venv", "--without-pip", str(venv)], check=True, env=env, timeout=300)
    py = str(venv / "bin" / "python")
    found = subprocess.run([python, "-c", "import os, pip; print(os.path.dirname(pip.__file__))"], capture_output=True, text=True, env=env, timeout=120)  # fmt: skip
    if found.returncode != 0:
        subprocess.run([py, "-m", "ensurepip", "--default-pip"], check=True, env=env, timeout=300)
        return py, env
    only_pip = venv.parent / "only-pip"
    only_pip.mkdir(exist_ok=True)
    (only_pip / "pip").symlink_to(found.stdout.strip(), target_is_directory=True)
    return py, dict(env, PYTHONPATH=str(only_pip))


LEGACY_RUN = """
env = gym.make("CartPole-v0")
env.seed(0)
obs = env.reset()
obs, reward, done, info = env.step(env.action_space.sample())
assert reward == 1.0 and isinstance(done, bool) and callable(plot_v) and callable(plot_policy)
print("lecture imports ok", spaces.Discrete(8))
"""


@pytest.mark.parametrize("which", ["this-python", "another-python"])
def test_the_wheel_installs_and_runs_without_rust(dist, tmp_path, which):
    house = wheelhouse()
    python = getattr(sys, "_base_executable", sys.executable) if which == "this-python" else house.other_python()
    if python is None:
        pytest.skip("no second CPython 3.10+ is installed here (pyenv or python3.X on PATH)")
    env = without_rust()
    assert shutil.which("cargo", path=env["PATH"]) is None and shutil.which("rustc", path=env["PATH"]) is None
    venv = tmp_path / "venv"
    py, pip_env = venv_without_pip(python, venv, env)
    wheel = only(list(dist.glob("*.whl")))
    local = house.fresh(python)
    index = ["--no-index", "--find-links", str(local)] if local is not None else []
    args = ["--quiet", "--disable-pip-version-check", "--no-compile", *index, f"{wheel}[plot]"]
    install = subprocess.run(
        [py, "-m", "pip", "install", *args],
        capture_output=True,
        text=True,
        env=pip_env,
        timeout=900,
    )
    assert install.returncode == 0, install.stderr[-4000:]
    listed = subprocess.run([py, "-c", "import importlib.metadata as m; print(sorted(d.metadata['Name'].lower() for d in m.distributions()))"], capture_output=True, text=True, env=env, timeout=120)  # fmt: skip
    assert "'fastgym'" in listed.stdout and "'pip'" not in listed.stdout, listed.stdout + listed.stderr

    blocks = re.findall(r"```python\n(.*?)```", (ROOT / "README.md").read_text(), flags=re.S)
    tour = (
        blocks[0]
        + "\nimport fastgym, sys\nprint('FASTGYM', fastgym.__file__, fastgym.__version__, sys.version_info[:2])\n"
    )
    (tmp_path / "tour.py").write_text(tour)
    (tmp_path / "lecture.py").write_text("\n".join(lecture_import_lines()) + "\n" + LEGACY_RUN)
    run_env = dict(env, MPLBACKEND="Agg", SDL_VIDEODRIVER="dummy", SDL_AUDIODRIVER="dummy")
    outputs = {}
    for script, expected in (("tour.py", "FASTGYM"), ("lecture.py", "lecture imports ok Discrete(8)")):
        result = subprocess.run([py, script], cwd=tmp_path, capture_output=True, text=True, env=run_env, timeout=600)
        assert result.returncode == 0, f"{script}:\n{result.stderr[-4000:]}"
        assert expected in result.stdout, result.stdout
        outputs[script] = result.stdout
    agreement = float(outputs["tour.py"].splitlines()[0])  # the tour's first print
    assert 0.9 < agreement <= 1.0
    where = next(line for line in outputs["tour.py"].splitlines() if line.startswith("FASTGYM")).split()[1]
    assert Path(where).is_relative_to(venv), f"fastgym came from {where}, not the fresh venv"
