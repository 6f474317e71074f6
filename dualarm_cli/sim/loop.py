"""The closed loop's per-step work: checks, measurement, control, actuation (paper §6).

:func:`dualarm_cli.sim.runner.simulate` prepares one :class:`Slot` per task and runs
:func:`control_loop`: the checks and logging of each step are the two functions of
:mod:`.step_kernel`, compiled (the default) or run as plain Python (``DUALARM_KERNEL=numpy``,
the reference); both give bit-identical logs. A failed check raises
:class:`CheckFailedError` carrying the step; the runner turns it into its ``BlowUpError``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from dualarm_cli.errors import ModelError, SimulationError
from dualarm_cli.runtime.mujoco_import import mujoco
from dualarm_cli.runtime.plugin_calls import real_array
from dualarm_cli.sim.step_kernel import SIZE_MISMATCH

if TYPE_CHECKING:
    from dualarm_cli.sim.runner import SlotTask

BAD_STATE = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
)


class Slot:
    """Per-task views into MjData, preallocated buffers and the allowed band.

    ``band[k] = (lo[k], hi[k])`` (n, 2, w) [rad] is the joint range (plus margin),
    intersected with the output bounds ``(θd − k_a, θd + k_b)`` when the task stops at the
    barrier, so one comparison per joint and step checks finiteness, joint limits and the
    barrier; the cause is diagnosed only when it fails. ``log[k] = (q, dq, τ_cmd)``
    (n, 3, w); ``limits = (−τ_max, τ_max)`` (2, w) [N·m].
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
        # the compiled step indexes these by w and trusts it: check them against the model
        sizes = (len(self.q), len(self.dq), len(self.ctrl), len(self.qfrc), len(s.tau_max))
        if any(size != w for size in sizes):
            raise ModelError(
                f"task {self.name!r}: the slot's qpos, qvel, ctrl, qfrc_applied and tau_max "
                f"have {sizes} entries; the slot has {w} joints"
            )
        self.width = w
        # one (n, 3, w) log and one (n, 2, w) band: the compiled step takes few arguments
        self.log = np.zeros((n, 3, w))
        self.log_q, self.log_dq, self.log_tau = self.log[:, 0], self.log[:, 1], self.log[:, 2]
        self.qm, self.dqm = np.empty(w), np.empty(w)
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
        self.limits = np.stack([self.tau_lo, self.tau_hi]).astype(float)
        self.noise_q = None if task.noise is None else task.noise.q
        self.noise_dq = None if task.noise is None else task.noise.dq
        self.disturbance = task.disturbance
        self.torque = task.controller.torque


class CheckFailedError(Exception):
    """A failed check inside the loop (the runner turns it into its ``BlowUpError``)."""

    def __init__(self, kind: str, slot: Slot, joint: int, detail: str) -> None:
        self.kind, self.slot, self.joint, self.detail = kind, slot, joint, detail
        self.k = 0  # the failing control step, set by the loop


def control_loop(
    model, data, slots, n, sub, kernels, warn, on_step, on_step_every, progress, progress_every
) -> None:
    """The control loop: per step and slot, check and log the state, control, clip, step.

    Args:
        model, data: The scene. slots: One :class:`Slot` per task. n: Control steps.
        sub: Physics steps per control step. kernels: :func:`.step_kernel.compiled`
            or :func:`.step_kernel.reference`.
        warn: ``(counts, i0, i1, i2, total0)``: MuJoCo's warning counts (a view), the
            indices of :data:`BAD_STATE` and their sum before the run.
        on_step, on_step_every, progress, progress_every: As for ``simulate``.

    Raises:
        CheckFailedError: A failed check, ``k`` set to its control step.
    """
    check, clip, step = kernels.log_and_check, kernels.log_and_clip, mujoco.mj_step
    counts, w0, w1, w2, warn0 = warn
    counts = memoryview(counts)  # Python ints: a third of the cost of NumPy scalars
    hook = on_step is not None and on_step_every > 0
    s0 = slots[0]
    # the common case (one slot, both arms stacked, no noise or disturbance) runs inline
    # with every name bound here: no per-slot Python call in the loop
    inline = len(slots) == 1 and s0.noise_q is None and s0.disturbance is None
    q, dq, band, log, torque = s0.q, s0.dq, s0.band, s0.log, s0.torque
    limits, ctrl, shape = s0.limits, s0.ctrl, s0.ctrl.shape
    k = 0
    try:
        for k in range(n):
            if inline:
                if not check(k, q, dq, band, log):
                    _raise_state(s0, k)
                tau = torque(k, q, dq)
                if not _fits(tau, shape):
                    tau = _as_torque(s0, k, tau)  # the compiled clip trusts dtype and length
                j = clip(k, tau, log, limits, ctrl)
                if j != -1:
                    _raise_torque(s0, j)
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
    except CheckFailedError as f:
        f.k = k
        raise


def _actuate(s: Slot, k: int, clip) -> None:
    """Measure, control, log and clip one slot at step k."""
    if s.noise_q is None:
        tau = s.torque(k, s.q, s.dq)
    else:
        np.add(s.q, s.noise_q[k], out=s.qm)
        np.add(s.dq, s.noise_dq[k], out=s.dqm)
        tau = s.torque(k, s.qm, s.dqm)
    if not _fits(tau, s.ctrl.shape):
        tau = _as_torque(s, k, tau)  # the compiled clip trusts its dtype and length
    j = clip(k, tau, s.log, s.limits, s.ctrl)
    if j != -1:
        _raise_torque(s, j)
    if s.disturbance is not None:
        s.qfrc[:] = s.disturbance[k]


def _fits(tau, shape: tuple[int, ...]) -> bool:
    """Whether ``tau`` is what the compiled clip takes as it is: C-contiguous float64 of
    the slot's shape."""
    return (
        type(tau) is np.ndarray
        and tau.dtype == np.float64
        and tau.shape == shape
        and tau.flags.c_contiguous
    )


def _raise_torque(s: Slot, j: int) -> None:
    """What the clip's return ``j`` (not −1) means: sizes that disagree, or joint j's
    torque is not finite."""
    if j == SIZE_MISMATCH:
        raise ModelError(f"task {s.name!r}: the logs or torque limits do not fit the slot")
    raise CheckFailedError("nan", s, j, "controller returned a non-finite torque")


def _as_torque(s: Slot, k: int, tau) -> np.ndarray:
    """``tau`` as the slot's ``w`` float64 torques [N·m], C-contiguous.

    Raises:
        SimulationError: The controller returned anything else; one line naming the task,
            the step and the time.
    """
    a = real_array(tau)
    if a is not None and a.shape == s.ctrl.shape:
        return a
    what = f"shape {a.shape}" if a is not None else type(tau).__name__
    t = float(s.task.reference.t[k])  # the control grid's time [s]
    raise SimulationError(
        f"{s.name}: the controller's torque() at step {k} (t = {t:.4g} s) returned {what}; "
        f"expected {s.width} real torques [N·m]",
        t,
    )


def _raise_unstable(slots: list[Slot], warnings) -> None:
    dof = max((warnings[int(w)] for w in BAD_STATE), key=lambda w: w.number).lastinfo
    for s in slots:
        sl = s.task.slot.dof
        if sl.start <= dof < sl.stop:
            raise CheckFailedError(
                "unstable",
                s,
                dof - sl.start,
                "MuJoCo found a non-finite or huge state (and reset it)",
            )
    raise CheckFailedError("unstable", slots[0], 0, f"MuJoCo found a non-finite state at dof {dof}")


def _raise_state(s: Slot, k: int) -> None:
    """Names the failed check at step k: non-finite state, joint limit, else the barrier."""
    q, dq, slot = s.q, s.dq, s.task.slot
    if s.band.shape[2] != len(q) or s.log.shape[2] != len(q) or k >= len(s.band):
        raise ModelError(f"task {s.name!r}: the band or logs do not fit the slot at step {k}")
    bad = ~np.isfinite(q) | ~np.isfinite(dq)
    if bad.any():
        raise CheckFailedError("nan", s, int(np.argmax(bad)), "state is not finite")
    beyond = (q <= slot.q_lower - s.margin) | (q >= slot.q_upper + s.margin)
    if beyond.any() or not s.stop_barrier:
        j = int(np.argmax(np.maximum(slot.q_lower - q, q - slot.q_upper)))
        raise CheckFailedError(
            "joint_limit",
            s,
            j,
            f"joint beyond its limit (q = {q[j]:.4f} rad, "
            f"range [{slot.q_lower[j]:.4f}, {slot.q_upper[j]:.4f}] rad)",
        )
    b = s.task.bounds
    e1 = q - s.task.reference.q[k]
    j = int(np.argmin(np.minimum(b.kb[k] - e1, e1 + b.ka[k])))
    raise CheckFailedError(
        "barrier",
        s,
        j,
        f"position error left the barrier (e1 = {e1[j]:.4g} rad, "
        f"allowed ({-b.ka[k, j]:.4g}, {b.kb[k, j]:.4g}) rad)",
    )
