"""`dualarm compare`: planted changes in a copy of small reference tables, rule by rule.

Value and statistic classes, timing columns, one-line summaries of files on one side
only, bad tolerance files. Rows and keys, NaN and the exact class are in
test_compare_rows.py, reading limits in test_compare_limits.py, `dualarm calibrate` in
test_calibrate.py.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from compare_support import compare, edit, failures, make_dirs, tolerances

from dualarm_cli.compare import compare_dirs
from dualarm_cli.compare.read import find_tables
from dualarm_cli.config.tolerances import load_tolerances

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def dirs(tmp_path) -> tuple[Path, Path]:
    return make_dirs(tmp_path)


def test_identical_folders_pass(dirs):
    res = compare(*dirs)
    assert res.exit_code == 0, res.output
    assert "no regression: 2 tables" in res.output


def test_a_committed_run_folder_against_itself_passes(tmp_path):
    """Real plan tables (a frozen copy in tests/data, not generated results/) match themselves."""
    plan = ROOT / "tests" / "data" / "plan_run"
    shutil.copytree(plan, tmp_path / "plan")
    res = compare(plan, tmp_path / "plan")
    assert res.exit_code == 0, res.output
    assert "no regression: 2 tables" in res.output


def test_the_committed_reference_and_its_tolerances_match_themselves():
    """results/reference/tolerances.yaml is valid, and every key it names or infers is unique."""
    ref = ROOT / "results" / "reference"
    report = compare_dirs(ref, ref)
    assert not report.regressed, report.findings
    tol = load_tolerances(ref)
    compared = [
        name
        for name in find_tables(ref)
        if not (
            tol.table_rule(name).skip or tol.resolve(tol.table_rule(name).class_name).mode == "skip"
        )
    ]
    assert 0 < report.tables == len(compared)


def test_a_change_beyond_tolerance_fails_and_is_named(dirs):
    run, ref = dirs
    edit(run / "optimize" / "trials.csv", 1, "best_fitness", 231.2)
    res = compare(run, ref)
    assert res.exit_code == 1, res.output
    line = next(ln for ln in res.output.splitlines() if "best_fitness" in ln)
    for text in ("optimize/trials.csv", "run=improved, test=2", "231.051", "231.2", "FAIL"):
        assert text in line, text
    assert "1 regression(s)" in res.output


def test_a_change_within_the_reference_tolerance_passes(dirs):
    run, ref = dirs
    tolerances(
        ref, 'tables:\n  "optimize/*.csv":\n    columns:\n      best_fitness: {rel: 1.0e-3}\n'
    )
    edit(run / "optimize" / "trials.csv", 1, "best_fitness", 231.2)
    res = compare(run, ref, "--all")
    assert res.exit_code == 0, res.output
    assert "within" in res.output and "1 column(s) moved within tolerance" in res.output
    edit(run / "optimize" / "trials.csv", 1, "best_fitness", 232.0)  # 0.4 % > 0.1 %
    assert compare(run, ref).exit_code == 1


def test_timing_only_changes_pass_within_an_order_of_magnitude(dirs):
    run, ref = dirs
    edit(run / "optimize" / "trials.csv", 0, "time_s", 7.0)  # ×2.9
    edit(run / "optimize" / "trials.csv", 2, "time_s", 0.01)  # below the 0.1 s floor
    edit(run / "control" / "tracking.csv", 1, "real_time_factor", 20.0)
    assert compare(run, ref).exit_code == 0
    edit(run / "optimize" / "trials.csv", 1, "time_s", 30.0)  # ×12: out of bound
    res = compare(run, ref)
    assert res.exit_code == 1 and "FAIL (timing)" in res.output
    tolerances(ref, "timing: {mode: skip}\n")
    assert compare(run, ref).exit_code == 0


def test_t_f_is_a_result_not_a_timing(dirs):
    run, _ = dirs
    edit(run / "optimize" / "trials.csv", 0, "t_f_s", 14.5)
    assert compare(*dirs).exit_code == 1


def test_missing_table_column_or_row_fails_extra_ones_do_not(dirs):
    run, ref = dirs
    (run / "control" / "extra.csv").write_text("a\n1\n")
    df = pd.read_csv(run / "optimize" / "trials.csv")
    new = df.iloc[:1].assign(run="ESGA")
    pd.concat([df, new]).assign(note="x").to_csv(run / "optimize" / "trials.csv", index=False)
    res = compare(run, ref)
    assert res.exit_code == 0, res.output
    assert "1 extra file(s) in the run: control/extra.csv" in res.output
    assert "run=ESGA, test=1" in res.output and "note" in res.output
    (run / "control" / "tracking.csv").unlink()
    res = compare(run, ref)
    assert res.exit_code == 1
    assert "FAIL: 1 reference table(s) missing from the run: control/tracking.csv" in res.output
    shutil.copy(ref / "control" / "tracking.csv", run / "control" / "tracking.csv")
    df.drop(columns="t_f_s").to_csv(run / "optimize" / "trials.csv", index=False)
    assert compare(run, ref).exit_code == 1
    df.iloc[:2].to_csv(run / "optimize" / "trials.csv", index=False)
    res = compare(run, ref)
    assert res.exit_code == 1 and "run=SGA, test=1" in res.output and "FAIL (missing)" in res.output


def test_a_changed_text_cell_fails(dirs):
    run, ref = dirs
    edit(run / "control" / "tracking.csv", 1, "status", "failed (barrier)")
    report = compare_dirs(run, ref)
    assert report.regressed
    assert [(f.table, f.column, f.ours) for f in report.findings] == [
        ("control/tracking.csv", "status", "failed (barrier)")
    ]


# --- classes ---------------------------------------------------------------------------

CLASSES = """\
classes:
  tight: {mode: value, abs: 0, rel: 1.0e-9}
  loose: {mode: value, abs: 0, rel: 1.0e-2}
  search: {mode: statistic, abs: 0, rel: 0.1, range_rel: 0.2}
tables:
  "control/*.csv": {class: tight, columns: {max_abs_e1_rad: {class: loose}}}
  "optimize/*.csv": {class: search, group: [run]}
"""


def test_a_table_class_and_a_column_class(dirs):
    run, ref = dirs
    tolerances(ref, CLASSES)
    edit(run / "control" / "tracking.csv", 0, "max_abs_e1_rad", 0.01855 * 1.005)
    assert not compare_dirs(run, ref).regressed  # the column's class: 1 %
    edit(run / "control" / "tracking.csv", 0, "real_time_factor", 72.9 * 1.005)
    assert not compare_dirs(run, ref).regressed  # a timing column: its ratio
    tolerances(ref, CLASSES.replace("columns: {max_abs_e1_rad: {class: loose}}", ""))
    assert failures(compare_dirs(run, ref)) == [
        ("control/tracking.csv", "max_abs_e1_rad", "regression")
    ]


def test_a_forked_search_passes_on_its_statistics_but_not_value_by_value(dirs):
    """Two trials swap outcomes: each row moves 20-30 %, their median, min and max 1 %."""
    run, ref = dirs
    tolerances(ref, CLASSES)
    for folder, (first, second) in ((ref, (200.0, 260.0)), (run, (262.0, 199.0))):
        edit(folder / "optimize" / "trials.csv", 0, "best_fitness", first)
        edit(folder / "optimize" / "trials.csv", 1, "best_fitness", second)
    edit(run / "optimize" / "trials.csv", 0, "t_f_s", 14.35)  # and swap their t_f
    edit(run / "optimize" / "trials.csv", 1, "t_f_s", 14.37)
    report = compare_dirs(run, ref)
    assert not report.regressed, report.findings
    within = {(f.column, f.row) for f in report.findings if f.kind == "within"}
    assert ("best_fitness", "run=improved (max)") in within
    by_row = CLASSES.replace(
        "mode: statistic, abs: 0, rel: 0.1, range_rel: 0.2", "mode: value, rel: 0.1"
    )
    tolerances(ref, by_row.replace(", group: [run]", ""))  # the same 10 %, row by row
    assert failures(compare_dirs(run, ref)) == [
        ("optimize/trials.csv", "best_fitness", "regression")
    ]


@pytest.mark.parametrize(
    ("factors", "row"),
    [
        ({0: 1.12, 1: 1.12}, "run=improved (median)"),  # +12 %; min and max too, within 20 %
        ({0: 0.9, 1: 1.22}, "run=improved (max)"),  # median +6 %, min -10 %
        ({0: 0.78, 1: 1.1}, "run=improved (min)"),  # median -6 %, max +10 %
        ({2: 1.12}, "run=SGA (median)"),  # one trial: its min and max move by as much
    ],
)
def test_a_statistic_beyond_its_tolerance_fails(dirs, factors, row):
    """Median within 10 % of the reference's, min and max within 20 %; only the one fails."""
    run, ref = dirs
    tolerances(ref, CLASSES)
    trials = run / "optimize" / "trials.csv"
    for i, factor in factors.items():
        edit(trials, i, "best_fitness", pd.read_csv(trials).best_fitness[i] * factor)
    bad = [f for f in compare_dirs(run, ref).findings if f.failed]
    assert [(f.column, f.row, f.count) for f in bad] == [("best_fitness", row, 1)], bad


@pytest.mark.parametrize("side", ["run", "reference"])
def test_a_statistic_group_on_one_side_only_fails(dirs, side):
    run, ref = dirs
    tolerances(ref, CLASSES)
    folder = run if side == "run" else ref
    df = pd.read_csv(folder / "optimize" / "trials.csv")
    pd.concat([df, df.iloc[[2]].assign(run="ESGA")]).to_csv(
        folder / "optimize" / "trials.csv", index=False
    )
    bad = [f for f in compare_dirs(run, ref).findings if f.failed]
    assert [(f.kind, f.row, f.difference) for f in bad if f.kind == "group"] == [
        ("group", "run=ESGA", f"only in the {side}")
    ]


def test_a_statistic_text_column_must_keep_its_values_and_nan_fails(dirs):
    run, ref = dirs
    tolerances(ref, CLASSES)
    trials = run / "optimize" / "trials.csv"
    df = pd.read_csv(trials).assign(algorithm=["improved", "improved", "sga"])
    df.to_csv(trials, index=False)
    df.to_csv(ref / "optimize" / "trials.csv", index=False)
    assert not compare_dirs(run, ref).regressed
    edit(trials, 1, "algorithm", "esga")
    assert failures(compare_dirs(run, ref)) == [("optimize/trials.csv", "algorithm", "regression")]
    edit(trials, 1, "algorithm", "improved")
    edit(trials, 1, "best_fitness", np.nan)
    assert failures(compare_dirs(run, ref)) == [
        ("optimize/trials.csv", "best_fitness", "regression")
    ]


# --- display ---------------------------------------------------------------------------


def test_files_on_one_side_are_one_line_each_way(dirs):
    run, ref = dirs
    for i in range(52):
        (run / "control" / f"x{i:02d}.csv").write_text("a\n1\n")
    for name in ("a", "b"):
        (ref / "control" / f"{name}.csv").write_text("a\n1\n")
    res = compare(run, ref)
    lines = res.output.splitlines()
    extra = [ln for ln in lines if "x0" in ln or "x1" in ln]
    assert extra == [
        "52 extra file(s) in the run: control/x00.csv, control/x01.csv, control/x02.csv, "
        "… (+49 more)"
    ]
    assert "FAIL: 2 reference table(s) missing from the run: control/a.csv, control/b.csv" in lines
    assert res.exit_code == 1


def test_a_long_key_is_cut_and_a_finding_stays_one_line(dirs):
    run, ref = dirs
    long = "run_" + "x" * 100
    for folder in (run, ref):
        edit(folder / "control" / "tracking.csv", 0, "run", long)
    edit(run / "control" / "tracking.csv", 0, "max_abs_e1_rad", 1.0)
    res = compare(run, ref)
    line = next(ln for ln in res.output.splitlines() if "max_abs_e1_rad" in ln)
    assert "FAIL" in line and "run=run_xxx" in line and "…" in line


# --- bad tolerance files ---------------------------------------------------------------


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("tables: [unclosed\n", "YAML syntax error"),
        ("defaults: {abs: 1}\n", "unknown key"),
        ("default: {abs: -1}\n", "default.abs"),
        (
            'tables: {"a/*.csv": {class: determinstic}}\n',
            "tables.\"a/*.csv\".class: unknown class 'determinstic'; valid classes: default, "
            "exact, skip",
        ),
        (
            'tables: {"a.csv": {columns: {x: {class: nope}}}}\n',
            'tables."a.csv".columns.x.class: unknown class',
        ),
        ("classes: {c: {mode: fuzzy}}\n", "classes.c.mode"),
        ("classes: {c: {rel: 1}}\n", "classes.c.mode: required field is missing"),
        ("classes: {c: {mode: value, range_rel: 0.3}}\n", "mode value does not use range_rel"),
        ("classes: {c: {mode: exact, rel: 0.3}}\n", "mode exact does not use rel"),
        ("classes: {c: {mode: statistic, range_rel: -0.3}}\n", "classes.c.range_rel"),
        ("classes: {c: {mode: value, rel: 1.0e+9}}\n", "classes.c.rel"),
        ("classes: {default: {mode: value}}\n", "classes.default"),
        ('tables: {"a.csv": {group: [run]}}\n', "only a statistic class uses group"),
        ('tables: {"a.csv": {key: [run, run]}}\n', "key: names a column twice"),
        ('tables: {"a.csv": {columns: {x: {class: exact, rel: 1}}}}\n', "either class or rel"),
    ],
)
def test_a_bad_tolerance_file_exits_2_with_one_line(dirs, text, message):
    run, ref = dirs
    tolerances(ref, text)
    res = compare(run, ref)
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:") and message in lines[0], lines
    assert "tolerances.yaml" in lines[0]


@pytest.mark.parametrize("which", ["run", "reference"])
def test_a_missing_folder_exits_2(dirs, which):
    run, ref = dirs
    args = (run.parent / "nope", ref) if which == "run" else (run, ref.parent / "nope")
    res = compare(*args)
    assert res.exit_code == 2 and f"{which} folder not found" in res.output
