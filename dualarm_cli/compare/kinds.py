"""How ``dualarm compare`` compares the columns of one table, by the mode of their class.

``value``: value by value, ``|ours − ref| ≤ abs + rel·|ref|`` (NaN only equals NaN); text
must be equal. ``exact``: identical numbers, equal text. Timing columns: the ratio
ours/ref within ``[1/max_ratio, max_ratio]``. ``statistic``: per group of rows, the median
within ``abs + rel·|ref|`` and the minimum and maximum within ``abs + range_rel·|ref|``;
text columns hold the same set of values. Each comparison adds the worst value that moved
to the report as a finding and its largest deviation as a :class:`Spread`.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from dualarm_cli.compare.read import fmt
from dualarm_cli.compare.read import row_labels as _labels
from dualarm_cli.compare.report import Finding
from dualarm_cli.compare.spread import Spread
from dualarm_cli.config.tolerances import TRIAL_COLUMNS, TableRule, Tolerances
from dualarm_cli.errors import DualarmError


def _worst(report, name, col, labels, a, b, mask, score, diff, tol_text, kind) -> None:
    """Adds one finding for the entries in ``mask``: the one of highest ``score``, and a count."""
    rows = np.flatnonzero(mask)
    if len(rows):
        i = rows[np.argmax(score[rows])]
        report.findings.append(
            Finding(name, col, labels[i], fmt(a[i]), fmt(b[i]), diff[i], tol_text, kind, len(rows))
        )


def _is_number(s: pd.Series) -> bool:
    return pd.api.types.is_numeric_dtype(s) and not pd.api.types.is_bool_dtype(s)


def _text(s: pd.Series) -> np.ndarray:
    return s.astype(str).where(s.notna(), "").to_numpy()


def _measure(report, name, col, cname, cls, a=None, b=None, ranges=None, changed=0) -> None:
    """Records what moved for calibration: the deviations of ``b`` from ``a`` (statistic:
    the medians; ``ranges``: the minima and maxima) and the changes no tolerance covers."""
    if cname is None or cname == "timing":
        return  # an explicit abs/rel or a timing: nothing a class is calibrated from
    s = report.spreads.setdefault((name, col), Spread(cname, cls.mode))
    where = f"{name} {col}"
    if a is not None:
        changed += s.values.add(a, b, where)
    if ranges is not None:
        changed += s.ranges.add(*ranges, where)
    s.changed += changed


def _compare_numbers(report, name, col, labels, a, b, abs_, rel, tol_text) -> None:
    """``|b − a| ≤ abs_ + rel·|a|`` (``rel`` a number or one per entry); NaN only equals NaN."""
    same = (a == b) | (np.isnan(a) & np.isnan(b))
    with np.errstate(divide="ignore", invalid="ignore"):
        delta = np.abs(b - a)
        allowed = abs_ + rel * np.abs(a)
        out = ~same & ~(delta <= allowed)  # NaN against a number: not ≤, so out
        score = np.nan_to_num(delta / np.maximum(allowed, 1e-300), nan=np.inf)
    diff = [f"{x:+.3g}" for x in b - a]
    _worst(report, name, col, labels, a, b, out, score, diff, tol_text, "regression")
    moved = ~same & ~out
    _worst(report, name, col, labels, a, b, moved, np.nan_to_num(delta), diff, tol_text, "within")


def _compare_text(report, name, col, labels, a, b, tol_text="equal") -> int:
    """Equal text; returns how many entries changed."""
    changed = a != b
    order = -np.arange(len(a), dtype=float)  # the first changed row
    diff = ["changed"] * len(a)
    _worst(report, name, col, labels, a, b, changed, order, diff, tol_text, "regression")
    return int(changed.sum())


def _compare_timing(report, name, col, labels, a, b, tol: Tolerances) -> None:
    """Wall times: the ratio ours/ref within the timing rule's bound, or both under its floor."""
    t = tol.timing
    same = (a == b) | (np.isnan(a) & np.isnan(b))
    with np.errstate(divide="ignore", invalid="ignore"):
        small = (np.abs(a) < t.floor) & (np.abs(b) < t.floor)
        ratio = np.where(a != 0, b / a, np.inf)
        out = ~same & ~small & ~((ratio <= t.max_ratio) & (ratio >= 1 / t.max_ratio))
        score = np.nan_to_num(np.abs(np.log(np.abs(ratio))), nan=np.inf)
    diff = [f"×{x:.3g}" for x in ratio]
    tol_text = f"ratio in [1/{t.max_ratio:g}, {t.max_ratio:g}]"
    _worst(report, name, col, labels, a, b, out, score, diff, tol_text, "timing")


def compare_rows(report, name, col, r, o, labels, cname, cls, tol) -> None:
    """One column of key-matched rows: value, exact or timing (the module docstring's rules)."""
    if len(r) == 0:
        return
    report.values += len(r)
    if not (_is_number(r) and _is_number(o)):
        changed = _compare_text(report, name, col, labels, _text(r), _text(o))
        _measure(report, name, col, cname, cls, changed=changed)
        return
    a, b = r.to_numpy(float), o.to_numpy(float)
    if cname == "timing":
        _compare_timing(report, name, col, labels, a, b, tol)
    elif cls.mode == "exact":
        changed = ~((a == b) | (np.isnan(a) & np.isnan(b)))
        diff = [f"{x:+.3g}" for x in b - a]
        first = -np.arange(len(a), dtype=float)
        _worst(report, name, col, labels, a, b, changed, first, diff, "identical", "regression")
        _measure(report, name, col, cname, cls, changed=int(changed.sum()))
    else:
        _compare_numbers(report, name, col, labels, a, b, cls.abs, cls.rel, cls.text())
        _measure(report, name, col, cname, cls, a, b)


def _groups(df: pd.DataFrame, group: tuple[str, ...]) -> dict[str, np.ndarray]:
    """Row positions of each group, in order of first appearance (``()``: one group)."""
    if not group:
        return {"all rows": np.arange(len(df))} if len(df) else {}
    out: dict[str, list[int]] = {}
    for i, lab in enumerate(_labels(df, group)):
        out.setdefault(lab, []).append(i)
    return {k: np.asarray(v) for k, v in out.items()}


def _summaries(values: np.ndarray, groups: list[np.ndarray]) -> np.ndarray:
    """Median, then minima, then maxima of each group (NaN in a group: NaN)."""
    parts = [[np.median(values[g]) for g in groups]]
    parts += [[np.min(values[g]) for g in groups], [np.max(values[g]) for g in groups]]
    return np.concatenate([np.asarray(p, float) for p in parts])


def compare_groups(report, name, ref, ours, key, rule: TableRule, plan) -> None:
    """The statistic columns of a table: each group's median, minimum and maximum."""
    group = rule.group
    if group is None:  # the key without the columns that number the repeats
        group = tuple(k for k in key if k.lower() not in TRIAL_COLUMNS)
    absent = [g for g in group if g not in ref.columns]
    if absent:
        raise DualarmError(
            f"{name}: group column(s) {', '.join(absent)} not in the reference table"
        )
    if any(g not in ours.columns for g in group):
        missing = ", ".join(g for g in group if g not in ours.columns)
        report.findings.append(Finding(name, missing, "group column", kind="missing"))
        return
    plan = {c: p for c, p in plan.items() if c not in group}
    rg, og = _groups(ref, group), _groups(ours, group)
    for only, side in (
        ([g for g in rg if g not in og], "reference"),
        ([g for g in og if g not in rg], "run"),
    ):
        if only:
            text = f"only in the {side}"
            report.findings.append(
                Finding(
                    name,
                    ", ".join(group) or "(all)",
                    only[0],
                    difference=text,
                    kind="group",
                    count=len(only),
                )
            )
    common = [g for g in rg if g in og]
    if not common:
        return
    r_idx, o_idx = [rg[g] for g in common], [og[g] for g in common]
    labels = [f"{g} ({stat})" for stat in ("median", "min", "max") for g in common]
    n = len(common)
    for col, (cname, cls) in plan.items():
        report.values += int(sum(len(i) for i in r_idx))
        r, o = ref[col], ours[col]
        if not (_is_number(r) and _is_number(o)):
            a = np.array(["|".join(sorted(set(_text(r.iloc[i])))) for i in r_idx], dtype=object)
            b = np.array(["|".join(sorted(set(_text(o.iloc[i])))) for i in o_idx], dtype=object)
            changed = _compare_text(
                report, name, col, [f"{g} (values)" for g in common], a, b, "same values"
            )
            _measure(report, name, col, cname, cls, changed=changed)
            continue
        a = _summaries(r.to_numpy(float), r_idx)
        b = _summaries(o.to_numpy(float), o_idx)
        rel = np.concatenate([np.full(n, cls.rel), np.full(2 * n, cls.range_rel)])
        _compare_numbers(report, name, col, labels, a, b, cls.abs, rel, cls.text())
        _measure(report, name, col, cname, cls, a[:n], b[:n], ranges=(a[n:], b[n:]))
