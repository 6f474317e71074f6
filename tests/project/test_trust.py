"""Runs a reader can trust: provenance and exploratory marks, verdicts that agree everywhere,
re-runs that change nothing but timing files. The tests that read only tables and REPORT.md
text draft their figures (tests/support/figure_support.py); the re-run test draws them."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.report.paper_report import README_BEGIN, README_END
from dualarm_cli.report.verdicts import markdown, verdicts

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
TINY_TABLE1 = [
    "optimize",
    "--config",
    str(ROOT / "experiments" / "table1.yaml"),
    "--quiet",
    "--no-cache",
    "--set",
    "experiment.trials=2",
    "--set",
    "optimizer.generations=3",
    "--set",
    "optimizer.population_size=6",
    "--set",
    "references.cma=false",
    "--set",
    "references.gradient=false",
    "--set",
    "references.toppra=false",
    "--set",
    "references.front=false",
]


def _files(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes()
        for p in folder.rglob("*")
        if p.is_file() and not p.name.startswith("timings.")
    }


def test_a_run_with_an_override_is_marked_exploratory_in_the_report(tmp_path, draft_figures):
    res = runner.invoke(
        app, ["plan", "--quiet", "--set", "planner.n_steps=20", "--out", str(tmp_path / "plan")]
    )
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["report", "--results", str(tmp_path), "--quiet"])
    assert res.exit_code == 0, res.output
    text = (tmp_path / "REPORT.md").read_text()
    section = text.split("## Planning")[1].split("\n## ")[0]
    assert "`--set planner.n_steps=20`" in section  # the source names the override
    assert "**Exploratory run**" in section and "`planner.n_steps` 20 (full: 50)" in section
    assert re.search(r"revision `[0-9a-f]{40}|revision `unknown", section)


def test_the_full_profile_run_is_not_exploratory(tmp_path, draft_figures):
    res = runner.invoke(app, ["plan", "--quiet", "--out", str(tmp_path / "plan")])
    assert res.exit_code == 0, res.output
    runner.invoke(app, ["report", "--results", str(tmp_path), "--quiet"])
    section = (tmp_path / "REPORT.md").read_text().split("## Planning")[1].split("\n## ")[0]
    assert "*Source:*" in section and "Exploratory" not in section


def test_verdicts_console_and_report_agree(tmp_path, draft_figures):
    out = tmp_path / "optimize" / "table1"
    res = runner.invoke(app, [*TINY_TABLE1, "--out", str(out)])
    assert res.exit_code == 0, res.output
    rows = {r.claim: r for r in verdicts(tmp_path)}
    improved = rows["Table 1: median best fitness, improved (eq 12 as printed)"]
    import json

    from dualarm_cli.report.console import summary_rows

    summary = json.loads((out / "summary.json").read_text())
    console = {r[0]: r for r in summary_rows(summary)}
    assert improved.ours.split(";")[0] == console["improved: median best fitness"][1]
    assert improved.paper == console["improved: median best fitness"][2] == "129.2"
    assert all(r.holds in ("yes", "partly", "no", "—", "yes (faster)") for r in rows.values())
    runner.invoke(app, ["report", "--results", str(tmp_path), "--quiet"])
    assert (
        markdown(list(rows.values()), "").splitlines()[2].split("|")[3]
        in (tmp_path / "REPORT.md").read_text()
    )
    assert "nan" not in (tmp_path / "REPORT.md").read_text().split("## Planning")[0]


def test_the_readme_table_is_the_report_of_the_committed_results():
    readme = (ROOT / "README.md").read_text()
    block = readme.split(README_BEGIN)[1].split(README_END)[0].strip()
    assert block == markdown(verdicts(ROOT / "results")).strip()


@pytest.mark.heavy
def test_a_rerun_with_the_same_seed_changes_only_timing_files(tmp_path):
    """Every file but the timings, figures drawn for real: their PNG and PDF bytes too."""
    for name in ("a", "b"):
        res = runner.invoke(app, [*TINY_TABLE1, "--out", str(tmp_path / name)])
        assert res.exit_code == 0, res.output
        res = runner.invoke(app, ["plan", "--quiet", "--out", str(tmp_path / f"plan_{name}")])
        assert res.exit_code == 0, res.output
    assert _files(tmp_path / "a") == _files(tmp_path / "b")
    assert _files(tmp_path / "plan_a") == _files(tmp_path / "plan_b")
    assert (tmp_path / "a" / "timings.csv").is_file()


def test_every_option_shows_its_default_or_config_key():
    for command in ("plan", "optimize", "control", "transport", "sweep", "reproduce"):
        res = runner.invoke(app, [command, "--help"], env={"COLUMNS": "200"})
        assert res.exit_code == 0
        assert "--out" in res.output or command == "reproduce"
    res = runner.invoke(app, ["optimize", "--help"], env={"COLUMNS": "200"})
    for key in (
        "optimizer.algorithm",
        "optimizer.scheme",
        "experiment.trials",
        "seed",
        "experiment.jobs",
    ):
        assert key in res.output, key
