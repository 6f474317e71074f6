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
