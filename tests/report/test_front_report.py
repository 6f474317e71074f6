"""REPORT.md's front section: its numbers are those of the files it names."""

from __future__ import annotations

import json
from types import SimpleNamespace

import pandas as pd

from dualarm_cli import paper
from dualarm_cli.report.front_report import section_front
from dualarm_cli.stages.optimize.front import front_summary
from dualarm_cli.trajectory.fitness import FitnessSettings


def _front() -> pd.DataFrame:
    """A hand-made front: t_f² + S2 is 16 at the paper's weight (t_f 3, S2 7)."""
    return pd.DataFrame(
        {
            "weight_jerk": [0.1, 1.0, 10.0],
            "paper_weight": [False, True, False],
            "t_f_s": [2.5, 3.0, 5.0],
            "jerk_integral": [40.0, 7.0, 0.5],
            "fitness": [10.25, 16.0, 30.0],
            "fitness_paper_weights": [46.25, 16.0, 25.5],
            "evaluations": [10, 20, 30],
            "time_s": [0.1, 0.2, 0.3],
        }
    )


def test_section_states_the_files_numbers(tmp_path):
    front = _front()
    summary = front_summary(front, SimpleNamespace(cfg=FitnessSettings()), None)
    assert summary["monotone"] and summary["at_paper_weight"]["fitness"] == 16.0
    position = summary["paper_best_against_front"]["table1"]
    assert position["paper_best"] == min(paper.TABLES["improved"].best)
    assert position["front_min_fitness"] == 16.0  # 3² + 7 < 2.5² + 40 and 5² + 0.5
    folder = tmp_path / "optimize" / "table1"
    folder.mkdir(parents=True)
    front.to_csv(folder / "front.csv", index=False)
    pd.DataFrame({"method": ["gradient (reference)"], "t_f_s": [3.0]}).to_csv(
        folder / "peer_trajectories.csv", index=False
    )
    (folder / "summary.json").write_text(json.dumps({"front": summary}))
    text = section_front(tmp_path)
    assert "optimize/table1/front.csv" in text and "peer_trajectories.csv" in text
    assert f"{position['ratio']:.4g} × the front's smallest f" in text
    assert "monotone (larger w2: longer, smoother): **yes**" in text
    assert "gradient (reference)" in text
    assert section_front(tmp_path / "elsewhere") == ""


def test_a_non_monotone_front_is_reported():
    front = _front()
    front.loc[2, "jerk_integral"] = 8.0  # more jerk at a larger weight
    assert not front_summary(front, SimpleNamespace(cfg=FitnessSettings()), None)["monotone"]
