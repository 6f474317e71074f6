"""Time-optimal duration of the master waypoints under the same limits, from toppra.

A reference beside the GA (beyond the paper): TOPP-RA finds the fastest timing of a
*fixed geometric path* under |v| ≤ Vmax and |a| ≤ Amax per joint. The path here is the
clamped quintic spline through the waypoints with the uniform nominal timing as its path
parameter; the GA instead re-shapes the spline when it changes the intervals, so the
bound is a reference for t_f, not a strict lower bound on every spline the GA can build.
It ignores jerk, so its trajectory is not smooth enough to be a fitness competitor.
"""

from __future__ import annotations

import logging
import time
from typing import NamedTuple

import numpy as np

from dualarm_cli.errors import DualarmError
from dualarm_cli.trajectory.bspline import fit

log = logging.getLogger(__name__)


class ToppraBound(NamedTuple):
    """Time-optimal duration t_f [s], the wall time [s] to compute it, and the times [s]
    (n + 1,) at which the time-optimal motion passes the waypoints."""

    duration_s: float
    wall_time_s: float
    waypoint_times_s: np.ndarray | None = None


def times_at(gridpoints: np.ndarray, sd: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Times [s] at path parameters ``s`` of TOPP-RA's constant-acceleration timing.

    Between grid points ``ṡ²`` is linear in ``s``, so the time from grid point k to ``s``
    is exactly ``2 (s − s_k) / (ṡ_k + ṡ(s))``.

    Args:
        gridpoints: TOPP-RA's grid (N + 1,), ascending. sd: ``ṡ`` there (N + 1,).
        s: Path parameters (P,) within the grid.
    """
    ds = np.diff(gridpoints)
    t_grid = np.concatenate([[0.0], np.cumsum(2.0 * ds / (sd[:-1] + sd[1:]))])
    k = np.clip(np.searchsorted(gridpoints, s, side="right") - 1, 0, len(ds) - 1)
    x = sd**2
    x_s = x[k] + (x[k + 1] - x[k]) * (s - gridpoints[k]) / ds[k]
    part = s - gridpoints[k]
    with np.errstate(invalid="ignore", divide="ignore"):
        step = np.where(part > 0, 2.0 * part / (sd[k] + np.sqrt(np.maximum(x_s, 0.0))), 0.0)
    return t_grid[k] + step


def time_optimal_duration(
    waypoints: np.ndarray, max_velocity: float, max_acceleration: float, grid_points: int = 1000
) -> ToppraBound:
    """TOPP-RA duration of the path through ``waypoints`` (n + 1, J) [rad], waypoint i
    being at path parameter i / n, and the times at which it passes them.

    Raises:
        DualarmError: if toppra is missing or finds no feasible parametrization.
    """
    try:
        import toppra as ta
        import toppra.algorithm as algo
        import toppra.constraint as constraint
    except ImportError:
        raise DualarmError("toppra is not installed; install the project's extras") from None
    start = time.perf_counter()
    q = np.asarray(waypoints, float)
    n = len(q) - 1
    spline = fit(np.full((1, n), 1.0 / n), q)
    ss = np.linspace(0.0, 1.0, 20 * n + 1)
    path = ta.SplineInterpolator(ss, spline(ss, 0), bc_type="clamped")
    J = q.shape[1]
    vlim = np.tile([-max_velocity, max_velocity], (J, 1))
    alim = np.tile([-max_acceleration, max_acceleration], (J, 1))
    cons = [constraint.JointVelocityConstraint(vlim), constraint.JointAccelerationConstraint(alim)]
    instance = algo.TOPPRA(
        cons,
        path,
        gridpoints=np.linspace(0, 1, grid_points + 1),
        parametrizer="ParametrizeConstAccel",
    )
    traj = instance.compute_trajectory(0.0, 0.0)
    if traj is None:
        raise DualarmError("toppra found no feasible time parametrization of the waypoints")
    data = instance.problem_data
    stamps = times_at(
        np.asarray(data.gridpoints), np.asarray(data.sd_vec), np.linspace(0, 1, n + 1)
    )
    return ToppraBound(float(traj.duration), time.perf_counter() - start, stamps)
