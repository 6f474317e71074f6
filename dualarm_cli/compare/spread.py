"""How far compared values moved from the reference, and a tolerance covering it.

Each comparison of ``dualarm compare`` records, per (table, column), the deviations it saw
(:class:`Deviations`: pairs ``(|ref|, |ours − ref|)``, of which only those no other pair
dominates are kept — a pair with a smaller ``|ref|`` and a larger deviation needs more
of any ``abs + rel·|ref|`` — and the column's typical ``|ref|``). ``dualarm calibrate``
merges them per class and sets (:func:`fit`) ``abs`` from the values that are round-off
next to zero and ``rel`` from the others: the largest ``|Δ|/|ref|`` alone would be set by
a residual of 1e-16 that moved by 1e-16, and the largest ``|Δ|`` alone would let the
small values of a class move by as much as its large ones.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

#: A reference value below this fraction of its class's typical |ref| counts as zero.
ZERO = 1e-6


def _front(points: np.ndarray) -> np.ndarray:
    """The pairs ``(r, d)`` that no other pair dominates (smaller-or-equal r, larger d)."""
    if len(points) <= 1:
        return points
    order = np.lexsort((-points[:, 1], points[:, 0]))  # r ascending, d descending
    p = points[order]
    best = np.maximum.accumulate(p[:, 1])
    keep = np.ones(len(p), bool)
    keep[1:] = p[1:, 1] > best[:-1]
    return p[keep]


@dataclass
class Deviations:
    """Deviations of values from the reference: their extremes and their covering front.

    Attributes:
        max_abs: Largest ``|Δ|`` and where it was.
        max_rel: Largest ``|Δ|/|ref|`` (``ref ≠ 0``) and where it was.
        count: Values measured (finite on both sides).
        sum_ref: ``Σ |ref|`` over them.
        front: The non-dominated pairs ``(|ref|, |Δ|)``.
        scales: Per column measured: its median nonzero ``|ref|`` and its count of values.
    """

    max_abs: tuple[float, str] = (0.0, "")
    max_rel: tuple[float, str] = (0.0, "")
    count: int = 0
    sum_ref: float = 0.0
    front: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    scales: list[tuple[float, int]] = field(default_factory=list)

    def add(self, ref: np.ndarray, ours: np.ndarray, where: str) -> int:
        """Adds the finite pairs; returns how many pairs no tolerance covers (NaN vs number)."""
        same = (ref == ours) | (np.isnan(ref) & np.isnan(ours))
        finite = np.isfinite(ref) & np.isfinite(ours)
        r, d = np.abs(ref[finite]), np.abs(ours[finite] - ref[finite])
        if len(d):
            if d.max() > self.max_abs[0]:
                self.max_abs = (float(d.max()), where)
            nz = r > 0
            if nz.any() and (d[nz] / r[nz]).max() > self.max_rel[0]:
                self.max_rel = (float((d[nz] / r[nz]).max()), where)
            self.count += len(d)
            self.sum_ref += float(r.sum())
            self.front = _front(np.concatenate([self.front, np.column_stack([r, d])]))
            if nz.any():
                self.scales.append((float(np.median(r[nz])), int(nz.sum())))
        return int(np.sum(~same & ~finite))

    def merge(self, other: Deviations) -> None:
        """Adds another set of deviations (of another column or run) to this one."""
        if other.max_abs[0] > self.max_abs[0]:
            self.max_abs = other.max_abs
        if other.max_rel[0] > self.max_rel[0]:
            self.max_rel = other.max_rel
        self.count += other.count
        self.sum_ref += other.sum_ref
        self.front = _front(np.concatenate([self.front, other.front]))
        self.scales += other.scales

    def scale(self) -> float:
        """The typical nonzero ``|ref|``: the median of the columns' medians, by count."""
        if not self.scales:
            return 0.0
        medians, counts = np.array(self.scales).T
        order = np.argsort(medians)
        cumulative = np.cumsum(counts[order])
        return float(medians[order][np.searchsorted(cumulative, cumulative[-1] / 2)])


@dataclass
class Spread:
    """What one (table, column) measured, in the terms of its class.

    Attributes:
        class_name: The column's class.
        mode: The class's mode.
        values: value: every value; statistic: the group medians.
        ranges: statistic: the group minima and maxima.
        changed: Values no tolerance covers: NaN against a number, changed text or exact.
    """

    class_name: str
    mode: str
    values: Deviations = field(default_factory=Deviations)
    ranges: Deviations = field(default_factory=Deviations)
    changed: int = 0


def fit(dev: Deviations) -> tuple[float, float]:
    """``(abs, rel)`` covering every deviation: ``abs`` the largest ``|Δ|`` where ``|ref|`` is
    below :data:`ZERO` × the typical ``|ref|``, ``rel`` what the others need beyond it."""
    front = dev.front
    if not len(front):
        return 0.0, 0.0
    near = front[:, 0] <= ZERO * dev.scale()
    abs_ = float(front[near, 1].max()) if near.any() else 0.0
    return fit_range(Deviations(front=front[~near]), abs_)


def fit_range(dev: Deviations, abs_: float) -> tuple[float, float]:
    """``(abs, rel)`` covering every deviation given an ``abs`` (a statistic's minima and
    maxima, given the medians'); deviations at a reference of 0 beyond ``abs_`` raise it."""
    front = dev.front
    if not len(front):
        return abs_, 0.0
    zero = front[:, 0] == 0
    if zero.any():
        abs_ = max(abs_, float(front[zero, 1].max()))
    excess = np.maximum(front[~zero, 1] - abs_, 0.0) / front[~zero, 0]
    return abs_, float(excess.max()) if len(excess) else 0.0
