"""Weighing an unknown load with the arms before the lift, then modelling it (paper §6).

The paper (§6) claims robustness to the 10 kg box without saying how its weight is taken
up. When no controller knows the box's mass, the box rests on its support during the hold
and the joint torques say nothing about it. :class:`LoadEstimator` wraps a joint controller
whose gravity model is the bare arm(s) and, during the hold before the lift:

1. **lift-off** (``lift_start_s`` for ``lift_s``): the held reference is raised by
   ``δq = J⁺ (0, 0, δz, 0, 0, 0)`` (smoothly), so both flanges rise ``δz`` with the
   orientation fixed, and a vertical integral force at each flange,
   ``F_I = −k_I ∫ e_z dt``, ``τ_I = J_zᵀ F_I`` (``e_z = J_z (e1 − δq)`` the flange's height
   error, ``k_I = K_zz ω_i`` with ``K_zz`` the PD's vertical stiffness at the flange, no
   leakage), takes up whatever load that needs — along the one direction the load acts,
   so nothing winds up against the closed chain of the two arms and the box;
2. **weighing** (``measure_start_s`` for ``measure_s``): the mean of ``τ − g_arm(q)``
   (commanded torque minus the bare arm's gravity, the quasi-static external torque) over
   the window gives each flange's wrench by least squares, ``J(q)ᵀ f = g_arm(q) − τ``
   (world-aligned flange frame), and the arm's share of the load ``m_s = −f_z / g``;
3. **hand-over** (``feed_s`` after the weighing): the share, as a point mass at the grasp
   (the ``half_at_grasp`` model of :mod:`dualarm_cli.robot.payload` with the estimate), is
   faded into the gravity model (``3x² − 2x³``) while the integral term and the reference
   offset fade out; afterwards the inner controller runs with the estimated model.

Only this wrapper sees torques; the controller it wraps never knows the box's mass.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from dualarm_cli.control.load_ramp import smoothstep
from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.errors import ModelError
from dualarm_cli.numerics import least_squares, matmul, matvec, min_norm_solve, norm, solve_spd
from dualarm_cli.robot.model import NQ, Arm
from dualarm_cli.robot.payload import FlangePayload, StackedArms, arm_with_payload

#: Standard gravity [m/s²] (Pinocchio's model gravity is (0, 0, −9.81)).
GRAVITY_M_S2 = 9.81


@dataclass(frozen=True)
class EstimatorTiming:
    """When the estimator lifts, weighs and hands over [s], and how hard it lifts.

    Attributes:
        lift_start_s, lift_s: Start and duration of the lift-off ramp [s].
        lift_height_m: Flange rise δz during the weighing [m].
        integral_rate_rad_s: ω_i of ``k_I = K_zz ω_i`` [rad/s].
        measure_start_s, measure_s: Averaging window of the torques [s].
        feed_s: Duration of the hand-over after the window [s].
        force_rate_n_s: > 0: take the load up by a vertical force ramping at this rate
            [N/s] from ``lift_start_s`` with the reference held, until a flange rises
            ``lift_detect_m`` [m] (the box is off its support); then the reference rises
            ``lift_height_m`` over ``lift_s`` and the integral holds it. The offset stays
            through the hand-over and is lowered from ``offset_fade_start_s`` over
            ``offset_fade_s`` [s], during the lift. 0: the reference rises from
            ``lift_start_s`` and the integral alone takes the load up.
        load_feedforward: ``gravity``: the estimated load enters the gravity model only;
            ``dynamics``: also its inertial torques along the reference,
            ``RNEA_loaded(q, θ̇d, θ̈d) − RNEA_arm(q, θ̇d, θ̈d)``.
    """

    lift_start_s: float = 0.1
    lift_s: float = 0.6
    lift_height_m: float = 0.0015
    integral_rate_rad_s: float = 6.0
    measure_start_s: float = 2.8
    measure_s: float = 0.4
    feed_s: float = 0.6
    force_rate_n_s: float = 30.0
    lift_detect_m: float = 2e-4
    offset_fade_start_s: float = 4.0
    offset_fade_s: float = 1.0
    load_feedforward: str = "dynamics"

    @property
    def end_s(self) -> float:
        return self.measure_start_s + self.measure_s + self.feed_s


class LoadEstimate(NamedTuple):
    """What the weighing found, per arm in slot order.

    Attributes:
        share_kg: Each arm's share of the load ``−f_z / g`` [kg] (arms,).
        wrench: Each flange's wrench from the box, world axes (f [N], m [N·m]), (arms, 6).
        residual_nm: RMS of ``Jᵀ f − (g_arm − τ)`` per arm [N·m] (arms,).
        time_s: When the estimate was taken [s].
    """

    share_kg: np.ndarray
    wrench: np.ndarray
    residual_nm: np.ndarray
    time_s: float

    @property
    def mass_kg(self) -> float:
        return float(self.share_kg.sum())


class LoadEstimator:
    """A joint controller that weighs its load during the hold, then models it.

    Args:
        inner: The controller, built with the bare arms' gravity (box unknown); if it has a
            ``gravity`` attribute (the built-ins), it is switched to the estimated model
            after the hand-over.
        arms: The bare Pinocchio arms of the slot, in joint order (7 joints each).
        kp: Stiffness of the inner loop's linear part [N·m/rad] (dof,), for ``K_zz``.
        timing: The windows.
        torque_error: What the joint-torque sensor adds to the torque it reads [N·m]
            (n, dof) on the control grid (bias and noise); ``None``: a perfect sensor.
    """

    def __init__(
        self,
        inner,
        arms: Sequence[Arm],
        kp: np.ndarray,
        timing: EstimatorTiming,
        torque_error: np.ndarray | None = None,
    ) -> None:
        if len(kp) != NQ * len(arms):
            raise ModelError(f"kp has {len(kp)} joints, the arms have {NQ * len(arms)}")
        t = timing
        if not (t.lift_start_s + t.lift_s <= t.measure_start_s):
            raise ModelError("the weighing window must start after the lift-off ramp")
        self.inner, self.arms, self.timing = inner, list(arms), timing
        self.kp = np.asarray(kp, float)
        self.torque_error = torque_error
        self.name = getattr(inner, "name", "")
        self.uses_barrier = getattr(inner, "uses_barrier", False)
        self.estimate: LoadEstimate | None = None

    def _offset(self, q0: np.ndarray) -> np.ndarray:
        """``δq = J⁺ (0, 0, δz, 0, 0, 0)`` per arm at ``q0`` [rad] (dof,)."""
        out = []
        for i, arm in enumerate(self.arms):
            J = self._jacobian(arm, q0[NQ * i : NQ * (i + 1)])
            out.append(min_norm_solve(J, np.array([0, 0, self.timing.lift_height_m, 0, 0, 0])))
        return np.concatenate(out)

    @staticmethod
    def _jacobian(arm: Arm, q: np.ndarray) -> np.ndarray:
        """Flange Jacobian (6, 7), rows (v, ω) in world axes (the base's rotation applied)."""
        J = pin.computeFrameJacobian(
            arm.model, arm.data, np.asarray(q, float), arm.flange_id, pin.LOCAL_WORLD_ALIGNED
        )
        R = arm.T_world_base[:3, :3]
        return np.vstack([matmul(R, J[:3]), matmul(R, J[3:])])

    def start(self, reference: JointReference, bounds: ErrorBounds | None, dt: float) -> None:
        self.inner.start(reference, bounds, dt)
        self.estimate, self.dt = None, float(dt)
        t, tm = reference.t, self.timing
        self.t = t
        if tm.force_rate_n_s > 0:  # the reference stays until the box is off its support
            self.level, self.level_rate = np.zeros(len(t)), np.zeros(len(t))
        else:
            rise = smoothstep((t - tm.lift_start_s) / tm.lift_s)
            self.level, self.level_rate = self._faded(rise, t)
        self.k_lift: int | None = None
        self.k_measure = int(np.searchsorted(t, tm.measure_start_s))
        self.k_estimate = int(np.searchsorted(t, tm.measure_start_s + tm.measure_s))
        fed = smoothstep((t - tm.measure_start_s - tm.measure_s) / tm.feed_s)
        self.fed = np.where(np.arange(len(t)) >= self.k_estimate, fed, 0.0)
        self.k_end = int(np.searchsorted(t, tm.end_s))
        if tm.force_rate_n_s <= 0:  # the lift-off offset fades out with the hand-over
            self.level[self.k_end :] = self.level_rate[self.k_end :] = 0.0
            self.level[: self.k_end] *= 1.0 - self.fed[: self.k_end]
            self.level_rate[: self.k_end] *= 1.0 - self.fed[: self.k_end]
        self.dq_offset = self._offset(reference.q[0])
        n = len(self.kp)
        # vertical rows of the flange Jacobians at the start (the weighing moves millimetres)
        self.jz = np.zeros((len(self.arms), n))
        self.ki = np.zeros(len(self.arms))
        for i, arm in enumerate(self.arms):
            sl = slice(NQ * i, NQ * (i + 1))
            J = self._jacobian(arm, reference.q[0, sl])
            self.jz[i, sl] = J[2]
            compliance = matmul(J / self.kp[sl], J.T)  # J K_p⁻¹ Jᵀ: flange compliance of the PD
            stiffness_z = solve_spd(compliance, np.eye(6)[2])[2]  # (compliance⁻¹)[2, 2]
            self.ki[i] = self.timing.integral_rate_rad_s * stiffness_z
        self.force = np.zeros(len(self.arms))
        self.sum_tau, self.sum_q, self.count = np.zeros(n), np.zeros(n), 0
        self.loaded: list[Arm] = []
        self._q_d, self._ref, self._switched = reference.q, reference, False

    def reference_shift(self, n: int) -> tuple[np.ndarray, np.ndarray]:
        """The weighing motion the inner controller tracked on top of the reference.

        Returns:
            ``(δθ(t_k), δθ̇(t_k))`` for the first ``n`` control steps [rad], [rad/s],
            (n, dof) each: the lift-off offset, faded out by the hand-over, zero after it.
            The run's errors are taken against ``θd + δθ``, so the lift-off is motion, not
            error.
        """
        return (
            self.level[:n, None] * self.dq_offset,
            self.level_rate[:n, None] * self.dq_offset,
        )

    @staticmethod
    def _faded(level: np.ndarray, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        rate = np.gradient(level, t) if len(t) > 1 else np.zeros_like(t)
        return level, rate

    def _lifted(self, k: int) -> None:
        """The box left its support at step k: the reference rises ``lift_height_m`` over
        ``lift_s`` from here, and is lowered again (``offset_fade_*``) once the box is
        carried by the model, during the lift."""
        tm, t = self.timing, self.t
        self.k_lift = k
        up = smoothstep((t - t[k]) / tm.lift_s) * (np.arange(len(t)) >= k)
        down = 1.0 - smoothstep((t - tm.offset_fade_start_s) / tm.offset_fade_s)
        self.level, self.level_rate = self._faded(up * down, t)

    def torque(self, k: int, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        q_s = q - self.level[k] * self.dq_offset
        dq_s = dq - self.level_rate[k] * self.dq_offset
        if k >= self.k_end:
            tau = self.inner.torque(k, q_s, dq_s)
            return tau if self._switched else tau + self._load_torque(k, q, 1.0)
        keep = 1.0 - self.fed[k]
        tau = self.inner.torque(k, q_s, dq_s).copy()
        if k < self.k_estimate:
            e_z = matvec(self.jz, q_s - self._q_d[k])  # each flange's height error [m]
            ramp = self.timing.force_rate_n_s
            if ramp > 0 and self.k_lift is None:
                if self.t[k] >= self.timing.lift_start_s:
                    self.force += self.dt * ramp
                if e_z.max() > self.timing.lift_detect_m:
                    self._lifted(k)
            else:
                self.force -= (self.dt * self.ki) * e_z
        tau += keep * matvec(self.jz.T, self.force)
        if self.k_measure <= k < self.k_estimate:
            self.sum_tau += tau if self.torque_error is None else tau + self.torque_error[k]
            self.sum_q += q
            self.count += 1
        elif k >= self.k_estimate:
            if self.estimate is None:
                self._weigh(k)
            tau += self._load_torque(k, q, self.fed[k])
        if k == self.k_end - 1:
            self._switch()
        return tau

    def _weigh(self, k: int) -> None:
        """Least squares of each flange's wrench from the window's mean torques."""
        if self.count == 0:
            raise ModelError("the weighing window holds no control step")
        tau, q = self.sum_tau / self.count, self.sum_q / self.count
        shares, wrenches, residuals = [], [], []
        for i, arm in enumerate(self.arms):
            sl = slice(NQ * i, NQ * (i + 1))
            external = arm.gravity(q[sl]) - tau[sl]  # = Jᵀ f, f the box's wrench on the flange
            J = self._jacobian(arm, q[sl])
            f = least_squares(J.T, external)
            shares.append(-f[2] / GRAVITY_M_S2)
            wrenches.append(f)
            residuals.append(norm(matvec(J.T, f) - external) / np.sqrt(len(external)))
        self.estimate = LoadEstimate(
            np.array(shares), np.array(wrenches), np.array(residuals), k * self.dt
        )
        self.loaded = [
            arm_with_payload(arm, FlangePayload(m, np.zeros(3), np.zeros((3, 3)))) if m > 0 else arm
            for arm, m in zip(self.arms, shares, strict=True)
        ]

    def _load_torque(self, k: int, q: np.ndarray, share: float) -> np.ndarray:
        """``share × (g_estimated(q) − g_arm(q))`` [N·m] (dof,), or with
        ``load_feedforward: dynamics`` the RNEA difference along the reference at step k."""
        out = np.empty(len(q))
        dynamics = self.timing.load_feedforward == "dynamics"
        for i, (arm, loaded) in enumerate(zip(self.arms, self.loaded, strict=True)):
            sl = slice(NQ * i, NQ * (i + 1))
            if dynamics:
                dq_d, ddq_d = self._ref.dq[k, sl], self._ref.ddq[k, sl]
                out[sl] = loaded.inverse_dynamics(q[sl], dq_d, ddq_d) - arm.inverse_dynamics(
                    q[sl], dq_d, ddq_d
                )
            else:
                out[sl] = loaded.gravity(q[sl]) - arm.gravity(q[sl])
        return share * out

    def _switch(self) -> None:
        """After the hand-over, the inner controller's own gravity model carries the load
        (with ``load_feedforward: dynamics`` the wrapper keeps adding the load's torques)."""
        if self.timing.load_feedforward == "dynamics":
            return
        gravity = getattr(self.inner, "gravity", None)
        if gravity is None or not self.loaded:
            return
        self.inner.gravity = StackedArms(*self.loaded) if len(self.loaded) == 2 else self.loaded[0]
        self._switched = True
