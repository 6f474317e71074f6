"""The plant that is not the model: perturbed MuJoCo model, friction, delay, torque sensor."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from pydantic import ValidationError

from dualarm_cli.config.base import load_config
from dualarm_cli.config.control import ControlStageConfig
from dualarm_cli.config.mismatch import MismatchCaseConfig, MismatchConfig
from dualarm_cli.control import sinusoid_reference
from dualarm_cli.sim import SimSettings, SlotTask, arm_slot, build_model, simulate
from dualarm_cli.sim.plant_mismatch import (
    DelayedController,
    PlantMismatch,
    link_bodies,
    perturb_plant,
    torque_sensor_error,
)
from dualarm_cli.stages.control import run as control_run
from dualarm_cli.stages.control.types import Case

EXPERIMENT = Path(__file__).resolve().parents[2] / "experiments" / "control.yaml"


class CapturedError(Exception):
    """Raised by the spy in place of the simulation."""


def _capture_run_case(case_name: str, run_name: str = "pd"):
    """Runs the control stage's run_case up to the simulation; returns (model, task, setup)."""
    cfg = load_config(
        ControlStageConfig,
        EXPERIMENT,
        ["simulation.duration_s=0.05", "robustness.mismatch.enabled=true"],
    )
    setup = control_run.prepare(cfg)
    run = next(r for r in cfg.all_runs if r.name == run_name)
    seen = {}

    def spy(model, tasks, settings):
        seen["model"], seen["task"] = model, tasks[0]
        raise CapturedError

    case = Case(f"plant_{case_name}", mismatch=case_name) if case_name else Case("nominal")
    original = control_run.simulate
    control_run.simulate = spy
    try:
        with pytest.raises(CapturedError):
            control_run.run_case(setup, run, case)
    finally:
        control_run.simulate = original
    return seen["model"], seen["task"], setup


def test_links_heavier_in_the_plant_only():
    nominal, _, _ = _capture_run_case("")
    model, task, setup = _capture_run_case("links_plus_10pct")
    bodies = link_bodies(model, task.slot)
    assert np.allclose(model.body_mass[bodies], 1.1 * nominal.body_mass[bodies])
    assert np.allclose(model.body_inertia[bodies], 1.1 * nominal.body_inertia[bodies])
    others = np.setdiff1d(np.arange(model.nbody), bodies)
    assert np.array_equal(model.body_mass[others], nominal.body_mass[others])
    # the controller's (Pinocchio) model keeps the nominal masses: the MJCF's
    pin_masses = np.array([setup.arm.model.inertias[j].mass for j in range(1, 8)])
    assert np.allclose(pin_masses, nominal.body_mass[bodies])
    assert task.controller.gravity is setup.arm or task.controller.gravity.model is setup.arm.model


def test_friction_only_in_the_plant():
    nominal, _, _ = _capture_run_case("")
    model, task, setup = _capture_run_case("joint_friction")
    dof = task.slot.dof
    assert (model.dof_frictionloss[dof] > 0).all()
    assert np.allclose(model.dof_frictionloss[dof], [2.0, 2.0, 1.0, 1.0, 0.5, 0.2, 0.2])
    assert np.allclose(
        model.dof_damping[dof] - nominal.dof_damping[dof], model.dof_frictionloss[dof]
    )
    assert not nominal.dof_frictionloss[dof].any()
    # Pinocchio's model of the controller: no Coulomb friction, the MJCF's damping
    assert not np.asarray(setup.arm.model.friction).any()
    assert np.allclose(setup.arm.model.damping, nominal.dof_damping[dof])


class Echo:
    """Returns its step's measured q (+ k), remembering every torque it computed."""

    uses_barrier = False
    name = "echo"

    def start(self, reference, bounds, dt):
        self.out = []

    def torque(self, k, q, dq):
        tau = np.full(7, float(k)) + 0.0 * q
        self.out.append(tau.copy())
        return tau


def test_delay_is_exactly_one_step_in_the_loop():
    cfg = load_config(ControlStageConfig, EXPERIMENT, [])
    model = build_model(cfg.robot.model_file, (), 1e-3)
    slot = arm_slot(model)
    n = 6
    ref = sinusoid_reference(1e-3 * np.arange(n), 7, 0.0, 1.0)
    inner = Echo()
    task = SlotTask(slot, DelayedController(inner, 1), ref, q0=ref.q[0], dq0=ref.dq[0])
    log = simulate(model, [task], SimSettings(n, 1e-3)).logs[0]
    applied = log.tau_cmd[:, 0]
    assert applied[0] == 0.0
    assert np.array_equal(applied[1:], np.arange(n - 1, dtype=float))  # computed at k − 1


def test_delay_wrapper_steps():
    for steps in (0, 1, 3):
        inner = Echo()
        ctrl = DelayedController(inner, steps)
        ctrl.start(None, None, 1e-3)
        out = [ctrl.torque(k, np.zeros(7), np.zeros(7))[0] for k in range(8)]
        assert out == [float(max(0, k - steps)) for k in range(8)]


def test_torque_sensor_noise_repeats_from_the_seed():
    m = PlantMismatch("s", torque_bias_nm=(0.5,) * 7, torque_noise_nm=0.5)
    a = torque_sensor_error(np.random.default_rng(3), 2000, 14, m)
    b = torque_sensor_error(np.random.default_rng(3), 2000, 14, m)
    c = torque_sensor_error(np.random.default_rng(4), 2000, 14, m)
    assert a.shape == (2000, 14) and np.array_equal(a, b) and not np.array_equal(a, c)
    assert abs(a.mean() - 0.5) < 0.05 and abs(a.std() - 0.5) < 0.05
    assert torque_sensor_error(np.random.default_rng(3), 5, 7, PlantMismatch("none")) is None


def test_perturb_plant_rejects_bad_input():
    cfg = load_config(ControlStageConfig, EXPERIMENT, [])
    model = build_model(cfg.robot.model_file, (), 1e-3)
    slot = arm_slot(model)
    from dualarm_cli.errors import ModelError

    with pytest.raises(ModelError, match="> 0"):
        perturb_plant(model, [slot], PlantMismatch("x", link_mass_scale=0.0))
    with pytest.raises(ModelError, match="≥ 0"):
        perturb_plant(model, [slot], PlantMismatch("x", coulomb_nm=(-1.0,) * 7))
    with pytest.raises(ModelError, match="7 per arm"):
        perturb_plant(model, [slot], PlantMismatch("x", viscous_nms_rad=(1.0,) * 5))
    with pytest.raises(ModelError, match="≥ 0"):
        DelayedController(Echo(), -1)


@pytest.mark.parametrize(
    ("fields", "message"),
    [
        ({"link_mass_scale": 2.0}, "less than or equal to 1.5"),
        ({"link_mass_scale": 0.2}, "greater than or equal to 0.5"),
        ({"coulomb_friction_nm": (-1.0,) * 7}, "≥ 0"),
        ({"viscous_damping_nms_rad": (60.0,) * 7}, "within"),
        ({"coulomb_friction_nm": (1.0,) * 6}, "7"),
        ({"delay_steps": 11}, "less than or equal to 10"),
        ({"delay_steps": -1}, "greater than or equal to 0"),
        ({"torque_bias_nm": (99.0,) * 7}, "within"),
        ({"torque_noise_std_nm": -0.1}, "greater than or equal to 0"),
        ({}, "changes nothing"),
        ({"link_mass_scale": 1.1, "friction": 1}, "Extra inputs"),
    ],
)
def test_mismatch_case_validators(fields, message):
    with pytest.raises(ValidationError, match=message):
        MismatchCaseConfig(name="case", **fields)


def test_mismatch_config_validators():
    case = {"name": "a", "delay_steps": 1}
    with pytest.raises(ValidationError, match="case names repeat"):
        MismatchConfig(cases=[case, case])
    with pytest.raises(ValidationError, match="runs repeat"):
        MismatchConfig(runs=["pd", "pd"])
    with pytest.raises(ValidationError, match="at least 1"):
        MismatchConfig(runs=[])
    with pytest.raises(ValidationError, match="not runs"):
        ControlStageConfig(robustness={"mismatch": {"enabled": True, "runs": ["nope"]}})
    ControlStageConfig(robustness={"mismatch": {"runs": ["nope"]}})  # off: not checked


def test_control_stage_skips_torque_sensor_only_cases():
    cfg = ControlStageConfig(
        robustness={
            "mismatch": {
                "enabled": True,
                "cases": [
                    {"name": "s", "torque_noise_std_nm": 1.0},
                    {"name": "d", "delay_steps": 1},
                ],
            }
        }
    )
    assert list(control_run.mismatch_cases(cfg)) == ["d"]
    items = control_run.mismatch_items(cfg)
    assert [(r.name, c.name) for r, c in items] == [
        (n, "plant_d") for n in ["blf", "blf_fair_pid", "pd", "computed_torque"]
    ]


@pytest.mark.slow
def test_mismatched_run_completes_and_differs():
    cfg = load_config(
        ControlStageConfig,
        EXPERIMENT,
        ["simulation.duration_s=1", "robustness.mismatch.enabled=true"],
    )
    setup = control_run.prepare(cfg)
    run = next(r for r in cfg.all_runs if r.name == "pd")
    nominal = control_run.run_case(setup, run, Case("nominal"))
    heavy = control_run.run_case(
        setup, run, Case("plant_links_plus_10pct", mismatch="links_plus_10pct")
    )
    assert nominal.completed and heavy.completed
    assert not np.allclose(nominal.log.q, heavy.log.q)
