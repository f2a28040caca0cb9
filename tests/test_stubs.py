"""The type stub python/fastgym/_core.pyi matches the extension module `fastgym._core`, and the
package, which ships `py.typed`, type-checks with its own annotations and that stub."""

import ast
from pathlib import Path

import pytest

import fastgym._core as core

STUB = Path(core.__file__).with_name("_core.pyi")
ALLOWLIST = Path(__file__).with_name("stubtest_allowlist.txt")

# Dunders a pyclass defines itself that the stub must declare too (pickling, calling).
CHECKED_DUNDERS = {"__getnewargs__", "__getstate__", "__setstate__", "__call__"}


def _public(name: str) -> bool:
    return not name.startswith("_")


def _stub_tree() -> ast.Module:
    return ast.parse(STUB.read_text(), filename=str(STUB))


def _top_level_names(tree: ast.Module) -> dict[str, ast.stmt]:
    names: dict[str, ast.stmt] = {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names[node.name] = node
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names[node.target.id] = node
        elif isinstance(node, ast.Assign):
            for target in node.targets:
                if isinstance(target, ast.Name):
                    names[target.id] = node
    return names


def _class_members(cls: ast.ClassDef) -> set[str]:
    members = set()
    for node in cls.body:
        if isinstance(node, ast.FunctionDef):
            members.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            members.add(node.target.id)
        elif isinstance(node, ast.Assign):
            members.update(t.id for t in node.targets if isinstance(t, ast.Name))
    return members


def _stub_all(tree: ast.Module) -> list[str]:
    for node in tree.body:
        if isinstance(node, ast.Assign) and any(isinstance(t, ast.Name) and t.id == "__all__" for t in node.targets):
            return ast.literal_eval(node.value)
    raise AssertionError("the stub has no __all__")


def test_stub_exists_with_py_typed():
    assert STUB.is_file()
    assert STUB.with_name("py.typed").is_file()


def test_public_names_match_runtime():
    stub = {n for n in _top_level_names(_stub_tree()) if _public(n)}
    runtime = {n for n in dir(core) if _public(n)}
    assert stub == runtime, f"missing from stub: {sorted(runtime - stub)}; not at runtime: {sorted(stub - runtime)}"


def test_all_matches_runtime():
    assert sorted(_stub_all(_stub_tree())) == sorted(core.__all__)


def _runtime_classes() -> list[str]:
    return sorted(n for n in dir(core) if _public(n) and isinstance(getattr(core, n), type))


def _all_members(cls: ast.ClassDef, names: dict[str, ast.stmt]) -> set[str]:
    """The members of a stub class with those of the stub classes it derives from (the
    stub-only bases, such as `_Seeded`, that say once what many classes have)."""
    members = _class_members(cls)
    for base in cls.bases:
        node = names.get(base.id) if isinstance(base, ast.Name) else None
        if isinstance(node, ast.ClassDef):
            members |= _all_members(node, names)
    return members


def test_the_seeding_methods_are_declared_once():
    # Every env core has the same seeding methods: the stub says so in one base class.
    tree = _stub_tree()
    holders = [n.name for n in tree.body if isinstance(n, ast.ClassDef) and "link_generator" in _class_members(n)]
    assert holders == ["_Seeded"]
    names = _top_level_names(tree)
    for name in _runtime_classes():
        if "link_generator" in vars(getattr(core, name)):
            node = names[name]
            assert isinstance(node, ast.ClassDef) and "link_generator" in _all_members(node, names), name


@pytest.mark.parametrize("name", _runtime_classes())
def test_class_members_match_runtime(name):
    names = _top_level_names(_stub_tree())
    node = names.get(name)
    assert isinstance(node, ast.ClassDef), f"{name} is not a class in the stub"
    members = _all_members(node, names)
    runtime_dict = vars(getattr(core, name))
    stub_public = {m for m in members if _public(m)}
    runtime_public = {m for m in runtime_dict if _public(m)}
    assert stub_public == runtime_public, (
        f"{name}: missing from stub: {sorted(runtime_public - stub_public)}; "
        f"not at runtime: {sorted(stub_public - runtime_public)}"
    )
    assert members & CHECKED_DUNDERS == set(runtime_dict) & CHECKED_DUNDERS


# stubtest and mypy over the package run in scripts/lint (after scripts/test in CI), not in the
# suite: they keep caches that persist between runs, which a test would rebuild from scratch.
