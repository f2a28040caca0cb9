import json
import os
import resource
import time

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

#: The modules that take longest, longest first, by their CPU time in a whole run (user + system
#: of the test process and the subprocesses it waits for: ``FASTGYM_TEST_CPU`` below), which a
#: loaded machine does not skew as it skews wall times; test_experiment_ray.py, mostly waiting
#: on Ray's own processes, by its wall time. scripts/test runs pytest-xdist with ``--dist
#: loadscope --no-loadscope-reorder``: whole modules go to the two workers in collection order,
#: so these are collected first and the workers start on them while the many short modules fill
#: in the end of the run (longest job first). xdist's own reordering, by number of tests, would
#: put these few-test, long modules last, where one of them alone bounds the run.
LONGEST_FIRST = [
    "tests/test_wheel.py",  # 90 s: two fresh virtualenvs' pip installs, the sdist's cargo check
    "tests/test_dp_naturals.py",  # 90 s: 300,000 games of Gymnasium's pure-Python Blackjack
    "tests/test_experiment_ray.py",  # 25 s of CPU, but a Ray cluster's start-ups and kills
    "tests/test_render.py",  # 105 s: Gymnasium's pygame frames, compared pixel for pixel
    "tests/test_lint_checks.py",  # 120 s cold: clippy, mypy and stubtest (warm: seconds)
    "tests/test_docs.py",  # 80 s: the mkdocs build; it executes the lecture and the examples, the
    # runs that test_notebook.py and test_examples.py read too (docs/executions.py): they come
    # late, so that the build has made those runs before they ask and no worker waits on them.
    "tests/test_atari.py",
    "tests/test_vector.py",
    "tests/test_plot.py",
    "tests/test_mc.py",
    "tests/test_examples.py",
    "tests/test_cli.py",
    "tests/test_experiment.py",
    "tests/test_dropin.py",
    "tests/test_td.py",
    "tests/test_mc_chapter.py",
    "tests/test_dp.py",
    "tests/envs/test_taxi.py",
    "tests/envs/test_every_env.py",
    "tests/envs/test_mountain_car.py",
    "tests/test_lecture.py",
]


def pytest_collection_modifyitems(session, config, items):
    rank = {path: i for i, path in enumerate(LONGEST_FIRST)}
    root = config.rootpath

    def key(item):
        path = item.path.relative_to(root).as_posix() if item.path.is_relative_to(root) else str(item.path)
        return rank.get(path, len(rank))

    items.sort(key=key)  # stable: the order within a module and among the rest is kept


def _cpu_seconds() -> tuple[float, float]:
    """CPU time (user + system) of this process and of its finished, waited-for children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, children.ru_utime + children.ru_stime


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_protocol(item, nextitem):
    """With ``FASTGYM_TEST_CPU=PREFIX``, each test's CPU time (its setup, call and teardown, in
    this process and in the subprocesses it ran) and wall time go to ``PREFIX.<worker>.jsonl``,
    one line a test: the figures LONGEST_FIRST is ordered by, steady on a loaded machine where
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
