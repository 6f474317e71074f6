"""`dualarm plan` end to end through typer's runner, and the CLI's error contract."""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from dualarm_cli.cli import app

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()


@pytest.fixture(scope="module")
def plan_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("r") / "plan"
    res = runner.invoke(
        app, ["plan", "--config", str(ROOT / "experiments/plan.yaml"), "--out", str(out), "--quiet"]
    )
    return res, out


def test_plan_writes_outputs_and_meets_tolerances(plan_run):
    res, out = plan_run
    assert res.exit_code == 0, res.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["max_ik_residual"] <= 1e-10
    assert summary["max_relative_pose_error"] <= 1e-9
    assert 0 < summary["max_differential_error"] < 1e-3
    wp = pd.read_csv(out / "waypoints.csv")
    assert list(wp.columns) == ["arm", "index"] + [f"q{i}" for i in range(1, 8)]
    assert (wp.groupby("arm").size() == 51).all()
    diff = pd.read_csv(out / "differential_vs_exact.csv")
    assert len(diff) == 51 and (diff["twist_residual_exact"] < 1e-10).all()
    for name in (
        "figure_7d.png",
        "figure_7d.pdf",
        "manifest.json",
        "config.yaml",
        "differential_vs_exact.md",
        "motion.csv",
    ):
        assert (out / name).stat().st_size > 0


def test_help_lists_all_stages():
    res = runner.invoke(app, ["--help"])
    for stage in ("plan", "optimize", "control", "transport"):
        assert stage in res.output


def _fails_cleanly(args, match, tmp_path):
    out = tmp_path / "out"
    res = runner.invoke(app, [*args, "--out", str(out), "--quiet"])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and match in lines[0], res.output
    assert "Traceback" not in res.output
    assert not out.exists()


def test_unreachable_lift_fails_with_waypoint_and_residual(tmp_path):
    _fails_cleanly(
        [
            "plan",
            "-c",
            str(ROOT / "experiments/plan.yaml"),
            "--set",
            "planner.displacement_m=[0, 0, 1.5]",
        ],
        "inverse kinematics failed at waypoint",
        tmp_path,
    )


def test_bad_override_fails_in_one_line(tmp_path):
    _fails_cleanly(
        ["plan", "-c", str(ROOT / "experiments/plan.yaml"), "--set", "planner.n_steps=2"],
        "--set planner.n_steps=2: planner.n_steps",
        tmp_path,
    )


def test_missing_config_fails_in_one_line(tmp_path):
    _fails_cleanly(["plan", "-c", str(tmp_path / "missing.yaml")], "file not found", tmp_path)


def test_bad_yaml_fails_in_one_line(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("planner: {n_steps: [\n")
    _fails_cleanly(["plan", "-c", str(bad)], "YAML syntax error", tmp_path)
