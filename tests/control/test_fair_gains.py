"""The barrier law at fair gains, stopped runs named, the config's checks."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from dualarm_cli.config.base import CrossFieldError
from dualarm_cli.config.control import ControlStageConfig, RunConfig
from dualarm_cli.control import AffineBounds, PDGains, paper_gains, sinusoid_reference
from dualarm_cli.control.fair_gains import fair_gains, linear_part
from dualarm_cli.errors import ModelError
from dualarm_cli.stages.outcome import label_stopped, outcome


def _bounds():
    ref = sinusoid_reference(0.001 * np.arange(5000), 7, 1.0, 1.0, 0.0, 0.0)
    return AffineBounds(0.2, -3.0, 1.2, 0.8).error_bounds(ref)


def test_fair_gains_linear_part_is_the_pd():
    m = np.array([3.3, 6.9, 2.1, 2.2, 0.33, 0.30, 0.21])
    w = 10.0
    pd = PDGains(m * w * w, 2 * m * w, m)
    b = _bounds()
    g = fair_gains(paper_gains(), pd, b)
    lin = linear_part(g, b)
    np.testing.assert_allclose(lin.kp, pd.kp, rtol=1e-12)
    np.testing.assert_allclose(lin.kd, pd.kd, rtol=1e-12)
    np.testing.assert_allclose(g.k2, 2 * w)  # 2 ζ ω
    s_mean = np.sqrt(0.2 + 0 * m)  # lower bound of s; the mean is a little above
    assert np.all(g.k1 + s_mean <= w / 2 + 1e-12) and np.all(g.k1 > 0)
    assert g.k3 == paper_gains().k3 and g.adaptive_law == paper_gains().adaptive_law


def test_fair_gains_need_a_design_inertia_and_positive_k1():
    b = _bounds()
    with pytest.raises(ModelError, match="design inertia"):
        fair_gains(paper_gains(), PDGains(np.ones(7), np.ones(7), np.full(7, np.nan)), b)
    with pytest.raises(ModelError, match="k1"):  # K_p/K_d = 0.1 1/s < s̄
        fair_gains(paper_gains(), PDGains(0.1 * np.ones(7), np.ones(7), np.ones(7)), b)


def test_fair_gains_only_on_blf_and_with_pole_placement():
    with pytest.raises(ValueError, match="controller 'blf' only"):
        RunConfig(name="x", controller="pd", gains="fair")
    with pytest.raises((ValueError, CrossFieldError), match="pole_placement"):
        ControlStageConfig.model_validate(
            {
                "controllers": {
                    "pd": {"tuning": "explicit", "kp_nm_rad": [1] * 7, "kd_nms_rad": [1] * 7}
                }
            }
        )


def test_stopped_runs_are_named():
    assert outcome("", 0.0) == "ok"
    assert outcome("barrier", 1.5234, 2) == "barrier exit at t = 1.523 s (joint 2)"
    df = pd.DataFrame(
        {"run": ["a", "b"], "outcome": ["ok", outcome("joint_limit", 1.558, 2)], "e": [0.5, 1.4]}
    )
    shown = label_stopped(df, ["e"])
    assert shown["e"][0] == "0.5"
    assert shown["e"][1] == "1.4 (until stop)"  # where and why: the row's outcome cell
    assert shown["outcome"][1] == "joint limit at t = 1.558 s (joint 2)"
