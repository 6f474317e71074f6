"""The ``fastest`` step (experiments/transport_fastest.yaml): the summary's ``lift_vs_paper``.

The gradient optimizer's motion (the committed reference's, as the ``ci`` profile's
``fastest`` step reads it) is lifted under the law at fair gains, shortened holds; the
summary must say how long the motion took against the paper's 10 s (Figure 10: 4 s to
14 s) and give booleans for the verdict row of the report.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from dualarm_cli import paper
from dualarm_cli.cli import app
from dualarm_cli.config.profiles import load_profile
from dualarm_cli.stages.transport.tables import PAPER_CLAIMS

ROOT = Path(__file__).resolve().parents[3]
EXPERIMENT = ROOT / "experiments/transport_fastest.yaml"


def _ci_fastest_overrides(out: Path) -> list[str]:
    """The ``ci`` profile's overrides of the ``fastest`` step (the reference's gradient
    intervals)."""
    return load_profile(ROOT / "experiments/profiles.yaml", "ci", out)["fastest"]


@pytest.mark.slow
def test_the_fastest_lift_is_shorter_than_the_papers_and_the_verdict_is_boolean(
    tmp_path, draft_figures
):
    """Checked by the summary alone; the figures are drafted (figure_support.py)."""
    out = tmp_path / "transport_fastest"
    sets = [
        *_ci_fastest_overrides(tmp_path),
        "motion.hold_before_s=1.0",
        "motion.hold_after_s=0.3",
        "box.settle_s=0.2",
        "box.load_ramp_start_s=0.1",
        "box.load_ramp_s=0.6",
        "render.enabled=false",
        "baseline_run=null",
        "runs=[{name: blf_fair, controller: blf, gains: fair, box_model: half_at_grasp}]",
    ]
    args = ["transport", "--config", str(EXPERIMENT), "--out", str(out), "--quiet"]
    res = CliRunner().invoke(app, [*args, *(a for s in sets for a in ("--set", s))])
    assert res.exit_code == 0, res.output
    summary = json.loads((out / "summary.json").read_text())
    verdict = summary["lift_vs_paper"]
    paper_s = paper.TRANSPORT.motion_end_s - paper.TRANSPORT.motion_start_s
    assert verdict["paper_motion_time_s"] == pytest.approx(paper_s)
    # the motion is the reference's gradient intervals (read, not optimized on the spot),
    # times the experiment's time scale: its sum, to the summary's 4 decimals
    (csv,) = [s.partition("=")[2] for s in sets if s.startswith("motion.intervals_csv=")]
    intervals = pd.read_csv(csv)["interval_s"]
    assert len(intervals) == 50 and (intervals > 0).all()
    scale = yaml.safe_load((out / "config.yaml").read_text())["motion"]["time_scale"]
    assert verdict["intervals_source"] == f"file {csv}"
    assert verdict["motion_time_s"] == pytest.approx(intervals.sum() * scale, abs=6e-5)
    assert verdict["motion_time_s"] < paper_s and verdict["faster_than_paper"] is True
    run = verdict["runs"]["blf_fair"]
    assert set(run["paper_bounds_met"]) == set(PAPER_CLAIMS)
    assert all(isinstance(v, bool) for v in run["paper_bounds_met"].values())
    assert run["within_paper_bounds"] is (
        all(run["paper_bounds_met"].values()) and run["meets"]["rise"]
    )
    assert verdict["runs_within_paper_bounds"] == (
        ["blf_fair"] if run["within_paper_bounds"] else []
    )
    assert verdict["lifts_faster_than_paper_within_bounds"] is (
        run["within_paper_bounds"] and verdict["faster_than_paper"]
    )
    # the motion alone (the optimized intervals' sum), not the run with its holds
    assert verdict["motion_time_s"] == pytest.approx(
        summary["motion_end_s"] - summary["motion_start_s"], abs=2e-3
    )
    assert verdict["motion_time_s"] < summary["duration_s"] - 1.0
