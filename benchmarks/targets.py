"""The speed targets, in one place, and the ``target`` / ``met`` columns they give a table.

Each target names a benchmark row (by its exact name, or a prefix ending in ``*``), the
column it is read from (``median``, or ``ratio`` against the baseline measured beside
it) and a bound. A row without a target gets empty cells; a target whose row is missing
(a section not run) is simply absent from the table.
"""

from __future__ import annotations

import operator
from typing import NamedTuple

import pandas as pd


class Target(NamedTuple):
    """``column`` of the row named ``benchmark`` must be ``op`` ``bound``."""

    benchmark: str
    column: str
    op: str  # ">=" or "<="
    bound: float
    unit: str = ""

    def matches(self, name: str) -> bool:
        if self.benchmark.endswith("*"):
            return name.startswith(self.benchmark[:-1])
        return name == self.benchmark

    def text(self) -> str:
        where = " of the baseline" if self.column == "ratio" else ""
        unit = f" {self.unit}" if self.unit else ""
        return f"{'≥' if self.op == '>=' else '≤'} {self.bound:g}{unit}{where}"

    def met(self, row: pd.Series) -> bool | None:
        value = row[self.column]
        if pd.isna(value):
            return None
        return bool({">=": operator.ge, "<=": operator.le}[self.op](value, self.bound))


TARGETS = (
    Target("import dualarm_cli (fresh interpreter)", "median", "<=", 0.3, "s"),
    Target(
        "fitness evaluations, batched population of 30 (compiled kernel)",
        "median",
        ">=",
        250e3,
        "/s",
    ),
    Target(
        "fitness evaluations, one vector per call (compiled kernel)", "median", ">=", 120e3, "/s"
    ),
    Target("improved: seconds per trial", "median", "<=", 0.3, "s"),
    Target("improved: first trial in a worker, parent warm", "median", "<=", 0.4, "cpu s"),
    Target(
        "gradient (default settings: 1 start to convergence): seconds per run",
        "median",
        "<=",
        0.3,
        "s",
    ),
    Target(
        "improved trial, one busy process beside it (1 BLAS thread, in-process)", "ratio", "<=", 1.5
    ),
    Target("rtf_*", "ratio", ">=", 0.7),  # control and the lift against MuJoCo alone
    Target("dualarm optimize --scheme 2 (cold, 2 jobs)", "median", "<=", 2.0, "s"),
    Target("dualarm optimize --scheme 2 (first run after an install)", "median", "<=", 15.0, "s"),
    Target("dualarm reproduce (full profile, cold)", "median", "<=", 45.0, "s"),
    Target("make test (after the install)", "median", "<=", 60.0, "s"),
)


def with_targets(table: pd.DataFrame, targets: tuple[Target, ...] = TARGETS) -> pd.DataFrame:
    """``table`` with a ``target`` column (the bound as text) and ``met`` (yes/no/blank).

    The numeric ``rtf_*`` rows whose name says ``numpy_reference`` are the slow path kept
    for comparison, not a product: they get no target.
    """
    out = table.copy()
    texts, mets = [], []
    for _, row in out.iterrows():
        name = str(row["benchmark"])
        target = next((t for t in targets if t.matches(name)), None)
        if target is None or "numpy_reference" in name:
            texts.append("")
            mets.append("")
            continue
        ok = target.met(row)
        texts.append(target.text())
        mets.append("" if ok is None else ("met" if ok else "missed"))
    out["target"], out["met"] = texts, mets
    return out
