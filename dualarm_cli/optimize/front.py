"""The time–jerk trade-off of eq (9) as a front (beyond the paper, §3.1 and §5.2).

Eq (9) weighs the two objectives, ``f = w1 t_f² + w2 S2 + n Pv + m Pa``, with one pair of
weights (§5.2). Sweeping the jerk weight ``w = w2`` over a log grid, ``w1``, ``n`` and ``m``
kept, traces the front of (t_f, S2) that eq (9) can reach: small ``w`` and the time term
dominates (the limits then bind), large ``w`` and the jerk term does (the interval box then
binds). Every weight is minimized by L-BFGS-B on the log-intervals with the adjoint
gradient, as :mod:`dualarm_cli.optimize.gradient` does, started from the optimum of the
neighbouring weight (a warm start: the front is followed continuously from the paper's
weight outward instead of jumping between the landscape's many local minima). Each end
point is then scaled in time onto the limits (:mod:`.feasible`), exactly like every trial
of the optimize stage, so the front and the trials are compared under the same limits.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from scipy import optimize

from dualarm_cli.errors import DualarmError
from dualarm_cli.optimize.feasible import FeasibleResult, make_feasible
from dualarm_cli.optimize.result import Bounds
from dualarm_cli.trajectory.adjoint import value_and_gradient
from dualarm_cli.trajectory.fitness import FitnessParts, TrajectoryFitness, make_fitness


@dataclass(frozen=True)
class FrontSettings:
    """Grid of jerk weights and the local solver of every point.

    Attributes:
        weights: Points of the log grid (the paper's weight is added when not on it).
        decades_below, decades_above: Span of the grid below and above the paper's jerk
            weight, in decades.
        max_iterations: L-BFGS-B iterations per weight (away from the paper's weight the
            problem is badly conditioned: a few thousand are needed to converge to 1e-6).
        tolerance: L-BFGS-B ``ftol`` (relative).
    """

    weights: int = 25
    decades_below: float = 3.0
    decades_above: float = 5.0
    max_iterations: int = 3000
    tolerance: float = 1e-10

    def __post_init__(self) -> None:
        if self.weights < 2 or not (self.decades_below > 0 and self.decades_above > 0):
            raise DualarmError("FrontSettings: need ≥ 2 weights and decades > 0 on both sides")


class FrontPoint(NamedTuple):
    """One weight of the front.

    Attributes:
        weight: Jerk weight w2 of this point.
        optimum: L-BFGS-B end point [s] (n,), before the time scaling.
        feasible: That point scaled onto the limits (the reported trajectory).
        parts: Eq (9) parts of the reported trajectory at this weight.
        evaluations: Fitness-and-gradient evaluations of this weight.
        wall_time_s: Wall time of this weight [s].
    """

    weight: float
    optimum: np.ndarray
    feasible: FeasibleResult
    parts: FitnessParts
    evaluations: int
    wall_time_s: float


def weight_grid(paper_weight: float, s: FrontSettings) -> np.ndarray:
    """Ascending jerk weights: ``s.weights`` log-spaced ones and the paper's weight."""
    if not paper_weight > 0:
        raise DualarmError(f"the jerk weight must be > 0 for a front, got {paper_weight}")
    lo, hi = np.log10(paper_weight) - s.decades_below, np.log10(paper_weight) + s.decades_above
    grid = np.logspace(lo, hi, s.weights)
    if not np.any(np.isclose(grid, paper_weight, rtol=1e-9)):
        grid = np.sort(np.append(grid, paper_weight))
    return grid


def with_jerk_weight(fitness: TrajectoryFitness, weight: float) -> TrajectoryFitness:
    """The same eq (9) with the jerk weight w2 replaced."""
    return make_fitness(fitness.waypoints, dataclasses.replace(fitness.cfg, weight_jerk=weight))


def local_minimum(
    fitness: TrajectoryFitness, bounds: Bounds, x0: np.ndarray, s: FrontSettings
) -> tuple[np.ndarray, int]:
    """L-BFGS-B on log-intervals from ``x0`` (n,) [s]; returns (end point [s], evaluations).

    The objective and its gradient in ``z = log h`` are ``f(e^z)`` and ``df/dh · e^z``.
    """
    calls = [0]

    def in_log(z: np.ndarray) -> tuple[float, np.ndarray]:
        calls[0] += 1
        h = np.exp(z)
        out = value_and_gradient(fitness, h)
        return float(out.value[0]), out.gradient[0] * h

    box = optimize.Bounds(np.log(bounds.lower), np.log(bounds.upper))
    opts = {"maxiter": s.max_iterations, "ftol": s.tolerance, "gtol": 1e-9}
    z0 = np.log(bounds.clip(x0))
    z = optimize.minimize(in_log, z0, jac=True, method="L-BFGS-B", bounds=box, options=opts).x
    return bounds.clip(np.exp(z)), calls[0]


def _point(fitness, bounds, weight, x0, s) -> FrontPoint:
    start = time.perf_counter()
    f = with_jerk_weight(fitness, weight)
    x, evaluations = local_minimum(f, bounds, x0, s)
    feasible = make_feasible(f, x)
    parts = f.parts(feasible.intervals)
    return FrontPoint(weight, x, feasible, parts, evaluations, time.perf_counter() - start)


def time_jerk_front(
    fitness: TrajectoryFitness, bounds: Bounds, anchor: np.ndarray, s: FrontSettings
) -> list[FrontPoint]:
    """The front over :func:`weight_grid`, followed outward from the paper's weight.

    Args:
        fitness: Eq (9) at the paper's weights (its ``weight_jerk`` is the grid's centre).
        bounds: Interval box [s].
        anchor: Starting intervals [s] (n,) of the paper's weight, e.g. the gradient
            optimizer's result there.
        s: Grid and solver settings.

    Returns:
        One point per weight, ascending in weight. Each weight starts from the optimum of
        its neighbour towards the paper's weight.
    """
    grid = weight_grid(fitness.cfg.weight_jerk, s)
    centre = int(np.argmin(np.abs(np.log(grid / fitness.cfg.weight_jerk))))
    points: dict[int, FrontPoint] = {centre: _point(fitness, bounds, grid[centre], anchor, s)}
    for order in (range(centre + 1, len(grid)), range(centre - 1, -1, -1)):
        x = points[centre].optimum
        for i in order:
            points[i] = _point(fitness, bounds, grid[i], x, s)
            x = points[i].optimum
    return [points[i] for i in range(len(grid))]


#: The share of a level set's reachable t range that may stay undominated and still count
#: as dominated: a front sampled at a few weights leaves slivers between its points that
#: a denser front closes (the CI profile's 7-point front leaves 0.041 % of Table 2's level
#: set under three of the four emulated machines of ``make emulate`` and 0 % on the host
#: and under the fourth; the full profile's 25 points 0 %).
GAP_SHARE = 1e-3


def level_set_dominated(position: dict) -> bool:
    """The verdict of an :func:`iso_fitness_position` result: dominated but for gaps
    (results written before that field was added: every reachable pair dominated)."""
    return bool(position.get("dominated_but_gaps", position["every_reachable_pair_dominated"]))


def iso_fitness_position(
    t_f: np.ndarray,
    jerk: np.ndarray,
    level: float,
    weight_time: float,
    weight_jerk: float,
    max_slowdown: np.ndarray | None = None,
) -> dict[str, float | bool]:
    """Where a fitness level ``f = w1 t² + w2 S2`` (no penalties) lies against the front.

    The level set is the curve ``S2(t) = (level − w1 t²) / w2``, t in (0, √(level / w1)). A
    pair on it is dominated when a front point has both a shorter-or-equal t_f and a
    smaller-or-equal S2. With ``max_slowdown``, a front point also stands for its slower
    copies: every interval × c (1 ≤ c ≤ its max_slowdown, which keeps the intervals in the
    box) takes c t_f and S2 / c⁵ (jerk ∝ c⁻³, dt ∝ c) and stays within the limits (v and a
    only shrink), so it dominates ``(t, S2)`` when ``t_f ≤ t ≤ c_max t_f`` and
    ``S2_point (t_f / t)⁵ ≤ S2``. Without it, a front sampled at a few weights leaves
    slivers of the level set between its points undominated only because no weight was
    sampled there. Pairs faster than the front's shortest t_f or smoother than its
    smallest S2 are counted apart: no front point can dominate them (the front ends there
    because the limits, respectively the interval box, bind).

    Args:
        t_f, jerk: The front's points (P,) [s], [rad²/s⁵], in any order.
        level: The fitness level, e.g. a reported best value.
        weight_time, weight_jerk: w1, w2 of eq (9).
        max_slowdown: Per point, the largest time scale c that keeps its intervals in the
            box (P,; below 1 counts as 1); ``None``: the points as they are.

    Returns:
        ``front_min_fitness`` (the front's smallest f at these weights), ``ratio`` (level
        over it), ``dominated_t_f_range_s`` (lo, hi) of the level set's dominated part (NaN
        when none), ``beyond_front_share`` of the level set's t range faster or smoother
        than every front point, ``dominated_share`` of the rest, and
        ``every_reachable_pair_dominated`` (every pair of the rest is dominated), and
        ``dominated_but_gaps`` (all but a share :data:`GAP_SHARE` of the rest is).
    """
    t_f, jerk = np.asarray(t_f, float), np.asarray(jerk, float)
    f = weight_time * t_f**2 + weight_jerk * jerk
    t = np.linspace(0.0, np.sqrt(level / weight_time), 4001)[1:-1]
    s2 = (level - weight_time * t**2) / weight_jerk
    cap = np.ones_like(t_f) if max_slowdown is None else np.asarray(max_slowdown, float)
    # each point slowed as far as it may towards t: its copy at c t_f ≤ t has S2 / c⁵
    c = np.clip(t[:, None] / t_f[None, :], 1.0, np.maximum(cap, 1.0)[None, :])
    reaches = t_f[None, :] <= t[:, None]
    dominated = (reaches & (jerk[None, :] / c**5 <= s2[:, None])).any(axis=1)
    reachable = (t >= t_f.min()) & (s2 >= jerk.min())
    nan = float("nan")
    hit = t[dominated]
    return {
        "front_min_fitness": float(f.min()),
        "ratio": float(level / f.min()),
        "dominated_t_f_range_s": [float(hit.min()), float(hit.max())] if len(hit) else [nan, nan],
        "beyond_front_share": float(1.0 - reachable.mean()),
        "dominated_share": float(dominated[reachable].mean()) if reachable.any() else 0.0,
        "every_reachable_pair_dominated": bool(reachable.any() and dominated[reachable].all()),
        "dominated_but_gaps": bool(
            reachable.any() and dominated[reachable].mean() >= 1.0 - GAP_SHARE
        ),
    }
