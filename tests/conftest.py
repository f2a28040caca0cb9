import json
import os
import resource
import time

import pytest

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

#: The longest work units first, by their CPU time in a whole run (user + system of the test
#: process and the subprocesses it waits for: ``FASTGYM_TEST_CPU`` below), which a loaded machine
#: does not skew as it skews wall times; test_experiment_ray.py, mostly waiting on Ray's own
#: processes, by its wall time. scripts/test runs pytest-xdist with ``--dist loadscope
#: --no-loadscope-reorder``: whole work units (a module, or one test function of a module in
#: SPLIT_BY_FUNCTION) go to the two workers in collection order, so these are collected first
#: and the workers start on them while the many short modules fill in the end of the run
#: (longest job first). xdist's own reordering, by number of tests, would put these few-test,
#: long units last, where one of them alone bounds the run. An entry is a module or a module's
#: test function (``path::name``, all its parameters).
LONGEST_FIRST = [
    "tests/envs/test_car_racing.py::test_long_episodes_equal_gymnasiums",  # Gymnasium's ms steps
    "tests/envs/test_car_racing.py::test_long_random_episodes_equal_gymnasiums",
    "tests/test_docs.py",  # 80 s: the mkdocs build; it executes the lecture and the examples, the
    # runs that test_notebook.py and test_examples.py read too (docs/executions.py): they come
    # late, so that the build has made those runs before they ask and no worker waits on them.
    "tests/test_wheel.py",  # two fresh virtualenvs' pip installs of the wheel
    "tests/test_experiment_ray.py",  # 25 s of CPU, but a Ray cluster's start-ups and kills
    "tests/test_render.py",  # Gymnasium's pygame frames, compared pixel for pixel
    "tests/test_dp_naturals.py::test_values_are_every_visit_mc_on_gymnasium",  # Gymnasium's Blackjack
    "tests/envs/test_bipedal_walker_render.py::test_frames_of_walking_episodes_equal_gymnasiums",
    "tests/test_dp_naturals.py::test_optimal_values_are_every_visit_mc_on_gymnasium_under_the_optimal_policy",
    "tests/envs/test_bipedal_walker_render.py",
    "tests/envs/test_bipedal_walker.py",
    "tests/test_atari.py",
    "tests/test_vector.py",
    "tests/test_plot.py",
    "tests/test_dropin.py",
    "tests/test_mc.py",
    "tests/test_dp_naturals.py",
    "tests/test_examples.py",
    "tests/test_cli.py",
    "tests/test_experiment.py",
    "tests/envs/test_frozen_lake.py",
    "tests/envs/test_lunar_lander.py",
    "tests/test_td.py",
    "tests/test_mc_chapter.py",
    "tests/test_dp.py",
    "tests/envs/test_taxi.py",
    "tests/envs/test_every_env.py",
    "tests/envs/test_mountain_car.py",
    "tests/test_lecture.py",
]

#: Modules whose test functions are separate work units: their long tests share no
#: module-scoped fixture with another function (test_dp_naturals.py's sample of Gymnasium games
#: serves the parameters of one function), so the workers can run them side by side instead
#: of one worker running the whole module while the other runs out of work.
SPLIT_BY_FUNCTION = {
    "tests/envs/test_car_racing.py",
    "tests/test_dp_naturals.py",
    "tests/envs/test_bipedal_walker_render.py",
}


def _function_of(nodeid: str) -> str:
    """``path::name`` of a node id, without its parameters."""
    return nodeid.split("[", 1)[0]


def _unit_of(nodeid: str) -> str:
    """The work unit of a test: its function in a SPLIT_BY_FUNCTION module, else its module
    (or class), as xdist's loadscope groups."""
    module = nodeid.split("::", 1)[0]
    return _function_of(nodeid) if module in SPLIT_BY_FUNCTION else nodeid.rsplit("::", 1)[0]


def pytest_collection_modifyitems(session, config, items):
    rank = {entry: i for i, entry in enumerate(LONGEST_FIRST)}
    root = config.rootpath

    def key(item):
        path = item.path.relative_to(root).as_posix() if item.path.is_relative_to(root) else str(item.path)
        function = f"{path}::{_function_of(item.name)}"
        return rank.get(function, rank.get(path, len(rank)))

    items.sort(key=key)  # stable: the order within a module and among the rest is kept


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_make_scheduler(config, log):
    """loadscope's scheduling, with the work units of ``_unit_of``."""
    if config.getvalue("dist") != "loadscope":
        return None
    from xdist.scheduler import LoadScopeScheduling

    class Scheduling(LoadScopeScheduling):
        def _split_scope(self, nodeid: str) -> str:
            return _unit_of(nodeid)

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
