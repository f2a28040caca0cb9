"""examples/sutton_barto: every figure script runs with a tiny budget, writes its PNG and finds
the numbers the book reports (CleanRL-style smoke tests)."""

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from fastgym import dp, mc  # noqa: E402

EXAMPLES = Path(__file__).resolve().parents[1] / "examples" / "sutton_barto"
SCRIPTS = ["figure_5_1", "figure_5_2", "figure_5_3", "figure_5_4"]
#: The fastgym.mc functions each script needs (part 1 of the Monte Carlo chapter).
NEEDS = {
    "figure_5_1": ["first_visit_mc_prediction"],
    "figure_5_2": ["exploring_starts_mc_control"],
    "figure_5_3": ["off_policy_state_value"],
    "figure_5_4": ["off_policy_state_value"],
}


def load(name):
    missing = [f for f in NEEDS[name] if not hasattr(mc, f)]
    if missing:
        pytest.skip(f"{name} needs fastgym.mc.{', '.join(missing)}, not in this build")
    spec = importlib.util.spec_from_file_location(f"sutton_barto_{name}", EXAMPLES / f"{name}.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def run(name, tmp_path, *args):
    module = load(name)
    result = module.main(module.parse_settings([*args, "--out", str(tmp_path)]))
    path = tmp_path / f"{name}.png"
    assert result["path"] == path and path.stat().st_size > 20_000
    return result


def test_readme_lists_every_script():
    readme = (EXAMPLES / "README.md").read_text()
    for name in SCRIPTS:
        assert f"{name}.py" in readme


@pytest.mark.parametrize("name", SCRIPTS)
@pytest.mark.slow
def test_help_documents_every_setting(name):
    module = load(name)
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / f"{name}.py"), "--help"], capture_output=True, text=True, timeout=600
    )
    assert out.returncode == 0, out.stderr
    for f in module.dataclasses.fields(module.Settings):
        assert f"--{f.name.replace('_', '-')}" in out.stdout and f.metadata["help"]
    assert "--out" in out.stdout


@pytest.mark.slow
def test_figure_5_1_runs_as_a_script(tmp_path):
    load("figure_5_1")
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / "figure_5_1.py"), "--budget", "0.02", "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=600,
        env=env,
    )
    assert out.returncode == 0, out.stderr
    assert "After 200 episodes" in out.stdout and "After 10,000 episodes" in out.stdout
    assert (tmp_path / "figure_5_1.png").stat().st_size > 20_000


@pytest.mark.slow
def test_figure_5_1_more_episodes_come_closer_to_the_exact_values(tmp_path):
    result = run("figure_5_1", tmp_path, "--episodes", "2000,100000")
    small, large = result["rmse"].values()
    assert large < small and large < 0.1
    assert result["start_value"] == pytest.approx(dp.evaluate(policy=mc.StickAt(20), sab=True).start_value)


@pytest.mark.slow
def test_figure_5_2_reports_the_near_ties_and_when_es_agrees(tmp_path):
    result = run("figure_5_2", tmp_path, "--budget", "0.04", "--seeds", "2", "--checkpoints", "8")
    best = dp.optimal(sab=True)
    assert result["ties"] == best.ties(0.01)
    assert [s for s, _ in result["ties"]] == [(12, 4, 0), (16, 10, 0)]  # margins 0.0025 and 0.0065
    assert result["lengths"][0] == 400 and result["lengths"][-1] == 200_000
    assert set(result["agreed_from"]) == {0, 1}
    assert all(n is None or n in result["lengths"] for n in result["agreed_from"].values())
    assert result["agreement"] > 0.9  # 200,000 episodes of ES
    assert result["greedy_return"] <= result["optimal_return"] + 1e-12
    assert result["greedy_return"] > result["optimal_return"] - 0.01


@pytest.mark.slow
def test_figure_5_3_weighted_beats_ordinary_early_and_both_converge(tmp_path):
    result = run("figure_5_3", tmp_path, "--runs", "30", "--episodes", "2000")
    assert result["exact"] == pytest.approx(-0.27720, abs=1e-5)  # the book: -0.27726 by simulation
    ordinary, weighted = result["mse"].values()
    assert ordinary.shape == weighted.shape == (2000,)
    assert ordinary[0] > 1.0 > weighted[0]  # one scaled return is far off; a weighted one is a return
    assert ordinary[:10].mean() > weighted[:10].mean()
    assert ordinary[-1] < 0.05 and weighted[-1] < 0.05
    assert ordinary[-1] < ordinary[9] and weighted[-1] < weighted[9]


@pytest.mark.slow
def test_figure_5_4_ordinary_wanders_weighted_is_exact(tmp_path):
    result = run("figure_5_4", tmp_path, "--budget", "0.002", "--runs", "4", "--points", "50")
    assert result["exact"] == pytest.approx(1.0)
    assert result["episodes"] == 20_000 and result["checkpoints"][-1] == 20_000
    ordinary, weighted = result["ordinary"], result["weighted"]
    assert ordinary.shape == weighted.shape == (4, len(result["checkpoints"]))
    np.testing.assert_array_equal(weighted[:, -1], 1.0)
    assert not np.allclose(ordinary[:, -1], 1.0)  # still off after 20,000 episodes


@pytest.mark.parametrize(
    "name, args, bar",
    [
        ("figure_5_2", ["--budget", "0.004", "--seeds", "1", "--checkpoints", "4"], "Monte Carlo ES runs"),
        ("figure_5_4", ["--budget", "0.0005", "--runs", "2", "--points", "20"], "importance-sampling runs"),
    ],
)
def test_long_scripts_show_progress_then_say_they_are_plotting(name, args, bar, tmp_path):
    load(name)  # skips if this build lacks what the script needs
    env = {**os.environ, "MPLBACKEND": "Agg"}
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / f"{name}.py"), *args, "--out", str(tmp_path)],
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )
    assert out.returncode == 0, out.stderr
    assert bar in out.stderr and "100%" in out.stderr  # tqdm's bar, on stderr as learn's
    lines = out.stdout.splitlines()
    assert lines[0] == "plotting ..."  # said before the drawing, first thing on stdout
    assert (tmp_path / f"{name}.png").stat().st_size > 20_000
