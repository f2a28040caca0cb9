"""fastgym.experiment on Ray: a real Ray head on 127.0.0.1 with two worker CPUs, started by
the test itself; the same table as the local backend, a worker killed mid-run, a driver
killed mid-experiment and resumed, and resuming across backends."""

import importlib.util
import json
import os
import secrets
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
from pathlib import Path

import pytest

pd = pytest.importorskip("pandas")
# Whether Ray is installed, without importing it (a second of start-up on each pytest worker,
# which collects every module but runs this one on one worker only): the fixtures import it.
if importlib.util.find_spec("ray") is None:
    pytest.skip("the ray package is missing (pip install 'fastgym[experiments-ray]')", allow_module_level=True)

from test_experiment import COLUMNS_AFTER_PARAMS  # noqa: E402

from fastgym import experiment as ex  # noqa: E402

pytestmark = pytest.mark.slow

#: The columns that are a function of the configuration and the seed (all but the wall time).
DETERMINISTIC = ["algorithm", "label", "alpha", *[c for c in COLUMNS_AFTER_PARAMS if c != "wall_time"]]
RAY = str(Path(sys.executable).with_name("ray"))


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def cluster():
    """A Ray head on the loopback address with two CPUs, with a token of its own (Ray's token
    authentication; the driver and the CLI's subprocesses read it from the environment);
    stopped after the module."""
    import ray

    saved = os.environ.get("RAY_AUTH_TOKEN")
    os.environ["RAY_AUTH_TOKEN"] = secrets.token_hex(32)
    port = _free_port()
    temp = tempfile.mkdtemp(prefix="fgray-", dir="/tmp")  # short: Ray's socket paths have a length limit
    start = [
        RAY,
        "start",
        "--head",
        "--node-ip-address=127.0.0.1",
        f"--port={port}",
        "--num-cpus=2",
        "--include-dashboard=false",
        "--disable-usage-stats",
        f"--temp-dir={temp}",
    ]
    started = subprocess.run(start, timeout=300, capture_output=True, text=True)
    assert started.returncode == 0, started.stdout + started.stderr
    try:
        yield f"127.0.0.1:{port}"
    finally:
        if ray.is_initialized():
            ray.shutdown()
        subprocess.run([RAY, "stop", "--force"], timeout=120, capture_output=True)
        if saved is None:
            del os.environ["RAY_AUTH_TOKEN"]
        else:
            os.environ["RAY_AUTH_TOKEN"] = saved


@pytest.fixture(scope="module")
def driver(cluster):
    """This process joined to ``cluster`` once for the module's in-process runs: one Ray job,
    whose worker processes, started once, run the tasks of every run, where each
    ``run_experiment`` call would otherwise join the cluster, start its own workers and leave
    again (``ray.init`` inside ``run_experiment`` is the CLI test's, whose runs join on their
    own). Yields the cluster's address."""
    import ray

    ray.init(address=cluster, log_to_driver=False)
    try:
        yield cluster
    finally:
        ray.shutdown()


def grid(**kw):
    base = dict(
        algorithms=["constant_alpha"], params={"alpha": [0.02, 0.005]}, seeds=[0, 1, 2], episodes=20_000, checkpoints=3
    )
    base.update(kw)
    return ex.ExperimentConfig(**base)


def rows(table):
    return table[DETERMINISTIC].sort_values(["label", "seed", "episodes"]).reset_index(drop=True)


def test_ray_gives_the_local_table_and_resumes_across_backends(driver, tmp_path):
    config = grid()
    local = ex.run_experiment(config, tmp_path / "local", workers=0, progress=False)
    on_ray = ex.run_experiment(config, tmp_path / "ray", backend="ray", address=driver, progress=False)
    pd.testing.assert_frame_equal(rows(on_ray), rows(local))
    assert sorted(on_ray.attrs["ran"]) == sorted(u.key for u in config.units())
    # the unit files are the same, value for value, whichever backend wrote them
    for unit in config.units():
        a = pd.read_csv(tmp_path / "local" / "units" / f"{unit.key}.csv").drop(columns="wall_time")
        b = pd.read_csv(tmp_path / "ray" / "units" / f"{unit.key}.csv").drop(columns="wall_time")
        pd.testing.assert_frame_equal(a, b)

    # a grid begun locally and grown on Ray runs only the new units, in one task each
    bigger = grid(seeds=[0, 1, 2, 3])
    resumed = ex.run_experiment(
        bigger, tmp_path / "local", backend="ray", address=driver, batch=1, resume=True, progress=False
    )
    new = {u.key for u in bigger.units()} - {u.key for u in config.units()}
    assert set(resumed.attrs["ran"]) == new and len(new) == 2
    fresh = ex.run_experiment(bigger, tmp_path / "fresh", workers=0, progress=False)
    pd.testing.assert_frame_equal(rows(resumed), rows(fresh))


def _kill_first_task(name: str, killed: list[int], stop: threading.Event) -> None:
    """Kills (SIGKILL) the first Ray worker process seen running task ``name``."""
    while not stop.is_set():
        out = subprocess.run(["pgrep", "-f", f"ray::{name}"], capture_output=True, text=True).stdout.split()
        if out:
            pid = int(out[0])
            os.kill(pid, signal.SIGKILL)
            killed.append(pid)
            return
        time.sleep(0.05)


def test_a_worker_killed_mid_run_is_retried_and_no_row_is_lost_or_doubled(driver, tmp_path):
    config = grid(episodes=1_000_000, checkpoints=2, seeds=[0, 1])
    killed: list[int] = []
    stop = threading.Event()
    killer = threading.Thread(target=_kill_first_task, args=("_run_batch", killed, stop), daemon=True)
    killer.start()
    try:
        table = ex.run_experiment(config, tmp_path / "ray", backend="ray", address=driver, batch=1, progress=False)
    finally:
        stop.set()
        killer.join(5)
    assert killed, "no Ray worker was seen running a task"
    local = ex.run_experiment(config, tmp_path / "local", workers=0, progress=False)
    assert len(table) == len(local) == len(config.units()) * 2
    assert not table.duplicated(["label", "seed", "episodes"]).any()
    pd.testing.assert_frame_equal(rows(table), rows(local))


def _cli(out: Path, cluster: str, *extra: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "fastgym",
        "experiment",
        "--algorithms",
        "constant_alpha",
        "--alpha",
        "0.02,0.005",
        "--seeds",
        "0-2",
        "--episodes",
        "600000",
        "--checkpoints",
        "2",
        "--backend",
        "ray",
        "--address",
        cluster,
        "--batch",
        "1",
        "--no-plots",
        "--no-progress",
        "--out",
        str(out),
        *extra,
    ]


def test_a_driver_killed_mid_experiment_resumes_running_only_the_missing_units(cluster, tmp_path):
    out = tmp_path / "exp"
    driver = subprocess.Popen(_cli(out, cluster), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        deadline = time.monotonic() + 300
        while not any((out / "units").glob("*.csv")) and driver.poll() is None and time.monotonic() < deadline:
            time.sleep(0.02)
        driver.send_signal(signal.SIGKILL)
    finally:
        driver.wait(60)
    before = {p.stem: p.stat().st_mtime_ns for p in (out / "units").glob("*.csv")}
    config = ex.ExperimentConfig.from_json(json.loads((out / "config.json").read_text())["config"])
    all_units = {u.key for u in config.units()}
    assert before and set(before) != all_units, "the driver was not killed mid-experiment"

    resumed = subprocess.run(_cli(out, cluster, "--resume"), capture_output=True, text=True, timeout=600)
    assert resumed.returncode == 0, resumed.stderr
    assert f"({len(before)} already done)" in resumed.stdout
    after = {p.stem: p.stat().st_mtime_ns for p in (out / "units").glob("*.csv")}
    assert set(after) == all_units
    assert {k: after[k] for k in before} == before  # the finished units were not run again
    local = ex.run_experiment(config, tmp_path / "local", workers=0, progress=False)
    pd.testing.assert_frame_equal(rows(ex.load_results(out, config)), rows(local))


def test_bad_backend_arguments_are_refused(tmp_path):
    with pytest.raises(ValueError, match="backend must be 'local' or 'ray'"):
        ex.run_experiment(grid(), tmp_path / "a", backend="spark", progress=False)
    with pytest.raises(ValueError, match="address and batch are for backend='ray'"):
        ex.run_experiment(grid(), tmp_path / "b", address="127.0.0.1:1", progress=False)
    with pytest.raises(ValueError, match="positive number of runs per Ray task"):
        ex._batches([], 2, 0)
