"""The fair-gains verdict counts only the cases both laws ran in."""

from __future__ import annotations

import json

from dualarm_cli.report.verdicts import beyond_rows


def test_cases_without_the_fair_run_are_not_counted(tmp_path):
    e = {"max_abs_e1_rad": 0.02}
    summary = {
        "fair_gains": {
            "blf_fair": {
                "peers": {"fair": "blf_fair", "pd": "pd", "paper_gains": "blf"},
                "cases": {
                    "nominal": {"blf_fair": e, "pd": {"max_abs_e1_rad": 0.03}, "blf": e},
                    "plant_joint_friction": {"pd": e, "blf": e},
                },
                "fair_wins_in": ["nominal"],
            }
        }
    }
    (tmp_path / "control").mkdir()
    (tmp_path / "control" / "summary.json").write_text(json.dumps(summary))
    row = next(r for r in beyond_rows(tmp_path) if "(blf_fair)" in r.claim)
    assert row.ours.startswith("in 1 of 1 cases") and row.holds == "yes"
