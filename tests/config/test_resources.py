"""Runs from any folder: the package finds its experiment files; `dualarm config`."""

from __future__ import annotations

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config import resources
from dualarm_cli.stages.plan import compute_plan

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()


def test_the_checkout_is_the_source_of_the_defaults():
    assert resources.data_root() == ROOT
    assert resources.experiment_path("plan") == ROOT / "experiments" / "plan.yaml"


@pytest.mark.heavy
def test_plan_runs_from_another_folder_without_config(tmp_path):
    env = {**os.environ, "DUALARM_CACHE": "off", "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    out = subprocess.run(
        [sys.executable, "-m", "dualarm_cli.cli", "plan", "--quiet", "--out", "p"],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        env=env,
        check=False,
        timeout=300,
    )
    assert out.returncode == 0, out.stderr
    # the run read the checkout's default experiment, and planned from it
    default = resources.default_config("plan")
    run = tmp_path / "p"
    assert yaml.safe_load((run / "config.yaml").read_text()) == default.model_dump(mode="json")
    planned = compute_plan(default).waypoints
    waypoints = pd.read_csv(run / "waypoints.csv")
    joints = [f"q{j}" for j in range(1, 8)]
    assert list(waypoints.columns) == ["arm", "index", *joints]
    for arm, q in (("left", planned.q_left), ("right", planned.q_right)):
        rows = waypoints[waypoints["arm"] == arm]
        assert len(q) == default.planner.n_steps + 1
        assert rows["index"].tolist() == list(range(len(q)))
        np.testing.assert_allclose(rows[joints].to_numpy(), q, rtol=0, atol=1e-9)


def test_config_show_prints_the_resolved_default_and_applies_set():
    res = runner.invoke(app, ["config", "show", "optimize", "--set", "optimizer.scheme=2"])
    assert res.exit_code == 0, res.output
    doc = yaml.safe_load(res.output)
    assert doc["optimizer"]["scheme"] == 2 and doc["optimizer"]["population_size"] == 30
    bad = runner.invoke(app, ["config", "show", "nope"])
    assert bad.exit_code == 2 and "stages are: plan, optimize" in bad.output


def test_config_init_writes_editable_files_and_never_overwrites(tmp_path):
    res = runner.invoke(app, ["config", "init", str(tmp_path / "mine")])
    assert res.exit_code == 0, res.output
    plan = tmp_path / "mine" / "experiments" / "plan.yaml"
    assert plan.read_text() == (ROOT / "experiments" / "plan.yaml").read_text()
    assert (tmp_path / "mine" / "configs" / "robot.yaml").is_file()
    show = runner.invoke(app, ["config", "show", "plan", "--config", str(plan)])
    assert show.exit_code == 0, show.output
    again = runner.invoke(app, ["config", "init", str(tmp_path / "mine")])
    assert again.exit_code == 2 and "already exists" in again.output


@pytest.mark.slow
def test_a_built_wheel_carries_the_experiment_files(tmp_path):
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "--no-deps",
            "--no-build-isolation",
            "-q",
            "-w",
            str(tmp_path),
            str(ROOT),
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
    )
    assert out.returncode == 0, out.stderr
    wheel = next(tmp_path.glob("dualarm-*.whl"))
    names = set(zipfile.ZipFile(wheel).namelist())
    for folder in resources.FOLDERS:
        for path in (ROOT / folder).rglob("*.yaml"):
            assert f"dualarm_cli/_data/{path.relative_to(ROOT)}" in names
