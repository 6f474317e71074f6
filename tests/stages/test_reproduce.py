"""`dualarm reproduce`: profiles, the step sequence, the report, and clean failure."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
import yaml
from output_support import check_output
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.profiles import STEPS, load_profile
from dualarm_cli.errors import ConfigError

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()


def test_shipped_profiles_load_and_fill_the_results_folder():
    """The full profile's lift reads this run's Table 2; the CI profile's reads the frozen
    intervals of the committed reference, so its tables compare tightly."""
    profiles = ROOT / "experiments" / "profiles.yaml"
    full = load_profile(profiles, "full", Path("out/x"))
    ci = load_profile(profiles, "ci", Path("out/x"))
    for sets in (full, ci):
        assert set(sets) <= {s.name for s in STEPS}
    assert "motion.intervals_csv=out/x/optimize/table2/best_intervals.csv" in full["transport"]
    reference = ROOT / "results" / "reference" / "optimize" / "table2"
    assert f"motion.intervals_csv={reference / 'best_intervals.csv'}" in ci["transport"]
    assert f"motion.intervals_csv={reference / 'gradient_intervals.csv'}" in ci["fastest"]


def _profiles(tmp_path: Path, doc) -> Path:
    p = tmp_path / "profiles.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return p


def test_unknown_profile_lists_the_profiles(tmp_path):
    with pytest.raises(ConfigError, match="unknown profile; profiles are: full, ci"):
        load_profile(_profiles(tmp_path, {"full": {}, "ci": {}}), "fast", tmp_path)


def test_unknown_step_lists_the_steps(tmp_path):
    with pytest.raises(ConfigError, match="unknown step; steps are: plan, table1"):
        load_profile(_profiles(tmp_path, {"full": {"tabel1": []}}), "full", tmp_path)


def test_overrides_must_be_strings(tmp_path):
    with pytest.raises(ConfigError, match=r"list of 'dotted\.key=value'"):
        load_profile(_profiles(tmp_path, {"full": {"plan": [3]}}), "full", tmp_path)


@pytest.fixture
def workspace(tmp_path):
    for folder in ("experiments", "configs"):
        shutil.copytree(ROOT / folder, tmp_path / folder)
    tiny = [
        "experiment.trials=1",
        "optimizer.generations=2",
        "references.gradient=false",
        "references.cma=false",
        "references.toppra=false",
    ]
    _profiles(
        tmp_path / "experiments",
        {"tiny": {"table1": tiny}, "broken": {"table1": ["optimizer.generations=0"]}},
    )
    return tmp_path


def test_runs_the_steps_in_order_and_writes_the_report(workspace, draft_figures):
    """Tables and REPORT.md text are checked; the steps draft their figures."""
    results = workspace / "results"
    res = runner.invoke(
        app,
        [
            "reproduce",
            "--profile",
            "tiny",
            "--results",
            str(results),
            "--experiments",
            str(workspace / "experiments"),
            "--only",
            "plan",
            "--only",
            "table1",
            "--quiet",
        ],
    )
    assert res.exit_code == 0, res.output
    check_output(results / "plan" / "waypoints.csv", columns=["arm", "index", "q1", "q7"])
    check_output(results / "optimize" / "table1" / "table1.csv", columns=["run", "best_fitness"])
    report = (results / "REPORT.md").read_text()
    assert "### Table 1" in report and "## Control, single arm" not in report
    assert "Not run." in report  # control and transport were not asked for


def test_a_bad_step_stops_with_one_line_and_keeps_finished_steps(workspace, draft_figures):
    results = workspace / "results"
    res = runner.invoke(
        app,
        [
            "reproduce",
            "--profile",
            "broken",
            "--results",
            str(results),
            "--experiments",
            str(workspace / "experiments"),
            "--only",
            "plan",
            "--only",
            "table1",
            "--quiet",
        ],
    )
    assert res.exit_code == 2
    assert "optimizer.generations" in res.output and "Traceback" not in res.output
    check_output(results / "plan" / "summary.json")
    assert not (results / "optimize").exists() and not (results / "REPORT.md").exists()
