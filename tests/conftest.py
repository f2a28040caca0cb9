import ast
import functools
import json
import os
import resource
import time
from pathlib import Path

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

#: The recorded time of each work unit's tests (``path::name`` of a test function or class, its
#: parameters summed: seconds), written by ``scripts/record-durations`` from a run's
#: ``--durations=0`` log or ``FASTGYM_TEST_CPU`` files. It is data: the schedule below reads it
#: and no test writes it; re-record it when tests change much.
DURATIONS = Path(__file__).with_name("durations.json")
#: The time given a unit (or a module) the file does not know: a new test, a renamed one.
DEFAULT_SECONDS = 1.0
#: A module recorded as longer than this is split into work units of one test function (or
#: class) each, so that the two workers can share it out (unless it defines a module- or
#: session-scoped fixture, which every unit would build again: such a module stays whole).
SPLIT_SECONDS = 30.0

# scripts/test runs pytest-xdist with ``--dist loadscope --no-loadscope-reorder``: whole work
# units (a module, or in a split module one test function or class) go to the two workers in
# collection order. Collection is reordered here, longest recorded unit first, so that the
# workers start on the long units and the many short ones fill in the end of the run (longest
# job first); xdist's own reordering, by number of tests, would put the few-test, long units
# last, where one of them alone bounds the run.


@functools.cache
def _recorded() -> dict[str, float]:
    """``path::name`` -> seconds, from DURATIONS (empty without the file)."""
    try:
        return {str(k): float(v) for k, v in json.loads(DURATIONS.read_text()).items()}
    except FileNotFoundError:
        return {}


@functools.cache
def _module_seconds() -> dict[str, float]:
    totals: dict[str, float] = {}
    for unit, seconds in _recorded().items():
        module = unit.split("::", 1)[0]
        totals[module] = totals.get(module, 0.0) + seconds
    return totals


@functools.cache
def _shares_fixtures(module: str) -> bool:
    """Whether the module (a path from the root) defines a fixture of a scope wider than a
    class: split into units, it would be built once per unit."""
    try:
        tree = ast.parse((DURATIONS.parent.parent / module).read_text())
    except (OSError, SyntaxError):
        return False
    for node in ast.walk(tree):
        if isinstance(node, ast.keyword) and node.arg == "scope":
            if isinstance(node.value, ast.Constant) and node.value.value in ("module", "package", "session"):
                return True
    return False


def _split(module: str) -> bool:
    return _module_seconds().get(module, 0.0) > SPLIT_SECONDS and not _shares_fixtures(module)


def unit_of(nodeid: str) -> str:
    """The work unit of a test: in a split module, its first-level name (the test function,
    all its parameters, or its class); otherwise its module (or class), as xdist's loadscope
    groups."""
    base = nodeid.split("[", 1)[0]  # (a parameter may hold "::")
    module, _, rest = base.partition("::")
    if _split(module):
        return f"{module}::{rest.split('::', 1)[0]}"
    return base.rsplit("::", 1)[0]


def unit_seconds(unit: str) -> float:
    """A unit's recorded seconds: a split module's unit its own, a whole module (or a class
    in one) its module's, DEFAULT_SECONDS where nothing is recorded."""
    module = unit.split("::", 1)[0]
    if _split(module):
        return _recorded().get(unit, DEFAULT_SECONDS)
    return _module_seconds().get(module, DEFAULT_SECONDS)


def pytest_collection_modifyitems(session, config, items):
    first: dict[str, int] = {}
    for k, item in enumerate(items):
        first.setdefault(unit_of(item.nodeid), k)

    def key(item):
        unit = unit_of(item.nodeid)
        return (-unit_seconds(unit), first[unit])

    items.sort(key=key)  # stable: a unit's tests stay together and in their order


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_make_scheduler(config, log):
    """loadscope's scheduling, with the work units of ``unit_of``."""
    if config.getvalue("dist") != "loadscope":
        return None
    from xdist.scheduler import LoadScopeScheduling

    class Scheduling(LoadScopeScheduling):
        def _split_scope(self, nodeid: str) -> str:
            return unit_of(nodeid)

    return Scheduling(config, log)


def _cpu_seconds() -> tuple[float, float]:
    """CPU time (user + system) of this process and of its finished, waited-for children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, children.ru_utime + children.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """With ``FASTGYM_TEST_CPU=PREFIX``, each test's CPU time (its setup, call and teardown, in
    this process and in the subprocesses it ran) and wall time go to ``PREFIX.<worker>.jsonl``,
    one line a test: figures for ``scripts/record-durations``, steady on a loaded machine where
    wall times are not."""
    prefix = os.environ.get("FASTGYM_TEST_CPU")
    if not prefix:
        yield
        return
    own0, children0 = _cpu_seconds()
    wall0 = time.perf_counter()
    yield
    own1, children1 = _cpu_seconds()
    row = {
        "test": item.nodeid,
        "cpu": round(own1 - own0, 4),
        "children_cpu": round(children1 - children0, 4),
        "wall": round(time.perf_counter() - wall0, 4),
    }
    with open(f"{prefix}.{os.environ.get('PYTEST_XDIST_WORKER', 'main')}.jsonl", "a") as out:
        out.write(json.dumps(row) + "\n")
