"""Every validator of the control-stage config rejects bad input with a useful message."""

from __future__ import annotations

from pathlib import Path

import pytest
from pydantic import ValidationError

from dualarm_cli.config.base import load_config
from dualarm_cli.config.control import (
    BLFConfig,
    ComputedTorqueConfig,
    ControlStageConfig,
    DisturbanceConfig,
    NoiseConfig,
    PayloadConfig,
    PDConfig,
    ReferenceConfig,
    RobustnessConfig,
    RunConfig,
    SimulationConfig,
)
from dualarm_cli.errors import ConfigError

EXPERIMENT = Path(__file__).parents[2] / "experiments" / "control.yaml"


def test_the_default_experiment_is_the_papers_single_arm_test():
    cfg = load_config(ControlStageConfig, EXPERIMENT)
    b = cfg.controllers.blf
    assert (b.k1, b.beta, b.k2, b.k3, b.k4) == (0.1, 0.2, 30.0, 5.0, 1.0)
    assert b.kf == pytest.approx((1.2, 1.6, 1.6, 1.6, 1.6, 1.2, 0.8))
    assert (cfg.bounds.lower_gain, cfg.bounds.lower_offset_rad) == (0.2, -3.0)
    assert (cfg.bounds.upper_gain, cfg.bounds.upper_offset_rad) == (1.2, 0.8)
    assert (cfg.simulation.duration_s, cfg.simulation.timestep_s) == (20.0, 0.001)
    assert cfg.simulation.substeps == 1
    assert cfg == ControlStageConfig()  # the YAML files spell out the code defaults


@pytest.mark.parametrize(
    ("model", "field", "value", "message"),
    [
        (BLFConfig, "k1", 0.0, "greater than 0"),
        (BLFConfig, "beta", -0.2, "greater than 0"),
        (BLFConfig, "k2", 0.5, "greater than 0.5"),
        (BLFConfig, "k3", -1.0, "greater than or equal to 0"),
        (BLFConfig, "k4", -1.0, "greater than or equal to 0"),
        (BLFConfig, "kf_scale", 0.0, "greater than 0"),
        (BLFConfig, "kf_diag", (3, 4, 4, 4, 4, 3), "exactly 7"),
        (BLFConfig, "kf_diag", (3, 4, 4, 4, 4, 3, 0), "must be > 0"),
        (BLFConfig, "p", 0, "greater than or equal to 1"),
        (BLFConfig, "p", 1.5, "valid integer"),
        (BLFConfig, "adaptive_law", "pi", "'sigma', 'integral', 'pd_terms' or 'none'"),
        (BLFConfig, "barrier_gain", 0.0, "greater than 0"),
        (BLFConfig, "xi_max", 1.0, "less than 1"),
        (PDConfig, "bandwidth_rad_s", 0.0, "greater than 0"),
        (PDConfig, "damping_ratio", -1.0, "greater than 0"),
        (PDConfig, "tuning", "ziegler", "'pole_placement' or 'explicit'"),
        (ComputedTorqueConfig, "bandwidth_rad_s", -5.0, "greater than 0"),
        (ReferenceConfig, "amplitude_rad", -1.0, "greater than or equal to 0"),
        (ReferenceConfig, "frequency_rad_s", 0.0, "greater than 0"),
        (SimulationConfig, "duration_s", 0.0, "greater than 0"),
        (SimulationConfig, "timestep_s", 0.02, "less than or equal to 0.01"),
        (SimulationConfig, "control_rate_hz", 0.0, "greater than 0"),
        (SimulationConfig, "log_every", 0, "greater than or equal to 1"),
        (SimulationConfig, "initial_state", "flying", "'on_reference' or 'rest'"),
        (SimulationConfig, "armature_kgm2", (0.1,) * 6 + (-0.1,), "must be ≥ 0"),
        (RunConfig, "name", "Bad Name", "should match pattern"),
        (
            RunConfig,
            "controller",
            "lqr",
            "lqr: unknown controller; expected one of blf, computed_torque",
        ),
        (DisturbanceConfig, "sine_frequency_rad_s", 0.0, "greater than 0"),
        (DisturbanceConfig, "sine_amplitude_nm", (-1.0,) * 7, "must be ≥ 0"),
        (DisturbanceConfig, "step_time_s", -1.0, "greater than or equal to 0"),
        (PayloadConfig, "masses_kg", [-5.0], "greater than or equal to 0"),
        (PayloadConfig, "masses_kg", [], "at least 1"),
        (PayloadConfig, "radius_m", 0.0, "greater than 0"),
        (NoiseConfig, "q_std_rad", -1e-3, "greater than or equal to 0"),
        (RobustnessConfig, "runs", [], "at least 1"),
    ],
)
def test_field_ranges(model, field, value, message):
    base = {"name": "x", "controller": "pd"} if model is RunConfig else {}
    with pytest.raises(ValidationError, match=message):
        model(**{**base, field: value})


@pytest.mark.parametrize(
    ("model", "kwargs", "message"),
    [
        (PDConfig, {"tuning": "explicit", "kp_nm_rad": (1.0,) * 7}, "needs both kp_nm_rad and kd"),
        (PDConfig, {"kp_nm_rad": (1.0,) * 7, "kd_nms_rad": (1.0,) * 7}, "only used with tuning"),
        (SimulationConfig, {"control_rate_hz": 300.0}, "whole multiple of timestep_s"),
        (SimulationConfig, {"control_rate_hz": 2000.0}, "whole multiple of timestep_s"),
        (SimulationConfig, {"duration_s": 0.0005}, "at least one control period"),
        (
            RunConfig,
            {"name": "ct", "controller": "computed_torque", "gravity_compensation": False},
            "always uses the full model",
        ),
        (RunConfig, {"name": "b", "controller": "blf", "pd_gains": "blf_linear"}, "'pd' only"),
        (
            DisturbanceConfig,
            {"sine_amplitude_nm": (0.0,) * 7, "step_nm": (0.0,) * 7},
            "the disturbance is zero",
        ),
        (PayloadConfig, {"masses_kg": [5.0, 5.0]}, "must not repeat"),
        (NoiseConfig, {"q_std_rad": 0.0, "dq_std_rad_s": 0.0}, "both noise levels are zero"),
    ],
)
def test_cross_field_checks(model, kwargs, message):
    with pytest.raises(ValidationError, match=message):
        model(**kwargs)


def _runs(*specs):
    return [RunConfig(name=n, controller=c) for n, c in specs]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"runs": _runs(("pd", "pd"), ("pd", "pd"))}, "run names must be unique"),
        ({"proposed_run": "nope"}, "proposed_run 'nope' is not a run; runs are: pd, blf"),
        ({"baseline_run": "nope"}, "baseline_run 'nope' is not a run"),
        ({"proposed_run": "pd"}, "must use controller 'blf'"),
        ({"robustness": RobustnessConfig(runs=["pd", "ghost"])}, r"robustness.runs \['ghost'\]"),
        ({"bounds": {"upper_offset_rad": 0.1}}, "bounds must contain the reference"),
        ({"bounds": {"lower_offset_rad": -0.5}}, "bounds must contain the reference"),
        ({"runs": []}, "at least 1"),
    ],
)
def test_stage_checks(kwargs, message):
    with pytest.raises(ValidationError, match=message):
        ControlStageConfig(**kwargs)


def test_load_config_reports_file_field_and_allowed_keys():
    with pytest.raises(ConfigError) as info:
        load_config(ControlStageConfig, EXPERIMENT, ["controllers.blf.k5=1"])
    assert "controllers.blf.k5: unknown key; allowed keys are: adaptive_law, barrier_gain" in str(
        info.value
    )
    with pytest.raises(
        ConfigError,
        match=r"--set simulation.duration_s=-2: simulation.duration_s: .*greater than 0",
    ):
        load_config(ControlStageConfig, EXPERIMENT, ["simulation.duration_s=-2"])


def test_override_changes_the_run(tmp_path):
    cfg = load_config(
        ControlStageConfig,
        EXPERIMENT,
        ["simulation.duration_s=2", "controllers.blf.adaptive_law=integral"],
    )
    assert cfg.simulation.duration_s == 2 and cfg.controllers.blf.adaptive_law == "integral"
