"""The law at the PD's gains with its terms on and off: the fair PID (the law's leaky
integral, no barrier), barrier only, neither — what the barrier term itself contributes."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from dualarm_cli.config.base import load_config
from dualarm_cli.config.control import ControlStageConfig, RunConfig
from dualarm_cli.control.blf_pd import paper_gains
from dualarm_cli.report.verdicts import beyond_rows
from dualarm_cli.stages.controllers import with_terms

ROOT = Path(__file__).resolve().parents[3]


@pytest.mark.parametrize(
    ("terms", "barrier_gain", "law"),
    [
        ("both", 1.0, "sigma"),
        ("barrier_only", 1.0, "none"),
        ("adaptive_only", 0.0, "sigma"),
        ("neither", 0.0, "none"),
    ],
)
def test_each_variant_keeps_only_its_terms(terms, barrier_gain, law):
    g = with_terms(paper_gains(), terms)
    assert (g.barrier_gain, g.adaptive_law) == (barrier_gain, law)
    np.testing.assert_array_equal(g.kf, paper_gains().kf)  # the linear part is untouched


def test_terms_apply_to_the_barrier_law_only():
    with pytest.raises(ValueError, match="blf_terms switches the barrier law's terms"):
        RunConfig(name="x", controller="pd", blf_terms="neither")


def test_the_ablation_compares_the_law_with_its_pid_case_by_case():
    from dualarm_cli.stages.control import run as control_stage
    from dualarm_cli.stages.control.tables import ablation, ablation_table

    cfg = load_config(
        ControlStageConfig,
        ROOT / "experiments/control.yaml",
        [
            "simulation.duration_s=1",
            "robustness.payload.masses_kg=[5]",
            "robustness.disturbance.step_time_s=0.5",
        ],
    )
    res = control_stage.compute_control(cfg)
    a = ablation(res)["blf_fair"]
    assert a["variants"] == {
        "both": "blf_fair",
        "adaptive_only": "blf_fair_pid",
        "barrier_only": "blf_fair_barrier_only",
        "neither": "blf_fair_neither",
    }
    assert set(a["cases"]) == {"nominal", "disturbance", "payload_5kg", "sensor_noise"}
    e = {n: float(o.metrics.max_abs_e1.max()) for n, o in res.nominal.items()}
    expected = 1.0 - round(e["blf_fair"], 6) / round(e["blf_fair_pid"], 6)
    assert a["cases"]["nominal"]["barrier_gain"] == pytest.approx(expected, abs=5e-5)
    table = ablation_table(res)
    assert len(table) == 4 * 4 and set(table["terms"]) == {
        "both",
        "barrier_only",
        "adaptive_only",
        "neither",
    }


@pytest.mark.parametrize(("gains", "holds"), [((0.01, 0.02), "yes"), ((0.01, -0.02), "partly")])
def test_the_verdict_row_counts_the_cases_the_barrier_lowers_the_error(tmp_path, gains, holds):
    (tmp_path / "control").mkdir()
    cases = {c: {"barrier_gain": g} for c, g in zip(("nominal", "disturbance"), gains, strict=True)}
    summary = {"ablation": {"blf_fair": {"variants": {"adaptive_only": "pid"}, "cases": cases}}}
    (tmp_path / "control" / "summary.json").write_text(json.dumps(summary))
    (row,) = [r for r in beyond_rows(tmp_path) if "barrier term on top" in r.claim]
    assert row.holds == holds and "of 2 cases" in row.ours and "+1.0%" in row.ours
