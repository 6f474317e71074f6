"""Is a linear joint feedback stable when sampled at the control rate?

Near the reference every controller of this package is, to first order, a joint PD:
``τ = −K_p e − K_d ė`` (the barrier PD with ``K_p = K_f (k2 (k1 + s) + c_b/k²)``,
``K_d = K_f k2``). MuJoCo integrates ``M v̇ = τ − D v + …`` with the torque held over the
step and the joint damping ``D`` implicit (``implicitfast``), then ``q ← q + h v⁺``:

    (M + h D) v⁺ = M v − h (K_p e + K_d v),     e⁺ = e + h v⁺.

The closed loop is stable at period ``h`` when the spectral radius of this map is < 1. For
one joint with inertia ``m`` the velocity loop alone, ``v⁺ = (m − h K_d)/(m + h D) v``, needs
``h K_d < 2m + h D``: light links with no reflected rotor inertia and a large ``K_d`` break
it. (``velocity_ratio = h K_d / (m + h D)`` below 2 is the same test only when D = 0.)
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


def sampled_pd_map(
    M: np.ndarray, kp: np.ndarray, kd: np.ndarray, h: float, joint_damping: np.ndarray | None = None
) -> np.ndarray:
    """Transition matrix (2n, 2n) of the state ``(e, ė)`` over one control period.

    Args:
        M: Joint-space inertia at the configuration [kg·m²], (n, n).
        kp, kd: Diagonal stiffness [N·m/rad] and damping [N·m·s/rad], (n,).
        h: Control period [s].
        joint_damping: Viscous joint damping integrated implicitly [N·m·s/rad], (n,).
    """
    n = len(M)
    D = np.zeros(n) if joint_damping is None else np.asarray(joint_damping, float)
    Minv = np.linalg.inv(M + h * np.diag(D))
    Av_e = -h * Minv @ np.diag(kp)  # v⁺ = Av_e e + Av_v v
    Av_v = Minv @ (M - h * np.diag(kd))
    top = np.hstack([np.eye(n) + h * Av_e, h * Av_v])  # e⁺ = e + h v⁺
    return np.vstack([top, np.hstack([Av_e, Av_v])])


def spectral_radius(T: np.ndarray) -> float:
    """Largest eigenvalue modulus of a square matrix."""
    return float(np.abs(np.linalg.eigvals(T)).max())


class StabilityScan(NamedTuple):
    """Spectral radii of the sampled loop over configurations.

    Attributes:
        radius: One per configuration, (m,). worst: max of ``radius``.
        worst_joint: Joint (1-based) with the largest single-joint ratio ``h K_d / m_ii``.
        velocity_ratio: ``h K_d / (M_ii + h D)`` per joint at its lightest configuration, (n,).
    """

    radius: np.ndarray
    worst: float
    worst_joint: int
    velocity_ratio: np.ndarray


def scan(
    mass_matrices: np.ndarray,
    kp: np.ndarray,
    kd: np.ndarray,
    h: float,
    joint_damping: np.ndarray | None = None,
) -> StabilityScan:
    """Spectral radius of :func:`sampled_pd_map` at each inertia of ``mass_matrices`` (m, n, n)."""
    D = np.zeros(len(kp)) if joint_damping is None else np.asarray(joint_damping, float)
    radius = np.array([spectral_radius(sampled_pd_map(M, kp, kd, h, D)) for M in mass_matrices])
    m_min = np.array([np.diag(M) for M in mass_matrices]).min(axis=0)
    ratio = h * np.asarray(kd, float) / (m_min + h * D)
    return StabilityScan(radius, float(radius.max()), int(ratio.argmax()) + 1, ratio)
