import os

os.environ.setdefault("MPLBACKEND", "Agg")
os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")

#: The modules that take longest, longest first (``pytest --durations`` and per-test CPU time
#: of a whole run). scripts/test runs pytest-xdist with ``--dist loadscope
#: --no-loadscope-reorder``: whole modules go to the two workers in collection order, so
#: these are collected first and the workers start on them while the many short modules fill
#: in the end of the run (longest job first). xdist's own reordering, by number of tests,
#: would put these few-test, long modules last, where one of them alone bounds the run.
LONGEST_FIRST = [
    "tests/test_docs.py",
    "tests/test_wheel.py",
    "tests/test_notebook.py",
    "tests/test_plot.py",
    "tests/test_examples.py",
    "tests/test_lecture.py",
    "tests/test_experiment.py",
    "tests/test_video.py",
    "tests/test_cli.py",
]


def pytest_collection_modifyitems(session, config, items):
    rank = {path: i for i, path in enumerate(LONGEST_FIRST)}
    root = config.rootpath

    def key(item):
        path = item.path.relative_to(root).as_posix() if item.path.is_relative_to(root) else str(item.path)
        return rank.get(path, len(rank))

    items.sort(key=key)  # stable: the order within a module and among the rest is kept
