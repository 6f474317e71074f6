"""Run folders: atomic publication, nothing half-written, failed simulations keep their log."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from dualarm_cli.config import PlanStageConfig
from dualarm_cli.errors import IKError, SimulationError
from dualarm_cli.io import atomic_write_text, git_revision, open_run


def test_successful_run_publishes_everything(tmp_path):
    out = tmp_path / "plan"
    with open_run(out, "plan", PlanStageConfig(), seed=3) as run:
        run.write_table("t", pd.DataFrame({"a": [1.0, 2.0]}))
        run.write_json("summary.json", {"x": 1})
        assert not out.exists()  # nothing visible before the end
    names = {p.name for p in out.iterdir()}
    assert {"t.csv", "t.md", "summary.json", "config.yaml", "manifest.json"} <= names
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "ok" and manifest["seed"] == 3 and manifest["stage"] == "plan"
    assert manifest["config"]["planner"]["n_steps"] == 50
    assert {"numpy", "mujoco", "pin"} <= set(manifest["versions"])
    assert manifest["wall_time_s"] >= 0 and manifest["git_revision"]
    assert not list(tmp_path.glob(".*tmp*"))


def test_failed_run_leaves_previous_results_untouched(tmp_path):
    out = tmp_path / "plan"
    with open_run(out, "plan", PlanStageConfig(), seed=0) as run:
        run.write_json("summary.json", {"version": 1})
    with pytest.raises(IKError), open_run(out, "plan", PlanStageConfig(), seed=0) as run:
        run.write_json("summary.json", {"version": 2})
        raise IKError("unreachable")
    assert json.loads((out / "summary.json").read_text()) == {"version": 1}
    assert not list(tmp_path.glob(".*tmp*"))


def test_simulation_failure_keeps_partial_log_beside_the_good_results(tmp_path):
    out = tmp_path / "control"
    with open_run(out, "control", PlanStageConfig(), 0) as run:
        run.write_json("summary.json", {"good": True})
    for attempt in (1, 2):  # a second failure replaces the first failed folder
        with (
            pytest.raises(SimulationError) as exc,
            open_run(out, "control", PlanStageConfig(), 0) as run,
        ):
            run.write_table("timeseries", pd.DataFrame({"t": [0.0, attempt]}), markdown=False)
            raise SimulationError(f"NaN state at t = 0.002 s, joint 7 ({attempt})", time_s=0.002)
    failed = tmp_path / "control.failed"
    assert exc.value.log_path == str(failed)
    manifest = json.loads((failed / "manifest.json").read_text())
    assert manifest["status"] == "failed" and "joint 7 (2)" in manifest["error"]
    assert pd.read_csv(failed / "timeseries.csv")["t"].tolist() == [0.0, 2.0]
    assert json.loads((out / "summary.json").read_text()) == {"good": True}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["control", "control.failed"]


def test_atomic_write_text_replaces(tmp_path):
    p = tmp_path / "a" / "f.txt"
    atomic_write_text(p, "one")
    atomic_write_text(p, "two")
    assert p.read_text() == "two" and len(list(p.parent.iterdir())) == 1


def test_git_revision_is_a_sha_or_unknown():
    rev = git_revision()
    assert rev == "unknown" or len(rev.split("+")[0]) == 40
