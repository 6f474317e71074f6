"""``dualarm compare``: every result table of a run against a reference, by kind of value.

Tables are the ``*.csv`` files under both folders (recursively; hidden folders, timings and
the reference/bench/ci folders of a results folder skipped), matched by relative path and
read within limits (:mod:`dualarm_cli.compare.read`). Each table's rule in the reference's
``tolerances.yaml`` (:mod:`dualarm_cli.config.tolerances`) names its class: ``value``
columns pass value by value when ``|ours − ref| ≤ abs + rel·|ref|``; ``statistic`` columns
(outcomes of a stochastic search, which a last-bit difference forks) by the median, minimum
and maximum of each group of rows; ``exact`` columns when equal; timing columns as ratios.

Rows are matched by key columns (the rule's ``key``, else inferred from the reference
table), by position when a table has none; a key that two rows share is a regression.
A regression is also a value out of tolerance, NaN against a number, a statistic group on
one side only, or a table, column or row of the reference missing from the run (or
unreadable); tables, columns or rows only in the run are reported, not failed. Each
comparison also records the largest deviation it saw (:class:`Spread`), from which
``dualarm calibrate`` sets tolerances.
"""

from __future__ import annotations

import fnmatch
from pathlib import Path

import pandas as pd

from dualarm_cli.compare.kinds import compare_groups, compare_rows
from dualarm_cli.compare.read import TableReadError, find_tables, infer_key, read_table
from dualarm_cli.compare.read import row_labels as _labels
from dualarm_cli.compare.report import (
    CompareReport,
    Finding,
    file_lines,
    render,
    shown,
    summary_line,
)
from dualarm_cli.config.tolerances import (
    TableRule,
    ToleranceClass,
    Tolerances,
    is_timing_column,
    load_tolerances,
)
from dualarm_cli.errors import DualarmError

__all__ = [
    "CompareReport",
    "Finding",
    "compare_dirs",
    "file_lines",
    "render",
    "shown",
    "summary_line",
]

SKIP = ToleranceClass(mode="skip")


def column_class(col: str, rule: TableRule, tol: Tolerances) -> tuple[str | None, ToleranceClass]:
    """(class name, class) of one column: its column rule, the timing rule or its table's.

    The name is ``None`` for an explicit abs/rel and ``"timing"`` for a timing column.
    """
    explicit = next((r for g, r in rule.columns.items() if fnmatch.fnmatchcase(col, g)), None)
    if explicit is not None:
        if explicit.skip:
            return None, SKIP
        if explicit.class_name is not None:
            return explicit.class_name, tol.resolve(explicit.class_name)
        return None, ToleranceClass(mode="value", abs=explicit.abs, rel=explicit.rel)
    if is_timing_column(col, tol.timing.columns):
        return "timing", SKIP if tol.timing.mode == "skip" else ToleranceClass(mode="value")
    name = "skip" if rule.skip else rule.class_name
    return name, tol.resolve(name)


def _key(name: str, ref: pd.DataFrame, ours: pd.DataFrame, rule: TableRule, report):
    """The key columns of a table (``()``: by position), or None when the run lacks one."""
    if rule.key is None:
        key = infer_key(ref)
    else:
        key = rule.key
        absent = [k for k in key if k not in ref.columns]
        if absent:
            raise DualarmError(
                f"{name}: key column(s) {', '.join(absent)} not in the reference table "
                f"(its columns: {', '.join(map(str, ref.columns[:12]))})"
            )
    absent = [k for k in key if k not in ours.columns]
    if absent:
        report.findings.append(Finding(name, ", ".join(absent), "key column", kind="missing"))
        return None
    return tuple(key)


def _unique_rows(name: str, df: pd.DataFrame, key, side: str, report) -> pd.DataFrame:
    """``df`` with one row per key (the first); a key that rows share is a finding."""
    shared = df.duplicated(subset=list(key), keep=False)
    if not shared.any():
        return df
    labels = _labels(df[shared], key)
    first = labels[0]
    report.findings.append(
        Finding(
            name,
            ", ".join(key),
            first,
            difference=f"{labels.count(first)} rows in the {side}",
            tolerance="one row per key",
            kind="duplicate",
            count=len(set(labels)),
        )
    )
    return df.drop_duplicates(subset=list(key), keep="first")


def _align(name: str, ref: pd.DataFrame, ours: pd.DataFrame, key, report):
    """Rows of both in matching order, with their labels; missing/extra rows reported."""
    if key:
        ref = _unique_rows(name, ref, key, "reference", report)
        ours = _unique_rows(name, ours, key, "run", report)
        r_lab, o_lab = _labels(ref, key), _labels(ours, key)
        o_index = {lab: i for i, lab in enumerate(o_lab)}
        pairs = [(i, o_index[lab]) for i, lab in enumerate(r_lab) if lab in o_index]
        missing = [lab for lab in r_lab if lab not in o_index]
        r_set = set(r_lab)
        extra = [lab for lab in o_lab if lab not in r_set]
    else:
        n = min(len(ref), len(ours))
        r_lab = _labels(ref, ())
        pairs = [(i, i) for i in range(n)]
        missing, extra = r_lab[n:], _labels(ours, ())[n:]
    if missing:
        report.findings.append(Finding(name, "", missing[0], kind="missing", count=len(missing)))
    if extra:
        report.findings.append(Finding(name, "", extra[0], kind="extra", count=len(extra)))
    ri, oi = [p[0] for p in pairs], [p[1] for p in pairs]
    return (
        ref.iloc[ri].reset_index(drop=True),
        ours.iloc[oi].reset_index(drop=True),
        [r_lab[i] for i in ri],
    )


def _first_rows(name: str, ref: pd.DataFrame, ours: pd.DataFrame, rule, tol, report) -> None:
    """The rows up to ``rule.first.until`` of its column, compared under its class."""
    first = rule.first
    if first.column not in ref.columns:
        raise DualarmError(
            f"{name}: first.column {first.column!r} not in the reference table "
            f"(its columns: {', '.join(map(str, ref.columns[:12]))})"
        )
    if first.column not in ours.columns:
        return  # reported as a missing column already

    def head(df: pd.DataFrame) -> pd.DataFrame:
        rows = df[pd.to_numeric(df[first.column], errors="coerce") <= first.until]
        return rows.drop(columns=[c for c in first.exclude if c in rows.columns])

    sub = rule.model_copy(
        update={"class_name": first.class_name, "group": None, "first": None, "columns": {}}
    )
    label = f"{name} [{first.column} <= {first.until}]"
    compare_table(label, head(ref), head(ours), sub, tol, report, columns_checked=True)


def compare_table(
    name: str, ref: pd.DataFrame, ours: pd.DataFrame, rule, tol, report, columns_checked=False
) -> None:
    """Compares one table (both sides read) and records its findings in ``report``."""
    if not columns_checked:
        for col in ref.columns:
            if col not in ours.columns:
                report.findings.append(Finding(name, str(col), kind="missing"))
        for col in ours.columns:
            if col not in ref.columns:
                report.findings.append(Finding(name, str(col), kind="extra"))
    if rule.first is not None:
        _first_rows(name, ref, ours, rule, tol, report)
    key = _key(name, ref, ours, rule, report)
    if key is None:
        return
    plan = {
        c: column_class(c, rule, tol) for c in ref.columns if c in ours.columns and c not in key
    }
    plan = {c: p for c, p in plan.items() if p[1].mode != "skip"}
    by_group = {c: p for c, p in plan.items() if p[1].mode == "statistic" and p[0] != "timing"}
    r, o, labels = _align(name, ref, ours, key, report)
    for col, (cname, cls) in plan.items():
        if col not in by_group:
            compare_rows(report, name, str(col), r[col], o[col], labels, cname, cls, tol)
    if by_group:
        compare_groups(report, name, ref, ours, key, rule, by_group)


def compare_dirs(
    run_dir: Path, reference_dir: Path, tolerance_file: Path | None = None
) -> CompareReport:
    """Compares every table of ``reference_dir`` with the same table of ``run_dir``.

    Raises:
        DualarmError: A folder is missing, the reference has no tables or a table that
            cannot be read, or a rule's key names a column the reference table lacks.
        ConfigError: The tolerance file is unreadable or not allowed.
    """
    run_dir, reference_dir = Path(run_dir), Path(reference_dir)
    if not run_dir.is_dir():
        raise DualarmError(
            f"run folder not found: {run_dir} (make it with `make reproduce PROFILE=ci` or "
            f"`dualarm reproduce --profile ci --results {run_dir}`)"
        )
    if not reference_dir.is_dir():
        raise DualarmError(f"reference folder not found: {reference_dir}")
    tol = load_tolerances(reference_dir, tolerance_file)
    ref_tables, our_tables = find_tables(reference_dir), find_tables(run_dir)
    if not ref_tables:
        raise DualarmError(f"no tables (*.csv) under the reference folder {reference_dir}")
    report = CompareReport(run_dir, reference_dir)
    for name in our_tables:
        if name not in ref_tables:
            report.findings.append(Finding(name, kind="extra_file"))
    for name, ref_path in ref_tables.items():
        rule = tol.table_rule(name)
        if rule.skip or tol.resolve(rule.class_name).mode == "skip":
            continue
        if name not in our_tables:
            report.findings.append(Finding(name, kind="missing_file"))
            continue
        try:
            ref = read_table(ref_path)
        except TableReadError as exc:
            raise DualarmError(f"reference table {ref_path} {exc}") from None
        try:
            ours = read_table(our_tables[name])
        except TableReadError as exc:
            report.findings.append(Finding(name, difference=str(exc), kind="unreadable"))
            continue
        report.tables += 1
        compare_table(name, ref, ours, rule, tol, report)
    return report
