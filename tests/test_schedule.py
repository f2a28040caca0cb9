"""The suite's schedule (tests/conftest.py): work units, and their order, from the recorded
durations of tests/durations.json."""

import json
from types import SimpleNamespace

import conftest
import pytest

CACHED = (conftest._recorded, conftest._module_seconds, conftest._shares_fixtures)


@pytest.fixture
def recorded(tmp_path, monkeypatch):
    """``recorded(durations, modules)``: a durations file and test modules (path -> source)
    in a tree of their own, read by conftest's schedule for this test."""

    def write(durations: dict, modules: dict) -> None:
        (tmp_path / "tests").mkdir()
        for path, source in modules.items():
            (tmp_path / path).write_text(source)
        (tmp_path / "tests" / "durations.json").write_text(json.dumps(durations))
        monkeypatch.setattr(conftest, "DURATIONS", tmp_path / "tests" / "durations.json")
        for f in CACHED:
            f.cache_clear()

    yield write
    for f in CACHED:
        f.cache_clear()


SHARED = 'import pytest\n\n@pytest.fixture(scope="module")\ndef world():\n    return 1\n'


def test_a_long_module_is_split_unless_it_shares_a_module_fixture(recorded):
    long = conftest.SPLIT_SECONDS
    recorded(
        {
            "tests/test_long.py::test_a": long,
            "tests/test_long.py::TestB": 1.0,
            "tests/test_shared.py::test_a": long,
            "tests/test_shared.py::test_b": 1.0,
            "tests/test_short.py::test_a": 2.0,
        },
        {"tests/test_long.py": "def test_a(): pass\n", "tests/test_shared.py": SHARED, "tests/test_short.py": ""},
    )
    unit = conftest.unit_of
    assert (
        unit("tests/test_long.py::test_a[x::y]")
        == unit("tests/test_long.py::test_a[1]")
        == "tests/test_long.py::test_a"
    )
    assert unit("tests/test_long.py::TestB::test_c[1]") == "tests/test_long.py::TestB"
    assert unit("tests/test_long.py::test_new") == "tests/test_long.py::test_new"
    assert conftest.unit_seconds("tests/test_long.py::test_a") == long
    assert conftest.unit_seconds("tests/test_long.py::test_new") == conftest.DEFAULT_SECONDS
    assert unit("tests/test_shared.py::test_a[1]") == unit("tests/test_shared.py::test_b") == "tests/test_shared.py"
    assert conftest.unit_seconds("tests/test_shared.py") == long + 1.0
    assert unit("tests/test_short.py::test_a") == "tests/test_short.py"
    assert unit("tests/test_short.py::TestC::test_d") == "tests/test_short.py::TestC"
    assert conftest.unit_seconds("tests/test_short.py::TestC") == 2.0
    assert conftest.unit_seconds("tests/test_unknown.py") == conftest.DEFAULT_SECONDS


def test_the_longest_units_come_first_each_in_one_piece(recorded):
    recorded(
        {"tests/test_long.py::test_a": 50.0, "tests/test_long.py::test_b": 5.0, "tests/test_mid.py::test_a": 20.0},
        {"tests/test_long.py": "", "tests/test_mid.py": ""},
    )
    ids = [
        "tests/test_mid.py::test_a[0]",
        "tests/test_new.py::test_a",
        "tests/test_long.py::test_b",
        "tests/test_mid.py::test_z",
        "tests/test_long.py::test_a[0]",
        "tests/test_long.py::test_a[1]",
    ]
    items = [SimpleNamespace(nodeid=i) for i in ids]
    conftest.pytest_collection_modifyitems(None, None, items)
    assert [i.nodeid for i in items] == [
        "tests/test_long.py::test_a[0]",
        "tests/test_long.py::test_a[1]",
        "tests/test_mid.py::test_a[0]",
        "tests/test_mid.py::test_z",
        "tests/test_long.py::test_b",
        "tests/test_new.py::test_a",
    ]
