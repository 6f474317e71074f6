"""Helpers of the determinism and cache tests: CSV tables compared as text, timing aside."""

from __future__ import annotations

import csv
from pathlib import Path

from dualarm_cli.config.tolerances import is_timing_column


def tables(folder: Path) -> dict[str, list[list[str]]]:
    """Every CSV under ``folder`` as rows of text cells, timing columns dropped."""
    out = {}
    for path in sorted(folder.rglob("*.csv")):
        if path.name == "timings.csv":  # this machine's speed, not a result
            continue
        with open(path, newline="") as fh:
            rows = list(csv.reader(fh))
        keep = [i for i, name in enumerate(rows[0]) if not is_timing_column(name)]
        out[path.relative_to(folder).as_posix()] = [[r[i] for i in keep] for r in rows]
    return out


def differences(a: Path, b: Path) -> list[str]:
    """Tables only in one folder, and tables whose cells differ (timing columns aside)."""
    ta, tb = tables(a), tables(b)
    diffs = [f"{name}: only in one run" for name in sorted(set(ta) ^ set(tb))]
    diffs += [f"{name}: differs" for name in sorted(set(ta) & set(tb)) if ta[name] != tb[name]]
    return diffs
