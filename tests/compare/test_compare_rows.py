"""`dualarm compare`: rows matched by (inferred) key columns, duplicated keys, NaN, exact."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from compare_support import compare, edit, failures, make_dirs, tolerances

from dualarm_cli.compare import compare_dirs
from dualarm_cli.compare.read import infer_key, read_table

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def dirs(tmp_path) -> tuple[Path, Path]:
    return make_dirs(tmp_path)


def test_an_added_run_shifts_no_other_row(tmp_path):
    """Reference runs a, b, c; the run has a, x, b, c: only x is reported (extra)."""
    ref, run = tmp_path / "ref", tmp_path / "run"
    ref.mkdir(), run.mkdir()
    table = {"run": ["a", "b", "c"], "max_abs_e1_rad": [0.1, 0.2, 0.3]}
    pd.DataFrame(table).to_csv(ref / "t.csv", index=False)
    more = {"run": ["a", "x", "b", "c"], "max_abs_e1_rad": [0.1, 9.9, 0.2, 0.3]}
    pd.DataFrame(more).to_csv(run / "t.csv", index=False)
    report = compare_dirs(run, ref)
    assert [(f.kind, f.row, f.count) for f in report.findings] == [("extra", "run=x", 1)]
    assert not report.regressed


def test_reordered_rows_match_by_inferred_key_and_by_position_when_asked(dirs):
    run, ref = dirs
    df = pd.read_csv(run / "optimize" / "trials.csv")
    df.iloc[::-1].to_csv(run / "optimize" / "trials.csv", index=False)
    assert compare(run, ref).exit_code == 0
    tolerances(ref, 'tables:\n  "optimize/trials.csv": {key: []}\n')
    assert compare(run, ref).exit_code == 1


def test_key_inference_on_the_reference_tables():
    ref = ROOT / "results" / "reference"
    expected = {
        "optimize/table1/trials.csv": ("run", "test"),
        "optimize/table1/history.csv": ("run", "test", "generation"),
        "control/tracking.csv": ("run",),
        "control/tracking_per_joint.csv": ("case", "run", "joint"),
        "transport/claims.csv": ("run", "arm", "quantity"),
        "plan/waypoints.csv": ("arm", "index"),  # arm alone repeats: every leading column
        "readings/readings.csv": ("reading", "scheme"),
        "control/stability.csv": (),  # a float first, `loop` repeats: by position
    }
    for name, key in expected.items():
        assert infer_key(read_table(ref / name)) == key, name
    series = pd.DataFrame({"t_s": [0.0, 0.1], "q1": [1.0, 2.0]})
    assert infer_key(series) == ()


def test_a_time_series_matches_by_position(tmp_path):
    ref, run = tmp_path / "ref", tmp_path / "run"
    ref.mkdir(), run.mkdir()
    pd.DataFrame({"t_s": [0.0, 0.1, 0.2], "q1": [1.0, 2.0, 3.0]}).to_csv(ref / "s.csv", index=False)
    pd.DataFrame({"t_s": [0.0, 0.1], "q1": [1.0, 2.5]}).to_csv(run / "s.csv", index=False)
    report = compare_dirs(run, ref)
    assert {(f.column, f.row, f.kind) for f in report.findings} == {
        ("q1", "row 2", "regression"),
        ("", "row 3", "missing"),
    }


@pytest.mark.parametrize("side", ["run", "reference"])
def test_a_duplicated_key_fails_and_names_the_key(dirs, side):
    run, ref = dirs
    tolerances(ref, 'tables:\n  "optimize/trials.csv": {key: [run, test]}\n')
    folder = run if side == "run" else ref
    df = pd.read_csv(folder / "optimize" / "trials.csv")
    pd.concat([df, df.iloc[[2]]]).to_csv(folder / "optimize" / "trials.csv", index=False)
    res = compare(run, ref)
    assert res.exit_code == 1, res.output
    line = next(ln for ln in res.output.splitlines() if "FAIL (duplicate)" in ln)
    assert "run, test" in line and "run=SGA, test=1" in line and f"2 rows in the {side}" in line


def test_a_key_column_missing_from_the_reference_is_one_line(dirs):
    run, ref = dirs
    tolerances(ref, 'tables:\n  "optimize/trials.csv": {key: [run, seed]}\n')
    res = compare(run, ref)
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1, res.output
    assert "optimize/trials.csv: key column(s) seed not in the reference table" in lines[0]


def test_a_key_column_missing_from_the_run_fails(dirs):
    run, ref = dirs
    df = pd.read_csv(run / "optimize" / "trials.csv")
    df.drop(columns="test").to_csv(run / "optimize" / "trials.csv", index=False)
    report = compare_dirs(run, ref)
    assert ("optimize/trials.csv", "test", "missing") in failures(report)


# --- NaN, exact ------------------------------------------------------------------------


def test_nan_against_a_number_fails_and_nan_equals_nan(dirs):
    run, ref = dirs
    tolerances(ref, "default: {abs: 1.0e+6, rel: 1.0}\n")  # any number would be within
    edit(run / "control" / "tracking.csv", 0, "max_abs_e1_rad", np.nan)
    assert failures(compare_dirs(run, ref)) == [
        ("control/tracking.csv", "max_abs_e1_rad", "regression")
    ]
    edit(ref / "control" / "tracking.csv", 0, "max_abs_e1_rad", np.nan)
    assert not compare_dirs(run, ref).regressed
    edit(run / "control" / "tracking.csv", 0, "max_abs_e1_rad", 0.5)  # a number against NaN
    assert compare_dirs(run, ref).regressed


def test_exact_class_wants_identical_numbers_and_equal_text(dirs):
    run, ref = dirs
    tolerances(ref, 'tables:\n  "control/*.csv": {class: exact}\n')
    edit(run / "control" / "tracking.csv", 0, "max_abs_e1_rad", 0.01855 * (1 + 1e-15))
    assert failures(compare_dirs(run, ref)) == [
        ("control/tracking.csv", "max_abs_e1_rad", "regression")
    ]
    tolerances(ref, "")  # the default class lets the last bits move
    assert not compare_dirs(run, ref).regressed
