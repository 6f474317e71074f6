"""`dualarm transport` end to end (paper §6): outputs, the lift, failures, the slot layouts.

The short lift of both required laws runs once, in a fresh interpreter
(transport_support.py); the other runs go through typer's runner or the library.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from output_support import check_output
from PIL import Image
from transport_support import EXPERIMENT, SHORT, SHORT_LIFT_GROUP, sets
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.base import load_config
from dualarm_cli.config.transport import TransportStageConfig
from dualarm_cli.stages.transport.run import master_timing, prepare
from dualarm_cli.stages.transport.simulate import run_transport

pytest_plugins = ["transport_support"]

ROOT = Path(__file__).resolve().parents[3]
runner = CliRunner()


def _invoke(out: Path, *extra: str):
    return runner.invoke(
        app,
        [
            "transport",
            "--config",
            EXPERIMENT,
            "--out",
            str(out),
            "--quiet",
            *sets(SHORT),
            *sets(list(extra)),
        ],
    )


@SHORT_LIFT_GROUP
def test_writes_figures_9_10_the_table_the_animation_and_the_summary(short_lift):
    res, out = short_lift
    assert res.returncode == 0, res.stderr
    for name in (
        "figure_9.png",
        "figure_9.pdf",
        "figure_10.png",
        "figure_10.pdf",
        "figure_10_pd.png",
        "figure_10g.png",
        "figure_10g.pdf",
        "figure_load_transfer.png",
        "transport.csv",
        "transport.md",
        "claims.csv",
        "claims.md",
        "transport.gif",
        "summary.json",
        "config.yaml",
        "timeseries/blf.csv",
        "timeseries/blf_box.csv",
    ):
        check_output(out / name)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "ok" and manifest["seed"] == 0
    with Image.open(out / "transport.gif") as gif:
        assert gif.size == (160, 120) and gif.n_frames >= 5
    table = pd.read_csv(out / "transport.csv")
    assert list(zip(table["run"], table["arm"], strict=True)) == [
        ("blf", "left"),
        ("blf", "right"),
        ("pd", "left"),
        ("pd", "right"),
    ]
    for col in (
        "max_abs_e1_rad",
        "mean_abs_e1_rad",
        "max_abs_e2_rad_s",
        "mean_abs_e2_rad_s",
        "max_torque_rate_nm_s",
        "box_height_change_m",
        "box_max_tilt_deg",
        "box_max_internal_force_n",
        *(f"peak_tau_j{j}_nm" for j in range(1, 8)),
    ):
        assert table[col].notna().all(), col
    assert set(table["paper_max_abs_e1_rad"]) == {"< 0.004"}
    assert "paper (§6)" in (out / "transport.md").read_text()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["rendering"] == "ok" and summary["failures"] == []
    assert summary["intervals_source"].startswith("file ")


@SHORT_LIFT_GROUP
def test_the_box_is_lifted_0_3_m_and_the_grasp_holds(short_lift):
    _, out = short_lift
    summary = json.loads((out / "summary.json").read_text())
    for name in ("blf", "pd"):
        run = summary["runs"][name]
        assert run["status"] == "ok"
        assert run["box_height_change_m"] == pytest.approx(0.300, abs=0.005), name
        assert run["box_max_tilt_deg"] < 1.0, name
    box = pd.read_csv(out / "timeseries/blf_box.csv")
    # The grasp holds: the welds stretch by micrometres and the box moves with the flanges.
    assert box[["left_weld_gap_m", "right_weld_gap_m"]].to_numpy().max() < 1e-5
    assert box[["left_weld_twist_deg", "right_weld_twist_deg"]].to_numpy().max() < 0.01
    flanges_z = (box["left_flange_z_m"] + box["right_flange_z_m"]) / 2
    np.testing.assert_allclose(box["box_z_m"] - flanges_z, -0.05, atol=1e-3)  # half height
    # The load transfer is real: the support carries the box first, nothing after the lift.
    assert box["support_force_n"].iloc[0] == pytest.approx(98.1, rel=0.01)
    assert box.loc[box["t_s"] > 1.2, "support_force_n"].max() == 0.0
    assert box["box_z_m"].iloc[-1] - box["box_z_m"].iloc[0] == pytest.approx(0.3, abs=0.005)


@pytest.mark.heavy
def test_without_gl_everything_but_the_frames_is_written_with_one_warning(tmp_path):
    out = tmp_path / "transport"
    args = [
        sys.executable,
        "-m",
        "dualarm_cli.cli",
        "transport",
        "--config",
        EXPERIMENT,
        "--out",
        str(out),
        "--quiet",
        *sets(SHORT),
        *sets(
            [
                "runs=[{name: blf, controller: blf}]",
                "baseline_run=null",
                "planner.slave_method=differential",
            ]
        ),
    ]
    env = {**os.environ, "MUJOCO_GL": "nonsense", "DUALARM_CACHE": "off"}
    res = subprocess.run(args, env=env, capture_output=True, text=True, timeout=300, cwd=ROOT)
    assert res.returncode == 0, res.stderr
    warnings = [line for line in res.stderr.splitlines() if "WARNING" in line]
    assert len(warnings) == 1, res.stderr
    assert "Figure 9 and transport.gif not written" in warnings[0] and "MUJOCO_GL" in warnings[0]
    for name in (
        "figure_10.png",
        "figure_10g.png",
        "transport.csv",
        "transport.md",
        "claims.csv",
        "summary.json",
        "manifest.json",
        "timeseries/blf.csv",
    ):
        check_output(out / name)
    assert not list(out.glob("figure_9*")) and not (out / "transport.gif").exists()
    summary = json.loads((out / "summary.json").read_text())
    assert "unavailable" in summary["rendering"] and summary["slave_method"] == "differential"
    assert summary["runs"]["blf"]["box_height_change_m"] == pytest.approx(0.3, abs=0.005)


def test_a_required_run_that_blows_up_exits_2_and_keeps_its_log(tmp_path, draft_figures):
    """The failed folder keeps the partial log, the table and Figure 10, built from the
    partial run and saved (drafted here; the short lift's test draws it). The run's
    controller returns NaN from t = 2 s on, so the failure is certain on any machine."""
    out = tmp_path / "transport"
    res = _invoke(
        out,
        "runs=[{name: blf, controller: blf}, "
        '{name: blowup, controller: "plugin_support:nan_from_2s"}]',
        "baseline_run=null",
        "render.enabled=false",
    )
    assert res.exit_code == 2, res.output
    text = res.output.replace("\n", "")
    expected = "error: required run 'blowup' blew up: blowup: controller returned a non-finite"
    assert f"{expected} torque" in text
    failed = out.with_name(out.name + ".failed")
    assert " arm joint " in text and f"log kept in {failed}" in text
    out = failed
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "failed"
    table = pd.read_csv(out / "transport.csv").set_index("run")
    assert set(table.loc["blowup", "status"]) == {"failed (nan)"}
    partial = pd.read_csv(out / "timeseries/blowup.csv")
    assert 1.9 < partial["t_s"].iloc[-1] < 2.0 + 1e-9
    check_output(out / "figure_10.png", drafted=True)


def _short_config(*extra: str) -> TransportStageConfig:
    return load_config(TransportStageConfig, EXPERIMENT, [*SHORT, *extra])


def test_both_arms_as_one_slot_give_the_same_run_as_one_slot_per_arm():
    short = [
        "motion.time_scale=0.15",
        "motion.hold_after_s=0.2",
        "runs=[{name: blf, controller: blf}, {name: pd, controller: pd}]",
    ]
    stacked = prepare(_short_config(*short))
    # The setup (plan, timing, both references, bounds) does not read simulation.stacked_arms,
    # which only picks the loop: the per-arm runs start from the same setup, with its config.
    per_arm = stacked._replace(cfg=_short_config(*short, "simulation.stacked_arms=false"))
    assert not per_arm.cfg.simulation.stacked_arms
    for name in ("blf", "pd"):
        run = next(r for r in stacked.cfg.runs if r.name == name)
        a, b = run_transport(stacked, run), run_transport(per_arm, run)
        assert a.completed and b.completed
        for side in ("left", "right"):
            np.testing.assert_allclose(a.arms[side].q, b.arms[side].q, atol=1e-10)
            np.testing.assert_allclose(a.arms[side].tau_cmd, b.arms[side].tau_cmd, atol=1e-7)
        np.testing.assert_allclose(a.trace.centre_m, b.trace.centre_m, atol=1e-10)


@pytest.mark.slow
def test_the_intervals_optimized_on_the_spot_are_optimizes_best(tmp_path):
    """Seed 0, improved GA, scheme 3, minimizing Newton step, best of 3: Table 2's best.

    The transport stage optimizes on the spot with a result cache that holds, under the
    keys of Table 2's "scheme 3 (minimize)" trials as the optimize stage builds them, the
    outcomes of those trials cut to two generations. A trial's key holds every input of the
    trial but its label (method, GA settings, fitness, bounds, budget, waypoints, seed), so
    three hits and no miss say the transport stage set up exactly Table 2's trials; their
    best is then its intervals, its source and its peaks. Any difference in those settings
    or seeds misses the cache and fails the count. (The GA's results at Table 2's settings
    are the optimize tests' subject; here the short stand-ins keep them out of the way.)
    """
    import dataclasses

    from dualarm_cli.config.optimize import OptimizeStageConfig
    from dualarm_cli.config.plan import PlanStageConfig
    from dualarm_cli.runtime.cache import ResultCache
    from dualarm_cli.stages.optimize.run import build_tasks
    from dualarm_cli.stages.plan import compute_plan
    from dualarm_cli.stages.trials import run_trials, trial_key

    cfg = load_config(TransportStageConfig, EXPERIMENT, ["motion.intervals_csv=null"])
    q = compute_plan(PlanStageConfig(robot=cfg.robot, planner=cfg.planner)).waypoints.q_left
    table2 = load_config(
        OptimizeStageConfig,
        ROOT / "experiments" / "table2.yaml",
        ["references.gradient=false", "references.cma=false"],
    )
    tasks = [t for t in build_tasks(table2, q) if t.label == "scheme 3 (minimize)"]
    assert len(tasks) == cfg.motion.optimize_trials == 3
    short = [dataclasses.replace(t, settings={**t.settings, "generations": 2}) for t in tasks]
    outcomes = run_trials(short)
    stand_ins = ResultCache(tmp_path)
    for task, outcome in zip(tasks, outcomes, strict=True):
        stand_ins.store(trial_key(task), outcome)
    best = min(outcomes, key=lambda o: o.parts.total)
    cache = ResultCache(tmp_path)
    timing = master_timing(cfg, q, cache=cache)
    assert (cache.hits, cache.misses, cache.stores) == (3, 0, 0)
    assert timing.source.startswith("optimized on the spot: improved (scheme 3")
    assert f"best of 3 trial(s): test {best.trial + 1}" in timing.source
    np.testing.assert_allclose(timing.intervals_s, best.feasible.intervals, atol=1e-12)
    assert timing.peak_velocity_rad_s <= 0.4 and timing.peak_acceleration_rad_s2 <= 1.0
