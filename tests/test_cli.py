"""The fastgym command line: run in this process (``cli.main``, what ``python -m fastgym``
calls), its exit code and output as a process's; one test runs it as a process."""

import contextlib
import io
import json
import subprocess
import sys

import pytest

import fastgym
from fastgym import cli, dp


def run(*args, check=True):
    """``fastgym *args``, run by ``cli.main`` here (a process each took a second of imports):
    its exit code (argparse's ``SystemExit`` included) and what it wrote to stdout and stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            code = cli.main(list(args))
        except SystemExit as e:
            code = e.code
    done = subprocess.CompletedProcess(["fastgym", *args], code or 0, out.getvalue(), err.getvalue())
    if check:
        assert done.returncode == 0, done.stderr
    return done


@pytest.mark.slow
def test_the_module_runs_as_a_command():
    out = subprocess.run([sys.executable, "-m", "fastgym.cli", "--help"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0 and out.stdout == run("--help").stdout, out.stderr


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
        (["learn", "--alpha", "2"], "expected a step size in (0, 1], got '2'"),
        (["learn", "--alpha", "0"], "expected a step size in (0, 1] (0 never learns), got '0'"),
        (["learn", "--alpha", "-1"], "expected a step size in (0, 1], got '-1'"),
        (["learn", "--gamma", "1.5"], "expected a number in [0, 1], got '1.5'"),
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
    assert cli.main(["solve", "--no-plots"]) == 0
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


def test_a_mistyped_option_gets_the_subcommand_s_usage_and_a_suggestion():
    out = run("learn", "--epsiodes", "1000", check=False)
    assert out.returncode == 2
    assert "usage: fastgym learn" in out.stderr
    assert "unrecognized arguments: --epsiodes" in out.stderr and "did you mean --episodes?" in out.stderr
    out = run("solve", "--rulez", "sab", check=False)
    assert out.returncode == 2 and "usage: fastgym solve" in out.stderr and "--rules" in out.stderr


def test_learn_takes_any_tabular_env_with_q_learning_by_default(tmp_path):
    out = run("learn", "FrozenLake-v1", "--episodes", "3000", "--out", str(tmp_path), "--no-progress")
    assert "with Q-learning: 3,000 episodes" in out.stdout
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["env"] == "FrozenLake-v1" and summary["algorithm"] == "q_learning"
    best = dp.optimal(fastgym.make("FrozenLake-v1"))
    assert summary["optimal_value"] == pytest.approx(best.start_value)
    assert 0.0 <= summary["agreement"] <= 1.0
    assert summary["learned_policy_value"] <= summary["optimal_value"] + 1e-9
    assert "policy agreement with the exact optimal policy" in out.stdout and "of its 16 states" in out.stdout
    assert (tmp_path / "learned.png").stat().st_size > 10_000


@pytest.mark.parametrize(
    "env_id, algorithm",
    [
        ("CliffWalking-v1", "sarsa"),
        ("CliffWalking-v1", "expected_sarsa"),
        ("FrozenLake-v1", "on_policy_mc"),
        ("FrozenLake-v1", "constant_alpha"),
    ],
)
def test_learn_runs_the_chosen_algorithm(tmp_path, env_id, algorithm):
    out = run(
        "learn",
        env_id,
        "--algorithm",
        algorithm,
        "--episodes",
        "300",
        "--gamma",
        "0.9",
        "--out",
        str(tmp_path),
        "--no-progress",
        "--no-plots",
    )
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["algorithm"] == algorithm and summary["gamma"] == 0.9
    assert summary["optimal_value"] == pytest.approx(dp.optimal(fastgym.make(env_id), gamma=0.9).start_value)
    assert "expected return per episode (gamma=0.9)" in out.stdout


def test_learn_other_algorithms_on_blackjack(tmp_path):
    out = run(
        "learn",
        "--algorithm",
        "q_learning",
        "--episodes",
        "200000",
        "--out",
        str(tmp_path),
        "--no-progress",
        "--no-plots",
    )
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["algorithm"] == "q_learning" and summary["sab"] is True
    assert 0.5 < summary["agreement"] <= 1.0
    assert "of the 200 states of Figure 5.2" in out.stdout


@pytest.mark.parametrize(
    "args, message",
    [
        (["learn", "CartPole-v1"], "CartPole-v1 has no tabular model P"),
        (["learn", "FrozenLak-v1"], "FrozenLake-v1"),
        (["learn", "FrozenLake-v1", "--rules", "sab"], "--rules are Blackjack's"),
        (["learn", "FrozenLake-v1", "--algorithm", "exploring_starts"], "Blackjack only"),
        (
            ["learn", "FrozenLake-v1", "--epsilon-decay", "0.9"],
            "--epsilon-decay do not apply to --algorithm q_learning",
        ),
        (["solve", "CartPole-v1"], "CartPole-v1 has no tabular model P"),
        (["solve", "--gamma", "0.9"], "--gamma does not apply"),
    ],
)
def test_learn_and_solve_refuse_clearly(args, message):
    out = run(*args, check=False)
    assert out.returncode == 2
    assert message in out.stderr


def test_solve_prints_and_plots_any_env_with_a_model(tmp_path):
    out = run("solve", "FrozenLake-v1", "--out", str(tmp_path))
    best = dp.optimal(fastgym.make("FrozenLake-v1"))
    assert f"expected return {best.start_value:+.5f} per episode" in out.stdout
    arrows = {0: "<", 1: "v", 2: ">", 3: "^"}
    first_row = " ".join(arrows[int(a)] for a in best.policy[:4])
    assert first_row in out.stdout
    assert (tmp_path / "optimal.png").stat().st_size > 10_000
    out = run("solve", "Taxi-v4", "--gamma", "0.95", "--no-plots")
    taxi = dp.optimal(fastgym.make("Taxi-v4"), gamma=0.95)
    assert f"expected return {taxi.start_value:+.5f} per episode" in out.stdout
    assert "   0: " + " ".join(str(int(a)) for a in taxi.policy[:25]) in out.stdout
