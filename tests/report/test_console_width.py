"""Every stage's summary fits 15 lines of an 80-column terminal, one line per row.

The summaries are the stages' own ``summary.json`` of the committed full run (plan,
optimize, the readings sweep, control, transport) and a ``reproduce`` summary built from
that folder's verdicts; one stage (plan) also runs through the CLI with ``COLUMNS=80``.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import pytest
from rich.console import Console
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.report.console import MAX_LINES, print_summary
from dualarm_cli.stages.reproduce import verdict_counts

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "results"
STAGES = ["plan", "optimize/table1", "optimize/table2", "readings", "control", "transport"]


def render(summary: dict, written: list[str], width: int = 80) -> list[str]:
    buf = io.StringIO()
    print_summary(Console(file=buf, width=width, color_system=None), summary, written)
    return buf.getvalue().splitlines()


def check_fits(lines: list[str], width: int = 80) -> None:
    assert len(lines) <= MAX_LINES, "\n".join(lines)
    assert max(map(len, lines)) <= width, "\n".join(lines)


@pytest.mark.parametrize("stage", STAGES)
def test_a_stage_summary_fits_15_lines_at_80_columns(stage):
    path = RESULTS / stage / "summary.json"
    if not path.is_file():
        pytest.skip(f"{path} not in this checkout")
    lines = render(json.loads(path.read_text()), [f"results/{stage}"])
    check_fits(lines)
    assert lines[-1].lstrip().startswith("written to")
    if stage == "plan":  # no paper value in any row: no empty paper column
        assert "paper" not in lines[1]


def test_many_long_runs_still_fit_and_keep_the_verdict_rows():
    runs = {
        f"controller_with_a_long_name_{i}": {"max_abs_e1_rad": 0.1, "status": "ok"}
        for i in range(20)
    }
    summary = {
        "stage": "control",
        "runs": runs,
        "barrier_held_by_proposed": True,
        "baseline_run": "controller_with_a_long_name_0",
        "proposed_run": "controller_with_a_long_name_1",
    }
    lines = render(summary, ["results/control"])
    check_fits(lines)
    text = "\n".join(lines)
    assert "more runs" in text and "barrier held by the proposed law" in text
    assert "PD errors larger" in text


def test_reproduce_ends_with_the_verdicts_and_the_full_run_time():
    if not (RESULTS / "REPORT.md").is_file():
        pytest.skip("no full run in this checkout")
    counts = verdict_counts(RESULTS)
    assert "Table 1" in counts and sum(counts["Table 1"].values()) >= 1
    summary = {
        "stage": "reproduce",
        "profile": "full",
        "plan_wall_s": 2.5,
        "table1_wall_s": 310.0,
        "total_wall_s": 1234.5,
        "report": "results/REPORT.md",
        "verdicts": counts,
    }
    lines = render(summary, [])
    check_fits(lines)
    assert "paper" not in lines[1]  # claims and how they hold, no empty paper column
    assert any(line.startswith("Table 1:") and "yes" in line for line in lines)
    assert "full run wall time [s]" in lines[-3] and "1234" in lines[-3]
    assert "table1" in lines[-2] and lines[-1].rstrip().endswith("results/REPORT.md")


def test_the_plan_command_prints_its_summary_within_80_columns(tmp_path):
    res = CliRunner().invoke(app, ["plan", "--out", str(tmp_path / "plan")], env={"COLUMNS": "80"})
    assert res.exit_code == 0, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    table = lines[lines.index(next(ln for ln in lines if ln.strip() == "plan")) :]
    check_fits(table)
    assert "written to" in table[-1]
