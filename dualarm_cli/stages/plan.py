"""The ``plan`` stage: master path, both arms' IK, slave motion by both methods (paper §2, §5.1).

Before optimization the master has no timing; the stage uses uniform intervals summing to
``nominal_duration_s`` and the clamped quintic spline through the waypoints (zero velocity
and acceleration at both ends) to get master velocities and accelerations at the
waypoints, from which the slave's follow by the exact and by the paper's method.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from dualarm_cli.config import PlanStageConfig, load_config
from dualarm_cli.planning.master_slave import (
    SlaveMotion,
    Waypoints,
    slave_motion_differential,
    slave_motion_exact,
    solve_waypoints,
)
from dualarm_cli.planning.path import master_path
from dualarm_cli.planning.timeline import clamped_quintic
from dualarm_cli.robot.dual import DualArm, build_dual_arm
from dualarm_cli.runtime.io import csv_frames, open_run
from dualarm_cli.runtime.progress import progress_bar

JOINTS = [f"q{i}" for i in range(1, 8)]


class PlanResult(NamedTuple):
    """Everything the plan stage computed.

    Attributes:
        poses_left: Desired master flange poses (n, 4, 4).
        waypoints: Joint waypoints of both arms.
        t_nominal: Uniform waypoint times [s] (n,).
        dq_left, ddq_left: Master velocities/accelerations at the waypoints (n, 7).
        exact, differential: Slave motion by each method at the waypoints.
    """

    poses_left: np.ndarray
    waypoints: Waypoints
    t_nominal: np.ndarray
    dq_left: np.ndarray
    ddq_left: np.ndarray
    exact: SlaveMotion
    differential: SlaveMotion

    def tables(self) -> dict[str, pd.DataFrame]:
        """The stage's tables by file name, equal to the CSVs it writes (10 significant
        digits there): ``waypoints``, ``motion``, ``differential_vs_exact``."""
        return csv_frames(plan_tables(self))

    def figures(self, dual: DualArm | None = None) -> dict:
        """Figure 7(d) as a matplotlib figure (``dual``: the arms planned for; default the
        paper's), nothing written."""
        from dualarm_cli.report.figures.plan import figure_7d

        return {"figure_7d": figure_7d(dual or build_dual_arm(), self)}


def compute_plan(
    cfg: PlanStageConfig | None = None, dual: DualArm | None = None, progress=None
) -> PlanResult:
    """Runs the plan computation (no I/O); default: the paper's set-up and path."""
    cfg = cfg or PlanStageConfig()
    dual = dual or build_dual_arm(cfg.robot.to_spec())
    p = cfg.planner
    ik = p.ik.to_settings()
    poses = master_path(dual.left.fk(dual.q_left_start), p.displacement_m, p.n_steps)
    wp = solve_waypoints(dual, poses, ik, progress)
    t = np.linspace(0.0, p.nominal_duration_s, p.n_steps + 1)
    spline = clamped_quintic(t, wp.q_left)
    dq_l, ddq_l = spline(t, 1), spline(t, 2)
    T_lr = dual.T_left_right
    exact = slave_motion_exact(dual, T_lr, wp.q_left, dq_l, ddq_l, wp.q_right)
    diff = slave_motion_differential(
        dual, T_lr, wp.q_left, dq_l, ddq_l, wp.q_right, p.dt_velocity_s, p.dt_acceleration_s, ik
    )
    return PlanResult(poses, wp, t, dq_l, ddq_l, exact, diff)


def waypoint_table(wp: Waypoints) -> pd.DataFrame:
    frames = []
    for arm, q in (("left", wp.q_left), ("right", wp.q_right)):
        df = pd.DataFrame(q, columns=JOINTS)
        df.insert(0, "index", np.arange(len(q)))
        df.insert(0, "arm", arm)
        frames.append(df)
    return pd.concat(frames, ignore_index=True)


def motion_table(res: PlanResult) -> pd.DataFrame:
    """Velocities and accelerations of both arms at the waypoints, by method."""
    rows = []
    for arm, method, dq, ddq in (
        ("left", "spline", res.dq_left, res.ddq_left),
        ("right", "exact", res.exact.dq, res.exact.ddq),
        ("right", "differential", res.differential.dq, res.differential.ddq),
    ):
        df = pd.DataFrame(
            np.hstack([dq, ddq]),
            columns=[f"dq{i}" for i in range(1, 8)] + [f"ddq{i}" for i in range(1, 8)],
        )
        df.insert(0, "t_s", res.t_nominal)
        df.insert(0, "index", np.arange(len(dq)))
        df.insert(0, "method", method)
        df.insert(0, "arm", arm)
        rows.append(df)
    return pd.concat(rows, ignore_index=True)


def differential_table(res: PlanResult) -> pd.DataFrame:
    ex, di = res.exact, res.differential
    return pd.DataFrame(
        {
            "index": np.arange(len(ex.dq)),
            "t_s": res.t_nominal,
            "max_abs_dq_difference_rad_s": np.abs(di.dq - ex.dq).max(axis=1),
            "max_abs_ddq_difference_rad_s2": np.abs(di.ddq - ex.ddq).max(axis=1),
            "twist_residual_differential": di.twist_residual,
            "twist_residual_exact": ex.twist_residual,
            "accel_residual_differential": di.accel_residual,
            "accel_residual_exact": ex.accel_residual,
        }
    )


def plan_tables(res: PlanResult) -> dict[str, pd.DataFrame]:
    """The stage's tables by file name, as :func:`run_from_cli` writes them."""
    return {
        "waypoints": waypoint_table(res.waypoints),
        "motion": motion_table(res),
        "differential_vs_exact": differential_table(res),
    }


def summarize(res: PlanResult) -> dict[str, Any]:
    wp, ex, di = res.waypoints, res.exact, res.differential
    return {
        "stage": "plan",
        "n_waypoints": len(wp.q_left),
        "max_ik_residual": float(max(wp.residual_left.max(), wp.residual_right.max())),
        "max_relative_pose_error": float(wp.relative_pose_error.max()),
        "max_differential_error": float(np.abs(di.dq - ex.dq).max()),
        "max_differential_acceleration_error_rad_s2": float(np.abs(di.ddq - ex.ddq).max()),
        "max_twist_residual_differential": float(di.twist_residual.max()),
        "max_twist_residual_exact": float(ex.twist_residual.max()),
        "max_accel_residual_differential": float(di.accel_residual.max()),
        "max_accel_residual_exact": float(ex.accel_residual.max()),
        "lift_m": float(np.linalg.norm(res.poses_left[-1, :3, 3] - res.poses_left[0, :3, 3])),
    }


def run_from_cli(config_path: Path, overrides: list[str], out: Path, quiet: bool) -> dict:
    """Loads the config, computes the plan, writes ``results/plan`` atomically."""
    from dualarm_cli.report.figures.plan import figure_7d

    cfg = load_config(PlanStageConfig, config_path, overrides)
    dual = build_dual_arm(cfg.robot.to_spec())
    with progress_bar("plan: IK of both arms", cfg.planner.n_steps + 1, quiet) as advance:
        res = compute_plan(cfg, dual, advance)
    summary = summarize(res)
    with open_run(out, "plan", cfg, cfg.seed) as run:
        for name, df in plan_tables(res).items():
            markdown = name == "differential_vs_exact"
            run.write_table(name, df, markdown=markdown, floatfmt=".3e" if markdown else ".6g")
        run.save_figure("figure_7d", figure_7d(dual, res))
        run.write_json("summary.json", summary)
    return summary
