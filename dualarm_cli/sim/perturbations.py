"""What the plant adds that the controller does not know: external torques and sensor noise.

Beyond the paper (robustness cases): an external joint-torque disturbance ``τ_d(t)``
(eq (19) has it, the paper never sizes it) made of a sinusoid and a step, and white
Gaussian noise on the measured joint positions and velocities. Both are sampled once for
the whole run on the control grid, so the runner only indexes arrays.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class SensorNoise(NamedTuple):
    """Additive measurement noise on the control grid.

    Attributes:
        q: Position noise [rad], (n, dof). dq: Velocity noise [rad/s], (n, dof).
    """

    q: np.ndarray
    dq: np.ndarray


def joint_disturbance(
    t: np.ndarray, sine_amplitude_nm, sine_frequency_rad_s: float, step_nm, step_time_s: float
) -> np.ndarray:
    """``τ_d(t) = a sin(ω t) + b [t ≥ t_step]`` per joint [N·m], shape (n, dof).

    Args:
        t: Times [s], (n,).
        sine_amplitude_nm: a [N·m], (dof,). sine_frequency_rad_s: ω [rad/s].
        step_nm: b [N·m], (dof,). step_time_s: t_step [s].
    """
    t = np.asarray(t, float)[:, None]
    a, b = np.asarray(sine_amplitude_nm, float), np.asarray(step_nm, float)
    return a * np.sin(sine_frequency_rad_s * t) + b * (t >= step_time_s)


def sensor_noise(
    rng: np.random.Generator, n: int, dof: int, q_std_rad: float, dq_std_rad_s: float
) -> SensorNoise:
    """Independent zero-mean Gaussian noise, drawn from ``rng`` for all n steps at once."""
    return SensorNoise(
        q_std_rad * rng.standard_normal((n, dof)), dq_std_rad_s * rng.standard_normal((n, dof))
    )
