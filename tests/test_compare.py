"""`dualarm compare` (issue 6 item 3): planted changes in a copy of the reference tables."""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.compare import compare_dirs

ROOT = Path(__file__).resolve().parents[1]
runner = CliRunner()


@pytest.fixture
def dirs(tmp_path) -> tuple[Path, Path]:
    """A reference with an optimize-like and a control-like table, and an identical run."""
    ref = tmp_path / "reference"
    (ref / "optimize").mkdir(parents=True)
    (ref / "control").mkdir()
    pd.DataFrame(
        {
            "run": ["improved", "improved", "SGA"],
            "test": [1, 2, 1],
            "best_fitness": [223.7528545, 231.0510019, 486.2763371],
            "time_s": [2.39, 2.41, 0.09],
            "t_f_s": [14.37, 14.35, 21.05],
        }
    ).to_csv(ref / "optimize" / "trials.csv", index=False)
    pd.DataFrame(
        {
            "run": ["pd", "blf"],
            "status": ["ok", "ok"],
            "max_abs_e1_rad": [0.01855, 0.01145],
            "real_time_factor": [72.9, 51.4],
        }
    ).to_csv(ref / "control" / "tracking.csv", index=False)
    run = tmp_path / "run"
    shutil.copytree(ref, run)
    return run, ref


def compare(run: Path, ref: Path, *extra: str):
    return runner.invoke(app, ["compare", str(run), str(ref), *extra])


def edit(path: Path, row: int, column: str, value) -> None:
    df = pd.read_csv(path)
    df.loc[row, column] = value
    df.to_csv(path, index=False)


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


def test_a_change_beyond_tolerance_fails_and_is_named(dirs):
    run, ref = dirs
    edit(run / "optimize" / "trials.csv", 1, "best_fitness", 231.2)
    res = compare(run, ref)
    assert res.exit_code == 1, res.output
    line = next(ln for ln in res.output.splitlines() if "best_fitness" in ln)
    for text in ("optimize/trials.csv", "row 2 (run=improved)", "231.051", "231.2", "FAIL"):
        assert text in line, text
    assert "1 regression(s)" in res.output


def test_a_change_within_the_reference_tolerance_passes(dirs):
    run, ref = dirs
    (ref / "tolerances.yaml").write_text(
        'tables:\n  "optimize/*.csv":\n    columns:\n      best_fitness: {rel: 1.0e-3}\n'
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
    (ref / "tolerances.yaml").write_text("timing: {mode: skip}\n")
    assert compare(run, ref).exit_code == 0


def test_t_f_is_a_result_not_a_timing(dirs):
    run, _ = dirs
    edit(run / "optimize" / "trials.csv", 0, "t_f_s", 14.5)
    assert compare(*dirs).exit_code == 1


def test_missing_table_column_or_row_fails_extra_ones_do_not(dirs):
    run, ref = dirs
    (run / "control" / "extra.csv").write_text("a\n1\n")
    df = pd.read_csv(run / "optimize" / "trials.csv")
    pd.concat([df, df.iloc[:1]]).assign(note="x").to_csv(
        run / "optimize" / "trials.csv", index=False
    )
    res = compare(run, ref)
    assert res.exit_code == 0, res.output
    assert "control/extra.csv" in res.output and "extra" in res.output
    (run / "control" / "tracking.csv").unlink()
    res = compare(run, ref)
    assert res.exit_code == 1 and "control/tracking.csv" in res.output
    assert "FAIL (missing)" in res.output
    shutil.copy(ref / "control" / "tracking.csv", run / "control" / "tracking.csv")
    df.drop(columns="t_f_s").to_csv(run / "optimize" / "trials.csv", index=False)
    assert compare(run, ref).exit_code == 1
    df.iloc[:2].to_csv(run / "optimize" / "trials.csv", index=False)
    res = compare(run, ref)
    assert res.exit_code == 1 and "row 3 (run=SGA)" in res.output


def test_rows_are_matched_by_key_columns_when_the_reference_names_them(dirs):
    run, ref = dirs
    df = pd.read_csv(run / "optimize" / "trials.csv")
    df.iloc[::-1].to_csv(run / "optimize" / "trials.csv", index=False)
    assert compare(run, ref).exit_code == 1
    (ref / "tolerances.yaml").write_text('tables:\n  "optimize/trials.csv": {key: [run, test]}\n')
    assert compare(run, ref).exit_code == 0


def test_a_changed_text_cell_fails(dirs):
    run, ref = dirs
    edit(run / "control" / "tracking.csv", 1, "status", "failed (barrier)")
    report = compare_dirs(run, ref)
    assert report.regressed
    assert [(f.table, f.column, f.ours) for f in report.findings] == [
        ("control/tracking.csv", "status", "failed (barrier)")
    ]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("tables: [unclosed\n", "YAML syntax error"),
        ("defaults: {abs: 1}\n", "unknown key"),
        ("default: {abs: -1}\n", "default.abs"),
    ],
)
def test_a_bad_tolerance_file_exits_2_with_one_line(dirs, text, message):
    run, ref = dirs
    (ref / "tolerances.yaml").write_text(text)
    res = compare(run, ref)
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:") and message in lines[0], lines


@pytest.mark.parametrize("which", ["run", "reference"])
def test_a_missing_folder_exits_2(dirs, which):
    run, ref = dirs
    args = (run.parent / "nope", ref) if which == "run" else (run, ref.parent / "nope")
    res = compare(*args)
    assert res.exit_code == 2 and f"{which} folder not found" in res.output
