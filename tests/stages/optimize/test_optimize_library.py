"""The optimize stage as a library (§5.2): the result's tables equal the CSVs it writes,
its figures come without files, and the timings still leave the tables."""

from __future__ import annotations

import matplotlib.pyplot as plt
import pandas as pd
import pytest

import dualarm_cli as da
from dualarm_cli.runtime.io import open_run
from dualarm_cli.stages.optimize.outputs import write_outputs

TINY = [
    "experiment.trials=1",
    "optimizer.generations=3",
    "optimizer.population_size=8",
    "references.cma=false",
    "references.toppra=false",
]


@pytest.mark.slow
def test_tables_equal_the_written_csvs_and_figures_write_nothing(tmp_path):
    res = da.compute_optimize(da.default_config("table1", TINY))
    out = tmp_path / "table1"
    with open_run(out, "optimize", res.cfg, res.cfg.seed) as run:
        write_outputs(run, res)
    tables = res.tables()
    written = {p.stem for p in out.glob("*.csv")} - {"timings"}
    assert set(tables) == written
    assert {"trials", "table1", "best_intervals", "gradient_intervals"} <= written
    for name, df in tables.items():
        # the CSVs hold 10 significant digits
        pd.testing.assert_frame_equal(
            pd.read_csv(out / f"{name}.csv"), df, check_dtype=False, rtol=1e-9
        )
    assert list(tables["best_intervals"].columns) == ["index", "interval_s"]
    # the trials' wall times leave the table for timings.csv, not for nowhere
    timings = pd.read_csv(out / "timings.csv")
    assert (timings["table"] == "trials").any()
    before = set(tmp_path.rglob("*"))
    figures = res.figures()
    assert set(figures) == {
        "figure_5",
        "figure_convergence",
        "figure_7a",
        "figure_7b",
        "figure_7c",
        "figure_front",
    }
    assert all(isinstance(f, plt.Figure) for f in figures.values())
    assert set(tmp_path.rglob("*")) == before
    for f in figures.values():
        plt.close(f)
