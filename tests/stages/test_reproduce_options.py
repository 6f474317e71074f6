"""`dualarm reproduce --jobs/--scheduler`: handed to every step that runs work items; the
run's wall times in ``<results>/timings.json``."""

from __future__ import annotations

import json
from pathlib import Path

from dualarm_cli.stages import reproduce as reproduce_stage


def test_jobs_and_scheduler_reach_every_distributed_step(tmp_path, monkeypatch):
    calls: list[tuple[str, dict]] = []

    def runner(stage):
        def run(path, overrides, out, quiet, **kwargs):
            calls.append((stage, kwargs))
            return {}

        return run

    monkeypatch.setattr(reproduce_stage, "_stage_runner", runner)
    results = tmp_path / "r"
    done = reproduce_stage.reproduce(
        results, "ci", quiet=True, jobs=3, scheduler="tcp://127.0.0.1:1"
    )
    stages = [stage for stage, _ in calls]
    assert stages == ["plan", "optimize", "optimize", "sweep", "control", "transport", "transport"]
    for stage, kwargs in calls:
        expected = {} if stage == "plan" else {"jobs": 3, "scheduler": "tcp://127.0.0.1:1"}
        assert kwargs == expected, stage
    timings = json.loads((results / "timings.json").read_text())
    assert timings["profile"] == "ci"
    assert list(timings["steps_wall_s"]) == [
        "plan",
        "table1",
        "table2",
        "readings",
        "control",
        "transport",
        "fastest",
    ]
    assert timings["total_wall_s"] >= sum(timings["steps_wall_s"].values())
    assert done["total_wall_s"] == timings["total_wall_s"]
    assert Path(done["report"]).is_file()
