"""`dualarm control` end to end through typer's runner (paper §6): outputs, the barrier,
the comparisons, failures and bad configs."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from output_support import check_output
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.base import load_config
from dualarm_cli.config.control import ControlStageConfig

ROOT = Path(__file__).resolve().parents[3]
EXPERIMENT = str(ROOT / "experiments/control.yaml")
runner = CliRunner()
SHORT = [
    "--set",
    "simulation.duration_s=4",
    "--set",
    "robustness.disturbance.step_time_s=1.5",
]


def _invoke(out: Path, *extra: str):
    return runner.invoke(
        app, ["control", "--config", EXPERIMENT, "--out", str(out), "--quiet", *extra]
    )


@pytest.fixture(scope="module")
def short_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("ctl") / "control"
    return _invoke(out, *SHORT), out


@pytest.mark.xdist_group("control_short_run")
def test_writes_figure_8_tables_time_series_and_summary(short_run):
    res, out = short_run
    assert res.exit_code == 0, res.output
    for name in (
        "figure_8.png",
        "figure_8.pdf",
        "figure_8_computed_torque.png",
        "figure_barrier.png",
        "figure_gravity.png",
        "figure_robustness.png",
        "figure_ablation.png",
        "ablation.csv",
        "ablation.md",
        "tracking.csv",
        "tracking.md",
        "robustness.csv",
        "robustness.md",
        "stability.csv",
        "gravity.csv",
        "summary.json",
        "config.yaml",
        "timeseries/nominal/blf.csv",
        "timeseries/payload_10kg/pd.csv",
    ):
        check_output(out / name)
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "ok" and manifest["seed"] == 0
    summary = json.loads((out / "summary.json").read_text())
    assert set(summary["runs"]) == {
        "pd",
        "blf",
        "computed_torque",
        "pd_matched",
        "blf_as_printed",
        "pd_no_gravity",
        "blf_fair",
        "blf_fair_pid",
        "blf_fair_barrier_only",
        "blf_fair_neither",
        "blf_fair_no_gravity",
    }
    tracking = pd.read_csv(out / "tracking.csv")
    for col in (
        "max_abs_e1_rad",
        "rms_e1_rad",
        "max_abs_e2_rad_s",
        "mean_abs_e2_rad_s",
        "min_barrier_margin_rad",
        "peak_torque_nm",
        "saturated_fraction",
    ):
        assert tracking[col].notna().all(), col
    cases = set(pd.read_csv(out / "robustness.csv")["case"])
    assert cases == {"nominal", "disturbance", "payload_5kg", "payload_10kg", "sensor_noise"}


def test_barrier_holds_for_the_whole_run_on_every_joint_with_the_proposed_controller(
    tmp_path, draft_figures
):
    """The proposed law's nominal run of the short run, every control step logged.

    Run alone (no other law, no robustness cases, figures drafted): a run's simulation
    depends on its own law, the reference, the bounds and the simulation settings only, not
    on which other runs the stage has (the control cache key relies on the same fact), so
    this is the short run's ``blf`` run, without writing every step of 27 other runs.
    """
    out = tmp_path / "control"
    alone = ["runs=[{name: blf, controller: blf}]", "baseline_run=blf", "model_based_run=null"]
    alone += ["robustness.enabled=false", "robustness.runs=[blf]", "simulation.log_every=1"]
    res = _invoke(out, *SHORT, *(arg for item in alone for arg in ("--set", item)))
    assert res.exit_code == 0, res.output
    ts = pd.read_csv(out / "timeseries/nominal/blf.csv")  # every control step (log_every=1)
    assert len(ts) == 4000 and ts["t_s"].iloc[-1] == pytest.approx(3.999)
    theta_d = np.sin(ts["t_s"].to_numpy())[:, None]
    k_a, k_b = 0.8 * theta_d + 3.0, 0.2 * theta_d + 0.8  # eq (14) with the §6 bounds
    e1 = ts[[f"e1_j{j}" for j in range(1, 8)]].to_numpy()
    assert np.all(e1 < k_b) and np.all(e1 > -k_a)
    per_joint = pd.read_csv(out / "tracking_per_joint.csv")
    blf = per_joint[per_joint["run"] == "blf"]
    assert len(blf) == 7 and (blf["min_barrier_margin_rad"] > 0).all()
    np.testing.assert_allclose(
        blf["min_barrier_margin_rad"], np.minimum(k_b - e1, e1 + k_a).min(axis=0), rtol=1e-9
    )


def _max_e1(out: Path, case: str, run: str) -> float:
    rob = pd.read_csv(out / "robustness.csv")
    row = rob[(rob["case"] == case) & (rob["run"] == run)]
    assert len(row) == 1 and row["status"].iloc[0] == "ok"
    return float(row["max_abs_e1_rad"].iloc[0])


@pytest.mark.xdist_group("control_short_run")
def test_proposed_beats_pd_with_its_own_linear_gains_under_disturbance(short_run):
    """Same K_p, K_d: the barrier and v̂ terms keep the error smaller, and inside the bounds."""
    _, out = short_run
    assert _max_e1(out, "disturbance", "blf") < _max_e1(out, "disturbance", "pd_matched")


@pytest.mark.xdist_group("control_short_run")
@pytest.mark.xfail(
    strict=True,
    reason="a pole-placement PD (ω = 10 rad/s, same peak torque) "
    "beats the paper's gains on joints 1–4; see docs/control.md",
)
def test_proposed_beats_the_tuned_pd_under_disturbance(short_run):
    _, out = short_run
    assert _max_e1(out, "disturbance", "blf") < _max_e1(out, "disturbance", "pd")


def test_a_required_run_that_blows_up_exits_2_and_keeps_its_log(tmp_path, draft_figures):
    """The failed folder keeps the partial logs, the tables and Figure 8: the stage builds it
    from the partial runs and saves it (drafted here; the short run's test draws it)."""
    out = tmp_path / "control"
    # θd = 2.1 sin t passes joint 2's ±2.094 rad range at t ≈ 1.49 s: every run reaches it.
    res = _invoke(
        out,
        "--set",
        "simulation.duration_s=2",
        "--set",
        "robustness.enabled=false",
        "--set",
        "reference.amplitude_rad=2.1",
    )
    assert res.exit_code == 2, res.output
    text = res.output.replace("\n", "")
    assert "error: required run 'pd' blew up: pd: joint beyond its limit" in text
    assert " at t = 1.4" in text and "(joint 2)" in text
    failed = out.with_name("control.failed")
    assert f"log kept in {failed}" in text
    assert not out.exists()  # no earlier results here: nothing replaced them
    out = failed
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "failed" and "blew up" in manifest["error"]
    partial = pd.read_csv(out / "timeseries/nominal/blf.csv")
    assert len(partial) < 2000 // 10 and 1.0 < partial["t_s"].iloc[-1] < 1.5
    last_q = partial[[f"q_j{j}" for j in range(1, 8)]].iloc[-1].abs()
    assert last_q[["q_j2", "q_j4", "q_j6"]].max() >= 2.0944  # the failing step is kept
    tracking = pd.read_csv(out / "tracking.csv").set_index("run")
    assert tracking.loc["blf", "status"] == "failed (joint_limit)"
    check_output(out / "figure_8.png", drafted=True)


def test_bad_config_exits_2_with_one_line(tmp_path):
    res = _invoke(tmp_path / "c", "--set", "controllers.blf.k2=0.1")
    assert res.exit_code == 2
    assert "controllers.blf.k2" in res.output and "greater than 0.5" in res.output
    assert not (tmp_path / "c").exists()


@pytest.mark.slow
def test_full_default_run_holds_the_barrier_for_20_s():
    from dualarm_cli.config.base import load_config
    from dualarm_cli.config.control import ControlStageConfig
    from dualarm_cli.stages.control.run import compute_control

    cfg = load_config(
        ControlStageConfig,
        EXPERIMENT,
        ["robustness.runs=[pd_matched, blf]", "robustness.payload.masses_kg=[5]"],
    )
    res = compute_control(cfg)
    blf = res.nominal["blf"]
    assert blf.completed and len(blf.log.t) == 20_000
    assert blf.metrics.min_margin.min() > 0.5
    by = {(o.case, o.run): o for o in res.robustness}
    for case in ("disturbance", "payload_5kg", "sensor_noise"):
        assert by[case, "blf"].completed and by[case, "blf"].metrics.min_margin.min() > 0
    assert (
        by["disturbance", "blf"].metrics.max_abs_e1.max()
        < by["disturbance", "pd_matched"].metrics.max_abs_e1.max()
    )


def test_a_disturbance_after_the_end_is_one_warning(caplog):
    from dualarm_cli.stages.control.run import warn_meaningless

    cfg = load_config(
        ControlStageConfig, ROOT / "experiments/control.yaml", ["simulation.duration_s=5"]
    )
    with caplog.at_level("WARNING"):
        lines = warn_meaningless(cfg)
    assert len(lines) == 1 and "runs without its step" in lines[0]
    assert "simulation.duration_s = 5 s" in caplog.records[0].message
    ok = load_config(
        ControlStageConfig,
        ROOT / "experiments/control.yaml",
        ["simulation.duration_s=5", "robustness.disturbance.step_time_s=2"],
    )
    assert warn_meaningless(ok) == []


def _files(folder: Path) -> dict[str, bytes]:
    """Every output file's bytes but the manifest and the timings (wall times, dates)."""
    skip = {"manifest.json", "timings.json", "timings.csv"}
    return {
        str(p.relative_to(folder)): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name not in skip
    }


@pytest.fixture(scope="module")
def tiny_cfg():
    """Three runs (pd, blf, computed torque), two robustness runs, 1 s each."""
    cfg = load_config(
        ControlStageConfig,
        EXPERIMENT,
        [
            "simulation.duration_s=1",
            "robustness.disturbance.step_time_s=0.5",
            "robustness.runs=[pd, blf]",
            "robustness.payload.masses_kg=[5]",
        ],
    )
    return cfg.model_copy(update={"runs": cfg.runs[:3]})


def test_runs_and_figures_in_two_processes_write_the_same_files(tmp_path, tiny_cfg):
    from dualarm_cli.runtime.io import open_run
    from dualarm_cli.stages.control.run import compute_control, write_outputs

    cfg, folders = tiny_cfg, {}
    for jobs in (1, 2):
        res = compute_control(cfg, jobs=jobs)
        assert [(o.case, o.run) for o in res.robustness] == [
            (case, run)
            for case in ("disturbance", "payload_5kg", "sensor_noise")
            for run in ("pd", "blf")
        ]
        folders[jobs] = tmp_path / f"jobs{jobs}"
        with open_run(folders[jobs], "control", cfg, cfg.seed) as run_dir:
            write_outputs(run_dir, res, jobs)
    serial, parallel = _files(folders[1]), _files(folders[2])
    assert "figure_8.png" in serial and "timeseries/sensor_noise/blf.csv" in serial
    assert list(parallel) == list(serial)
    assert [name for name in serial if serial[name] != parallel[name]] == []


def _broken_figure():
    raise RuntimeError("the figure could not be drawn")


def test_a_figure_failing_in_a_worker_fails_the_stage(tmp_path, tiny_cfg, monkeypatch):
    from dualarm_cli.runtime.io import open_run
    from dualarm_cli.stages.control import outputs as control_outputs
    from dualarm_cli.stages.control.run import compute_control

    quiet = tiny_cfg.robustness.model_copy(update={"enabled": False})
    res = compute_control(tiny_cfg.model_copy(update={"robustness": quiet}))
    tasks = [control_outputs.FigureTask("figure_broken", _broken_figure, ())]
    monkeypatch.setattr(control_outputs, "figure_tasks", lambda res: tasks * 2)
    with (
        pytest.raises(RuntimeError, match="could not be drawn"),
        open_run(tmp_path / "out", "control", tiny_cfg, 0) as run_dir,
    ):
        control_outputs.write_outputs(run_dir, res, jobs=2)
    assert not (tmp_path / "out").exists()
