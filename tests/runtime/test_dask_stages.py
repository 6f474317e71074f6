"""`control` and `transport` on a real Dask cluster equal the single-process run.

A ``dask scheduler`` and a ``dask worker`` are started here as subprocesses on
127.0.0.1 (the worker with this checkout on its ``PYTHONPATH``, so it imports the same
code), and each stage's tables are compared with a ``--jobs 1`` run: the control
stage's nominal runs and robustness cases, and the transport stage's lifts, are then
computed on the worker, as the scheduler's task counts show.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.tolerances import is_timing_column

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
STARTUP_S = 60.0
WORKER = ["--nworkers", "1", "--nthreads", "1", "--no-dashboard"]
QUIET = ["--quiet", "--no-cache"]
#: A short control experiment: 1 s of every run, the robustness cases (one payload, the
#: step inside the run) of the proposed law only.
CONTROL = [
    "--set",
    "simulation.duration_s=1",
    "--set",
    "robustness.runs=[blf]",
    "--set",
    "robustness.payload.masses_kg=[5]",
    "--set",
    "robustness.disturbance.step_time_s=0.5",
]
#: A short lift: the CI reference's fastest intervals (the gradient optimizer's), a short
#: hold after, no frames.
TRANSPORT = [
    "--set",
    f"motion.intervals_csv={ROOT}/results/reference/optimize/table2/gradient_intervals.csv",
    "--set",
    "motion.hold_after_s=0.2",
    "--set",
    "motion.trial_intervals_csv=null",
    "--set",
    "render.enabled=false",
]


def _dask() -> list[str]:
    exe = Path(sys.executable).with_name("dask")
    if not exe.exists():
        pytest.skip("the dask command is not installed")
    return [str(exe)]


@contextmanager
def dask_cluster(tmp_path: Path) -> Iterator[tuple[str, Path]]:
    """(address, worker log) of a scheduler and one single-threaded worker on localhost."""
    dask = _dask()
    pytest.importorskip("dask.distributed")
    file, log = tmp_path / "scheduler.json", tmp_path / "worker.log"
    env = {**os.environ, "PYTHONPATH": str(ROOT), "DASK_DISTRIBUTED__LOGGING__DISTRIBUTED": "info"}
    common = ["--scheduler-file", str(file)]
    procs = [
        subprocess.Popen(
            [*dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard", *common],
            env=env,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
    ]
    try:
        deadline = time.monotonic() + STARTUP_S
        while not file.exists():
            assert time.monotonic() < deadline, "no scheduler file"
            time.sleep(0.2)
        with log.open("w") as sink:
            procs.append(
                subprocess.Popen(
                    [*dask, "worker", *WORKER, "--host", "127.0.0.1", *common],
                    env=env,
                    stdout=sink,
                    stderr=subprocess.STDOUT,
                )
            )
        from dask.distributed import Client

        with Client(scheduler_file=str(file), timeout=STARTUP_S) as client:
            client.wait_for_workers(1, timeout=STARTUP_S)
            address = client.scheduler.address
        yield address, log
    finally:
        for proc in reversed(procs):
            proc.terminate()
        for proc in reversed(procs):
            try:
                proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                proc.kill()


def _tasks_run_on(address: str) -> dict[str, int]:
    """Tasks the scheduler has seen, by prefix (the function's name): how many."""
    from dask.distributed import Client

    def count(dask_scheduler) -> dict[str, int]:
        return {
            name: sum(prefix.state_counts.values())
            for name, prefix in dask_scheduler.task_prefixes.items()
        }

    with Client(address, timeout=STARTUP_S) as client:
        return client.run_on_scheduler(count)


def _run(stage: str, out: Path, *extra: str) -> None:
    res = runner.invoke(
        app,
        [
            stage,
            "--config",
            str(ROOT / f"experiments/{stage}.yaml"),
            "--out",
            str(out),
            *QUIET,
            *extra,
        ],
    )
    assert res.exit_code == 0, res.output


def _same_tables(a: Path, b: Path, names: list[str]) -> None:
    for name in names:
        left, right = pd.read_csv(a / name), pd.read_csv(b / name)
        keep = [c for c in left.columns if not is_timing_column(c)]
        assert len(left) > 0, name
        pd.testing.assert_frame_equal(left[keep], right[keep], obj=name)


@pytest.mark.slow
def test_control_and_transport_on_a_dask_cluster_equal_one_process(tmp_path, draft_figures):
    with dask_cluster(tmp_path) as (address, _):
        _run("control", tmp_path / "dask_control", *CONTROL, "--scheduler", address)
        _run("transport", tmp_path / "dask_transport", *TRANSPORT, "--scheduler", address)
        ran = _tasks_run_on(address)
    # every control item and every lift went through the scheduler to the worker
    assert ran.get("call_with", 0) >= 2, ran  # dask drops the leading underscore
    _run("control", tmp_path / "local_control", *CONTROL, "--jobs", "1")
    _run("transport", tmp_path / "local_transport", *TRANSPORT, "--jobs", "1")
    _same_tables(
        tmp_path / "local_control",
        tmp_path / "dask_control",
        ["tracking.csv", "robustness.csv", "tracking_per_joint.csv"],
    )
    _same_tables(tmp_path / "local_transport", tmp_path / "dask_transport", ["transport.csv"])
    robustness = pd.read_csv(tmp_path / "dask_control" / "robustness.csv")
    assert set(robustness["case"]) == {"nominal", "disturbance", "payload_5kg", "sensor_noise"}


def test_a_malformed_scheduler_address_is_refused_before_any_work(tmp_path):
    for stage in ("control", "transport"):
        res = runner.invoke(
            app, [stage, "--out", str(tmp_path / stage), "--scheduler", "localhost:8786"]
        )
        assert res.exit_code == 2, res.output
        assert "expected an address like tcp://HOST:PORT" in res.output
        assert not (tmp_path / stage).exists()
    res = runner.invoke(app, ["reproduce", "--results", str(tmp_path / "r"), "--scheduler", "8786"])
    assert res.exit_code == 2 and "tcp://HOST:PORT" in res.output, res.output
    assert not (tmp_path / "r").exists()
