"""examples/lecture.ipynb runs top to bottom in a real Jupyter kernel and shows what it says.

The kernel is this interpreter (``sys.executable``, so this venv's fastgym), started from a
kernelspec written into a temporary ``JUPYTER_PATH``: no installed kernelspec is needed or
changed. Figures use the notebook's inline backend, so they appear as PNG outputs. The
execution is docs/executions.py's, shared with the docs build: one per state of the notebook,
the package and the installed distributions (``FASTGYM_RUN_CACHE=off`` executes afresh).
"""

import importlib.util
import re
import sys
from pathlib import Path

import pytest

# Whether Jupyter's packages are installed, without importing them (half a second on each
# pytest worker, which collects every module but runs this one on one worker only).
for _package in ("nbformat", "nbclient", "ipykernel"):
    if importlib.util.find_spec(_package) is None:
        pytest.skip(f"{_package} is missing (pip install 'fastgym[notebook]')", allow_module_level=True)

ROOT = Path(__file__).resolve().parents[1]
NOTEBOOK = ROOT / "examples" / "lecture.ipynb"
sys.path.insert(0, str(ROOT / "docs"))
import executions  # noqa: E402  (docs/executions.py)


def test_committed_notebook_has_no_outputs():
    import nbformat

    nb = nbformat.read(NOTEBOOK, as_version=4)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert code and all(not c.outputs and c.execution_count is None for c in code)
    assert nb.metadata.kernelspec.name == "python3"


@pytest.fixture(scope="module")
def executed():
    """The notebook's code cells, executed: docs/executions.py runs it once per state of its
    inputs for this module and the docs build alike (whichever comes first)."""
    nb = executions.executed(NOTEBOOK)
    return [c for c in nb.cells if c.cell_type == "code"]


def text(cell) -> str:
    return "".join(o.get("text", "") for o in cell.outputs if o.output_type == "stream")


def find(cells, needle):
    matches = [c for c in cells if needle in c.source]
    assert matches, f"no code cell contains {needle!r}"
    return matches[0]


def images(cell) -> int:
    return sum("image/png" in o.get("data", {}) for o in cell.outputs)


@pytest.mark.slow
def test_every_cell_runs_without_error(executed):
    for cell in executed:
        assert not [o for o in cell.outputs if o.output_type == "error"], cell.source


@pytest.mark.slow
def test_kernel_is_this_interpreter(executed):
    # fastgym in the kernel is the one under test: the native and lecture paths agree
    out = text(find(executed, "identical Q"))
    assert "identical Q: True" in out


@pytest.mark.slow
def test_modern_api_cells(executed):
    out = text(find(executed, 'fastgym.make("MountainCar-v0")'))
    assert "terminated:" in out and "truncated:" in out
    assert "Discrete(8)" in text(find(executed, "spaces.Discrete(8"))
    assert "Discrete(2)" in text(find(executed, 'fastgym.make("CartPole-v1")'))
    games = text(find(executed, "Two games with a random policy"))
    assert games.count("End game! Reward:") == 2


@pytest.mark.slow
def test_prediction_is_close_to_the_exact_values(executed):
    out = text(find(executed, "Q = mc.first_visit_mc_prediction(env, 500_000"))
    rmse = float(re.search(r"RMSE ([0-9.]+)", out).group(1))
    assert rmse < 0.06
    assert "V(13, 2, usable ace) = -0.277" in out
    assert images(find(executed, "reference=exact.v")) == 1


@pytest.mark.slow
def test_legacy_cell_runs_the_lecture_code(executed):
    out = text(find(executed, "import fastgym.legacy as gym"))
    try:
        import fastgym.legacy  # noqa: F401
    except ImportError:
        assert "skipped: fastgym.legacy is not available" in out
        return
    assert "(4 values)" in out and re.search(r"step\(1\) -> \(\(\d+, \d+, (True|False)\), ", out)
    assert float(re.search(r"RMSE ([0-9.]+)", out).group(1)) < 0.4


@pytest.mark.slow
def test_ends_with_the_learned_policy_beside_the_optimum(executed):
    last = executed[-1]
    out = text(last)
    agreement = float(re.search(r"agreement with the exact optimal policy: ([0-9.]+)%", out).group(1))
    assert agreement >= 97.0
    learned, optimal = map(float, re.search(r"learned ([-+0-9.]+), optimal ([-+0-9.]+)", out).groups())
    assert learned <= optimal + 1e-9 and optimal == pytest.approx(-0.04311, abs=1e-5)
    assert "plot_policy(learned, reference=best.policy" in last.source
    assert images(last) == 1
