"""fastgym.experiment: grids of algorithms x hyperparameters x seeds, their tidy table,
resuming without repeating finished units, and reproducibility."""

import json
import os
import subprocess
import sys

import pytest

pd = pytest.importorskip("pandas")

import numpy as np  # noqa: E402

import fastgym  # noqa: E402
from fastgym import dp, mc, td  # noqa: E402
from fastgym import experiment as ex  # noqa: E402

COLUMNS_AFTER_PARAMS = [
    "seed",
    "episodes",
    "wall_time",
    "agreement",
    "agreement_no_ties",
    "value_rmse",
    "value_max_error",
    "greedy_return",
    "online_return",
    "optimal_return",
]
#: Everything but the wall time is a function of the configuration and the seed.
DETERMINISTIC = [c for c in COLUMNS_AFTER_PARAMS if c != "wall_time"]


def small(**kw):
    base = dict(
        algorithms=["constant_alpha"], params={"alpha": [0.02, 0.005]}, seeds=[0, 1], episodes=20_000, checkpoints=4
    )
    base.update(kw)
    return ex.ExperimentConfig(**base)


def mtimes(folder):
    return {p.name: p.stat().st_mtime_ns for p in (folder / "units").glob("*.csv")}


def test_grid_is_the_product_of_values_and_seeds():
    config = small(seeds=[0, 1, 2])
    units = config.units()
    assert len(units) == 2 * 3
    assert [dict(u.params)["alpha"] for u in units] == [0.02] * 3 + [0.005] * 3
    assert [u.seed for u in units] == [0, 1, 2] * 2
    # the defaults of the other hyperparameters are filled in, and keys are unique file names
    assert dict(units[0].params)["epsilon_min"] == ex.ALGORITHMS["constant_alpha"].params["epsilon_min"]
    assert len({u.key for u in units}) == len(units)
    assert all("/" not in u.key and " " not in u.key for u in units)
    assert units[0].label(config.params) == "constant_alpha(alpha=0.02)"
    assert config.checkpoint_episodes() == [5_000, 10_000, 15_000, 20_000]
    log = small(episodes=100_000, checkpoints=4, spacing="log").checkpoint_episodes()
    assert log[0] == 100 and log[-1] == 100_000 and log == sorted(log)


@pytest.mark.parametrize(
    "kw,message",
    [
        (dict(algorithms=["nope"]), "unknown algorithm 'nope'"),
        (dict(params={"beta": [1]}), "no chosen algorithm takes the hyperparameter 'beta'"),
        (dict(seeds=[0, 0]), "seeds must be distinct"),
        (dict(seeds=[-1]), "non-negative"),
        (dict(episodes=0), "episodes must be a positive int"),
        (dict(spacing="cubic"), "spacing must be"),
        (dict(params={"alpha": []}), "at least one value"),
    ],
)
def test_bad_configurations_are_refused(kw, message):
    with pytest.raises(ValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        small(**kw)


@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """One small experiment, run on a process pool."""
    out = tmp_path_factory.mktemp("exp")
    config = small()
    table = ex.run_experiment(config, out, workers=2, progress=False)
    return config, out, table


def test_tidy_table(finished):
    config, out, table = finished
    params = list(ex.ALGORITHMS["constant_alpha"].params)
    assert list(table.columns) == ["algorithm", "label", *params, *COLUMNS_AFTER_PARAMS]
    assert len(table) == len(config.units()) * len(config.checkpoint_episodes())
    assert not table.duplicated(["label", "seed", "episodes"]).any()
    assert set(table["label"]) == {"constant_alpha(alpha=0.02)", "constant_alpha(alpha=0.005)"}
    for _, curve in table.groupby(["label", "seed"]):
        assert list(curve["episodes"]) == config.checkpoint_episodes()
        assert curve["wall_time"].is_monotonic_increasing and (curve["wall_time"] >= 0).all()
    assert table["agreement"].between(0, 1).all() and table["agreement_no_ties"].between(0, 1).all()
    best = dp.optimal(sab=True)
    assert (table["optimal_return"] == best.start_value).all()
    assert (table["greedy_return"] <= best.start_value + 1e-12).all()
    assert (table["value_rmse"] <= table["value_max_error"] + 1e-12).all()
    # learning happens: the last checkpoint beats the first, on average
    first = table[table["episodes"] == 5_000]["agreement"].mean()
    last = table[table["episodes"] == 20_000]["agreement"].mean()
    assert last > first
    # saved beside it: the same table, and the configuration
    saved = pd.read_csv(out / "results.csv")
    pd.testing.assert_frame_equal(saved, table, check_dtype=False)
    meta = json.loads((out / "config.json").read_text())
    assert meta["config"]["episodes"] == 20_000 and meta["config"]["params"] == {"alpha": [0.02, 0.005]}
    assert meta["units"] == [u.key for u in config.units()]
    assert meta["optimal_return"] == best.start_value
    pd.testing.assert_frame_equal(ex.load_results(out), table, check_dtype=False)


def test_results_match_the_library_for_the_same_seed(finished):
    config, out, table = finished
    unit = config.units()[1]
    import fastgym

    env = fastgym.make("Blackjack-v1")
    Q = mc.every_visit_mc_control(env, config.episodes, seed=unit.seed, **dict(unit.params))
    best = dp.optimal(env)
    row = table[(table["label"] == unit.label(config.params)) & (table["seed"] == unit.seed)].iloc[-1]
    assert row["agreement"] == best.agreement(Q.greedy_policy())
    assert row["greedy_return"] == pytest.approx(dp.evaluate(env, Q.greedy_policy()).start_value, abs=1e-15)
    assert row["value_rmse"] == pytest.approx(best.value_error(Q.state_values()).rmse, abs=1e-15)


def test_same_seed_same_results_in_process_and_in_threads(finished, tmp_path):
    config, _, table = finished
    serial = ex.run_experiment(config, tmp_path / "serial", workers=0, progress=False)
    threads = ex.run_experiment(config, tmp_path / "threads", workers=2, executor="thread", progress=False)
    for other in (serial, threads):
        pd.testing.assert_frame_equal(other[DETERMINISTIC], table[DETERMINISTIC])


def test_resume_skips_finished_units_and_runs_the_rest(finished, tmp_path):
    config, out, table = finished
    import shutil

    copy = tmp_path / "exp"
    shutil.copytree(out, copy)
    before = mtimes(copy)

    # everything done: nothing runs, nothing is rewritten
    again = ex.run_experiment(config, copy, resume=True, workers=2, progress=False)
    assert again.attrs["ran"] == [] and len(again.attrs["skipped"]) == len(config.units())
    assert mtimes(copy) == before
    pd.testing.assert_frame_equal(again, table, check_dtype=False)

    # an interrupted run: one unit never finished, another was being written
    lost = config.units()[2]
    (copy / "units" / f"{lost.key}.csv").unlink()
    stale = copy / "units" / f".{config.units()[3].key}.csv.tmp-12345"
    stale.write_text("half a fil")
    done, pending = ex.plan(config, copy)
    assert pending == [lost] and len(done) == len(config.units()) - 1
    resumed = ex.run_experiment(config, copy, resume=True, workers=2, progress=False)
    assert resumed.attrs["ran"] == [lost.key]
    assert not stale.exists()
    after = mtimes(copy)
    assert {k: v for k, v in after.items() if k != f"{lost.key}.csv"} == {
        k: v for k, v in before.items() if k != f"{lost.key}.csv"
    }
    assert len(resumed) == len(table) and not resumed.duplicated(["label", "seed", "episodes"]).any()
    pd.testing.assert_frame_equal(resumed[DETERMINISTIC], table[DETERMINISTIC])

    # the grid may grow: only the new seed runs
    grown = small(seeds=[0, 1, 2])
    more = ex.run_experiment(grown, copy, resume=True, workers=2, progress=False)
    assert sorted(more.attrs["ran"]) == sorted(u.key for u in grown.units() if u.seed == 2)
    assert len(more) == len(grown.units()) * 4


def test_an_existing_experiment_needs_resume_and_the_same_curve_settings(finished):
    config, out, _ = finished
    with pytest.raises(FileExistsError, match="resume"):
        ex.run_experiment(config, out, progress=False)
    with pytest.raises(ValueError, match="episodes: 20000 -> 40000"):
        ex.run_experiment(small(episodes=40_000), out, resume=True, progress=False)


def test_an_algorithm_without_on_chunk_is_run_afresh_to_each_checkpoint(finished, tmp_path, monkeypatch):
    config, _, table = finished

    def no_chunks(env, num_of_episodes, alpha, gamma, epsilon, epsilon_decay, epsilon_min, *, seed):
        return mc.every_visit_mc_control(
            env,
            num_of_episodes,
            alpha=alpha,
            gamma=gamma,
            epsilon=epsilon,
            epsilon_decay=epsilon_decay,
            epsilon_min=epsilon_min,
            seed=seed,
        )

    monkeypatch.setattr(mc, "constant_alpha_without_chunks", no_chunks, raising=False)
    algo = ex.ALGORITHMS["constant_alpha"]
    monkeypatch.setitem(
        ex.ALGORITHMS,
        "plain",
        ex.Algorithm("plain", "constant_alpha_without_chunks", algo.params, "the same, without on_chunk"),
    )
    plain = ex.run_experiment(small(algorithms=["plain"]), tmp_path, workers=0, progress=False)
    # checkpoints fall on chunk boundaries here, so both ways see exactly the same episodes
    pd.testing.assert_frame_equal(plain[DETERMINISTIC], table[DETERMINISTIC])


def test_unavailable_algorithms_are_named():
    missing = ex.Algorithm("future", "no_such_function", {}, "not written yet")
    with pytest.raises(ex.AlgorithmUnavailable, match="fastgym.mc.no_such_function"):
        missing.resolve()
    assert "constant_alpha" in ex.available_algorithms()


@pytest.mark.parametrize("name", [n for n in ex.ALGORITHMS if n != "constant_alpha"])
def test_every_registered_algorithm_runs(name, tmp_path):
    algo = ex.ALGORITHMS[name]
    if not algo.available:
        pytest.skip(f"fastgym.mc.{algo.function} is not in this build (part 1 of the Monte Carlo chapter)")
    config = ex.ExperimentConfig(algorithms=[name], seeds=[0, 1], episodes=20_000, checkpoints=2)
    table = ex.run_experiment(config, tmp_path, workers=2, progress=False)
    assert len(table) == 2 * 2 and table["agreement"].between(0, 1).all()
    again = ex.run_experiment(config, tmp_path / "again", workers=0, progress=False)
    pd.testing.assert_frame_equal(again[DETERMINISTIC], table[DETERMINISTIC])


def test_plot_experiment(finished):
    import matplotlib

    matplotlib.use("Agg")
    _, _, table = finished
    fig = ex.plot_experiment(table, metric="agreement")
    ax = fig.axes[0]
    band = "95% CI of the mean over 2 seeds (Student's t), cut to [0, 1]"
    assert [t.get_text() for t in ax.get_legend().get_texts()] == [*dict.fromkeys(table["label"]), band]
    assert len(ax.lines) == 2 and len(ax.collections) == 2  # a line and a CI band per label
    fig = ex.plot_experiment(table, metric="greedy_return", x="wall_time")
    assert fig.axes[0].get_xlabel() == "Wall time (s)"
    assert any(line.get_linestyle() == "--" for line in fig.axes[0].lines)  # the optimum
    with pytest.raises(ValueError, match="no column 'speed'"):
        ex.plot_experiment(table, metric="speed")


@pytest.mark.slow
def test_command_line(tmp_path, capsys):
    from fastgym import cli

    out = tmp_path / "cli"
    args = [
        "experiment",
        "--alpha",
        "0.02,0.005",
        "--seeds",
        "0-1",
        "--episodes",
        "2e4",
        "--checkpoints",
        "4",
        "--out",
        str(out),
        "--no-progress",
        "--workers",
        "2",
    ]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    first = subprocess.run(
        [sys.executable, "-m", "fastgym", *args], capture_output=True, text=True, timeout=600, env=env
    )
    assert first.returncode == 0, first.stderr
    assert "4 runs (0 already done)" in first.stdout and "constant_alpha(alpha=0.02)" in first.stdout
    for name in ("results.csv", "config.json", "agreement.png", "value_rmse.png", "greedy_return.png"):
        assert (out / name).stat().st_size > 0
    assert len(pd.read_csv(out / "results.csv")) == 4 * 4

    assert cli.main(args) == 2
    assert "--resume" in capsys.readouterr().err
    before = mtimes(out)
    assert cli.main(args + ["--resume", "--seeds", "0-2", "--no-plots"]) == 0
    assert "6 runs (4 already done)" in capsys.readouterr().out
    after = mtimes(out)
    assert all(after[k] == v for k, v in before.items()) and len(after) == 6

    # other algorithms' keywords, scoped to one algorithm; None and booleans from the text
    assert (
        cli.main(
            [
                "experiment",
                "--algorithms",
                "constant_alpha,exploring_starts",
                "--alpha",
                "0.02",
                "--param",
                "exploring_starts.alpha=none,0.05",
                "--first-visit",
                "true",
                "--seeds",
                "0",
                "--episodes",
                "2e4",
                "--checkpoints",
                "2",
                "--out",
                str(tmp_path / "scoped"),
                "--no-progress",
                "--no-plots",
                "--workers",
                "0",
            ]
        )
        == 0
    )
    table = pd.read_csv(tmp_path / "scoped" / "results.csv")
    assert sorted(set(table["label"])) == [
        "constant_alpha(alpha=0.02)",
        "exploring_starts(first_visit=True, alpha=0.05)",
        "exploring_starts(first_visit=True, alpha=None)",
    ]

    with pytest.raises(SystemExit):
        cli.main(["experiment", "--seeds", "3-1"])
    assert "expected seeds such as 0-9" in capsys.readouterr().err
    assert cli.main(["experiment", "--param", "beta=1", "--out", str(tmp_path / "x")]) == 2
    assert "no chosen algorithm takes the hyperparameter 'beta'" in capsys.readouterr().err


def test_log_spacing_records_the_early_checkpoints_exactly(tmp_path):
    config = small(params={}, seeds=[0], episodes=100_000, checkpoints=6, spacing="log")
    targets = config.checkpoint_episodes()
    # log-spaced 100, 398, 1585, 6310, 25119, 100000: before the first chunk of on_chunk (1,000
    # episodes here) as they are, run afresh; later, moved up to the next chunk boundary
    assert targets == [100, 398, 2000, 7000, 26000, 100_000]
    table = ex.run_experiment(config, tmp_path, workers=0, progress=False)
    assert list(table["episodes"]) == targets


def test_greedy_policy_completes_the_states_q_never_saw():
    import fastgym

    Q = mc.exploring_starts_mc_control(fastgym.make("Blackjack-v1"), 1000, seed=0)
    policy = ex.greedy_policy(Q)
    assert set(policy) == set(dp.DECISION_STATES)
    assert all(policy[s] == dp.HIT for s in dp.DECISION_STATES if s[0] < 12)  # ES never starts there
    assert all(policy[s] == a for s, a in Q.greedy_policy().items() if s in policy)


# -- TD algorithms on the tabular envs -----------------------------------------------------------
TD_PARAMS = list(ex._TD_PARAMS)
#: CliffWalking's states the agent acts in: all but the cliff (37-46) and the goal (47).
CLIFF_STATES = list(range(37))


def cliff(**kw):
    base = dict(
        algorithms=["sarsa", "q_learning"],
        params={"alpha": [0.5]},
        seeds=[0, 1, 2],
        episodes=500,
        checkpoints=5,
        env="CliffWalking-v1",
    )
    base.update(kw)
    return ex.ExperimentConfig(**base)


def walk(policy):
    """The return of a deterministic policy on CliffWalking from the start, -inf if endless."""
    env = fastgym.make("CliffWalking-v1")
    obs, _ = env.reset(seed=0)
    total, seen = 0.0, set()
    while obs not in seen:
        seen.add(obs)
        obs, reward, terminated, _, _ = env.step(int(policy[obs]))
        total += reward
        if terminated:
            return total
    return -np.inf


@pytest.fixture(scope="module")
def cliff_finished(tmp_path_factory):
    out = tmp_path_factory.mktemp("cliff")
    config = cliff()
    return config, out, ex.run_experiment(config, out, workers=2, progress=False)


def test_td_table_on_cliff_walking(cliff_finished):
    config, out, table = cliff_finished
    assert list(table.columns) == ["algorithm", "label", *TD_PARAMS, *COLUMNS_AFTER_PARAMS]
    assert len(table) == 2 * 3 * 5 and not table.duplicated(["label", "seed", "episodes"]).any()
    assert set(table["label"]) == {"sarsa(alpha=0.5)", "q_learning(alpha=0.5)"}
    for _, curve in table.groupby(["label", "seed"]):
        assert list(curve["episodes"]) == [100, 200, 300, 400, 500]
        assert curve["wall_time"].is_monotonic_increasing
    best = dp.value_iteration(fastgym.make("CliffWalking-v1"))
    assert (table["optimal_return"] == best.start_value).all() and best.start_value == -13
    assert table["agreement"].between(0, 1).all() and table["online_return"].notna().all()
    assert (table["greedy_return"] <= -13).all()  # -inf where the greedy policy loops for ever
    # Example 6.6: Q-learning's greedy policy takes the optimal path along the cliff, while SARSA
    # plays more safely and so earns more online, exploration included
    q = table[table["algorithm"] == "q_learning"]
    sarsa = table[table["algorithm"] == "sarsa"]
    assert (q[q["episodes"] == 500]["greedy_return"] == -13).all()
    assert sarsa["online_return"].mean() > q["online_return"].mean()
    meta = json.loads((out / "config.json").read_text())
    assert meta["optimal_return"] == -13 and meta["config"]["env"] == "CliffWalking-v1"


def test_td_results_match_the_library_for_the_same_seed(cliff_finished):
    config, _, table = cliff_finished
    env = fastgym.make("CliffWalking-v1")
    best = dp.value_iteration(env)
    for algorithm, fn in (("q_learning", td.q_learning), ("sarsa", td.sarsa)):
        result = fn(fastgym.make("CliffWalking-v1"), 500, alpha=0.5, epsilon=0.1, seed=1)
        curve = table[(table["algorithm"] == algorithm) & (table["seed"] == 1)]
        row = curve.iloc[-1]
        policy = result.greedy_policy()
        assert row["agreement"] == best.agreement(policy, CLIFF_STATES)
        assert row["value_rmse"] == pytest.approx(best.value_error(result.Q.max(axis=1), CLIFF_STATES).rmse, abs=1e-12)
        assert row["value_max_error"] == pytest.approx(
            best.value_error(result.Q.max(axis=1), CLIFF_STATES).max_abs_error, abs=1e-12
        )
        # CliffWalking is deterministic: the greedy policy's return is that of its one path,
        # -inf if the path never ends (the states the path does not visit may loop for ever too,
        # and do not count)
        assert row["greedy_return"] == walk(policy)
        # the online return of each chunk: the mean of the run's returns since the checkpoint before
        edges = [0, *curve["episodes"]]
        means = [result.returns[a:b].mean() for a, b in zip(edges, edges[1:])]
        np.testing.assert_allclose(curve["online_return"], means, rtol=0, atol=1e-12)


def test_td_same_seed_same_results_serial_and_in_threads(cliff_finished, tmp_path):
    config, _, table = cliff_finished
    serial = ex.run_experiment(config, tmp_path / "serial", workers=0, progress=False)
    threads = ex.run_experiment(config, tmp_path / "threads", workers=2, executor="thread", progress=False)
    for other in (serial, threads):
        pd.testing.assert_frame_equal(other[DETERMINISTIC], table[DETERMINISTIC])


def test_td_resume(cliff_finished, tmp_path):
    config, out, table = cliff_finished
    import shutil

    copy = tmp_path / "cliff"
    shutil.copytree(out, copy)
    before = mtimes(copy)
    lost = config.units()[4]
    (copy / "units" / f"{lost.key}.csv").unlink()
    resumed = ex.run_experiment(config, copy, resume=True, workers=2, progress=False)
    assert resumed.attrs["ran"] == [lost.key]
    after = mtimes(copy)
    assert all(after[k] == v for k, v in before.items() if k != f"{lost.key}.csv")
    pd.testing.assert_frame_equal(resumed[DETERMINISTIC], table[DETERMINISTIC])
    # another env is another experiment
    with pytest.raises(ValueError, match="env: 'CliffWalking-v1' -> 'FrozenLake-v1'"):
        ex.run_experiment(cliff(env="FrozenLake-v1"), copy, resume=True, progress=False)


def test_td_grid_on_frozen_lake_with_a_discount(tmp_path):
    config = ex.ExperimentConfig(
        algorithms=["sarsa", "q_learning", "expected_sarsa"],
        params={"alpha": [0.1, 0.5], "gamma": [0.95], "epsilon": [0.5]},
        seeds=[0, 1],
        episodes=3000,
        checkpoints=3,
        env="FrozenLake-v1",
    )
    table = ex.run_experiment(config, tmp_path, workers=2, progress=False)
    assert len(table) == 3 * 2 * 2 * 3
    assert set(table["label"]) == {
        f"{a}(alpha={x}, gamma=0.95, epsilon=0.5)"
        for a in ("sarsa", "q_learning", "expected_sarsa")
        for x in (0.1, 0.5)
    }
    env = fastgym.make("FrozenLake-v1")
    best = dp.value_iteration(env, gamma=0.95)
    assert (table["optimal_return"] == best.start_value).all()
    assert np.isfinite(table["greedy_return"]).all()  # discounted: every policy has a value
    assert (table["greedy_return"] <= best.start_value + 1e-9).all()
    assert table["online_return"].between(0, 1).all() and table["agreement"].between(0, 1).all()
    # the same numbers as the library, the greedy policy evaluated with the run's discount
    result = td.expected_sarsa(fastgym.make("FrozenLake-v1"), 3000, alpha=0.5, gamma=0.95, epsilon=0.5, seed=1)
    curve = table[(table["label"] == "expected_sarsa(alpha=0.5, gamma=0.95, epsilon=0.5)") & (table["seed"] == 1)]
    # chunks of 30 episodes: the checkpoints land on the first boundary at or after 1000, 2000
    assert list(curve["episodes"]) == [1020, 2010, 3000]
    row = curve.iloc[-1]
    assert row["greedy_return"] == pytest.approx(
        dp.policy_evaluation(env, result.greedy_policy(), gamma=0.95).start_value, abs=1e-9
    )
    # the agent acts in the 10 states that are neither holes nor the goal
    acting = [s for s in range(16) if s not in (5, 7, 11, 12, 15)]
    assert row["agreement"] == best.agreement(result.greedy_policy(), acting)
    assert row["online_return"] == pytest.approx(result.returns[2010:].mean(), abs=1e-12)


@pytest.mark.parametrize("env_id", ["FrozenLake8x8-v1", "Taxi-v4"])
def test_td_on_the_other_tabular_envs(env_id, tmp_path):
    config = ex.ExperimentConfig(
        algorithms=["q_learning"], params={"alpha": [0.5]}, seeds=[0], episodes=2000, checkpoints=2, env=env_id
    )
    table = ex.run_experiment(config, tmp_path, workers=0, progress=False)
    assert len(table) == 2 and table["agreement"].between(0, 1).all()
    assert (table["optimal_return"] == dp.value_iteration(fastgym.make(env_id)).start_value).all()


def test_greedy_return_of_a_policy_that_never_ends():
    # always "up" (action 0): CliffWalking's agent pushes into the top wall for ever at -1 a step;
    # FrozenLake's always "left" stays in the corner earning nothing: a finite value, 0
    judge = ex._TabularJudge(fastgym.make("CliffWalking-v1"), 0.01, 1.0)
    assert judge.greedy_return(np.zeros(48, dtype=np.int64)) == -np.inf
    assert judge.greedy_return(dp.value_iteration(fastgym.make("CliffWalking-v1")).policy) == -13
    lake = ex._TabularJudge(fastgym.make("FrozenLake-v1"), 0.01, 1.0)
    assert lake.greedy_return(np.zeros(16, dtype=np.int64)) == 0.0
    taxi = ex._TabularJudge(fastgym.make("Taxi-v4"), 0.01, 1.0)
    assert taxi.greedy_return(np.zeros(500, dtype=np.int64)) == -np.inf
    # discounted, every policy has its value from dp
    cliff95 = ex._TabularJudge(fastgym.make("CliffWalking-v1"), 0.01, 0.95)
    assert cliff95.greedy_return(np.zeros(48, dtype=np.int64)) == pytest.approx(-1 / (1 - 0.95), rel=1e-6)


def test_monte_carlo_algorithms_stay_on_blackjack():
    with pytest.raises(ValueError, match="constant_alpha run on Blackjack-v1 only, not CliffWalking-v1"):
        ex.ExperimentConfig(algorithms=["constant_alpha", "q_learning"], env="CliffWalking-v1")
    assert {"sarsa", "q_learning", "expected_sarsa"} <= set(ex.available_algorithms())


@pytest.mark.slow
def test_command_line_td(tmp_path, capsys):
    from fastgym import cli

    out = tmp_path / "cliff"
    args = [
        "experiment",
        "--env",
        "CliffWalking-v1",
        "--algorithms",
        "sarsa,q_learning",
        "--alpha",
        "0.5",
        "--epsilon",
        "0.1",
        "--seeds",
        "0-4",
        "--episodes",
        "500",
        "--checkpoints",
        "10",
        "--out",
        str(out),
        "--no-progress",
        "--workers",
        "2",
    ]
    env = {**os.environ, "MPLBACKEND": "Agg"}
    first = subprocess.run(
        [sys.executable, "-m", "fastgym", *args], capture_output=True, text=True, timeout=600, env=env
    )
    assert first.returncode == 0, first.stderr
    assert "10 runs (0 already done)" in first.stdout and "on CliffWalking-v1" in first.stdout
    assert "q_learning(alpha=0.5, epsilon=0.1)" in first.stdout and "online_return" in first.stdout
    assert "-13.00000" in first.stdout  # the exact optimum
    table = pd.read_csv(out / "results.csv")
    assert len(table) == 2 * 5 * 10 and list(table.columns)[-len(COLUMNS_AFTER_PARAMS) :] == COLUMNS_AFTER_PARAMS
    for name in ("agreement.png", "value_rmse.png", "greedy_return.png"):
        assert (out / name).stat().st_size > 0
    assert cli.main(args + ["--resume", "--no-plots"]) == 0
    assert "10 runs (10 already done)" in capsys.readouterr().out

    # env keywords; Blackjack's rules and the Monte Carlo algorithms are refused elsewhere
    assert (
        cli.main(
            [
                "experiment",
                "--env",
                "FrozenLake-v1",
                "--env-arg",
                "is_slippery=false",
                "--algorithms",
                "q_learning",
                "--epsilon",
                "0.5",
                "--seeds",
                "0",
                "--episodes",
                "300",
                "--checkpoints",
                "2",
                "--out",
                str(tmp_path / "lake"),
                "--no-progress",
                "--no-plots",
                "--workers",
                "0",
            ]
        )
        == 0
    )
    assert json.loads((tmp_path / "lake" / "config.json").read_text())["config"]["env_kwargs"] == {"is_slippery": False}
    assert pd.read_csv(tmp_path / "lake" / "results.csv")["optimal_return"].eq(1.0).all()
    capsys.readouterr()
    assert (
        cli.main(
            [
                "experiment",
                "--env",
                "Taxi-v4",
                "--algorithms",
                "sarsa",
                "--rules",
                "natural",
                "--out",
                str(tmp_path / "x"),
            ]
        )
        == 2
    )
    assert "--rules are Blackjack's" in capsys.readouterr().err
    assert cli.main(["experiment", "--env", "Taxi-v4", "--out", str(tmp_path / "y")]) == 2
    assert "constant_alpha run on Blackjack-v1 only" in capsys.readouterr().err
    assert (
        cli.main(["experiment", "--env", "MountainCar-v0", "--algorithms", "sarsa", "--out", str(tmp_path / "z")]) == 2
    )
    assert "has no P" in capsys.readouterr().err and not (tmp_path / "z").exists()
    assert cli.main(["experiment", "--env", "Nope-v0", "--algorithms", "sarsa", "--out", str(tmp_path / "z")]) == 2
    assert "no environment 'Nope-v0'" in capsys.readouterr().err


# ------------------------------------------------------------------------------ what a newcomer trips on


def _band_edges(collection):
    vertices = np.concatenate([path.vertices for path in collection.get_paths()])
    return vertices[:, 1].min(), vertices[:, 1].max()


def test_plot_bands_are_labelled_and_cut_to_what_is_possible():
    import matplotlib

    matplotlib.use("Agg")
    # Two seeds far apart near the top: the t-interval of their mean runs far past 1 (and 0).
    rows = []
    for seed, agreement in ((0, 0.999), (1, 0.2)):
        for episodes in (100, 200):
            rows.append(
                {
                    "algorithm": "a",
                    "label": "a",
                    "seed": seed,
                    "episodes": episodes,
                    "wall_time": 0.01 * seed,
                    "agreement": agreement,
                    "value_rmse": 0.001 + agreement / 10,
                    "greedy_return": -0.05 + agreement / 20,
                    "optimal_return": -0.04,
                }
            )
    table = pd.DataFrame(rows)
    for metric, low, high in (("agreement", 0, 1), ("value_rmse", 0, None), ("greedy_return", None, -0.04)):
        ax = ex.plot_experiment(table, metric=metric).axes[0]
        (collection,) = ax.collections
        bottom, top = _band_edges(collection)
        assert low is None or bottom == pytest.approx(low)  # cut, where the t-interval went below
        assert high is None or top == pytest.approx(high)
        texts = [t.get_text() for t in ax.get_legend().get_texts()]
        assert texts[-1].startswith("95% CI of the mean over 2 seeds (Student's t), cut ")
    unclipped = fastgym.plot.plot_learning_curve([1, 2], [[0.999, 0.999], [0.2, 0.2]], band="ci").axes[0]
    assert _band_edges(unclipped.collections[0])[1] > 1  # without clip the interval is what it is
    assert [t.get_text() for t in unclipped.get_legend().get_texts()] == ["95% CI of the mean (Student's t, 2 runs)"]


def test_every_algorithm_is_recorded_at_the_same_checkpoints(tmp_path):
    if not ex.ALGORITHMS["exploring_starts"].available:
        pytest.skip("exploring_starts is not in this build")
    config = small(
        algorithms=["constant_alpha", "exploring_starts"], params={}, seeds=[0], episodes=30_000,
        checkpoints=7, spacing="log",
    )  # fmt: skip
    targets = config.checkpoint_episodes()
    chunk = ex.chunk_size(30_000)
    assert targets[-1] == 30_000 and all(t < chunk or t % chunk == 0 or t == 30_000 for t in targets)
    table = ex.run_experiment(config, tmp_path, workers=0, progress=False)
    by_algorithm = {name: list(group["episodes"]) for name, group in table.groupby("algorithm")}
    assert by_algorithm["constant_alpha"] == by_algorithm["exploring_starts"] == targets
    # A checkpoint between chunk boundaries is recorded by a run afresh, at exactly that count.
    alpha_rows = table[table["algorithm"] == "constant_alpha"]
    q_at = dict(zip(alpha_rows["episodes"], alpha_rows["value_rmse"]))
    Q = mc.every_visit_mc_control(
        fastgym.make("Blackjack-v1"), targets[1], seed=0, **ex.ALGORITHMS["constant_alpha"].params
    )
    assert dp.optimal(fastgym.make("Blackjack-v1")).value_error(Q.state_values()).rmse == pytest.approx(
        q_at[targets[1]]
    )


def test_a_mistyped_env_gets_the_nearest_id_not_blame_for_the_algorithm(tmp_path, capsys):
    from fastgym import cli
    from fastgym.error import UnknownEnv

    with pytest.raises(UnknownEnv, match="Did you mean 'FrozenLake-v1'"):
        ex.ExperimentConfig(env="FrozenLak-v1")
    assert cli.main(["experiment", "--env", "FrozenLak-v1", "--out", str(tmp_path / "x"), "--no-progress"]) == 2
    err = capsys.readouterr().err
    assert "FrozenLake-v1" in err and "Blackjack-v1 only" not in err
    assert not (tmp_path / "x").exists()


def test_bad_values_are_refused_before_anything_is_written(tmp_path, capsys):
    from fastgym import cli

    out = tmp_path / "bad"
    base = ["experiment", "--seeds", "0", "--episodes", "2000", "--checkpoints", "2", "--out", str(out)]
    base += ["--no-progress", "--no-plots", "--workers", "0"]
    for bad in ("0.1,abc", "0.1,2"):
        assert cli.main([*base, "--alpha", bad]) == 2
        err = capsys.readouterr().err
        assert "constant_alpha(" in err and "alpha" in err
        assert not (out / "config.json").exists() and not (out / "units").exists()
    assert cli.main([*base, "--alpha", "0.1,0.05"]) == 0  # the corrected run is not refused
    assert "2 runs (0 already done)" in capsys.readouterr().out
    # the same on a tabular env, where a one-step episode checks the TD algorithms' arguments
    lake = tmp_path / "lake"
    args = ["experiment", "--env", "FrozenLake-v1", "--algorithms", "q_learning", "--epsilon", "0.1,-1"]
    args += ["--seeds", "0", "--episodes", "200", "--checkpoints", "2", "--out", str(lake), "--no-progress"]
    assert cli.main([*args, "--no-plots", "--workers", "0"]) == 2
    assert "q_learning(" in capsys.readouterr().err and not lake.exists()


def test_without_pandas_the_extra_to_install_is_named(tmp_path):
    """A real run of the command in a Python where pandas cannot be imported."""
    script = (
        "import sys\n"
        "sys.modules['pandas'] = None  # import pandas now raises ImportError, as if not installed\n"
        "from fastgym.cli import main\n"
        f"sys.exit(main(['experiment', '--episodes', '100', '--out', {str(tmp_path / 'x')!r}, '--no-progress']))\n"
    )
    out = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=600)
    assert out.returncode == 2, out.stderr
    assert 'pip install "fastgym[experiments]"' in out.stderr and "Traceback" not in out.stderr
    assert not (tmp_path / "x").exists()
