"""Closed-loop MuJoCo runner: one or more arm slots, each with a controller (paper §6).

Each control step reads the true joint state of every slot from ``MjData``, checks it
(finite, inside the joint limits, and — for controllers that need it — the position error
inside the barrier ``(−k_a, k_b)``), logs it, adds the slot's sensor noise, asks the
slot's controller for a torque, clips it to the motors' ``ctrlrange`` into ``ctrl``, sets
the slot's external disturbance in ``qfrc_applied``, and then advances the physics by
``substeps`` steps (zero-order hold). Saturation is counted afterwards from the logged
commanded torques. A failed check raises :class:`BlowUpError` carrying the log up to and
including the failing step. Everything time-dependent is precomputed by the caller, so
the loop only indexes arrays and writes into preallocated buffers; the per-step work is in
:mod:`.loop` (checks and logging compiled by :mod:`.step_kernel`, NumPy as the reference).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from dualarm_cli.control.base import JointController
from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.errors import ModelError, SimulationError
from dualarm_cli.runtime.kernel_switch import use_numba
from dualarm_cli.runtime.mujoco_import import mujoco
from dualarm_cli.sim import step_kernel
from dualarm_cli.sim.loop import BAD_STATE, CheckFailedError, Slot, control_loop
from dualarm_cli.sim.perturbations import SensorNoise
from dualarm_cli.sim.scene import ArmSlot


@dataclass(frozen=True)
class SimSettings:
    """Timing of a run.

    Attributes:
        n_steps: Number of control steps.
        control_dt_s: Control period [s]; an integer multiple of the model's timestep.
        substeps: Physics steps per control step.
        joint_limit_margin_rad: A joint may exceed its range by this much [rad] before the
            run is stopped (MuJoCo's joint limits are soft).
    """

    n_steps: int
    control_dt_s: float
    substeps: int = 1
    joint_limit_margin_rad: float = 0.0


@dataclass
class SlotTask:
    """What runs on one arm slot.

    Attributes:
        slot: The arm's indices in the model.
        controller: Its controller.
        reference: Desired motion on the control grid, ``n_steps`` samples.
        bounds: Error bounds on the same grid (needed by barrier controllers, and for the
            barrier check).
        disturbance: External joint torques [N·m] added to the plant, (n_steps, w) with w
            the slot's joint count (7 for one arm).
        noise: Sensor noise added to the measured state.
        q0, dq0: Initial joint state [rad], [rad/s]; ``None`` leaves ``data`` as given.
        stop_at_barrier: Stop when the true error leaves the bounds; default: whether the
            controller uses the barrier.
        name: Label in logs and messages; default: the controller's name.
    """

    slot: ArmSlot
    controller: JointController
    reference: JointReference
    bounds: ErrorBounds | None = None
    disturbance: np.ndarray | None = None
    noise: SensorNoise | None = None
    q0: np.ndarray | None = None
    dq0: np.ndarray | None = None
    stop_at_barrier: bool | None = None
    name: str = ""


class SlotLog(NamedTuple):
    """What one slot did, one row per control step (true state before the step's torque).

    Attributes:
        name: The task's name. t: Times [s] (n,). q, dq: True joint state (n, w), w the
            slot's joints (7 for one arm).
        tau_cmd: Commanded torques before clipping [N·m] (n, w). tau_max: Limits (w,).
    """

    name: str
    t: np.ndarray
    q: np.ndarray
    dq: np.ndarray
    tau_cmd: np.ndarray
    tau_max: np.ndarray


class SimResult(NamedTuple):
    """A run's logs (truncated at the failing step when it blew up).

    Attributes:
        logs: One :class:`SlotLog` per task, in task order.
        completed: Whether all steps ran. wall_time_s: Time spent in the loop [s].
        simulated_s: Simulated time covered [s].
    """

    logs: tuple[SlotLog, ...]
    completed: bool
    wall_time_s: float
    simulated_s: float

    @property
    def real_time_factor(self) -> float:
        return self.simulated_s / self.wall_time_s if self.wall_time_s > 0 else float("inf")


class BlowUpError(SimulationError):
    """A run stopped by a failed check; ``result`` holds the log recorded so far.

    Attributes:
        kind: ``nan``, ``joint_limit``, ``barrier`` or ``unstable``.
        task: Name of the slot's task. joint: 1-based joint number. result: Partial log.
    """

    def __init__(
        self, message: str, time_s: float, kind: str, task: str, joint: int, result: SimResult
    ) -> None:
        super().__init__(message, time_s)
        self.kind, self.task, self.joint, self.result = kind, task, joint, result


def _check_task(task: SlotTask, n: int) -> None:
    name = task.name or getattr(task.controller, "name", "")
    if len(task.reference.t) < n:
        raise ModelError(
            f"task {name!r}: reference has {len(task.reference.t)} samples, the run needs {n}"
        )
    arrays = [("disturbance", task.disturbance)]
    if task.noise is not None:
        arrays += [("noise.q", task.noise.q), ("noise.dq", task.noise.dq)]
    w = len(task.slot.q_lower)
    for what, arr in arrays:
        if arr is not None and (arr.ndim != 2 or arr.shape[1] != w or arr.shape[0] < n):
            raise ModelError(f"task {name!r}: {what} has shape {arr.shape}, needs ({n}, {w})")


def simulate(
    model: mujoco.MjModel,
    tasks: Sequence[SlotTask],
    settings: SimSettings,
    data: mujoco.MjData | None = None,
    on_step: Callable[[int, mujoco.MjData], None] | None = None,
    on_step_every: int = 0,
    progress: Callable[[], None] | None = None,
    progress_every: int = 1000,
) -> SimResult:
    """Runs the closed loop for ``settings.n_steps`` control steps.

    Args:
        model: The compiled scene (its ``opt.timestep`` × ``substeps`` = control period).
        tasks: One per controlled arm.
        settings: Timing and the joint-limit margin.
        data: Prepared state (welds, object poses); a fresh ``MjData`` when ``None``.
        on_step: Called as ``on_step(k, data)`` every ``on_step_every`` control steps
            after the physics step (e.g. to render frames); not called when 0.
        progress: Called every ``progress_every`` control steps.

    Returns:
        The logs of every slot.

    Raises:
        BlowUpError: Non-finite state, a joint beyond its limit (plus margin), the error of a
            barrier controller outside ``(−k_a, k_b)``, or MuJoCo's instability warning;
            the message names the time and the joint, ``result`` keeps the log so far.
    """
    n, sub = settings.n_steps, settings.substeps
    if abs(model.opt.timestep * sub - settings.control_dt_s) > 1e-12:
        raise ModelError(
            f"control period {settings.control_dt_s} s is not {sub} × the model "
            f"timestep {model.opt.timestep} s"
        )
    data = mujoco.MjData(model) if data is None else data
    for task in tasks:
        _check_task(task, n)
        if task.q0 is not None:
            data.qpos[task.slot.qpos] = task.q0
        if task.dq0 is not None:
            data.qvel[task.slot.dof] = task.dq0
    mujoco.mj_forward(model, data)
    slots = [Slot(t, data, n, settings.joint_limit_margin_rad) for t in tasks]
    for s in slots:
        s.task.controller.start(s.task.reference, s.task.bounds, settings.control_dt_s)
    kernels = step_kernel.compiled() if use_numba() else step_kernel.reference()
    warn = data.warning.number  # a view: the counts MuJoCo raises on a bad state
    w0, w1, w2 = (int(w) for w in BAD_STATE)
    warn0 = int(warn[w0] + warn[w1] + warn[w2])
    t0 = data.time
    started = time.perf_counter()
    try:
        control_loop(
            model,
            data,
            slots,
            n,
            sub,
            kernels,
            (warn, w0, w1, w2, warn0),
            on_step,
            on_step_every,
            progress,
            progress_every,
        )
    except CheckFailedError as f:
        wall = time.perf_counter() - started
        k = f.k
        t_fail = t0 + k * settings.control_dt_s
        result = _result(slots, k + 1, settings, False, wall, t0)
        raise BlowUpError(
            f"{f.slot.name}: {f.detail} at t = {t_fail:.3f} s (joint {f.joint + 1})",
            t_fail,
            f.kind,
            f.slot.name,
            f.joint + 1,
            result,
        ) from None
    return _result(slots, n, settings, True, time.perf_counter() - started, t0)


def _result(
    slots: list[Slot], n: int, settings: SimSettings, completed: bool, wall: float, t0: float
) -> SimResult:
    t = t0 + settings.control_dt_s * np.arange(n)
    logs = tuple(
        SlotLog(
            s.name,
            t,
            s.log_q[:n].copy(),
            s.log_dq[:n].copy(),
            s.log_tau[:n].copy(),
            s.task.slot.tau_max.copy(),
        )
        for s in slots
    )
    return SimResult(logs, completed, wall, n * settings.control_dt_s)
