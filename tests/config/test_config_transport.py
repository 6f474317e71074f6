"""Every validator of the transport-stage config rejects bad input with a useful message."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from dualarm_cli.config.base import load_config
from dualarm_cli.config.transport import (
    BoxConfig,
    CameraConfig,
    EstimatorConfig,
    GraspConfig,
    MotionConfig,
    RenderConfig,
    TransportRunConfig,
    TransportSimulationConfig,
    TransportStageConfig,
)
from dualarm_cli.errors import ConfigError
from dualarm_cli.stages.transport.run import read_intervals

ROOT = Path(__file__).parents[2]
EXPERIMENT = ROOT / "experiments" / "transport.yaml"


def test_the_default_experiment_is_the_papers_lift_with_the_code_defaults():
    cfg = load_config(TransportStageConfig, EXPERIMENT)
    assert cfg.motion.intervals_csv == "results/optimize/table2/best_intervals.csv"
    assert (cfg.motion.hold_before_s, cfg.motion.hold_after_s) == (4.0, 4.0)
    assert cfg.box.mass_kg == 10.0 and cfg.planner.slave_method == "exact"
    assert cfg.controllers.blf.k2 == 30.0 and cfg.bounds.upper_offset_rad == 0.8
    assert cfg.simulation.substeps == 1 and cfg.simulation.integrator == "implicitfast"
    assert [r.name for r in cfg.runs][:2] == ["blf", "pd"]
    # Apart from where the intervals come from, the YAML files spell out the code defaults.
    assert cfg.model_copy(update={"motion": MotionConfig()}) == TransportStageConfig()


@pytest.mark.parametrize(
    ("model", "field", "value", "message"),
    [
        (MotionConfig, "intervals_csv", "best.txt", "must name a .csv file"),
        (MotionConfig, "time_scale", 0.0, "greater than 0.05"),
        (MotionConfig, "time_scale", 50.0, "less than or equal to 20"),
        (MotionConfig, "hold_before_s", -1.0, "greater than or equal to 0"),
        (MotionConfig, "hold_after_s", 1e4, "less than or equal to 600"),
        (TransportSimulationConfig, "timestep_s", 0.0, "greater than 0"),
        (TransportSimulationConfig, "timestep_s", 0.05, "less than or equal to 0.01"),
        (TransportSimulationConfig, "control_rate_hz", -1.0, "greater than 0"),
        (TransportSimulationConfig, "integrator", "verlet", "'implicitfast', 'implicit'"),
        (TransportSimulationConfig, "solver", "lcp", "'newton', 'cg' or 'pgs'"),
        (TransportSimulationConfig, "iterations", 0, "greater than or equal to 1"),
        (TransportSimulationConfig, "tolerance", -1e-8, "greater than or equal to 0"),
        (TransportSimulationConfig, "joint_limit_margin_rad", 1.0, "less than or equal to 0.5"),
        (TransportSimulationConfig, "record_every", 0, "greater than or equal to 1"),
        (TransportSimulationConfig, "log_every", 0, "greater than or equal to 1"),
        (TransportSimulationConfig, "stacked_arms", "maybe", "valid boolean"),
        (GraspConfig, "anchor", "flange", "'grasp_site' or 'box_origin'"),
        (GraspConfig, "weld_timeconst_s", 0.0, "greater than 0"),
        (GraspConfig, "weld_dampratio", 0.0, "greater than 0"),
        (GraspConfig, "weld_solimp", (0.9, 0.95), "exactly 3"),
        (GraspConfig, "weld_solimp", (1.0, 0.95, 0.001), "d0 and d_width must lie in"),
        (GraspConfig, "weld_solimp", (0.9, 0.0, 0.001), "d0 and d_width must lie in"),
        (GraspConfig, "weld_solimp", (0.9, 0.95, 0.0), "width must be > 0"),
        (BoxConfig, "mass_kg", 0.0, "greater than 0"),
        (BoxConfig, "mass_kg", 100.0, "less than or equal to 40"),
        (BoxConfig, "settle_s", -0.1, "greater than or equal to 0"),
        (BoxConfig, "load_ramp_start_s", -1.0, "greater than or equal to 0"),
        (BoxConfig, "load_ramp_s", -1.0, "greater than or equal to 0"),
        (TransportRunConfig, "name", "Bad Name", "should match pattern"),
        (
            TransportRunConfig,
            "controller",
            "lqr",
            "lqr: unknown controller; expected one of blf, computed_torque",
        ),
        (TransportRunConfig, "box_model", "full", "'half_at_centre' or 'estimated'"),
        (TransportRunConfig, "label", "x" * 81, "at most 80"),
        (CameraConfig, "lookat_m", (0.0, 0.0), "exactly 3"),
        (CameraConfig, "distance_m", 0.0, "greater than 0"),
        (CameraConfig, "elevation_deg", 95.0, "less than or equal to 90"),
        (RenderConfig, "strip_frames", 1, "greater than or equal to 2"),
        (RenderConfig, "strip_width", 2000, "less than or equal to 960"),
        (RenderConfig, "gif_height", 10, "greater than or equal to 48"),
        (RenderConfig, "gif_fps", 0.0, "greater than 0"),
        (RenderConfig, "gif_speedup", 0.0, "greater than 0"),
        (RenderConfig, "run", "Bad", "should match pattern"),
        (EstimatorConfig, "force_rate_n_s", -1.0, "greater than or equal to 0"),
        (EstimatorConfig, "force_rate_n_s", 2000.0, "less than or equal to 1000"),
        (EstimatorConfig, "lift_detect_m", 0.0, "greater than 0"),
        (EstimatorConfig, "lift_detect_m", 0.02, "less than or equal to 0.01"),
        (EstimatorConfig, "offset_fade_s", 0.0, "greater than 0"),
        (EstimatorConfig, "offset_fade_start_s", -1.0, "greater than or equal to 0"),
        (EstimatorConfig, "load_feedforward", "inertia", "'gravity' or 'dynamics'"),
    ],
)
def test_field_ranges(model, field, value, message):
    base = {"name": "x", "controller": "pd"} if model is TransportRunConfig else {}
    with pytest.raises(ValidationError, match=message):
        model(**{**base, field: value})


@pytest.mark.parametrize(
    ("model", "kwargs", "message"),
    [
        (TransportSimulationConfig, {"control_rate_hz": 300.0}, "whole multiple of timestep_s"),
        (TransportSimulationConfig, {"control_rate_hz": 2000.0}, "whole multiple of timestep_s"),
        (
            TransportRunConfig,
            {
                "name": "ct",
                "controller": "computed_torque",
                "gravity_compensation": False,
                "box_model": "none",
            },
            "always uses the full model",
        ),
        (
            TransportRunConfig,
            {"name": "b", "controller": "blf", "gravity_compensation": False},
            "box_model needs gravity_compensation",
        ),
        (EstimatorConfig, {"offset_fade_start_s": 3.0}, "before the hand-over ends"),
    ],
)
def test_cross_field_checks(model, kwargs, message):
    with pytest.raises(ValidationError, match=message):
        model(**kwargs)


def _runs(*specs):
    return [TransportRunConfig(name=n, controller=c) for n, c in specs]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"runs": _runs(("blf", "blf"), ("blf", "pd"))}, "run names must be unique"),
        ({"runs": []}, "at least 1"),
        ({"proposed_run": "nope"}, "proposed_run 'nope' is not a run; runs are: blf, pd"),
        ({"baseline_run": "nope"}, "baseline_run 'nope' is not a run"),
        ({"proposed_run": "pd"}, "proposed_run 'pd' must use controller 'blf'"),
        ({"render": RenderConfig(run="ghost")}, "render.run 'ghost' is not a run"),
        ({"box": BoxConfig(load_ramp_start_s=3.0)}, "load ramp ends at 5 s, after the lift"),
        ({"motion": MotionConfig(hold_before_s=1.0)}, "load ramp ends at 3 s, after the lift"),
        ({"grasp": GraspConfig(weld_timeconst_s=0.001)}, "must be at least 2 × simulation"),
        ({"seed": -1}, "greater than or equal to 0"),
    ],
)
def test_stage_checks(kwargs, message):
    with pytest.raises(ValidationError, match=message):
        TransportStageConfig(**kwargs)


def test_load_config_names_the_file_the_field_and_the_allowed_keys():
    with pytest.raises(ConfigError) as info:
        load_config(TransportStageConfig, EXPERIMENT, ["grasp.stiffness=1"])
    assert "grasp.stiffness: unknown key; allowed keys are: anchor, weld_dampratio" in str(
        info.value
    )
    with pytest.raises(ConfigError, match=r"--set box.mass_kg=-2: box.mass_kg: .*greater than 0"):
        load_config(TransportStageConfig, EXPERIMENT, ["box.mass_kg=-2"])


def test_override_changes_the_config():
    cfg = load_config(
        TransportStageConfig,
        EXPERIMENT,
        [
            "motion.intervals_csv=null",
            "planner.slave_method=differential",
            "runs=[{name: a, controller: blf}]",
            "proposed_run=a",
            "baseline_run=null",
            "mismatch.enabled=false",  # its runs name the experiment's runs
        ],
    )
    assert cfg.motion.intervals_csv is None and cfg.planner.slave_method == "differential"
    assert [r.name for r in cfg.runs] == ["a"] and cfg.render_run == "a"


@pytest.mark.parametrize(
    ("text", "n", "message"),
    [
        (None, 3, "file not found"),
        ("index,dt\n1,0.1\n", 1, "no 'interval_s' column"),
        ("interval_s\n0.1\n0.2\n", 3, "has 2 intervals, the planner has 3 steps"),
        ("interval_s\n0.1\n-0.2\n0.3\n", 3, "finite number > 0"),
        ("interval_s\n0.1\nabc\n0.3\n", 3, "finite number > 0"),
    ],
)
def test_bad_intervals_file_is_a_config_error(tmp_path, text, n, message):
    path = tmp_path / "intervals.csv"
    if text is not None:
        path.write_text(text)
    with pytest.raises(ConfigError, match=message) as info:
        read_intervals(str(path), n)
    assert "motion.intervals_csv" in str(info.value)


def test_good_intervals_file_is_read(tmp_path):
    path = tmp_path / "intervals.csv"
    path.write_text("index,interval_s\n1,0.25\n2,0.5\n")
    assert read_intervals(str(path), 2).tolist() == [0.25, 0.5]
