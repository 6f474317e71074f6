"""`dualarm plan` end to end through typer's runner, and the CLI's error contract."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pandas as pd
import pytest
import typer
from output_support import check_output, check_outputs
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
    names = ("figure_7d.png", "figure_7d.pdf", "manifest.json", "config.yaml")
    check_outputs(out, (*names, "differential_vs_exact.md"))
    check_output(out / "motion.csv", columns=["arm", "method", "index", "t_s", "dq1", "ddq7"])


def _commands(typer_app: typer.Typer) -> list[str]:
    """The names of the commands and groups registered on ``typer_app``, in order."""
    names = [
        info.name or typer.main.get_command_name(info.callback.__name__)
        for info in typer_app.registered_commands
    ]
    return names + [
        info.name or info.typer_instance.info.name for info in typer_app.registered_groups
    ]


def _listed(help_text: str) -> list[str]:
    """The command names a help page lists: the first word of a row of its commands panel
    (rich) or of its indented ``Commands:`` block (plain click)."""
    return re.findall(r"^(?:│ | {2})([a-z][a-z-]*)  ", help_text, flags=re.MULTILINE)


def test_help_lists_every_registered_command_and_each_has_help():
    res = runner.invoke(app, ["--help"])
    assert res.exit_code == 0, res.output
    commands = _commands(app)
    assert {"plan", "optimize", "control", "transport", "config"} <= set(commands)
    assert _listed(res.output) == commands
    groups = {info.name: info.typer_instance for info in app.registered_groups}
    for name in commands:
        sub = runner.invoke(app, [name, "--help"])
        assert sub.exit_code == 0, f"dualarm {name} --help: {sub.output}"
        assert re.search(rf"Usage: \S+ {name} ", sub.output), sub.output
        if name in groups:  # a group's own commands: listed, each with its help page
            assert _listed(sub.output) == _commands(groups[name])
            for leaf in _commands(groups[name]):
                page = runner.invoke(app, [name, leaf, "--help"])
                assert page.exit_code == 0, f"dualarm {name} {leaf} --help: {page.output}"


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
