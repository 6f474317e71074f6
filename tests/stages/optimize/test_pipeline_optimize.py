"""`dualarm optimize` end to end through typer's runner on a small config."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from output_support import check_output
from typer.testing import CliRunner

from dualarm_cli import paper
from dualarm_cli.cli import app
from dualarm_cli.config.plan import PlanStageConfig
from dualarm_cli.stages.plan import compute_plan
from dualarm_cli.trajectory.fitness import FitnessSettings, make_fitness

ROOT = Path(__file__).resolve().parents[3]
runner = CliRunner()
SMALL = [
    "--set",
    "optimizer.population_size=8",
    "--set",
    "optimizer.generations=4",
    "--set",
    "optimizer.gradient.starts=1",
    "--set",
    "optimizer.gradient.max_iterations=60",
    "--set",
    "references.toppra_grid_points=100",
    "--set",
    "references.front_weights=3",
    "--set",
    "references.front_max_iterations=60",
    "--set",
    "optimizer.evaluation_budget=600",
    "--quiet",
]


#: --out is the run folder itself; these tests keep one sub-folder per experiment.
FOLDER = {"table1.yaml": "table1", "table2.yaml": "table2", "optimize.yaml": "optimize"}


def invoke(config: str, out: Path, *extra: str):
    return runner.invoke(
        app,
        [
            "optimize",
            "--config",
            str(ROOT / "experiments" / config),
            "--out",
            str(out / FOLDER[config]),
            *SMALL,
            *extra,
        ],
    )


@pytest.fixture(scope="module")
def table1(tmp_path_factory):
    out = tmp_path_factory.mktemp("opt")
    res = invoke("table1.yaml", out, "--trials", "2", "--jobs", "1")
    assert res.exit_code == 0, res.output
    return out / "table1"


@pytest.mark.xdist_group("optimize_table1")
def test_table1_outputs(table1):
    for name in (
        "table1.csv",
        "table1.md",
        "trials.csv",
        "history.csv",
        "figure_5.png",
        "figure_7a.png",
        "figure_7b.png",
        "figure_7c.png",
        "best_intervals.csv",
        "summary.json",
        "manifest.json",
        "config.yaml",
    ):
        check_output(table1 / name)
    t1 = pd.read_csv(table1 / "table1.csv")
    paper_runs = {"improved", "ESGA", "SGA", "improved (minimize)"}
    assert set(t1["run"]) == paper_runs | {"gradient (reference)", "cma-es (reference)"}
    assert t1.loc[t1["run"] == "SGA", "paper_best_fitness"].tolist() == [446.0, 477.3]
    assert t1.loc[~t1["run"].isin(paper_runs), "paper_best_fitness"].isna().all()
    summary = json.loads((table1 / "summary.json").read_text())
    for key in (
        "best_fitness",
        "t_f",
        "jerk_integral",
        "velocity_penalty",
        "acceleration_penalty",
        "peaks_figure_sampling",
        "gradient",
        "cma",
        "toppra",
    ):
        assert key in summary
    ga = t1[t1["run"].isin(paper_runs)]
    assert summary["gradient"]["best_fitness"] < ga["best_fitness"].min()


@pytest.mark.xdist_group("optimize_table1")
def test_reported_trajectory_meets_limits_on_denser_sampling(table1):
    h = pd.read_csv(table1 / "best_intervals.csv")["interval_s"].to_numpy()
    assert h.shape == (50,)
    q = compute_plan(PlanStageConfig()).waypoints.q_left
    fit = make_fitness(q, FitnessSettings(static_joint_tolerance_rad=0.0))
    peaks = fit.peaks(h, 2000, joints="all")
    assert peaks.velocity[0] <= 0.4 and peaks.acceleration[0] <= 1.0
    summary = json.loads((table1 / "summary.json").read_text())
    assert summary["best_fitness"] == pytest.approx(fit(h), rel=1e-9)


@pytest.mark.xdist_group("optimize_table1")
def test_front_and_peer_table(table1):
    """The front over 3 weights and the paper's, and one peer row per method plus toppra."""
    for name in ("front.csv", "front.md", "peer_trajectories.csv", "peer_trajectories.md"):
        check_output(table1 / name)
    check_output(table1 / "figure_front.png")
    front = pd.read_csv(table1 / "front.csv")
    assert len(front) == 4 and front["paper_weight"].sum() == 1
    assert front["weight_jerk"].is_monotonic_increasing
    peers = pd.read_csv(table1 / "peer_trajectories.csv")
    trials = pd.read_csv(table1 / "trials.csv")
    methods = [*dict.fromkeys(trials["run"]), "toppra-timed spline"]
    assert peers["method"].tolist()[: len(methods)] == methods
    # every method's reported trajectory is within the limits on the dense resampling
    runs = peers[peers["method"].isin(trials["run"])]
    assert (runs[["peak_velocity_fraction", "peak_acceleration_fraction"]] <= 1 + 1e-9).all().all()
    best = trials.loc[trials.groupby("run", sort=False)["best_fitness"].idxmin()]
    np.testing.assert_allclose(runs["fitness"], best["best_fitness"], rtol=1e-9)
    summary = json.loads((table1 / "summary.json").read_text())["front"]
    toppra = peers.set_index("method").loc["toppra-timed spline", "t_f_s"]
    assert toppra >= summary["toppra_time_optimal_t_f"] - 1e-9
    position = summary["paper_best_against_front"]["table1"]
    assert position["paper_best"] == min(paper.TABLES["improved"].best)
    assert position["front_min_fitness"] == pytest.approx(front["fitness_paper_weights"].min())


@pytest.mark.xdist_group("optimize_table1")
def test_every_trial_is_feasible(table1):
    trials = pd.read_csv(table1 / "trials.csv")
    assert (trials["velocity_penalty"] == 0).all() and (trials["acceleration_penalty"] == 0).all()


def test_scheme_flag_and_jobs_independence(tmp_path, draft_figures):
    """trials.csv compared; the figures are drafted (test_table1_outputs draws them)."""
    a = invoke(
        "optimize.yaml",
        tmp_path / "a",
        "--scheme",
        "2",
        "--trials",
        "2",
        "--jobs",
        "1",
        "--set",
        "references.gradient=false",
        "--set",
        "references.cma=false",
    )
    b = invoke(
        "optimize.yaml",
        tmp_path / "b",
        "--scheme",
        "2",
        "--trials",
        "2",
        "--jobs",
        "2",
        "--set",
        "references.gradient=false",
        "--set",
        "references.cma=false",
    )
    assert a.exit_code == 0 and b.exit_code == 0, a.output + b.output
    ta = pd.read_csv(tmp_path / "a" / "optimize" / "trials.csv")
    tb = pd.read_csv(tmp_path / "b" / "optimize" / "trials.csv")
    assert ta["run"].tolist() == ["improved scheme 2"] * 2
    assert np.array_equal(ta["best_fitness"], tb["best_fitness"])


def test_algorithm_flag_gradient(tmp_path, draft_figures):
    res = invoke(
        "optimize.yaml",
        tmp_path,
        "--algorithm",
        "gradient",
        "--trials",
        "1",
        "--set",
        "references.gradient=false",
        "--set",
        "references.cma=false",
    )
    assert res.exit_code == 0, res.output
    assert pd.read_csv(tmp_path / "optimize" / "trials.csv")["algorithm"].tolist() == ["gradient"]


@pytest.mark.parametrize(
    "args",
    [
        ["--scheme", "4"],
        ["--trials", "0"],
        ["--set", "optimizer.interval_bounds_s=[1, 0.5]"],
        ["--set", "optimizer.population_size=1"],
        ["--algorithm", "pso"],
    ],
)
def test_bad_settings_exit_2_with_one_line(tmp_path, args):
    res = runner.invoke(
        app,
        [
            "optimize",
            "--config",
            str(ROOT / "experiments/optimize.yaml"),
            "--out",
            str(tmp_path),
            "--quiet",
            *args,
        ],
    )
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:")
    assert not (tmp_path / "optimize").exists()
