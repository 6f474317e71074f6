"""What the figures' fixes rest on: coinciding joints named and drawn apart (Figure 7(a)),
a key for the reading names (figure_readings), round-off named (Figure 7(d))."""

from __future__ import annotations

import numpy as np

from dualarm_cli.report.figures.optimize import joint_styles
from dualarm_cli.report.readings import READING_PARTS, reading_key


def test_coinciding_joints_are_named_and_drawn_differently():
    t = np.linspace(0, 1, 50)
    x = np.column_stack([np.zeros(50), t, np.zeros(50), t**2, np.zeros(50), -t, t + 1e-9])
    styles = joint_styles(x)
    labels = [label for label, _ in styles]
    assert labels == ["q1", "q2", "q3 = q1", "q4", "q5 = q1", "q6", "q7 = q2"]
    zero = [styles[j][1] for j in (0, 2, 4)]
    assert len({(s["lw"], str(s.get("ls"))) for s in zero}) == 3  # each visible over the other
    assert styles[3][1] == {"lw": 1.2}  # a joint alone keeps the plain line


def test_every_part_of_the_readings_names_has_a_key_line():
    names = ["printed", "minimize_log+mu_plus_lambda@9k", "value+early_stop", "esga"]
    key = reading_key(names)
    assert key[0].startswith("printed: ")
    assert any(line.startswith("mu_plus_lambda: ") for line in key)
    assert READING_PARTS["9k"] in key
    assert reading_key(["mystery"]) == ["mystery: see readings.yaml"]


def test_figure_7d_names_round_off_and_labels_every_line():
    from dualarm_cli.config.plan import PlanStageConfig
    from dualarm_cli.report.figures.plan import figure_7d
    from dualarm_cli.robot.dual import build_dual_arm
    from dualarm_cli.stages.plan import compute_plan

    cfg = PlanStageConfig()
    dual = build_dual_arm(cfg.robot.to_spec())
    fig = figure_7d(dual, compute_plan(cfg, dual))
    paths, straightness = fig.axes[0], fig.axes[1]
    labels = [line.get_label() for line in paths.get_lines()]
    assert "flange to flange through the box, at start and end" in labels
    desired = next(ln for ln in paths.get_lines() if ln.get_label().startswith("master, desired"))
    assert desired.get_zorder() > max(
        ln.get_zorder() for ln in paths.get_lines() if ln is not desired
    )
    assert not paths.computed_zorder  # else mplot3d re-sorts by depth and hides it again
    texts = [t.get_text() for t in straightness.texts]
    assert any("floating-point round-off" in t for t in texts), texts
    assert "[µm]" in straightness.get_ylabel() and straightness.get_ylim()[1] == 1.0
