"""Determinism: same config and seed → byte-identical CSV tables (timing columns aside).

Each stage runs twice through the CLI, the optimize stage with ``--jobs 1`` and
``--jobs 2``; every CSV of the two run folders is compared cell by cell as text, after
dropping the wall-time columns (:func:`dualarm_cli.config.tolerances.is_timing_column`).
The last tests check that this comparison does catch a jobs-dependent seed and a
one-digit change. Only CSV tables are compared, so the runs draft their figures
(tests/support/figure_support.py); test_trust compares a re-run's drawn figures byte for byte.
"""

from __future__ import annotations

import csv
from pathlib import Path

import pytest
from figure_support import drafting_figures
from table_support import differences, tables
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.stages.optimize import run as optimize_stage

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
SMALL_OPTIMIZE = [
    "--set",
    "optimizer.population_size=8",
    "--set",
    "optimizer.generations=3",
    "--set",
    "optimizer.gradient.starts=1",
    "--set",
    "optimizer.gradient.max_iterations=40",
    "--set",
    "references.toppra_grid_points=100",
    "--set",
    "optimizer.evaluation_budget=600",
    "--set",
    "references.front_weights=3",
    "--set",
    "references.front_max_iterations=40",
    "--trials",
    "2",
    "--no-cache",
    "--quiet",
]
TINY_ESGA = [
    "--algorithm",
    "esga",
    "--set",
    "references.gradient=false",
    "--set",
    "references.cma=false",
    "--set",
    "references.toppra=false",
    *SMALL_OPTIMIZE,
]


def invoke(stage: str, config: str, out: Path, *extra: str):
    if stage == "optimize":  # --out is the run folder: one sub-folder per experiment here
        out = out / Path(config).stem
    res = runner.invoke(
        app, [stage, "--config", str(ROOT / "experiments" / config), "--out", str(out), *extra]
    )
    assert res.exit_code == 0, res.output
    return res


def test_optimize_tables_do_not_depend_on_jobs(tmp_path, draft_figures):
    invoke("optimize", "table1.yaml", tmp_path / "j1", *SMALL_OPTIMIZE, "--jobs", "1")
    invoke("optimize", "table1.yaml", tmp_path / "j2", *SMALL_OPTIMIZE, "--jobs", "2")
    a, b = tmp_path / "j1" / "table1", tmp_path / "j2" / "table1"
    names = set(tables(a))
    assert {"trials.csv", "history.csv", "table1.csv", "best_intervals.csv"} <= names
    assert {"front.csv", "peer_trajectories.csv"} <= names
    assert differences(a, b) == []
    trials = tables(a)["trials.csv"]
    assert "time_s" not in trials[0] and "best_fitness" in trials[0]


def test_plan_tables_repeat_byte_for_byte(tmp_path, draft_figures):
    invoke("plan", "plan.yaml", tmp_path / "a", "--quiet")
    invoke("plan", "plan.yaml", tmp_path / "b", "--quiet")
    assert {"waypoints.csv", "motion.csv", "differential_vs_exact.csv"} <= set(
        tables(tmp_path / "a")
    )
    assert differences(tmp_path / "a", tmp_path / "b") == []


def test_control_tables_repeat_byte_for_byte(tmp_path, draft_figures):
    short = [
        "--set",
        "simulation.duration_s=0.2",
        "--set",
        "robustness.disturbance.step_time_s=0.1",
        "--set",
        "robustness.payload.masses_kg=[5]",
        "--set",
        "robustness.runs=[blf]",
        "--no-cache",
        "--quiet",
    ]
    invoke("control", "control.yaml", tmp_path / "a", *short)
    invoke("control", "control.yaml", tmp_path / "b", *short)
    names = set(tables(tmp_path / "a"))
    assert {"tracking.csv", "robustness.csv", "timeseries/sensor_noise/blf.csv"} <= names
    assert "real_time_factor" not in tables(tmp_path / "a")["tracking.csv"][0]
    assert differences(tmp_path / "a", tmp_path / "b") == []


def test_the_check_catches_seeds_that_depend_on_jobs(tmp_path, monkeypatch, draft_figures):
    real = optimize_stage.trial_seeds
    jobs_of_run = {}

    def jobs_dependent(seed, trials):  # the bug this test guards against
        return real(seed + jobs_of_run["jobs"], trials)

    monkeypatch.setattr(optimize_stage, "trial_seeds", jobs_dependent)
    for jobs in ("1", "2"):
        jobs_of_run["jobs"] = int(jobs)
        invoke("optimize", "optimize.yaml", tmp_path / jobs, *TINY_ESGA, "--jobs", jobs)
    diffs = differences(tmp_path / "1" / "optimize", tmp_path / "2" / "optimize")
    assert "trials.csv: differs" in diffs


@pytest.fixture(scope="module")
def tiny_run(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("tiny")
    with drafting_figures():
        invoke("optimize", "optimize.yaml", out, *TINY_ESGA, "--jobs", "1")
    return out / "optimize"


@pytest.mark.xdist_group("determinism_tiny_run")
@pytest.mark.parametrize(
    ("table", "column", "factor", "caught"),
    [("trials.csv", "avg_fitness", 1.001, True), ("timings.csv", "value", 3.0, False)],
)
def test_the_check_sees_a_one_digit_change_but_not_a_timing(
    tiny_run, tmp_path, table, column, factor, caught
):
    for path in tiny_run.glob("*.csv"):
        (tmp_path / path.name).write_text(path.read_text())
    with open(tmp_path / table, newline="") as fh:
        rows = list(csv.reader(fh))
    i = rows[0].index(column)
    rows[1][i] = f"{float(rows[1][i]) * factor:.10g}"
    with open(tmp_path / table, "w", newline="") as fh:
        csv.writer(fh, lineterminator="\n").writerows(rows)
    assert differences(tiny_run, tmp_path) == ([f"{table}: differs"] if caught else [])
