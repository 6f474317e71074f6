"""What the fitness and the adjoint call: the compiled kernels' inputs and entry points.

The eq (9) fitness (:mod:`.fitness`) and its exact gradient (:mod:`.adjoint`) call
:func:`parts` and :func:`value_and_gradient`; they return ``None`` when the NumPy reference
is to be used instead (``DUALARM_KERNEL=numpy``). The kernels are in :mod:`.kernel`
(fitness, §3.1 eq 9) and :mod:`.kernel_gradient` (adjoint gradient); this module imports
them, and with them numba, on the first evaluation.
"""

from __future__ import annotations

from functools import cache
from typing import NamedTuple

import numpy as np

from dualarm_cli.errors import DualarmError
from dualarm_cli.runtime.kernel_switch import use_numba
from dualarm_cli.trajectory.bspline import GAUSS_WEIGHTS, K1


def sum_program(n: int) -> np.ndarray:
    """Postfix program (rows ``(lo, n)`` or ``(−1, 0)``) of NumPy's pairwise sum of n values."""

    def walk(lo: int, m: int) -> list[tuple[int, int]]:
        if m <= 128:  # NumPy's PW_BLOCKSIZE
            return [(lo, m)]
        m2 = m // 2
        m2 -= m2 % 8
        return [*walk(lo, m2), *walk(lo + m2, m - m2), (-1, 0)]

    return np.array(walk(0, n), np.int64).reshape(-1, 2)


class KernelInputs(NamedTuple):
    """Per-fitness arrays of the kernel, C-contiguous float64.

    Attributes:
        q: Moving joints' waypoints (n + 1, J) [rad].
        tables: ``[K1 | bv | ba | bj]`` (6, 6 + 2K + 3), see :func:`_fitness_rows`.
        scalars: Limits, weights and Gauss weights (9,).
        program: :func:`sum_program` of the number of intervals.
    """

    q: np.ndarray
    tables: np.ndarray
    scalars: np.ndarray
    program: np.ndarray


#: What :attr:`KernelInputs.scalars` holds, in order: the limits [rad/s, rad/s²], the
#: weights of eq (9) and the three Gauss–Legendre weights of the jerk integral.
SCALARS = ("vmax", "amax", "w_time", "w_jerk", "w_velocity", "w_acceleration", "g0", "g1", "g2")
# Their indices by name (module-level ints: the kernels compile them as constants).
VMAX, AMAX, W_TIME, W_JERK, W_VELOCITY, W_ACCELERATION, GAUSS0 = range(7)


@cache
def _kernels():
    """The compiled fitness and gradient entry points, imported (with numba) on first use
    and then held: the fitness calls this once per evaluation batch."""
    from dualarm_cli.trajectory.kernel import _fitness_rows
    from dualarm_cli.trajectory.kernel_gradient import _value_gradient_rows

    return _fitness_rows, _value_gradient_rows


def warm(gradient: bool = False, fitness: bool = True) -> None:
    """Loads the compiled fitness (and gradient) from numba's disk cache and makes their
    first call, on a two-interval spline, so that worker processes forked afterwards
    inherit them ready and their first trial pays no loading (nothing with the NumPy
    reference). ``fitness=False`` leaves the fitness kernel alone (the gradient's warm-up
    calls its kernel directly): two processes can then compile the two at once."""
    if not use_numba():
        return
    from dualarm_cli.trajectory.fitness import make_fitness

    fit = make_fitness(np.array([[0.0], [0.5], [1.0]]))
    h = np.full((1, 2), 0.5)
    if fitness:
        parts(fit, h)
    if gradient:
        _, value_gradient_rows = _kernels()
        k = fit.kernel_inputs  # the argument types of value_and_gradient's call
        value_gradient_rows(h, k.q, k.tables, k.scalars, k.program, np.empty(h.shape))


def inputs(q_moving: np.ndarray, basis: tuple[np.ndarray, ...], cfg) -> KernelInputs:
    """Kernel inputs from the moving waypoints (n + 1, J), the fitness's basis tables
    ``(bv, ba, bj)`` and its settings (limits and weights, read by attribute)."""
    tables = np.ascontiguousarray(np.hstack([K1, *basis]), dtype=float)
    scalars = np.array(
        [
            cfg.max_velocity_rad_s,
            cfg.max_acceleration_rad_s2,
            cfg.weight_time,
            cfg.weight_jerk,
            cfg.weight_velocity,
            cfg.weight_acceleration,
            *GAUSS_WEIGHTS,
        ],
        float,
    )
    q = np.ascontiguousarray(q_moving, dtype=float)
    return KernelInputs(q, tables, scalars, sum_program(len(q) - 1))


def parts(fit, intervals: np.ndarray) -> np.ndarray | None:
    """Eq (9) by the compiled kernel: rows ``(f, t_f, S2, Pv, Pa)``, shape (5, B).

    Args:
        fit: A :class:`~dualarm_cli.trajectory.fitness.TrajectoryFitness`.
        intervals: (B, n) or (n,) [s].

    Returns:
        The parts, or ``None`` when the NumPy reference is to be used instead
        (``DUALARM_KERNEL=numpy``).

    Raises:
        DualarmError: on a wrong shape, an interval that is not a finite number > 0, or
            a knot system that is not positive definite.
    """
    if not use_numba():
        return None
    fitness_rows, _ = _kernels()

    h = np.ascontiguousarray(intervals, dtype=float)
    if h.ndim == 1:
        h = h[None]
    if h.ndim != 2 or h.shape[1] != fit.n_intervals:
        raise DualarmError(
            f"need intervals (B, {fit.n_intervals}) or ({fit.n_intervals},), got {h.shape}"
        )
    k = fit.kernel_inputs
    out = np.empty((5, len(h)))
    if fitness_rows(h, k.q, k.tables, k.scalars, k.program, out):
        raise DualarmError(
            "every time interval must be a finite number > 0 s (or the spline system "
            "is not positive definite)"
        )
    return out


def value_and_gradient(fit, intervals: np.ndarray):
    """``(f (B,), df/dh (B, n))`` by the compiled kernels, or ``None`` for the reference.

    Args:
        fit: A :class:`~dualarm_cli.trajectory.fitness.TrajectoryFitness`.
        intervals: (B, n) or (n,) [s].
    """
    if not use_numba():
        return None
    _, value_gradient_rows = _kernels()

    h = np.atleast_2d(np.ascontiguousarray(intervals, dtype=float))
    value = parts(fit, h)[0]  # checks the intervals; the value is the fitness's own
    k = fit.kernel_inputs
    grad = np.empty(h.shape)
    value_gradient_rows(h, k.q, k.tables, k.scalars, k.program, grad)
    return value, grad
