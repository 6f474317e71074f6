"""Helpers of the compare tests: a small reference folder, a copy of it, planted edits."""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd
from typer.testing import CliRunner

from dualarm_cli.cli import app

runner = CliRunner()


def make_dirs(tmp_path: Path) -> tuple[Path, Path]:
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


def tolerances(ref: Path, text: str) -> None:
    (ref / "tolerances.yaml").write_text(text)


def failures(report) -> list[tuple[str, str, str]]:
    return [(f.table, f.column, f.kind) for f in report.findings if f.failed]
