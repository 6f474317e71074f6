"""One transport run: both arms' controllers, the closed loop, the box trace (paper §6).

Each run builds a fresh scene (:mod:`dualarm_cli.sim.transport_scene`), gives each arm's
controller its model of the box (:mod:`dualarm_cli.robot.payload`, faded in by
:class:`~dualarm_cli.control.load_ramp.LoadRamp`), runs the closed loop with the runner of
the control stage — both arms as one 14-joint slot, or one slot per arm — and replays the
recorded states for the box and the grasp (:mod:`dualarm_cli.sim.box_trace`). A blow-up is
returned as a failed outcome with its partial logs.
"""

from __future__ import annotations

import logging

import numpy as np

from dualarm_cli.config.transport import TransportRunConfig, TransportStageConfig
from dualarm_cli.control import ErrorBounds, JointController, JointReference, PDGains
from dualarm_cli.control.load_estimate import LoadEstimator
from dualarm_cli.control.load_ramp import LoadRamp
from dualarm_cli.robot.model import NQ
from dualarm_cli.sim import BlowUpError, SlotTask, arm_slot, simulate
from dualarm_cli.sim.box_trace import StateRecorder, replay
from dualarm_cli.sim.dual_scene import SIDES
from dualarm_cli.sim.plant_mismatch import (
    DelayedController,
    PlantMismatch,
    perturb_plant,
    torque_sensor_error,
)
from dualarm_cli.sim.transport_scene import (
    GraspSettings,
    SolverSettings,
    TransportScene,
    both_arms_slot,
    build_transport_scene,
)
from dualarm_cli.stages import controllers
from dualarm_cli.stages.controllers import BoxModels
from dualarm_cli.stages.transport.types import ArmLog, RunOutcome, TransportSetup

__all__ = [
    "ArmLog",
    "RunOutcome",
    "build_controller",
    "build_tasks",
    "run_transport",
    "scene_for",
]

log = logging.getLogger(__name__)


def _concat(gains: list[PDGains]) -> PDGains:
    return PDGains(*(np.concatenate([getattr(g, f) for g in gains]) for f in PDGains._fields))


def _models(setup: TransportSetup, scene: TransportScene, box_model: str) -> BoxModels:
    bare = {"left": setup.dual.left, "right": setup.dual.right}
    known = "none" if box_model == "estimated" else box_model  # weighed during the run
    return controllers.box_models(
        bare, known, scene.box_mass_kg, scene.T_flange_box, scene.box_inertia_kgm2
    )


def build_controller(
    setup: TransportSetup,
    run: TransportRunConfig,
    models: BoxModels,
    side: str,
    reference: JointReference,
    bounds: ErrorBounds,
    mismatch: PlantMismatch | None = None,
) -> tuple[JointController, dict[str, PDGains]]:
    """The controller of one run for one arm (``side``) or both stacked (``side='both'``).

    PD is tuned per arm on that arm's model with its box share; the box share is faded in
    (:class:`LoadRamp`) for every controller whose run compensates gravity with a box model.

    ``mismatch``: the plant differs from the model (:mod:`dualarm_cli.sim.plant_mismatch`):
    the weighing reads a biased, noisy torque sensor (noise from ``cfg.seed``), and the
    torque reaches the plant ``delay_steps`` late.

    Returns:
        ``(controller, PD gains per side)``.
    """
    cfg = setup.cfg
    sides = SIDES if side == "both" else (side,)
    loaded = models.loaded_stacked if side == "both" else models.loaded[side]
    bare = models.bare_stacked if side == "both" else models.bare[side]
    gains = {
        s: controllers.tuned_pd_gains(
            cfg.controllers.pd, models.loaded[s], controllers.design_samples(setup.joint_ref[s])
        )
        for s in sides
    }
    context = controllers.make_context(
        run,
        cfg.controllers,
        [models.loaded[s] for s in sides],
        loaded,
        reference,
        bounds,
        setup.settings.control_dt_s,
        _concat([gains[s] for s in sides]),
    )
    ctrl = controllers.build_controller(run, context)
    box = cfg.box
    if run.box_model == "estimated":
        arms = [models.bare[s] for s in sides]
        error = None
        if mismatch is not None:
            rng = np.random.default_rng(cfg.seed)
            error = torque_sensor_error(rng, len(reference.t), NQ * len(sides), mismatch)
        timing = box.estimate.to_timing()
        ctrl = LoadEstimator(ctrl, arms, context.pd_gains.kp, timing, error)
    elif run.gravity_compensation and run.box_model != "none":
        ctrl = LoadRamp(ctrl, loaded, bare, box.load_ramp_start_s, box.load_ramp_s)
    if mismatch is not None and mismatch.delay_steps:
        ctrl = DelayedController(ctrl, mismatch.delay_steps)
    return ctrl, gains


def _stack(refs: list[JointReference]) -> JointReference:
    return JointReference(
        refs[0].t, *(np.hstack([getattr(r, f) for r in refs]) for f in ["q", "dq", "ddq"])
    )


def _stack_bounds(bounds: list[ErrorBounds]) -> ErrorBounds:
    return ErrorBounds(*(np.hstack([getattr(b, f) for b in bounds]) for f in ErrorBounds._fields))


def build_tasks(
    setup: TransportSetup,
    run: TransportRunConfig,
    scene: TransportScene,
    mismatch: PlantMismatch | None = None,
):
    """The runner's tasks of one run (one 14-joint slot or one per arm) and PD's gains.

    ``mismatch``: the scene's plant is changed in place (link inertias, friction), the
    controllers keep the nominal model.
    """
    models = _models(setup, scene, run.box_model)
    if setup.cfg.simulation.stacked_arms:
        ref = _stack([setup.joint_ref[s] for s in SIDES])
        bounds = _stack_bounds([setup.bounds[s] for s in SIDES])
        ctrl, gains = build_controller(setup, run, models, "both", ref, bounds, mismatch)
        task = SlotTask(both_arms_slot(scene.model), ctrl, ref, bounds, name=run.name)
        if mismatch is not None:
            perturb_plant(scene.model, [task.slot], mismatch)
        return [task], gains
    tasks, gains = [], {}
    for side in SIDES:
        ref, bounds = setup.joint_ref[side], setup.bounds[side]
        ctrl, g = build_controller(setup, run, models, side, ref, bounds, mismatch)
        gains.update(g)
        slot = arm_slot(scene.model, f"{side}_")
        if mismatch is not None:
            perturb_plant(scene.model, [slot], mismatch)
        tasks.append(SlotTask(slot, ctrl, ref, bounds, name=f"{run.name}/{side}"))
    return tasks, gains


def _split(logs) -> tuple[np.ndarray, dict[str, ArmLog]]:
    """Per-arm logs from one stacked (14-joint) log or two per-arm logs."""
    if len(logs) == 1:
        g = logs[0]
        arms = {
            side: ArmLog(g.q[:, sl], g.dq[:, sl], g.tau_cmd[:, sl], g.tau_max[sl])
            for side, sl in (("left", slice(0, NQ)), ("right", slice(NQ, 2 * NQ)))
        }
        return g.t, arms
    return logs[0].t, {
        side: ArmLog(g.q, g.dq, g.tau_cmd, g.tau_max) for side, g in zip(SIDES, logs, strict=True)
    }


def _describe(exc: BlowUpError, stacked: bool) -> str:
    """The runner's message with the arm named (a stacked slot numbers joints 1–14)."""
    if stacked:
        side, joint = ("left", exc.joint) if exc.joint <= NQ else ("right", exc.joint - NQ)
    else:
        side, joint = exc.task.rsplit("/", 1)[-1], exc.joint
    return f"{exc} = {side} arm joint {joint}"


def scene_for(cfg: TransportStageConfig, q_left: np.ndarray, q_right: np.ndarray) -> TransportScene:
    """The scene of one run, built from the config's simulation, grasp and box sections."""
    s, g = cfg.simulation, cfg.grasp
    return build_transport_scene(
        q_left,
        q_right,
        cfg.box.mass_kg,
        SolverSettings(s.timestep_s, s.integrator, s.solver, s.iterations, s.tolerance),
        GraspSettings(g.anchor, g.weld_timeconst_s, g.weld_dampratio, tuple(g.weld_solimp)),
        cfg.box.settle_s,
    )


def run_transport(
    setup: TransportSetup, run: TransportRunConfig, mismatch: PlantMismatch | None = None
) -> RunOutcome:
    """Simulates one run of the lift (on a plant that differs from the model by
    ``mismatch``, if given); a blow-up is returned as a failed outcome."""
    cfg = setup.cfg
    scene = scene_for(cfg, setup.joint_ref["left"].q[0], setup.joint_ref["right"].q[0])
    tasks, gains = build_tasks(setup, run, scene, mismatch)
    recorder = StateRecorder(scene.model, setup.settings.n_steps, cfg.simulation.record_every)
    recorder.record(scene.data)
    failure, kind, t_fail = "", "", float("nan")
    try:
        result = simulate(
            scene.model,
            tasks,
            setup.settings,
            data=scene.data,
            on_step=recorder.on_step,
            on_step_every=recorder.every,
        )
    except BlowUpError as exc:
        result, kind, t_fail = exc.result, exc.kind, exc.time_s
        failure = _describe(exc, cfg.simulation.stacked_arms)
        log.warning("run %r stopped: %s", run.name, failure)
    t, arms = _split(result.logs)
    states = recorder.states()
    for side in SIDES:  # the state at t = 0 was recorded before the first torque was applied
        if len(t):
            states.ctrl[0, scene.index.arms[side].actuators] = arms[side].tau[0]
    trace = replay(scene.model, scene.index, states, scene.data.eq_active.copy())
    pd_gains = gains if run.controller == "pd" else None  # the summary lists PD's gains
    estimates = [e for e in (getattr(task.controller, "estimate", None) for task in tasks) if e]
    return RunOutcome(
        run,
        t,
        arms,
        states,
        trace,
        failure,
        kind,
        t_fail,
        result.real_time_factor,
        pd_gains,
        tuple(estimates),
        _reference_shift(tasks, len(t), cfg.simulation.stacked_arms),
    )


def _reference_shift(tasks, n: int, stacked: bool) -> dict[str, tuple] | None:
    """Per side the weighing motion the estimator added to the reference, or ``None``."""
    shifts = [getattr(task.controller, "reference_shift", None) for task in tasks]
    if any(s is None for s in shifts):
        return None
    parts = [s(n) for s in shifts]
    if stacked:
        ((dq, ddq),) = parts
        arms = (slice(0, NQ), slice(NQ, 2 * NQ))
        return {side: (dq[:, sl], ddq[:, sl]) for side, sl in zip(SIDES, arms, strict=True)}
    return dict(zip(SIDES, parts, strict=True))
