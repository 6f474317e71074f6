"""A user's own master trajectory, ``t, q1 … q7``, checked before the lift (paper §2, §6).

Instead of time intervals over the eq (30) path, the transport stage can take the
master's (left arm's) joints sampled in time. The master then follows the clamped
quintic through the samples — zero velocity and acceleration at both ends, the spline
:func:`dualarm_cli.planning.timeline.master_reference` builds from any waypoints and
intervals — and the slave follows through the grasp as for the planned path (IK at every
control step). Velocities and accelerations are *derived from that same spline*
(evaluated at every sample and :data:`CHECK_POINTS_PER_INTERVAL` points between), so what
is checked is exactly what the controllers are asked to track.

Checked before any simulation, each failure one line naming the file, the data row
(1-based, header excluded), the joint and the value:

* columns ``t, q1 … q7``, 3 to :data:`MAX_ROWS` rows, every value finite;
* every |q| ≤ :data:`MAX_ABS_Q_RAD`, even with limit violations allowed;
* times increasing by at least :data:`MIN_STEP_S`, the motion at most
  :data:`MAX_DURATION_S` long (a typo such as ``1e10`` s is an error here, not an
  out-of-memory later);
* the first sample equal to ``robot.q_left_start_rad`` within ``motion.start_tolerance_rad``
  (the grasp ``T_LR`` of eq (3) is fixed at that pose);
* positions inside the model's joint ranges, |velocity| ≤ ``trajectory.max_velocity_rad_s``
  and |acceleration| ≤ ``trajectory.max_acceleration_rad_s2`` (eq (8)'s limits). With
  ``motion.allow_limit_violations`` these three become warnings (in ``summary.json``).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

import numpy as np
import pandas as pd

from dualarm_cli.errors import ConfigError, DualarmError
from dualarm_cli.planning.timeline import clamped_quintic
from dualarm_cli.robot.model import NQ

FIELD = "motion.master_csv"
COLUMNS = ("t", *(f"q{j}" for j in range(1, NQ + 1)))
MAX_ROWS = 100_000
#: Longest master motion [s]: the holds are capped at 600 s each, the motion likewise.
MAX_DURATION_S = 600.0
#: Shortest step between samples [s]: closer samples make the spline's system singular.
MIN_STEP_S = 1e-6
#: Largest |q| [rad] even with ``allow_limit_violations``: no joint turns further, and the
#: slave's inverse kinematics and the spline stay finite.
MAX_ABS_Q_RAD = 10.0
#: Points per sample interval (besides the samples) where velocity and acceleration are checked.
CHECK_POINTS_PER_INTERVAL = 16


class MasterSamples(NamedTuple):
    """The master's samples, shifted to start at 0 s and scaled by ``motion.time_scale``.

    Attributes:
        t_s: Times [s] (n,), t_s[0] = 0. q_rad: Joints [rad] (n, 7).
        peak_velocity_rad_s, peak_acceleration_rad_s2: Largest |q̇|, |q̈| of the spline.
        warnings: Limit violations let through (``allow_limit_violations``).
    """

    t_s: np.ndarray
    q_rad: np.ndarray
    peak_velocity_rad_s: float
    peak_acceleration_rad_s2: float
    warnings: tuple[str, ...]


#: How the messages name samples passed as arrays instead of a file.
ARRAYS = "the master's (t, q) arrays"


def source_name(source: str | Path | tuple[np.ndarray, np.ndarray]) -> str:
    """The file, or :data:`ARRAYS`: what a message about the samples names."""
    return str(source) if isinstance(source, str | Path) else ARRAYS


def _frame(source: tuple[np.ndarray, np.ndarray]) -> pd.DataFrame:
    """Samples given as arrays ``(t [s] (m,), q [rad] (m, 7))`` as the CSV's columns."""
    try:
        t, q = (np.asarray(a, float) for a in source)
    except (TypeError, ValueError) as exc:
        raise ConfigError(ARRAYS, FIELD, f"expected (t, q) arrays of numbers ({exc})") from None
    if t.ndim != 1 or q.shape != (len(t), NQ):
        raise ConfigError(
            ARRAYS, FIELD, f"expected t (m,) and q (m, {NQ}); got {t.shape} and {q.shape}"
        )
    return pd.DataFrame(np.column_stack([t, q]), columns=list(COLUMNS))


def _table(source: str | Path | tuple[np.ndarray, np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    path = source_name(source)
    if isinstance(source, str | Path):
        p = Path(source)
        if not p.is_file():
            raise ConfigError(path, FIELD, "file not found")
        try:
            df = pd.read_csv(p)
        except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
            raise ConfigError(path, FIELD, f"cannot read CSV: {exc}") from None
    else:
        df = _frame(source)
    df.columns = [str(c).strip() for c in df.columns]
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise ConfigError(
            path, FIELD, f"needs columns {', '.join(COLUMNS)}; missing {', '.join(missing)}"
        )
    if not 3 <= len(df) <= MAX_ROWS:
        raise ConfigError(path, FIELD, f"has {len(df)} rows; allowed 3 to {MAX_ROWS}")
    values = df[list(COLUMNS)].apply(pd.to_numeric, errors="coerce").to_numpy(float)
    bad = np.argwhere(~np.isfinite(values))
    if len(bad):
        row, col = bad[0]
        raw = df[COLUMNS[col]].iloc[row]
        raise ConfigError(path, FIELD, f"row {row + 1}, {COLUMNS[col]}: {raw!s} is not finite")
    far = np.argwhere(np.abs(values[:, 1:]) > MAX_ABS_Q_RAD)
    if len(far):
        row, col = far[0]
        raise ConfigError(
            path,
            FIELD,
            f"row {row + 1}, q{col + 1}: {values[row, col + 1]:g} rad; every joint value must "
            f"lie within ±{MAX_ABS_Q_RAD:g} rad",
        )
    return values[:, 0], values[:, 1:]


def _check_time(path: str, t: np.ndarray) -> None:
    steps = np.diff(t)
    if (steps < MIN_STEP_S).any():
        row = int(np.flatnonzero(steps < MIN_STEP_S)[0]) + 2
        raise ConfigError(
            path,
            FIELD,
            f"row {row}, t: {t[row - 1]:g} s is not at least {MIN_STEP_S:g} s after "
            f"{t[row - 2]:g} s (times must increase strictly)",
        )
    if t[-1] - t[0] > MAX_DURATION_S:
        raise ConfigError(
            path,
            FIELD,
            f"row {len(t)}, t: the motion lasts {t[-1] - t[0]:.6g} s; at most {MAX_DURATION_S:g} s",
        )


def _first_violation(values: np.ndarray, lo, hi) -> tuple[int, int] | None:
    """(point, joint) of the first value outside [lo, hi], or ``None``."""
    out = (values < lo) | (values > hi)
    if not out.any():
        return None
    point, joint = np.argwhere(out)[0]
    return int(point), int(joint)


def check_master_csv(
    path: str | Path | tuple[np.ndarray, np.ndarray],
    q_start: np.ndarray,
    q_lower: np.ndarray,
    q_upper: np.ndarray,
    max_velocity_rad_s: float,
    max_acceleration_rad_s2: float,
    start_tolerance_rad: float,
    time_scale: float = 1.0,
    allow_limit_violations: bool = False,
) -> MasterSamples:
    """Reads and checks a master trajectory CSV (see the module docstring).

    Args:
        path: The CSV file (``t`` [s], ``q1`` … ``q7`` [rad]), or the same samples as
            arrays ``(t [s] (m,), q [rad] (m, 7))`` (messages then name :data:`ARRAYS`).
        q_start: The configured start joints [rad] (7,).
        q_lower, q_upper: The model's joint ranges [rad] (7,).
        max_velocity_rad_s, max_acceleration_rad_s2: Limits of eq (8), every joint.
        start_tolerance_rad: Largest allowed |q(t0) − q_start| [rad].
        time_scale: Every time × this (``motion.time_scale``) before checking.
        allow_limit_violations: Range, velocity and acceleration violations become warnings.

    Raises:
        ConfigError: One line naming the file, the row, the joint and the value.
    """
    t, q = _table(path)
    path = source_name(path)
    _check_time(path, t)
    t = (t - t[0]) * time_scale
    gap = np.abs(q[0] - np.asarray(q_start, float))
    if (gap > start_tolerance_rad).any():
        j = int(gap.argmax())
        raise ConfigError(
            path,
            FIELD,
            f"row 1, q{j + 1}: {q[0, j]:.6g} rad differs from robot.q_left_start_rad "
            f"= {q_start[j]:.6g} rad by more than motion.start_tolerance_rad = "
            f"{start_tolerance_rad:g} rad",
        )
    try:
        spline = clamped_quintic(t, q)
    except (DualarmError, ValueError, np.linalg.LinAlgError) as exc:
        raise ConfigError(path, FIELD, f"the samples admit no spline ({exc})") from None
    problems: list[str] = []
    found: set[str] = set()
    peaks = [0.0, 0.0]
    u = np.arange(CHECK_POINTS_PER_INTERVAL + 1) / (CHECK_POINTS_PER_INTERVAL + 1)
    for start in range(0, len(t) - 1, 4096):  # in blocks: bounded memory for long files
        stop = min(start + 4096, len(t) - 1)
        rows = np.repeat(np.arange(start, stop), len(u))
        times = np.append(t[rows] + np.tile(u, stop - start) * (t[rows + 1] - t[rows]), t[stop])
        rows = np.append(rows, stop)
        checks = (
            ("position", spline(times), q_lower, q_upper, "rad", "the model's joint range"),
            (
                "velocity",
                spline(times, 1),
                -max_velocity_rad_s,
                max_velocity_rad_s,
                "rad/s",
                "trajectory.max_velocity_rad_s",
            ),
            (
                "acceleration",
                spline(times, 2),
                -max_acceleration_rad_s2,
                max_acceleration_rad_s2,
                "rad/s²",
                "trajectory.max_acceleration_rad_s2",
            ),
        )
        for i, (what, values, lo, hi, unit, limit) in enumerate(checks):
            if not np.isfinite(values).all():
                raise ConfigError(
                    path, FIELD, f"the spline through the samples has a {what} that is not finite"
                )
            if i:
                peaks[i - 1] = max(peaks[i - 1], float(np.abs(values).max()))
            hit = _first_violation(values, lo, hi)
            if hit is None or what in found:
                continue
            found.add(what)
            k, j = hit
            problems.append(
                f"row {rows[k] + 1}, q{j + 1}: {what} {values[k, j]:.6g} {unit} at t = "
                f"{times[k]:.6g} s is outside {limit} [{np.broadcast_to(lo, NQ)[j]:.4g}, "
                f"{np.broadcast_to(hi, NQ)[j]:.4g}]"
            )
    if problems and not allow_limit_violations:
        hint = " (motion.allow_limit_violations: true runs it anyway)"
        raise ConfigError(path, FIELD, problems[0] + hint)
    warnings = tuple(f"{path}: {p}" for p in problems)
    return MasterSamples(t, q, peaks[0], peaks[1], warnings)
