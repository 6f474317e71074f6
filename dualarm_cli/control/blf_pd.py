"""Time-varying output-constrained PD control with an asymmetric barrier Lyapunov function (§4).

Paper §4, eqs (14)–(21), with the printed gaps filled from Tee, Ren & Ge (Automatica
2011) as derived in ``docs/control.md``:

* eq (15): ``α = θ̇d − (k1 + s) e1``, ``s_i = sqrt((k̇_a/k_a)² + (k̇_b/k_b)² + β_i)``;
* eq (16): ``ξ = h ξ_b + (1 − h) ξ_a`` with ``ξ_a = e1/k_a``, ``ξ_b = e1/k_b``, ``h = [e1 > 0]``;
* eq (18)/(20): ``A_i = u_i e1_i^(2p−1)``, ``u_i = h/(k_b^2p − e1^2p) + (1 − h)/(k_a^2p − e1^2p)``
  (the printed ``u_i`` has ``e_b^(2p−1) − e_2^(2p−1)``, a garbling of this);
* eq (21): ``τ = −K_f [K2 e2 + v̂ + c_b A] (+ ĝ(q))`` with ``e2 = θ̇ − α`` and the adaptive
  term ``v̂`` of the σ-modified gradient law ``v̂̇ = k3 e2 − k4 v̂`` (the printed
  ``K3 e1 + K4 v ė1`` cannot be parsed; ``adaptive_law`` selects the other readings).

``c_b`` (``barrier_gain``) is 1 in the paper; ``ĝ(q)`` is the optional Pinocchio gravity.
:func:`blf_pd_law` is the law as a pure function of one time sample; :class:`BLFController`
is the same law stepped by the runner, with every time-only term precomputed.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from dualarm_cli import paper
from dualarm_cli.control import blf_kernel
from dualarm_cli.control.base import check_reference
from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.errors import ModelError
from dualarm_cli.robot.model import NQ, Arm
from dualarm_cli.runtime.kernel_switch import use_numba

ADAPTIVE_LAWS = ("sigma", "integral", "pd_terms", "none")


@dataclass(frozen=True)
class BLFGains:
    """Gains of eqs (15)–(21), per joint where the paper has a diagonal matrix.

    Attributes:
        k1: k_1i of α [1/s], shape (dof,).
        beta: β_i of s_i [1/s²], shape (dof,), > 0.
        k2: Diagonal of K2 [1/s], shape (dof,); the paper requires > 0.5.
        kf: Diagonal of the inertia estimate K_f [kg·m²], shape (dof,).
        k3, k4: Factors of the adaptive law; for ``sigma``: rate [1/s²] and leakage [1/s].
        p: Exponent of the barrier (integer ≥ 1).
        adaptive_law: ``sigma`` (v̂̇ = k3 e2 − k4 v̂), ``integral`` (v̂̇ = k3 e1 + k4 ė1),
            ``pd_terms`` (k3 e1 + k4 ė1 added directly, no state) or ``none``.
        barrier_gain: c_b multiplying A [rad²/s²]; 1 in the paper.
        xi_max: |ξ| is clipped to this below 1 so the torque stays finite on a noisy
            measurement that crosses the bound.
    """

    k1: np.ndarray
    beta: np.ndarray
    k2: np.ndarray
    kf: np.ndarray
    k3: float = paper.GAINS.k3
    k4: float = paper.GAINS.k4
    p: int = 1
    adaptive_law: str = "sigma"
    barrier_gain: float = 1.0
    xi_max: float = 1.0 - 1e-6

    def __post_init__(self) -> None:
        if self.adaptive_law not in ADAPTIVE_LAWS:
            raise ModelError(
                f"unknown adaptive law {self.adaptive_law!r}; laws are: {', '.join(ADAPTIVE_LAWS)}"
            )


def paper_gains(dof: int = NQ, **overrides) -> BLFGains:
    """The §6 gains (:data:`dualarm_cli.paper.GAINS`): k1 = 0.1, β = 0.2, k2 = 30, k3 = 5,
    k4 = 1, K_f = 0.4 diag(3,4,4,4,4,3,2), for ``dof`` joints (a multiple of 7: the
    per-joint pattern tiled, one copy per arm); ``overrides`` replace fields."""
    g = paper.GAINS
    base = dict(
        k1=np.full(dof, g.k1),
        beta=np.full(dof, g.beta),
        k2=np.full(dof, g.k2),
        kf=np.tile(g.kf_scale * np.array(g.kf_diag), _copies(dof)),
        k3=g.k3,
        k4=g.k4,
    )
    base.update(overrides)
    return BLFGains(**base)


def _copies(dof: int) -> int:
    if dof < NQ or dof % NQ:
        raise ModelError(f"dof must be a positive multiple of {NQ} (one arm or more), got {dof}")
    return dof // NQ


def barrier_rate(ka, kb, dka, dkb, beta) -> np.ndarray:
    """``s = sqrt((k̇_a/k_a)² + (k̇_b/k_b)² + β)`` of eq (15) [1/s], elementwise."""
    return np.sqrt((dka / ka) ** 2 + (dkb / kb) ** 2 + beta)


def virtual_control(e1, dq_d, k1, s) -> np.ndarray:
    """``α = θ̇d − (k1 + s) e1`` of eq (15) [rad/s]."""
    return dq_d - (k1 + s) * e1


class NormalizedError(NamedTuple):
    """Eq (16): ``ξ_a = e1/k_a``, ``ξ_b = e1/k_b``, ``h = [e1 > 0]``, ``ξ = h ξ_b + (1−h) ξ_a``."""

    xi_a: np.ndarray
    xi_b: np.ndarray
    xi: np.ndarray
    h: np.ndarray


def normalized_error(e1, ka, kb) -> NormalizedError:
    """Normalized errors of eq (16); ``|ξ| < 1`` exactly when ``−k_a < e1 < k_b`` (Lemma 2)."""
    xi_a, xi_b = e1 / ka, e1 / kb
    h = (np.asarray(e1) > 0).astype(float)
    return NormalizedError(xi_a, xi_b, h * xi_b + (1.0 - h) * xi_a, h)


def barrier_term(e1, ka, kb, p: int = 1, xi_max: float | None = None) -> np.ndarray:
    """``A_i = u_i e1^(2p−1) = ξ^(2p−1) / (k (1 − ξ^2p))``, ``k = k_b if e1 > 0 else k_a`` [1/rad].

    This is ∂V1/∂e1 of the barrier ``V1 = 1/(2p) log(1/(1 − ξ^2p))``; it grows without bound
    as the error approaches either bound.

    Args:
        e1: Position error [rad]. ka, kb: Error bounds [rad], > 0. p: Exponent (≥ 1).
        xi_max: If given, ξ is clipped to ``[−xi_max, xi_max]`` first.
    """
    k = np.where(np.asarray(e1) > 0, kb, ka)
    xi = np.asarray(e1) / k
    if xi_max is not None:
        xi = np.clip(xi, -xi_max, xi_max)
    return xi ** (2 * p - 1) / (k * (1.0 - xi ** (2 * p)))


class BLFStep(NamedTuple):
    """One evaluation of the law; every field (dof,).

    Attributes:
        tau: Joint torques [N·m]. e1: θ − θd [rad]. e2: θ̇ − α [rad/s].
        alpha: Virtual control [rad/s]. s: Barrier rate [1/s]. xi: Normalized error.
        A: Barrier term [1/rad]. v_hat_dot: Rate of the adaptive term [rad/s³].
    """

    tau: np.ndarray
    e1: np.ndarray
    e2: np.ndarray
    alpha: np.ndarray
    s: np.ndarray
    xi: np.ndarray
    A: np.ndarray
    v_hat_dot: np.ndarray


def blf_pd_law(
    q, dq, q_d, dq_d, bounds: ErrorBounds, v_hat, gains: BLFGains, tau_gravity=None
) -> BLFStep:
    """Torque of eq (21) at one time sample (pure; no state is changed).

    Args:
        q, dq: Measured joint positions [rad] and velocities [rad/s], (dof,).
        q_d, dq_d: Desired θd [rad] and θ̇d [rad/s], (dof,). (θ̈d is not used: the law is
            model-free; the model's ``α̇`` is part of the lumped error ε of eq (22).)
        bounds: ``k_a, k_b, k̇_a, k̇_b`` at this time, each (dof,).
        v_hat: Current adaptive term v̂ [rad/s²], (dof,).
        gains: The gains.
        tau_gravity: Optional gravity torques ĝ(q) [N·m] added to the law, (dof,).
    """
    g = gains
    e1, de1 = q - q_d, dq - dq_d
    s = barrier_rate(bounds.ka, bounds.kb, bounds.dka, bounds.dkb, g.beta)
    alpha = virtual_control(e1, dq_d, g.k1, s)
    e2 = dq - alpha
    xi = normalized_error(e1, bounds.ka, bounds.kb).xi
    A = barrier_term(e1, bounds.ka, bounds.kb, g.p, g.xi_max)
    bracket = g.k2 * e2 + g.barrier_gain * A
    if g.adaptive_law == "sigma":
        bracket, v_dot = bracket + v_hat, g.k3 * e2 - g.k4 * v_hat
    elif g.adaptive_law == "integral":
        bracket, v_dot = bracket + v_hat, g.k3 * e1 + g.k4 * de1
    elif g.adaptive_law == "pd_terms":
        bracket, v_dot = bracket + g.k3 * e1 + g.k4 * de1, np.zeros_like(e1)
    else:
        v_dot = np.zeros_like(e1)
    tau = -g.kf * bracket
    if tau_gravity is not None:
        tau = tau + tau_gravity
    return BLFStep(tau, e1, e2, alpha, s, xi, A, v_dot)


class BLFController:
    """Eq (21) stepped at the control rate; holds only the adaptive term v̂.

    Args:
        gains: The gains (:func:`paper_gains` for §6).
        gravity: An :class:`Arm` whose Pinocchio gravity ``ĝ(q)`` is added, or ``None`` for
            the law as printed.
        name: Identifier used in logs and tables.
    """

    uses_barrier = True

    def __init__(self, gains: BLFGains, gravity: Arm | None = None, name: str = "blf") -> None:
        self.gains, self.gravity, self.name = gains, gravity, name
        self.dof = len(gains.kf)

    def start(self, reference: JointReference, bounds: ErrorBounds | None, dt: float) -> None:
        if bounds is None:
            raise ModelError(f"controller {self.name!r} needs error bounds (eq 14)")
        check_reference(reference, self.dof)
        g, n = self.gains, self.dof
        self.dt = float(dt)
        self._q_d, self._dq_d = reference.q, reference.dq
        self._ka, self._kb = bounds.ka, bounds.kb
        self._c = g.k1 + barrier_rate(bounds.ka, bounds.kb, bounds.dka, bounds.dkb, g.beta)
        # the compiled step, or the same function as plain Python (the reference path)
        self._numba = use_numba()
        self._kernel = blf_kernel.compiled() if self._numba else blf_kernel.blf_step
        # τ and v̂ share one (2, dof) buffer: the compiled step takes few arguments, each
        # array argument costing a fraction of a microsecond to unbox
        self._state = np.zeros((2, n))
        self._tau, self.v_hat = self._state[0], self._state[1]
        self._zero_gravity = np.zeros(n)
        self._table = blf_kernel.time_table(self._q_d, self._dq_d, self._c, self._ka, self._kb)
        self._consts = blf_kernel.constants(g, self.dt)
        self._law = blf_kernel.LAW_CODES[g.adaptive_law]
        self._p, self._xi_max = int(g.p), float(g.xi_max)

    @property
    def backend(self) -> str:
        """``numba`` (the compiled step) or ``numpy`` (the reference), as chosen at start."""
        return "numba" if getattr(self, "_numba", True) else "numpy"

    def torque(self, k: int, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        gravity = self.gravity  # read each step: the load estimator swaps it mid-run
        g = (
            self._zero_gravity
            if gravity is None
            else pin.computeGeneralizedGravity(gravity.model, gravity.data, q)
        )
        self._kernel(
            k, q, dq, self._table, self._consts, self._state, g, self._p, self._law, self._xi_max
        )
        return self._tau
