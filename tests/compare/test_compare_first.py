"""``first:`` rules: a GA history compared as a statistic, its first generations by value."""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd
import pytest
from compare_support import compare, failures, tolerances

from dualarm_cli.compare import compare_dirs

RULES = """
classes:
  statistic: {mode: statistic, abs: 1.0e-9, rel: 0.5, range_rel: 1.0}
  early: {mode: value, abs: 1.0e-9, rel: 1.0e-4}
tables:
  "history.csv":
    class: statistic
    key: [run, test, generation]
    group: [run, generation]
    first: {column: generation, until: 1, class: early}
"""


def _history(best: list[float]) -> pd.DataFrame:
    """Two trials of one run over three generations; ``best`` are trial 1's values."""
    return pd.DataFrame(
        {
            "run": ["improved"] * 6,
            "test": [1, 1, 1, 2, 2, 2],
            "generation": [0, 1, 2, 0, 1, 2],
            "best_fitness": [*best, 600.0, 500.0, 400.0],
        }
    )


@pytest.fixture
def dirs(tmp_path: Path) -> tuple[Path, Path]:
    ref = tmp_path / "reference"
    ref.mkdir()
    _history([610.0, 520.0, 410.0]).to_csv(ref / "history.csv", index=False)
    tolerances(ref, RULES)
    run = tmp_path / "run"
    run.mkdir()
    return run, ref


def test_a_fork_after_the_first_generations_passes(dirs):
    run, ref = dirs
    # generation 2 forked by 10 %: within the statistic, and not among the first rows
    _history([610.0, 520.0 * (1 + 1e-6), 451.0]).to_csv(run / "history.csv", index=False)
    assert failures(compare_dirs(run, ref)) == []


def test_a_changed_first_generation_fails_by_value(dirs):
    run, ref = dirs
    # generation 1 moved by 1 %: far inside the statistic, outside the first rows' class
    _history([610.0, 525.2, 410.0]).to_csv(run / "history.csv", index=False)
    found = failures(compare_dirs(run, ref))
    assert found == [("history.csv [generation <= 1]", "best_fitness", "regression")]
    assert compare(run, ref).exit_code == 1


def test_without_the_first_rule_the_same_change_passes(dirs):
    """The first rule, not the statistic, is what sees a change of this size."""
    run, ref = dirs
    tolerances(ref, RULES.replace("    first: {column: generation, until: 1, class: early}\n", ""))
    _history([610.0, 525.2, 410.0]).to_csv(run / "history.csv", index=False)
    assert failures(compare_dirs(run, ref)) == []


@pytest.mark.parametrize(
    ("first", "message"),
    [
        ("{column: generation, until: 1, class: nosuch}", "unknown class 'nosuch'"),
        ("{column: generation, until: -1, class: early}", "until"),
        ("{column: generation, class: early}", "until"),
        ("{column: generation, until: 1, class: early, rows: 3}", "rows"),
    ],
)
def test_a_bad_first_rule_is_one_line_naming_the_field(dirs, first, message):
    run, ref = dirs
    shutil.copy(ref / "history.csv", run / "history.csv")
    tolerances(ref, RULES.replace("{column: generation, until: 1, class: early}", first))
    res = compare(run, ref)
    assert res.exit_code == 2
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert len(lines) == 1 and message in lines[0] and "first" in lines[0], res.output


def test_a_first_column_the_reference_lacks_is_one_line(dirs):
    run, ref = dirs
    shutil.copy(ref / "history.csv", run / "history.csv")
    tolerances(ref, RULES.replace("column: generation, until", "column: gen, until"))
    res = compare(run, ref)
    assert res.exit_code == 2 and "first.column 'gen' not in the reference table" in res.output


def test_an_excluded_column_is_held_by_the_statistic_only(tmp_path: Path):
    """A count forked by a few in generation 1 passes when the first rule excludes it,
    and fails by value when it does not."""

    def with_counts(counts: list[int]) -> pd.DataFrame:
        df = _history([610.0, 520.0, 410.0])
        df["evaluations"] = [*counts, 30, 1100, 2000]
        return df

    for exclude, expected in (("", 1), (", exclude: [evaluations]", 0)):
        ref, run = tmp_path / f"ref{expected}", tmp_path / f"run{expected}"
        ref.mkdir()
        run.mkdir()
        with_counts([30, 1121, 2000]).to_csv(ref / "history.csv", index=False)
        with_counts([30, 1123, 2000]).to_csv(run / "history.csv", index=False)
        tolerances(ref, RULES.replace("class: early}", f"class: early{exclude}}}"))
        assert len(failures(compare_dirs(run, ref))) == expected
