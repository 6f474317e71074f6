"""Tables, series and summary of the ``transport`` stage (paper §6, Figure 10).

Pure functions from the runs' outcomes to :class:`pandas.DataFrame` rows and the summary
dict. The errors are those Figure 10 plots: ``e1 = θ − θd`` and the velocity error
``θ̇ − θ̇d``; "mean" is the time mean of |·| of the worst joint (the conservative reading of
the paper's "average error").
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from dualarm_cli import paper
from dualarm_cli.control.reference import barrier_margin
from dualarm_cli.robot.model import NQ
from dualarm_cli.runtime.files import markdown_table
from dualarm_cli.sim.dual_scene import SIDES
from dualarm_cli.stages.outcome import label_stopped, outcome
from dualarm_cli.stages.transport.types import RunOutcome, TransportSetup

#: The paper's claims for Figure 10 (§6): metric → (bound, relation).
PAPER_CLAIMS = {
    "max_abs_e1_rad": (paper.TRANSPORT.max_position_error_rad, "<"),
    "max_abs_e2_rad_s": (paper.TRANSPORT.max_velocity_error_rad_s, "<="),
    "mean_abs_e2_rad_s": (paper.TRANSPORT.mean_velocity_error_rad_s, "<"),
}
#: This project's own targets for the box, beyond the paper's claims: the paper's 0.3 m lift
#: (§5.1) ± 0.005 m, tilt under 1° (``docs/decisions.md``).
LIFT_TARGET_M = paper.LIFT_DISPLACEMENT_M[2]
LIFT_TOLERANCE_M, TILT_LIMIT_DEG = 0.005, 1.0


class ArmErrors(NamedTuple):
    """One arm's errors and applied torques, (n, 7) each: e1 [rad], e2 [rad/s], tau [N·m]."""

    e1: np.ndarray
    e2: np.ndarray
    tau: np.ndarray


def arm_errors(setup: TransportSetup, out: RunOutcome) -> dict[str, ArmErrors]:
    """Per side: ``θ − θd``, ``θ̇ − θ̇d`` and the applied torque over the logged steps.

    A run whose controller moved on top of the reference (the weighing's lift-off,
    ``out.reference_shift``) is measured against the reference it tracked, ``θd + δθ``.
    """
    result = {}
    for side in SIDES:
        a, ref = out.arms[side], setup.joint_ref[side]
        n = len(a.q)
        e1, e2 = a.q - ref.q[:n], a.dq - ref.dq[:n]
        if out.reference_shift is not None:
            dq_shift, ddq_shift = out.reference_shift[side]
            e1, e2 = e1 - dq_shift[:n], e2 - ddq_shift[:n]
        result[side] = ArmErrors(e1, e2, a.tau)
    return result


def meets(key: str, value: float) -> bool:
    """Whether ``value`` meets the paper's claim :data:`PAPER_CLAIMS` ``[key]``."""
    bound, relation = PAPER_CLAIMS[key]
    return bool(value < bound) if relation == "<" else bool(value <= bound)


def claim_value(err: ArmErrors, key: str, window: np.ndarray | None = None) -> float:
    """One arm's value of a Figure 10 claim (a :data:`PAPER_CLAIMS` key) over the steps
    selected by ``window`` (n,) bool, or over the whole run."""
    e1, e2 = (err.e1, err.e2) if window is None else (err.e1[window], err.e2[window])
    if key == "max_abs_e1_rad":
        return float(np.abs(e1).max())
    if key == "max_abs_e2_rad_s":
        return float(np.abs(e2).max())
    if key == "mean_abs_e2_rad_s":
        return float(np.abs(e2).mean(axis=0).max())
    raise KeyError(f"{key!r} is not a claim; claims are: {', '.join(PAPER_CLAIMS)}")


def arm_metrics(setup: TransportSetup, out: RunOutcome, side: str) -> dict[str, Any]:
    """Error and torque figures of one arm in one run."""
    err = arm_errors(setup, out)[side]
    a, b = out.arms[side], setup.bounds[side]
    n, dt = len(a.q), setup.settings.control_dt_s
    abs_e1 = np.abs(err.e1)
    rate = np.abs(np.diff(err.tau, axis=0)) / dt if n > 1 else np.zeros((1, NQ))
    t = out.t[1:] if n > 1 else out.t
    moving = (t >= setup.reference.motion_start_s) & (t <= setup.reference.motion_end_s)
    margin = barrier_margin(err.e1, b.ka[:n], b.kb[:n])
    peaks = np.abs(err.tau).max(axis=0)
    row: dict[str, Any] = {
        "max_abs_e1_rad": claim_value(err, "max_abs_e1_rad"),
        "worst_joint_e1": int(abs_e1.max(axis=0).argmax()) + 1,
        "mean_abs_e1_rad": float(abs_e1.mean(axis=0).max()),
        "max_abs_e2_rad_s": claim_value(err, "max_abs_e2_rad_s"),
        "mean_abs_e2_rad_s": claim_value(err, "mean_abs_e2_rad_s"),
        "min_barrier_margin_rad": float(margin.min()),
        "max_torque_rate_nm_s": float(rate.max()),
        "torque_rate_joint": int(rate.max(axis=0).argmax()) + 1,
        "max_torque_rate_in_motion_nm_s": float(rate[moving].max()) if moving.any() else 0.0,
        "saturated_fraction": float((np.abs(a.tau_cmd) >= a.tau_max).any(axis=1).mean()),
    }
    row.update({f"peak_tau_j{j + 1}_nm": float(peaks[j]) for j in range(NQ)})
    return row


def box_metrics(out: RunOutcome) -> dict[str, Any]:
    """Box and grasp figures of one run: lift, tilt, internal force, weld violation, support."""
    tr = out.trace
    lift = float(tr.centre_m[-1, 2] - tr.centre_m[0, 2])
    idx = int(np.abs(tr.squeeze_n).argmax())
    carrying = np.flatnonzero(tr.support_force_n > 0.5)
    return {
        "box_height_change_m": lift,
        "box_max_tilt_deg": float(tr.tilt_deg.max()),
        "box_max_internal_force_n": float(abs(tr.squeeze_n[idx])),
        "box_internal_force_kind": "compression" if tr.squeeze_n[idx] > 0 else "tension",
        "weld_max_gap_mm": 1e3 * float(max(tr.weld_gap_m[s].max() for s in SIDES)),
        "weld_max_twist_deg": float(max(tr.weld_twist_deg[s].max() for s in SIDES)),
        "support_force_start_n": float(tr.support_force_n[0]),
        "support_released_s": float(tr.t[carrying[-1]]) if len(carrying) else 0.0,
    }


def _status(out: RunOutcome) -> str:
    return "ok" if out.completed else f"failed ({out.failure_kind})"


def run_outcome(out: RunOutcome) -> str:
    """``ok`` or the stop with its reason, time and arm/joint."""
    where = out.failure.rsplit(" = ", 1)[-1] if " = " in out.failure else None
    return outcome(out.failure_kind, out.failure_time_s, where)


def transport_table(
    setup: TransportSetup, outcomes: dict[str, RunOutcome], labels: dict[str, str]
) -> pd.DataFrame:
    """One row per run and arm, the paper's claims beside ours."""
    rows = []
    for name, out in outcomes.items():
        box = box_metrics(out)
        for side in SIDES:
            m = arm_metrics(setup, out, side)
            row: dict[str, Any] = {
                "run": name,
                "label": labels[name],
                "arm": side,
                "status": _status(out),
                "outcome": run_outcome(out),
            }
            for key, (bound, relation) in PAPER_CLAIMS.items():
                row[key] = m.pop(key)
                row[f"paper_{key}"] = f"{relation} {bound:g}"
                row[f"meets_paper_{key}"] = meets(key, row[key])
            row.update(m)
            row.update(box)
            row["real_time_factor"] = round(out.real_time_factor, 1)
            rows.append(row)
    return pd.DataFrame(rows)


def transport_markdown(table: pd.DataFrame) -> str:
    """The table for reading: peak torques on one line, the paper's claims as a header row."""
    df = table.copy()
    peaks = [f"peak_tau_j{j}_nm" for j in range(1, NQ + 1)]
    df["peak_tau_nm (j1…j7)"] = df[peaks].apply(lambda r: "/".join(f"{v:.1f}" for v in r), axis=1)
    keep = [
        "run",
        "arm",
        "outcome",
        "max_abs_e1_rad",
        "mean_abs_e1_rad",
        "max_abs_e2_rad_s",
        "mean_abs_e2_rad_s",
        "peak_tau_nm (j1…j7)",
        "max_torque_rate_nm_s",
        "max_torque_rate_in_motion_nm_s",
        "box_height_change_m",
        "box_max_tilt_deg",
        "box_max_internal_force_n",
        "weld_max_gap_mm",
    ]
    df = label_stopped(df[keep], [c for c in keep if pd.api.types.is_float_dtype(df[c])])
    claim = {c: "" for c in keep}
    claim.update(run="paper (§6)", arm="both", outcome="claim")
    for key, (bound, relation) in PAPER_CLAIMS.items():
        claim[key] = f"{relation} {bound:g}"
    claim["peak_tau_nm (j1…j7)"] = "smooth"
    text = pd.concat([pd.DataFrame([claim]), df], ignore_index=True)
    return markdown_table(text)


def claims_table(setup: TransportSetup, outcomes: dict[str, RunOutcome]) -> pd.DataFrame:
    """Each claim of the paper and each of our box targets, with every run's value per arm."""
    rows = []
    for name, out in outcomes.items():
        box = box_metrics(out)
        for side in SIDES:
            m = arm_metrics(setup, out, side)
            for key, (bound, relation) in PAPER_CLAIMS.items():
                rows.append(
                    {
                        "run": name,
                        "arm": side,
                        "quantity": key,
                        "ours": m[key],
                        "claim": f"{relation} {bound:g} (paper)",
                        "met": meets(key, m[key]),
                    }
                )
        lift = box["box_height_change_m"]
        rows.append(
            {
                "run": name,
                "arm": "box",
                "quantity": "box_height_change_m",
                "ours": lift,
                "claim": f"{LIFT_TARGET_M:.3f} ± {LIFT_TOLERANCE_M:.3f} (our target)",
                "met": bool(abs(lift - LIFT_TARGET_M) <= LIFT_TOLERANCE_M),
            }
        )
        rows.append(
            {
                "run": name,
                "arm": "box",
                "quantity": "box_max_tilt_deg",
                "ours": box["box_max_tilt_deg"],
                "claim": f"< {TILT_LIMIT_DEG:g} (our target)",
                "met": bool(box["box_max_tilt_deg"] < TILT_LIMIT_DEG),
            }
        )
    return pd.DataFrame(rows)


def _every(n: int, every: int) -> np.ndarray:
    idx = np.arange(0, n, every)
    return np.append(idx, n - 1) if n and idx[-1] != n - 1 else idx


def timeseries(setup: TransportSetup, out: RunOutcome, every: int) -> pd.DataFrame:
    """Decimated errors, torques and joints of both arms (the last step always kept)."""
    errs = arm_errors(setup, out)
    idx = _every(len(out.t), every)
    cols: dict[str, np.ndarray] = {"t_s": out.t[idx]}
    for side in SIDES:
        e = errs[side]
        for name, arr in (("e1", e.e1), ("e2", e.e2), ("tau", e.tau), ("q", out.arms[side].q)):
            for j in range(NQ):
                cols[f"{side}_{name}_j{j + 1}"] = arr[idx, j]
    return pd.DataFrame(cols)


def box_series(out: RunOutcome) -> pd.DataFrame:
    """The box trace as columns (recorded states)."""
    tr = out.trace
    cols: dict[str, np.ndarray] = {"t_s": tr.t}
    for i, axis in enumerate("xyz"):
        cols[f"box_{axis}_m"] = tr.centre_m[:, i]
    cols["box_tilt_deg"] = tr.tilt_deg
    cols["squeeze_n"] = tr.squeeze_n
    cols["support_force_n"] = tr.support_force_n
    for side in SIDES:
        for i, axis in enumerate("xyz"):
            cols[f"{side}_weld_f{axis}_n"] = tr.weld_force_n[side][:, i]
            cols[f"{side}_flange_{axis}_m"] = tr.flange_m[side][:, i]
        cols[f"{side}_weld_gap_m"] = tr.weld_gap_m[side]
        cols[f"{side}_weld_twist_deg"] = tr.weld_twist_deg[side]
    return pd.DataFrame(cols)


def flange_paths(setup: TransportSetup, out: RunOutcome) -> dict[str, tuple]:
    """Per side ``(t, desired (m, 3), actual (m, 3))`` flange positions [m] at the recorded
    states; desired by Pinocchio FK of the reference, actual from MuJoCo."""
    tr, dt = out.trace, setup.settings.control_dt_s
    k = np.clip(np.round(tr.t / dt).astype(int), 0, len(setup.reference.t) - 1)
    arms = {"left": setup.dual.left, "right": setup.dual.right}
    paths = {}
    for side in SIDES:
        q_ref = setup.joint_ref[side].q[k]
        desired = np.array([arms[side].fk(q)[:3, 3] for q in q_ref])
        paths[side] = (tr.t, desired, tr.flange_m[side])
    return paths


def _rounded(d: dict[str, Any]) -> dict[str, Any]:
    return {k: (round(v, 6) if isinstance(v, float) else v) for k, v in d.items()}


def summary(
    setup: TransportSetup, outcomes: dict[str, RunOutcome], labels: dict[str, str], rendering: str
) -> dict[str, Any]:
    """Headline figures per run (worst arm) and, under ``detail``, every figure per run and arm."""
    cfg, ref, tm = setup.cfg, setup.reference, setup.timing
    runs: dict[str, Any] = {}
    detail: list[dict[str, Any]] = []
    for name, out in outcomes.items():
        box = box_metrics(out)
        arms = {side: arm_metrics(setup, out, side) for side in SIDES}
        runs[name] = {
            "status": _status(out),
            "outcome": run_outcome(out),
            **{k: round(max(arms[s][k] for s in SIDES), 6) for k in PAPER_CLAIMS},
            "box_height_change_m": round(box["box_height_change_m"], 6),
            "box_max_tilt_deg": round(box["box_max_tilt_deg"], 4),
            "box_max_internal_force_n": round(box["box_max_internal_force_n"], 3),
            "real_time_factor": round(out.real_time_factor, 1),
        }
        if out.pd_gains:
            runs[name]["pd_gains"] = {
                side: {"kp_nm_rad": g.kp.round(2).tolist(), "kd_nms_rad": g.kd.round(2).tolist()}
                for side, g in out.pd_gains.items()
            }
        for side in SIDES:
            detail.append(
                {
                    "run": name,
                    "label": labels[name],
                    "arm": side,
                    "box_model": out.run.box_model,
                    "status": _status(out),
                    "failure": out.failure,
                    **_rounded(arms[side]),
                    **_rounded(box),
                }
            )
    proposed = outcomes[cfg.proposed_run]
    box = box_metrics(proposed)
    return {
        "stage": "transport",
        "intervals_source": tm.source,
        "master_duration_s": round(float(tm.intervals_s.sum()), 4),
        "master_fitness_eq9": round(tm.fitness, 3),
        "master_peak_velocity_rad_s": round(tm.peak_velocity_rad_s, 4),
        "master_peak_acceleration_rad_s2": round(tm.peak_acceleration_rad_s2, 4),
        "motion_start_s": round(ref.motion_start_s, 4),
        "motion_end_s": round(ref.motion_end_s, 4),
        "duration_s": round(float(ref.t[-1]), 4),
        "slave_method": cfg.planner.slave_method,
        "proposed_run": cfg.proposed_run,
        "proposed_box_height_change_m": round(box["box_height_change_m"], 6),
        "proposed_box_max_tilt_deg": round(box["box_max_tilt_deg"], 4),
        "proposed_lift_within_target": bool(
            proposed.completed
            and abs(box["box_height_change_m"] - LIFT_TARGET_M) <= LIFT_TOLERANCE_M
        ),
        "proposed_tilt_within_target": bool(box["box_max_tilt_deg"] < TILT_LIMIT_DEG),
        "paper_claims": {k: f"{r} {b:g}" for k, (b, r) in PAPER_CLAIMS.items()},
        "runs": runs,
        "rendering": rendering,
        "failures": [o.failure for o in outcomes.values() if o.failure],
        **({"warnings": list(tm.warnings)} if tm.warnings else {}),
        "detail": detail,
    }
