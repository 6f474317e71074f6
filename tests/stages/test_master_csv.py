"""A master trajectory ``t, q1 … q7`` for the transport stage, checked."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from dualarm_cli import paper
from dualarm_cli.cli import app
from dualarm_cli.config.transport import MotionConfig
from dualarm_cli.errors import ConfigError
from dualarm_cli.robot.model import Arm
from dualarm_cli.stages.master_csv import check_master_csv

Q0 = np.array(paper.Q_LEFT_START_RAD)
DELTA = np.array([0.0, -0.04, 0.0, -0.83, 0.0, -0.79, 0.0])
LIMITS = Arm("iiwa14.xml").limits
V_MAX, A_MAX = paper.MAX_VELOCITY_RAD_S, paper.MAX_ACCELERATION_RAD_S2


def min_jerk(duration_s: float, n: int = 61, delta=DELTA):
    t = np.linspace(0.0, duration_s, n)
    s = t / duration_s
    return t, Q0 + (10 * s**3 - 15 * s**4 + 6 * s**5)[:, None] * delta


def write(path, t, q, **extra):
    df = pd.DataFrame(q, columns=[f"q{j}" for j in range(1, 8)])
    df.insert(0, "t", t)
    for k, v in extra.items():
        df[k] = v
    df.to_csv(path, index=False)
    return str(path)


def check(path, **kw):
    args = dict(time_scale=1.0, allow_limit_violations=False)
    args.update(kw)
    return check_master_csv(path, Q0, LIMITS.q_lower, LIMITS.q_upper, V_MAX, A_MAX, 1e-3, **args)


def test_a_good_file_passes_with_the_minimum_jerk_peaks(tmp_path):
    T = 6.0
    out = check(write(tmp_path / "m.csv", *min_jerk(T)))
    assert out.t_s[0] == 0 and out.q_rad.shape == (61, 7) and out.warnings == ()
    # The quintic spline through samples of a quintic is that quintic: its peaks.
    d = np.abs(DELTA).max()
    assert out.peak_velocity_rad_s == pytest.approx(1.875 * d / T, rel=1e-3)
    assert out.peak_acceleration_rad_s2 == pytest.approx(10 / np.sqrt(3) * d / T**2, rel=2e-2)


def test_times_are_shifted_and_scaled(tmp_path):
    t, q = min_jerk(6.0)
    out = check(write(tmp_path / "m.csv", t + 2.0, q), time_scale=2.0)
    np.testing.assert_allclose(out.t_s, 2.0 * t)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        (lambda t, q: (t[::-1].copy(), q), "row 2, t: "),
        (lambda t, q: (np.where(np.arange(len(t)) == 5, t[4], t), q), "row 6, t: "),
        (lambda t, q: (t * 1e10, q), "at most 600 s"),
        (lambda t, q: (t, q + np.eye(7)[3] * 0.01), "row 1, q4: "),
        (lambda t, q: (t, np.where(np.arange(7) == 1, np.nan, q)), "row 1, q2: nan is not finite"),
    ],
)
def test_bad_times_and_start_pose_are_one_line_errors(tmp_path, edit, message):
    t, q = edit(*min_jerk(6.0))
    with pytest.raises(ConfigError, match=message) as exc:
        check(write(tmp_path / "bad.csv", t, q))
    assert "bad.csv: motion.master_csv: " in str(exc.value) and "\n" not in str(exc.value)


def test_missing_columns_and_too_few_rows(tmp_path):
    t, q = min_jerk(6.0)
    df = pd.DataFrame({"t": t, "q1": q[:, 0]})
    df.to_csv(tmp_path / "cols.csv", index=False)
    with pytest.raises(ConfigError, match="missing q2, q3"):
        check(str(tmp_path / "cols.csv"))
    with pytest.raises(ConfigError, match="has 2 rows; allowed 3"):
        check(write(tmp_path / "short.csv", t[:2], q[:2]))


def test_too_fast_names_row_joint_and_value_and_the_flag_turns_it_into_a_warning(tmp_path):
    path = write(tmp_path / "fast.csv", *min_jerk(2.0))  # peak 0.78 rad/s on q4 > 0.4
    with pytest.raises(ConfigError, match=r"row \d+, q4: velocity -?0\.\d+ rad/s .*max_velocity"):
        check(path)
    out = check(path, allow_limit_violations=True)
    assert len(out.warnings) == 2 and out.peak_velocity_rad_s > V_MAX
    assert ": velocity " in out.warnings[0] and ": acceleration " in out.warnings[1]


def test_outside_the_joint_range_is_an_error(tmp_path):
    delta = np.zeros(7)
    delta[3] = LIMITS.q_upper[3] - Q0[3] + 0.05  # q4 ends past its upper limit
    path = write(tmp_path / "range.csv", *min_jerk(40.0, delta=delta))
    with pytest.raises(ConfigError, match=r"row \d+, q4: position .*joint range"):
        check(path)


def test_config_takes_one_source_of_the_master_motion():
    with pytest.raises(ValueError, match="either intervals_csv or master_csv"):
        MotionConfig(intervals_csv="a.csv", master_csv="b.csv")


def test_the_stage_fails_before_simulating_with_exit_2(tmp_path):
    path = write(tmp_path / "fast.csv", *min_jerk(2.0))
    res = CliRunner().invoke(
        app,
        [
            "transport",
            "--out",
            str(tmp_path / "out"),
            "--quiet",
            "--set",
            f"motion.master_csv={path}",
            "--set",
            "motion.intervals_csv=null",
        ],
    )
    assert res.exit_code == 2 and "fast.csv: motion.master_csv: row " in res.output
    assert len(res.output.strip().splitlines()) == 1 and not (tmp_path / "out").exists()
