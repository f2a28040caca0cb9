"""Adding an env touches only its own files (issue 12): its core file, its render file, its
Python file, its line in ``crates/fastgym-py/src/registry.rs`` and its tests (ARCHITECTURE.md,
"To add an environment"). So ``git grep -il <name>`` for any registered env, outside tests,
examples, docs, Markdown and benchmarks, finds the name in those files and nowhere else but
the few listed in ``ALLOWED`` below: code whose subject is that env. Elsewhere a name may
stand in prose only (comments, docstrings, the examples of error messages), never in code.
An env's own files do not name another env in code either (shared helpers live in shared
files)."""

from __future__ import annotations

import functools
import io
import re
import shutil
import subprocess
import sys
import tokenize
from pathlib import Path

import pytest

import fastgym
from fastgym import atari

ROOT = Path(__file__).resolve().parents[1]

#: The rule's grep: outside tests, examples, docs, Markdown and benchmarks, and Rust's own
#: places for tests and examples (a crate's ``tests/`` and ``examples/``, a ``tests.rs``).
PATHSPECS = [
    ":!tests",
    ":!examples",
    ":!docs",
    ":!*.md",
    ":!benchmarks",
    ":!crates/*/examples/*",
    ":(exclude,glob)crates/**/tests.rs",
]

#: Files besides an env's own that may name it in code, by env name ("*": any env), each with
#: why: they are about that env, not plumbing a new env would have to edit.
ALLOWED: dict[str, tuple[str, str]] = {
    # The Rust side's one registration line per env.
    "crates/fastgym-py/src/registry.rs": ("*", "the registry: one line per env"),
    # Generated from registry.rs (scripts/stubs.py), one stub pair per registry line.
    "python/fastgym/_core.pyi": ("*", "the stubs of the registry's classes, written by scripts/stubs.py"),
    # The Monte Carlo lecture's toolkit, whose subject is Blackjack (and Example 5.5's MDP).
    "crates/fastgym-core/src/tabular/mod.rs": ("Blackjack", "declares blackjack_dp, Blackjack's exact DP"),
    "crates/fastgym-core/src/tabular/blackjack_dp.rs": ("Blackjack", "Blackjack's exact DP with naturals"),
    "crates/fastgym-py/src/dp.rs": ("Blackjack", "the binding of Blackjack's exact DP"),
    "python/fastgym/dp.py": ("Blackjack", "dp.optimal/evaluate: Blackjack's exact DP beside the generic one"),
    "python/fastgym/_tabular.py": ("Blackjack", "the lecture's Blackjack tables and state index"),
    "python/fastgym/mc.py": ("Blackjack InfiniteVariance", "the lecture's MC helpers, StickAt, Example 5.5"),
    "python/fastgym/td.py": ("Blackjack", "Blackjack's 200-state table in the TD helpers"),
    "python/fastgym/policy.py": ("Blackjack", "the lecture's Blackjack policies"),
    "python/fastgym/cli.py": ("Blackjack", "fastgym learn: the main job learns Blackjack"),
    "python/fastgym/experiment.py": ("Blackjack", "the lecture's Blackjack experiments"),
    "scripts/main": ("Blackjack", "the main job learns Blackjack"),
    # FrozenLake's generate_random_map and maps: functions of its Python module beside its
    # classes, which its registry line's #[functions] mark adds.
    "crates/fastgym-py/src/registry/frozen_lake.rs": ("FrozenLake", "generate_random_map and the maps"),
}

_RUST_STRING = re.compile(r'b?"(?:\\.|[^"\\])*"')
_RUST_CHAR = re.compile(r"'(?:\\.|[^'\\])'")


def own_envs() -> dict[str, dict]:
    """Every env fastgym registers (not Atari's), by its class name without ``Env``: its
    names (id stems, class name, module name, core class name) and its own files."""
    envs: dict[str, dict] = {}
    for env_id, spec in fastgym.registry.items():
        if atari._is_atari_spec(spec):
            continue
        module, _, cls = str(spec.entry_point).partition(":")
        parts = module.split(".")  # fastgym.envs.<family>.<module>
        assert parts[:2] == ["fastgym", "envs"] and len(parts) == 4, spec.entry_point
        family, stem = parts[2], parts[3]
        name = cls.removesuffix("Env")
        entry = envs.setdefault(
            name,
            {
                "names": {name, stem, name.replace("_", ""), f"{name.replace('_', '')}Core"},
                "files": {
                    f"crates/fastgym-core/src/envs/{stem}.rs",
                    f"crates/fastgym-core/src/render/{stem}.rs",
                    f"python/fastgym/envs/{family}/{stem}.py",
                },
            },
        )
        entry["names"].add(re.sub(r"-v\d+$", "", env_id))
    return envs


@functools.cache
def _texts() -> dict[str, str]:
    """The lower-cased text of every file (tracked or new) under the rule's pathspecs."""
    args = ["git", "ls-files", "--cached", "--others", "--exclude-standard", "--", *PATHSPECS]
    out = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, check=True)
    texts = {}
    for path in out.stdout.split():
        try:
            texts[path] = (ROOT / path).read_text().lower()
        except (UnicodeDecodeError, FileNotFoundError, IsADirectoryError):
            continue  # binary, or deleted but not yet staged
    return texts


def grep(names: set[str]) -> set[str]:
    """The files ``git grep -il`` finds any of ``names`` in, under the rule's pathspecs."""
    return {path for path, text in _texts().items() if any(n.lower() in text for n in names)}


def code_of(path: str) -> str:
    """The file's code without its prose: comments, docstrings and string literals go (a
    name in an error message's example or a docstring is allowed), and so does a Rust
    file's ``#[cfg(test)] mod tests`` (the tests are allowed to name envs)."""
    text = (ROOT / path).read_text()
    if path.endswith((".py", ".pyi")):
        kept = []
        prose = {tokenize.COMMENT, tokenize.STRING}
        prose |= {t for t in (getattr(tokenize, "FSTRING_MIDDLE", None),) if t is not None}
        for tok in tokenize.generate_tokens(io.StringIO(text).readline):
            if tok.type not in prose:
                kept.append(tok.string)
        return " ".join(kept)
    if path.endswith(".rs"):
        text = text.split("#[cfg(test)]\nmod tests {")[0]
        lines = []
        for line in text.splitlines():
            line = _RUST_CHAR.sub("''", _RUST_STRING.sub('""', line))
            lines.append(line.split("//")[0])
        return "\n".join(lines)
    return text  # a script: all of it counts


def named_in_code(path: str, names: set[str]) -> list[str]:
    code = code_of(path).lower()
    return sorted(n for n in names if n.lower() in code)


ENVS = own_envs()


@pytest.fixture(scope="module", autouse=True)
def _in_a_git_checkout():
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("needs the git checkout (git grep)")


def test_every_registered_env_is_found():
    assert {"CartPole", "Blackjack", "FrozenLake", "Acrobot", "Continuous_MountainCar"} <= set(ENVS)
    for name, env in ENVS.items():
        for f in env["files"]:
            if "/render/" not in f or (ROOT / f).exists():  # an env may draw nothing (ansi only)
                assert (ROOT / f).exists(), f"{name}: {f} is missing"


@pytest.mark.parametrize("env", sorted(ENVS))
def test_an_env_is_named_only_in_its_own_files(env):
    names = ENVS[env]["names"]
    wrong = {}
    for path in sorted(grep(names) - ENVS[env]["files"]):
        allowed_for, _why = ALLOWED.get(path, ("", ""))
        if allowed_for == "*" or env in allowed_for.split():
            continue
        # Another env's own file may contain this one's name inside its own (MountainCar in
        # Continuous_MountainCar), which is not a reference.
        owner = [o for o, e in ENVS.items() if path in e["files"]]
        found = named_in_code(path, names)
        if owner:
            own_names = ENVS[owner[0]]["names"]
            found = [n for n in found if not any(n.lower() in o.lower() for o in own_names)]
        if found:
            wrong[path] = found
    assert not wrong, f"{env} is named in code outside its own files (ARCHITECTURE.md's list): {wrong}"


def test_the_allowed_list_is_needed():
    """Each entry of ``ALLOWED`` names its env in code today (a stale entry goes)."""
    for path, (envs, _why) in ALLOWED.items():
        targets = set(ENVS) if envs == "*" else set(envs.split())
        names = set().union(*(ENVS[e]["names"] for e in targets))
        assert named_in_code(path, names), f"{path} no longer names {envs} in code: drop it from ALLOWED"


def test_the_check_sees_a_name_in_code_and_not_in_prose(tmp_path, monkeypatch):
    """The check itself: a name in a comment, a docstring or a message is prose; a name in an
    import or a call is code."""
    monkeypatch.setattr(sys.modules[__name__], "ROOT", tmp_path)
    (tmp_path / "a.py").write_text('"""CartPole."""\n# CartPole\nraise ValueError("such as CartPole-v1")\n')
    (tmp_path / "b.py").write_text("from fastgym.envs.classic_control.cartpole import CartPoleEnv\n")
    (tmp_path / "c.rs").write_text('//! CartPole\nlet x = "CartPole";\n#[cfg(test)]\nmod tests {\n cartpole::X\n}\n')
    (tmp_path / "d.rs").write_text("use crate::envs::cartpole::CartPole; // no\n")
    names = {"CartPole", "cartpole"}
    assert named_in_code("a.py", names) == [] and named_in_code("c.rs", names) == []
    assert named_in_code("b.py", names) and named_in_code("d.rs", names)


def test_the_rust_env_modules_are_declared_by_no_list():
    """envs/mod.rs and render/mod.rs declare only the shared modules; build.rs declares each
    env's file."""
    stems = {f.rsplit("/", 1)[1].removesuffix(".rs") for e in ENVS.values() for f in e["files"] if f.endswith(".rs")}
    for d in ("envs", "render"):
        text = (ROOT / f"crates/fastgym-core/src/{d}/mod.rs").read_text()
        declared = set(re.findall(r"^\s*(?:pub\s+)?mod\s+(\w+)\s*;", text, re.M))
        assert declared and not declared & stems, f"{d}/mod.rs declares env modules: {declared & stems}"
        assert f'include!(concat!(env!("OUT_DIR"), "/{d}_mods.rs"))' in text
