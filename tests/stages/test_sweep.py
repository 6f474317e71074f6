"""`dualarm sweep`: a grid on a Dask LocalCluster equals the local result."""

from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
from output_support import check_output, check_outputs
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.sweep import load_sweep
from dualarm_cli.config.tolerances import is_timing_column
from dualarm_cli.errors import ConfigError

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
SWEEP = """\
robot: {configs}/robot.yaml
planner: {configs}/planner.yaml
trajectory: {configs}/trajectory.yaml
optimizer: {{population_size: 8, generations: 3, algorithm: improved}}
experiment: {{trials: 1, jobs: 2}}
references: {{gradient: false, cma: false, toppra: false}}
seed: 0
sweep:
  axes:
{axes}
"""
AXES = "    seed: [0, 1]\n    optimizer.scheme: [1, 3]\n"


def sweep_file(tmp_path: Path, axes: str = AXES) -> Path:
    path = tmp_path / "sweep.yaml"
    path.write_text(SWEEP.format(configs=ROOT / "configs", axes=axes))
    return path


def run_sweep(config: Path, out: Path, *extra: str):
    res = runner.invoke(
        app, ["sweep", "--config", str(config), "--out", str(out), "--quiet", *extra]
    )
    assert res.exit_code == 0, res.output
    return pd.read_csv(out / "sweep.csv")


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("dask.distributed")
    with distributed.LocalCluster(
        n_workers=2,
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",
        dashboard_address=None,
    ) as c:
        yield c


def test_a_sweep_on_a_local_dask_cluster_equals_the_local_process_result(
    tmp_path, cluster, draft_figures
):
    """Tables compared; the sweep figure is saved but drafted (figure_support.py)."""
    config = sweep_file(tmp_path)
    local = run_sweep(config, tmp_path / "local", "--jobs", "2")
    dask = run_sweep(config, tmp_path / "dask", "--scheduler", cluster.scheduler_address)
    assert list(local.columns[:3]) == ["point", "seed", "optimizer.scheme"]
    assert local[["seed", "optimizer.scheme"]].values.tolist() == [[0, 1], [0, 3], [1, 1], [1, 3]]
    results = [c for c in local.columns if not is_timing_column(c)]
    assert "time_s" not in local.columns  # timings live in timings.csv, not in the table
    check_output(tmp_path / "local" / "timings.csv", columns=["table", "column", "value"])
    pd.testing.assert_frame_equal(local[results], dask[results])
    # the trials went through the cluster's scheduler; their execution times arrive with
    # the workers' heartbeats, so they may not be in yet and are not asserted
    ran = cluster.scheduler.task_prefixes.get("run")
    assert ran is not None, cluster.scheduler.task_prefixes
    assert local["best_fitness"].nunique() == 4
    names = ("sweep.md", "figure_sweep.png", "figure_sweep.pdf", "summary.json")
    check_outputs(tmp_path / "dask", names, drafted=True)


def test_a_grid_point_is_the_same_trial_as_dualarm_optimize(tmp_path, draft_figures):
    sweep = run_sweep(
        sweep_file(tmp_path, "    optimizer.scheme: [3]\n"),
        tmp_path / "s",
        "--jobs",
        "1",
        "--set",
        "seed=1",
    )
    res = runner.invoke(
        app,
        [
            "optimize",
            "--config",
            str(ROOT / "experiments" / "optimize.yaml"),
            "--out",
            str(tmp_path / "o" / "optimize"),
            "--quiet",
            "--no-cache",
            "--scheme",
            "3",
            "--seed",
            "1",
            "--trials",
            "1",
            "--jobs",
            "1",
            "--set",
            "optimizer.population_size=8",
            "--set",
            "optimizer.generations=3",
            "--set",
            "references.gradient=false",
            "--set",
            "references.cma=false",
            "--set",
            "references.toppra=false",
        ],
    )
    assert res.exit_code == 0, res.output
    trials = pd.read_csv(tmp_path / "o" / "optimize" / "trials.csv")
    assert sweep["run"].tolist() == trials["run"].tolist() == ["improved scheme 3"]
    assert sweep["best_fitness"].tolist() == trials["best_fitness"].tolist()


@pytest.mark.parametrize(
    ("axes", "message"),
    [
        ("    optimizer.shceme: [1, 2]\n", "unknown axis 'optimizer.shceme': no field 'shceme'"),
        ("    optimizer.scheme: [1, 4]\n", "sweep.axes.optimizer.scheme: value 4:"),
        ("    experiment.jobs: [1, 2]\n", "experiment.* cannot be swept"),
        ("    seed: []\n", "axis 'seed' has no values"),
    ],
)
def test_a_bad_axis_is_a_one_line_config_error(tmp_path, axes, message):
    config = sweep_file(tmp_path, axes)
    with pytest.raises(ConfigError, match=r"sweep\.axes") as err:
        load_sweep(config, [])
    assert message in str(err.value) and "\n" not in str(err.value)
    res = runner.invoke(app, ["sweep", "--config", str(config), "--out", str(tmp_path / "o")])
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error:") and message in lines[0]
    assert not (tmp_path / "o").exists()


def test_axes_can_be_set_from_the_command_line(tmp_path):
    _, points = load_sweep(
        sweep_file(tmp_path), ["sweep.axes.optimizer.scheme=[2]", "sweep.axes.seed=[5, 6, 7]"]
    )
    assert [(p.config.seed, p.config.optimizer.scheme) for p in points] == [(5, 2), (6, 2), (7, 2)]


def test_a_malformed_scheduler_address_exits_2(tmp_path):
    res = runner.invoke(
        app,
        [
            "sweep",
            "--config",
            str(sweep_file(tmp_path)),
            "--out",
            str(tmp_path / "o"),
            "--scheduler",
            "localhost:8786",
        ],
    )
    assert res.exit_code == 2 and "expected an address like tcp://HOST:PORT" in res.output
