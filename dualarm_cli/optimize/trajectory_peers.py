"""The trajectory itself compared across planners: duration, jerk, eq (9), peaks (§5.2).

A method's result is a vector of intervals; its trajectory is the clamped quintic spline
of :mod:`dualarm_cli.trajectory.bspline` through the master waypoints. Beside eq (9)'s
parts, every trajectory is resampled densely (fractions k/K of every piece, the ends
included) for the largest |v|, |a| and |jerk| of any joint; |v| and |a| are given as
fractions of Vmax and Amax of eq (8) (1 is on the limit), |jerk| in rad/s³ (eq 8 sets
no jerk limit). The waypoints timed by toppra use toppra's time stamps at the waypoints
as the intervals of the same spline; the spline between the waypoints is not toppra's
path, so its peaks may exceed the limits toppra met.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from dualarm_cli.trajectory.bspline import fit
from dualarm_cli.trajectory.fitness import TrajectoryFitness


class TrajectoryRow(NamedTuple):
    """One trajectory's figures.

    Attributes:
        t_f: Duration [s]. jerk_integral: S2 [rad²/s⁵]. fitness: Eq (9) with penalties.
        velocity_fraction, acceleration_fraction: Peak |v| / Vmax and |a| / Amax.
        peak_jerk: Peak |jerk| [rad/s³].
    """

    t_f: float
    jerk_integral: float
    fitness: float
    velocity_fraction: float
    acceleration_fraction: float
    peak_jerk: float


def dense_peaks(
    waypoints: np.ndarray, intervals: np.ndarray, samples_per_interval: int
) -> tuple[float, float, float]:
    """Largest |v| [rad/s], |a| [rad/s²] and |jerk| [rad/s³] over joints and a dense sampling.

    Args:
        waypoints: (n + 1, J) [rad]. intervals: (n,) [s].
        samples_per_interval: K; fractions k/K, k = 0…K, of every piece.
    """
    sp = fit(intervals, waypoints)
    s = np.linspace(0.0, 1.0, samples_per_interval + 1)
    v, a, j = (float(np.abs(sp.at_fractions(s, order)).max()) for order in (1, 2, 3))
    return v, a, j


def trajectory_row(fitness: TrajectoryFitness, intervals: np.ndarray) -> TrajectoryRow:
    """Eq (9) parts and the dense peaks of the trajectory of ``intervals`` (n,) [s].

    All seven joints are resampled (the static ones have no motion); the sampling is the
    fitness's ``check_samples_per_interval``, the one results are checked on.
    """
    c = fitness.cfg
    x = np.asarray(intervals, float)
    p = fitness.parts(x)
    v, a, j = dense_peaks(fitness.waypoints, x, c.check_samples_per_interval)
    return TrajectoryRow(
        p.t_f,
        p.jerk_integral,
        p.total,
        v / c.max_velocity_rad_s,
        a / c.max_acceleration_rad_s2,
        j,
    )


def intervals_from_times(times: np.ndarray) -> np.ndarray:
    """Intervals [s] (n,) between consecutive waypoint times [s] (n + 1,)."""
    return np.diff(np.asarray(times, float))
