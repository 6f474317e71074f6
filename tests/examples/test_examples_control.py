"""Examples (c) ``dualarm_cli/examples/my_controller.py`` and (d) ``master_trajectory.py``
run as a user runs them (typer's runner, small settings)."""

from __future__ import annotations

import importlib
import json
from pathlib import Path

import pandas as pd
import pytest
from output_support import check_output
from typer.testing import CliRunner

from dualarm_cli.cli import app

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()


def _sets(items):
    return [arg for item in items for arg in ("--set", item)]


@pytest.fixture
def at_root(monkeypatch):
    """The YAML names the checkout's configs/ by relative paths: run from its root."""
    monkeypatch.chdir(ROOT)


def test_c_my_controller_is_in_the_control_tables_and_figures(tmp_path, at_root, draft_figures):
    """The plug-in's rows, and its error figure saved (drafted: built from its run, not
    drawn; the control stage's figure test draws them)."""
    out = tmp_path / "control"
    res = runner.invoke(
        app,
        [
            "control",
            "--config",
            "examples/my_controller.yaml",
            "--out",
            str(out),
            "--quiet",
            "--no-cache",
            *_sets(
                [
                    "simulation.duration_s=1",
                    "robustness.disturbance.step_time_s=0.5",
                    "robustness.payload.masses_kg=[5.0]",
                ]
            ),
        ],
    )
    assert res.exit_code == 0, res.output
    tracking = pd.read_csv(out / "tracking.csv").set_index("run")
    assert tracking.loc["ff_pd", "status"] == "ok"
    assert tracking.loc["ff_pd", "label"] == "my PD + velocity feed-forward"
    robust = pd.read_csv(out / "robustness.csv")
    assert set(robust[robust.run == "ff_pd"].case) == {
        "nominal",
        "disturbance",
        "payload_5kg",
        "sensor_noise",
    }
    check_output(out / "figure_errors_ff_pd.png", drafted=True)
    # The feed-forward changes the law: its errors differ from the plain PD's.
    assert tracking.loc["ff_pd", "max_abs_e1_rad"] != tracking.loc["pd", "max_abs_e1_rad"]


def _example(name):
    return importlib.import_module(f"dualarm_cli.examples.{name}")


@pytest.mark.slow
def test_d_my_master_trajectory_runs_the_lift_with_a_plugged_in_controller(
    tmp_path, at_root, draft_figures
):
    """Checked by the summary and the table; the figures are drafted (figure_support.py)."""
    csv = tmp_path / "master.csv"
    _example("master_trajectory").write_master_csv(csv, duration_s=4.5)
    out = tmp_path / "transport"
    runs = (
        "runs=[{name: blf, controller: blf}, "
        "{name: ff_pd, controller: 'dualarm_cli.examples.my_controller:make', settings: {kv: 2.0}}]"
    )
    res = runner.invoke(
        app,
        [
            "transport",
            "--out",
            str(out),
            "--quiet",
            *_sets(
                [
                    f"motion.master_csv={csv}",
                    "motion.intervals_csv=null",
                    "motion.hold_before_s=0.5",
                    "motion.hold_after_s=0.5",
                    "box.settle_s=0.2",
                    "box.load_ramp_start_s=0.1",
                    "box.load_ramp_s=0.3",
                    "render.enabled=false",
                    "baseline_run=null",
                    runs,
                ]
            ),
        ],
    )
    assert res.exit_code == 0, res.output
    summary = json.loads((out / "summary.json").read_text())
    assert summary["intervals_source"].startswith(f"master_csv {csv}")
    assert summary["motion_end_s"] == pytest.approx(5.0) and "warnings" not in summary
    table = pd.read_csv(out / "transport.csv")
    assert set(table.run) == {"blf", "ff_pd"} and set(table[table.run == "ff_pd"].arm) == {
        "left",
        "right",
    }
    assert (table.status == "ok").all()
    # the box follows the master: its lift is close to the 0.3 m of the planned pose
    assert summary["proposed_box_height_change_m"] == pytest.approx(0.3, abs=0.02)
