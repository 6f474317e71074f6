"""Closed-loop MuJoCo runner: one or more arm slots, each with a controller (paper §6).

Each control step reads the true joint state of every slot from ``MjData``, checks it
(finite, inside the joint limits, and — for controllers that need it — the position error
inside the barrier ``(−k_a, k_b)``), logs it, adds the slot's sensor noise, asks the
slot's controller for a torque, clips it to the motors' ``ctrlrange`` into ``ctrl``, sets
the slot's external disturbance in ``qfrc_applied``, and then advances the physics by
``substeps`` steps (zero-order hold). Saturation is counted afterwards from the logged
commanded torques. A failed check raises :class:`BlowUpError` carrying the log up to and
including the failing step. Everything time-dependent is precomputed by the caller, so
the loop only indexes arrays and writes into preallocated buffers.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from dualarm_cli._mujoco import mujoco
from dualarm_cli.control.base import JointController
from dualarm_cli.control.blf_kernel import use_numba
from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.errors import ModelError, SimulationError
from dualarm_cli.sim import step_kernel
from dualarm_cli.sim.perturbations import SensorNoise
from dualarm_cli.sim.scene import ArmSlot

_BAD_STATE = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
)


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


class _Slot:
    """Per-task views into MjData, preallocated buffers and the allowed band (internal).

    ``lo[k], hi[k]`` (n, w) are the joint range (plus margin), intersected with the output
    bounds ``(θd − k_a, θd + k_b)`` when the task stops at the barrier, so one comparison
    per step checks finiteness, joint limits and the barrier; the cause is diagnosed only
    when it fails.
    """

    def __init__(self, task: SlotTask, data: mujoco.MjData, n: int, margin: float) -> None:
        s = task.slot
        # name and uses_barrier are optional for plug-in controllers (control.plugin)
        self.name = task.name or getattr(task.controller, "name", "")
        self.task, self.margin = task, margin
        self.q, self.dq = data.qpos[s.qpos], data.qvel[s.dof]
        self.ctrl, self.qfrc = data.ctrl[s.act], data.qfrc_applied[s.dof]
        self.tau_lo, self.tau_hi = -s.tau_max, s.tau_max
        w = len(s.q_lower)  # joints of the slot: 7 for one arm, 14 for both arms stacked
        # one (n, 3, w) log and one (n, 2, w) band: the compiled step takes few arguments
        self.log = np.zeros((n, 3, w))
        self.log_q, self.log_dq, self.log_tau = self.log[:, 0], self.log[:, 1], self.log[:, 2]
        self.m1, self.m2, self.qm, self.dqm = (np.empty(w) for _ in range(4))
        stop = task.stop_at_barrier
        barrier = getattr(task.controller, "uses_barrier", False)
        self.stop_barrier = barrier if stop is None else stop
        self.band = np.empty((n, 2, w))
        self.band[:, 0] = s.q_lower - margin
        self.band[:, 1] = s.q_upper + margin
        if self.stop_barrier:
            if task.bounds is None:
                raise ModelError(f"task {self.name!r} stops at the barrier but has no bounds")
            q_d = task.reference.q[:n]
            np.maximum(self.band[:, 0], q_d - task.bounds.ka[:n], out=self.band[:, 0])
            np.minimum(self.band[:, 1], q_d + task.bounds.kb[:n], out=self.band[:, 1])
        self.lo, self.hi = self.band[:, 0], self.band[:, 1]
        self.limits = np.stack([self.tau_lo, self.tau_hi]).astype(float)
        self.noise_q = None if task.noise is None else task.noise.q
        self.noise_dq = None if task.noise is None else task.noise.dq
        self.disturbance = task.disturbance
        self.torque = task.controller.torque


class _CheckFailedError(Exception):
    """A failed check inside the loop (internal; becomes :class:`BlowUpError`)."""

    def __init__(self, kind: str, slot: _Slot, joint: int, detail: str) -> None:
        self.kind, self.slot, self.joint, self.detail = kind, slot, joint, detail
        self.k = 0  # the failing control step, set by the loop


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
    slots = [_Slot(t, data, n, settings.joint_limit_margin_rad) for t in tasks]
    for s in slots:
        s.task.controller.start(s.task.reference, s.task.bounds, settings.control_dt_s)
    kernels = step_kernel.compiled() if use_numba() else None
    warn = data.warning.number  # a view: the counts MuJoCo raises on a bad state
    w0, w1, w2 = (int(w) for w in _BAD_STATE)
    warn0 = int(warn[w0] + warn[w1] + warn[w2])
    t0 = data.time
    loop = _loop_numpy if kernels is None else _loop_compiled
    started = time.perf_counter()
    try:
        loop(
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
    except _CheckFailedError as f:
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


def _loop_compiled(
    model, data, slots, n, sub, kernels, warn, on_step, on_step_every, progress, progress_every
) -> None:
    """The control loop with the compiled checks and logging (:mod:`.step_kernel`)."""
    check, clip, step = kernels.log_and_check, kernels.log_and_clip, mujoco.mj_step
    counts, w0, w1, w2, warn0 = warn
    hook = on_step is not None and on_step_every > 0
    single = len(slots) == 1
    s0 = slots[0]
    k = 0
    try:
        for k in range(n):
            if single:  # the common case: one slot (both arms stacked), no inner loops
                if not check(k, s0.q, s0.dq, s0.band, s0.log):
                    _raise_state(s0, k)
                _actuate(s0, k, clip)
            else:
                # every slot's state is logged before any check can fail
                ok = [check(k, s.q, s.dq, s.band, s.log) for s in slots]
                for s, good in zip(slots, ok, strict=True):
                    if not good:
                        _raise_state(s, k)
                    _actuate(s, k, clip)
            if sub == 1:
                step(model, data)
            else:
                for _ in range(sub):
                    step(model, data)
            if counts[w0] + counts[w1] + counts[w2] != warn0:
                _raise_unstable(slots, data.warning)
            if hook and k % on_step_every == 0:
                on_step(k, data)
            if progress is not None and k % progress_every == progress_every - 1:
                progress()
    except _CheckFailedError as f:
        f.k = k
        raise


def _actuate(s: _Slot, k: int, clip) -> None:
    """Measure, control, log and clip one slot at step k (compiled path)."""
    if s.noise_q is None:
        tau = s.torque(k, s.q, s.dq)
    else:
        np.add(s.q, s.noise_q[k], out=s.qm)
        np.add(s.dq, s.noise_dq[k], out=s.dqm)
        tau = s.torque(k, s.qm, s.dqm)
    j = clip(k, tau, s.log, s.limits, s.ctrl)
    if j >= 0:
        raise _CheckFailedError("nan", s, j, "controller returned a non-finite torque")
    if s.disturbance is not None:
        s.qfrc[:] = s.disturbance[k]


def _loop_numpy(
    model, data, slots, n, sub, kernels, warn, on_step, on_step_every, progress, progress_every
) -> None:
    """The control loop in NumPy (``DUALARM_KERNEL=numpy`` or no numba): the reference."""
    counts, w0, w1, w2, warn0 = warn
    k = 0
    try:
        for k in range(n):
            for s in slots:  # every slot's state is logged before any check can fail
                s.log_q[k] = s.q
                s.log_dq[k] = s.dq
            for s in slots:
                _control_step(s, k)
            for _ in range(sub):
                mujoco.mj_step(model, data)
            if counts[w0] + counts[w1] + counts[w2] != warn0:
                _raise_unstable(slots, data.warning)
            if on_step is not None and on_step_every and k % on_step_every == 0:
                on_step(k, data)
            if progress is not None and k % progress_every == progress_every - 1:
                progress()
    except _CheckFailedError as f:
        f.k = k
        raise


def _control_step(s: _Slot, k: int) -> None:
    """Check, measure, control, actuate one slot at step k (the loop's hot path)."""
    q, dq, m1 = s.q, s.dq, s.m1
    np.subtract(s.hi[k], q, out=m1)
    np.subtract(q, s.lo[k], out=s.m2)
    np.minimum(m1, s.m2, out=m1)
    if not (m1.min() > 0.0 and float(dq @ dq) < 1e30):
        _raise_state(s, k)
    if s.noise_q is None:
        tau = s.torque(k, q, dq)
    else:
        np.add(q, s.noise_q[k], out=s.qm)
        np.add(dq, s.noise_dq[k], out=s.dqm)
        tau = s.torque(k, s.qm, s.dqm)
    s.log_tau[k] = tau
    np.minimum(tau, s.tau_hi, out=s.ctrl)  # clip to ctrlrange (np.clip is slower)
    np.maximum(s.ctrl, s.tau_lo, out=s.ctrl)
    if not float(s.ctrl @ s.ctrl) < 1e30:  # NaN survives the clip
        j = int(np.argmax(~np.isfinite(s.ctrl)))
        raise _CheckFailedError("nan", s, j, "controller returned a non-finite torque")
    if s.disturbance is not None:
        s.qfrc[:] = s.disturbance[k]


def _raise_unstable(slots: list[_Slot], warnings) -> None:
    dof = max((warnings[int(w)] for w in _BAD_STATE), key=lambda w: w.number).lastinfo
    for s in slots:
        sl = s.task.slot.dof
        if sl.start <= dof < sl.stop:
            raise _CheckFailedError(
                "unstable",
                s,
                dof - sl.start,
                "MuJoCo found a non-finite or huge state (and reset it)",
            )
    raise _CheckFailedError(
        "unstable", slots[0], 0, f"MuJoCo found a non-finite state at dof {dof}"
    )


def _raise_state(s: _Slot, k: int) -> None:
    """Names the failed check at step k: non-finite state, joint limit, else the barrier."""
    q, dq, slot = s.q, s.dq, s.task.slot
    bad = ~np.isfinite(q) | ~np.isfinite(dq)
    if bad.any():
        raise _CheckFailedError("nan", s, int(np.argmax(bad)), "state is not finite")
    beyond = (q <= slot.q_lower - s.margin) | (q >= slot.q_upper + s.margin)
    if beyond.any() or not s.stop_barrier:
        j = int(np.argmax(np.maximum(slot.q_lower - q, q - slot.q_upper)))
        raise _CheckFailedError(
            "joint_limit",
            s,
            j,
            f"joint beyond its limit (q = {q[j]:.4f} rad, "
            f"range [{slot.q_lower[j]:.4f}, {slot.q_upper[j]:.4f}] rad)",
        )
    b = s.task.bounds
    e1 = q - s.task.reference.q[k]
    j = int(np.argmin(np.minimum(b.kb[k] - e1, e1 + b.ka[k])))
    raise _CheckFailedError(
        "barrier",
        s,
        j,
        f"position error left the barrier (e1 = {e1[j]:.4g} rad, "
        f"allowed ({-b.ka[k, j]:.4g}, {b.kb[k, j]:.4g}) rad)",
    )


def _result(
    slots: list[_Slot], n: int, settings: SimSettings, completed: bool, wall: float, t0: float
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
