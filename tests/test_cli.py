"""The fastgym command line."""

import json
import subprocess
import sys

import pytest

from fastgym import cli, dp


def run(*args, check=True):
    out = subprocess.run([sys.executable, "-m", "fastgym.cli", *args], capture_output=True, text=True, timeout=300)
    if check:
        assert out.returncode == 0, out.stderr
    return out


@pytest.mark.slow
def test_help_names_every_option():
    assert "learn" in run("--help").stdout
    text = run("learn", "--help").stdout
    for option in (
        "--episodes",
        "--alpha",
        "--gamma",
        "--epsilon",
        "--epsilon-decay",
        "--epsilon-min",
        "--seed",
        "--rules",
        "--out",
        "--no-progress",
        "--no-plots",
    ):
        assert option in text
    assert "--rules" in run("solve", "--help").stdout
    run("envs", "--help")


@pytest.mark.slow
def test_learn_writes_summary_and_plots(tmp_path):
    out = run("learn", "--episodes", "300000", "--out", str(tmp_path), "--no-progress")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["episodes"] == 300000 and summary["sab"] is True
    assert 0.5 < summary["agreement"] <= 1.0
    assert summary["learned_policy_value"] <= summary["optimal_value"] + 1e-12
    assert summary["optimal_value"] == pytest.approx(dp.optimal(sab=True).start_value)
    assert "policy agreement with the exact optimal policy" in out.stdout
    assert (tmp_path / "policy.png").stat().st_size > 10_000
    assert (tmp_path / "values.png").stat().st_size > 10_000


@pytest.mark.slow
def test_learn_shows_progress_on_stderr(tmp_path):
    out = run("learn", "--episodes", "200000", "--out", str(tmp_path), "--no-plots")
    assert "constant-alpha MC control" in out.stderr and "100%" in out.stderr


@pytest.mark.parametrize(
    "args,message",
    [
        (["learn", "--episodes", "ten"], "expected a whole number"),
        (["learn", "--alpha", "2"], "expected a number in [0, 1]"),
        (["learn", "--alpha", "0"], "expected a step size in (0, 1]"),
        (["learn", "--seed", "-1"], "expected a non-negative seed"),
        (["learn", "--rules", "casino"], "invalid choice"),
        (["lern"], "invalid choice"),
    ],
)
def test_bad_options_are_refused_clearly(args, message):
    out = run(*args, check=False)
    assert out.returncode == 2
    assert message in out.stderr


def test_solve_prints_the_optimal_policy(capsys):
    assert cli.main(["solve"]) == 0
    text = capsys.readouterr().out
    best = dp.optimal(sab=True)
    assert f"{best.start_value:+.5f}" in text
    row16 = next(line for line in text.splitlines() if line.strip().startswith("16 "))
    expected = " ".join("S" if best.policy[(16, d, 0)] == 0 else "H" for d in range(1, 11))
    assert " ".join(row16.split()[1:]) == expected


def test_envs_lists_blackjack(capsys):
    assert cli.main(["envs"]) == 0
    assert "Blackjack-v1" in capsys.readouterr().out


def test_experiment_refuses_an_unknown_plot_before_running(tmp_path, capsys):
    out = tmp_path / "x"
    assert cli.main(["experiment", "--plots", "agreement,agreemnt", "--out", str(out), "--no-progress"]) == 2
    assert "cannot plot 'agreemnt'" in capsys.readouterr().err
    assert not out.exists()  # nothing was run
