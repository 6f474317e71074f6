"""The plan and control stages as a library: a result's tables equal the CSVs the stage
writes, and its figures come without files (§5.1, §6)."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest

import dualarm_cli as da
from dualarm_cli.config.resources import experiment_path
from dualarm_cli.runtime.io import open_run
from dualarm_cli.stages import plan
from dualarm_cli.stages.control.outputs import write_outputs as write_control

#: Three runs of 1 s, the proposed law's robustness cases with one payload.
SHORT_CONTROL = [
    "runs=[{name: pd, controller: pd}, {name: blf, controller: blf}, "
    "{name: computed_torque, controller: computed_torque}]",
    "robustness.runs=[blf]",
    "simulation.duration_s=1",
    "robustness.disturbance.step_time_s=0.5",
    "robustness.payload.masses_kg=[5.0]",
]


def _same_as_written(tables: dict[str, pd.DataFrame], out) -> None:
    written = {
        p.relative_to(out).with_suffix("").as_posix()
        for p in out.rglob("*.csv")
        if p.name != "timings.csv"
    }
    assert set(tables) == written
    for name, df in tables.items():  # the CSVs hold 10 significant digits
        # and an empty text cell reads back from CSV as missing
        text = df.select_dtypes(exclude="number").columns
        df = df.astype({c: object for c in text}).replace({c: {"": np.nan} for c in text})
        pd.testing.assert_frame_equal(
            pd.read_csv(out / f"{name}.csv"), df, check_dtype=False, rtol=1e-9
        )


def _figures_write_nothing(result, tmp_path, expected: set[str]) -> None:
    before = set(tmp_path.rglob("*"))
    figures = result.figures()
    assert expected <= set(figures)
    assert all(isinstance(f, plt.Figure) for f in figures.values())
    assert set(tmp_path.rglob("*")) == before
    for f in figures.values():
        plt.close(f)


def test_plan_tables_equal_the_written_csvs(tmp_path):
    out = tmp_path / "plan"
    plan.run_from_cli(experiment_path("plan"), [], out, quiet=True)
    res = da.compute_plan()
    _same_as_written(res.tables(), out)
    _figures_write_nothing(res, tmp_path, {"figure_7d"})


@pytest.mark.slow
def test_control_tables_equal_the_written_csvs(tmp_path):
    res = da.compute_control(da.default_config("control", SHORT_CONTROL))
    out = tmp_path / "control"
    with open_run(out, "control", res.setup.cfg, 0) as run_dir:
        write_control(run_dir, res)
    tables = res.tables()
    assert {"tracking", "robustness", "timeseries/nominal/blf"} <= set(tables)
    _same_as_written(tables, out)
    _figures_write_nothing(res, tmp_path, {"figure_8"})
