"""Verdict rows of the plant-mismatch cases, and the barrier figure's per-joint share."""

from __future__ import annotations

import json

import numpy as np

from dualarm_cli.report import verdicts as v
from dualarm_cli.report.figures.control import barrier_usage


def _write(root, stage, summary):
    (root / stage).mkdir(parents=True, exist_ok=True)
    (root / stage / "summary.json").write_text(json.dumps(summary), encoding="utf-8")


def test_control_rows_one_per_plant_case_holding_when_the_barrier_held(tmp_path):
    ok = {"outcome": "ok", "max_abs_e1_rad": 0.02, "min_barrier_margin_rad": 0.5}
    broke = {"outcome": "barrier", "max_abs_e1_rad": 0.9, "min_barrier_margin_rad": -0.1}
    _write(
        tmp_path,
        "control",
        {
            "robustness": {
                "disturbance": {"blf": ok},
                "plant_delay_1_step": {"blf": ok, "pd": {**ok, "max_abs_e1_rad": 0.03}},
                "plant_links_plus_10pct": {"blf": broke, "pd": ok},
            }
        },
    )
    rows = [r for r in v.verdicts(tmp_path) if "plant that is not its model" in r.claim]
    assert [r.holds for r in rows] == ["yes", "no"]
    assert "delay_1_step" in rows[0].claim and "pd 0.03" in rows[0].ours
    assert rows[0].docs.startswith("docs/control.md#")


def test_transport_rows_say_who_is_within_the_bound_and_the_estimate(tmp_path):
    cases = {
        "joint_friction": {
            "blf": {"max_abs_e1_during_lift_rad": 0.0043},
            "pd": {"max_abs_e1_during_lift_rad": 0.0031},
            "blf_fair_box_estimated": {
                "max_abs_e1_during_lift_rad": 0.005,
                "estimated_mass_kg": 10.67,
                "estimate_error_percent": 6.7,
            },
        },
        "delay_1_step": {"blf": {"max_abs_e1_during_lift_rad": 0.0039}},
        "links_minus_10pct": {"blf": {"max_abs_e1_during_lift_rad": 0.09}},
    }
    _write(tmp_path, "transport", {"plant_mismatch": cases})
    rows = [r for r in v.verdicts(tmp_path) if "on a plant that is not the model" in r.claim]
    assert [r.holds for r in rows] == ["partly", "yes", "no"]
    assert "blf_fair_box_estimated weighs 10.67 kg (6.7 %)" in rows[0].ours


def test_no_rows_without_the_cases(tmp_path):
    _write(tmp_path, "control", {"robustness": {"disturbance": {}}})
    assert not [r for r in v.verdicts(tmp_path) if "plant" in r.claim]


def test_the_barrier_share_divides_by_the_bound_on_the_errors_side():
    e1 = np.array([[0.1, -0.2], [0.0, 0.3]])
    ka, kb = np.full((2, 2), 2.0), np.full((2, 2), 0.5)
    np.testing.assert_allclose(barrier_usage(e1, ka, kb), [[0.2, -0.1], [0.0, 0.6]])
