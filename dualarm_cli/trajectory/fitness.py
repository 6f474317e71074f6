"""Fitness of paper eq (9) on the time intervals, batched over a population (§3.1, §5.2).

Read as ``f = w1 S1² + w2 S2 + n Pv + m Pa`` (``docs/decisions.md``) with ``S1 = t_f``,
``S2 = Σ_joints ∫₀^t_f jerk² dt`` (exact: 3-point Gauss–Legendre on every piece, jerk being
quadratic there), and ``Pv``, ``Pa`` the sums, over a dense fixed sampling (fractions
``k/K``, k = 0…K−1, of every interval), of the squared amounts by which ``|v|`` exceeds
Vmax and ``|a|`` exceeds Amax. Joints whose waypoints do not move (span below
``static_joint_tolerance_rad``) are left out: every term of theirs is below 1e-12.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property
from typing import NamedTuple

import numpy as np

from dualarm_cli import paper
from dualarm_cli.errors import DualarmError
from dualarm_cli.trajectory import kernel_api
from dualarm_cli.trajectory.bspline import (
    GAUSS_NODES,
    GAUSS_WEIGHTS,
    QuinticSplines,
    fit,
    hermite_basis,
)


@dataclass(frozen=True)
class FitnessSettings:
    """Limits, weights and sampling of eq (9); defaults are the paper's §5.2 values.

    Attributes:
        max_velocity_rad_s, max_acceleration_rad_s2: Vmax [rad/s], Amax [rad/s²].
        weight_time, weight_jerk, weight_velocity, weight_acceleration: w1 [1/s²], w2, n, m.
        samples_per_interval: K of the fixed sampling of Pv and Pa (fractions k/K).
        check_samples_per_interval: Denser sampling used to check a result's limits.
        feasibility_margin: Relative extra time scaling when a result is scaled onto
            the limits (:mod:`dualarm_cli.optimize.feasible`).
        static_joint_tolerance_rad: Joints whose waypoints span less than this are left out.
    """

    max_velocity_rad_s: float = paper.MAX_VELOCITY_RAD_S
    max_acceleration_rad_s2: float = paper.MAX_ACCELERATION_RAD_S2
    weight_time: float = paper.FITNESS_WEIGHTS[0]
    weight_jerk: float = paper.FITNESS_WEIGHTS[1]
    weight_velocity: float = paper.FITNESS_WEIGHTS[2]
    weight_acceleration: float = paper.FITNESS_WEIGHTS[3]
    samples_per_interval: int = 10
    check_samples_per_interval: int = 200
    feasibility_margin: float = 1e-4
    static_joint_tolerance_rad: float = 1e-9

    def __post_init__(self) -> None:
        if not (self.max_velocity_rad_s > 0 and self.max_acceleration_rad_s2 > 0):
            raise DualarmError("FitnessSettings: the velocity and acceleration limits must be > 0")
        if self.samples_per_interval < 2 or self.check_samples_per_interval < 2:
            raise DualarmError("FitnessSettings: samples per interval must be ≥ 2")


class FitnessParts(NamedTuple):
    """Eq (9) and its parts, each shape (B,) (or float for one interval vector).

    Attributes:
        total: f.
        t_f: S1 [s].
        jerk_integral: S2 [rad²/s⁵].
        velocity_penalty: Pv [rad²/s²].
        acceleration_penalty: Pa [rad²/s⁴].
    """

    total: np.ndarray
    t_f: np.ndarray
    jerk_integral: np.ndarray
    velocity_penalty: np.ndarray
    acceleration_penalty: np.ndarray


class Peaks(NamedTuple):
    """Largest |v| [rad/s] and |a| [rad/s²] over all joints, shape (B,) each."""

    velocity: np.ndarray
    acceleration: np.ndarray


def sample_fractions(k: int) -> np.ndarray:
    """The fixed sampling of every interval: fractions k/K, k = 0…K−1 (the end has v = a = 0)."""
    return np.arange(k) / k


@dataclass(frozen=True, eq=False)
class TrajectoryFitness:
    """Callable fitness of eq (9) for the fixed master waypoints.

    Attributes:
        waypoints: Master waypoints [rad], (n + 1, 7), all joints.
        cfg: Limits, weights and sampling.
        moving: Indices of the joints that enter the fitness.
    """

    waypoints: np.ndarray
    cfg: FitnessSettings
    moving: np.ndarray
    _basis: tuple[np.ndarray, np.ndarray, np.ndarray]
    _k: int

    @property
    def n_intervals(self) -> int:
        return len(self.waypoints) - 1

    def splines(self, intervals: np.ndarray) -> QuinticSplines:
        """Splines of the moving joints for a batch (B, n) or one vector (n,)."""
        return fit(intervals, self.waypoints[:, self.moving])

    def parts(self, intervals: np.ndarray) -> FitnessParts:
        """All parts of eq (9); a 1-D input gives floats, a (B, n) input arrays (B,).

        Evaluated by the compiled kernel of :mod:`.kernel`, or by :meth:`parts_reference`
        when ``DUALARM_KERNEL=numpy``; the two agree to 1e-12.
        """
        x = np.asarray(intervals, float)
        out = kernel_api.parts(self, x)
        if out is None:
            return self.parts_reference(x)
        return FitnessParts(*out[:, 0].tolist()) if x.ndim == 1 else FitnessParts(*out)

    @cached_property
    def kernel_inputs(self) -> kernel_api.KernelInputs:
        """Moving joints' waypoints and basis tables laid out for the compiled kernel."""
        return kernel_api.inputs(self.waypoints[:, self.moving], self._basis, self.cfg)

    def parts_reference(self, intervals: np.ndarray) -> FitnessParts:
        """:meth:`parts` in NumPy (batched spline solve, then sampling): the reference."""
        x = np.asarray(intervals, float)
        single = x.ndim == 1
        sp = self.splines(x)
        c = self.cfg
        h = sp.h
        B = len(h)
        u = sp.scaled_pieces()  # (B, n, J, 6)
        inv = 1.0 / h[:, :, None, None]
        u1 = (u * inv).reshape(-1, 6)
        u2 = (u1.reshape(u.shape) * inv).reshape(-1, 6)
        u3 = (u2.reshape(u.shape) * inv).reshape(-1, 6)
        pv = _excess_squared(u1 @ self._basis[0], c.max_velocity_rad_s, B)
        pa = _excess_squared(u2 @ self._basis[1], c.max_acceleration_rad_s2, B)
        jerk = u3 @ self._basis[2]  # (B·n·J, 3) at the Gauss nodes
        s2 = ((jerk * jerk) @ GAUSS_WEIGHTS).reshape((*h.shape, -1)).sum(axis=2)
        s2 = np.einsum("bn,bn->b", s2, h)
        t_f = h.sum(axis=1)
        total = (
            c.weight_time * t_f**2
            + c.weight_jerk * s2
            + c.weight_velocity * pv
            + c.weight_acceleration * pa
        )
        out = FitnessParts(total, t_f, s2, pv, pa)
        return FitnessParts(*(float(p[0]) for p in out)) if single else out

    def __call__(self, intervals: np.ndarray) -> np.ndarray | float:
        """f of eq (9): float for one vector (n,), array (B,) for a batch (B, n)."""
        x = np.asarray(intervals, float)
        out = kernel_api.parts(self, x)  # the GA's hot path: no FitnessParts built
        if out is None:
            return self.parts_reference(x).total
        return float(out[0, 0]) if x.ndim == 1 else out[0]

    def peaks(
        self, intervals: np.ndarray, samples_per_interval: int | None = None, joints: str = "moving"
    ) -> Peaks:
        """Largest |v|, |a| on a (denser) fixed sampling, including the last knot.

        Args:
            intervals: (B, n) or (n,) [s].
            samples_per_interval: Default ``check_samples_per_interval``.
            joints: ``moving`` or ``all`` (all seven, static ones included).
        """
        k = samples_per_interval or self.cfg.check_samples_per_interval
        q = self.waypoints if joints == "all" else self.waypoints[:, self.moving]
        sp = fit(intervals, q)
        s = np.linspace(0.0, 1.0, k + 1)
        v = np.abs(sp.at_fractions(s, 1)).max(axis=(1, 2, 3))
        a = np.abs(sp.at_fractions(s, 2)).max(axis=(1, 2, 3))
        return Peaks(v, a)


def _excess_squared(values: np.ndarray, limit: float, batch: int) -> np.ndarray:
    """Σ max(|x| − limit, 0)² per member; ``values`` (batch · …, K) is overwritten."""
    np.abs(values, out=values)
    values -= limit
    np.maximum(values, 0.0, out=values)
    flat = values.reshape(batch, 1, -1)
    return (flat @ flat.transpose(0, 2, 1))[:, 0, 0]


def make_fitness(waypoints: np.ndarray, cfg: FitnessSettings | None = None) -> TrajectoryFitness:
    """Builds eq (9) for master waypoints (n + 1, J), n ≥ 2 (default settings: the paper's).

    Raises:
        DualarmError: if the waypoints are not a finite (n + 1, J) array, or none moves.
    """
    cfg = cfg or FitnessSettings()
    q = np.asarray(waypoints, float)
    if q.ndim != 2 or len(q) < 3 or not np.all(np.isfinite(q)):
        raise DualarmError(f"waypoints must be a finite (n + 1, J) array with n ≥ 2, got {q.shape}")
    span = q.max(axis=0) - q.min(axis=0)
    moving = np.flatnonzero(span > cfg.static_joint_tolerance_rad)
    if len(moving) == 0:
        raise DualarmError("no joint moves between the waypoints: nothing to optimize")
    k = cfg.samples_per_interval
    s = sample_fractions(k)
    basis = (hermite_basis(s, 1), hermite_basis(s, 2), hermite_basis(GAUSS_NODES, 3))
    return TrajectoryFitness(q, cfg, moving, basis, k)
