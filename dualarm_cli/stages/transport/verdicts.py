"""Headline comparisons of the ``transport`` stage for the report (paper §6).

* ``fair_gains``: each run of the barrier law at fair gains (``gains: fair``) beside the
  tuned PD and the law at its configured (paper's) gains with the same box model;
* ``unknown_box``: each run that weighed the box (``box_model: estimated``): the estimate
  against the true mass, and the lift against the targets (our own: rise 0.300 ± 0.005 m,
  tilt < 1°; the paper's bound: max |e1| < 0.004 rad);
* ``lift_vs_paper``: the motion time against the paper's (Figure 10: 4 s to 14 s) and which
  runs stay within the paper's bounds during the lift.

"During the lift" is the planned motion (``motion_start_s`` … ``motion_end_s``) and the
hold after it; "whole run" includes the hold before (where the estimator weighs the box).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dualarm_cli import paper
from dualarm_cli.stages.transport.tables import (
    LIFT_TARGET_M,
    LIFT_TOLERANCE_M,
    PAPER_CLAIMS,
    TILT_LIMIT_DEG,
    arm_errors,
    box_metrics,
    claim_value,
    meets,
    run_outcome,
)
from dualarm_cli.stages.transport.types import RunOutcome, TransportSetup

E1_BOUND_RAD = PAPER_CLAIMS["max_abs_e1_rad"][0]


def lift_figures(setup: TransportSetup, out: RunOutcome) -> dict[str, Any]:
    """Errors and box figures of one run, over the whole run and during the lift."""
    start = setup.reference.motion_start_s
    errs = arm_errors(setup, out)
    lifting = out.t >= start
    e1 = np.max([np.abs(e.e1).max(axis=1) for e in errs.values()], axis=0)
    e2 = np.max([np.abs(e.e2).max(axis=1) for e in errs.values()], axis=0)
    tr = out.trace
    box = box_metrics(out)
    tilt_lift = tr.tilt_deg[tr.t >= start]
    row = {
        "outcome": run_outcome(out),
        "max_abs_e1_rad": round(float(e1.max()), 6),
        "max_abs_e1_during_lift_rad": round(float(e1[lifting].max()), 6) if lifting.any() else None,
        "max_abs_e2_during_lift_rad_s": round(float(e2[lifting].max()), 6)
        if lifting.any()
        else None,
        "box_rise_m": round(box["box_height_change_m"], 6),
        "box_max_tilt_deg": round(box["box_max_tilt_deg"], 4),
        "box_max_tilt_during_lift_deg": round(float(tilt_lift.max()), 4)
        if len(tilt_lift)
        else None,
    }
    lift_e1 = row["max_abs_e1_during_lift_rad"]
    row["meets"] = {
        "rise": bool(out.completed and abs(row["box_rise_m"] - LIFT_TARGET_M) <= LIFT_TOLERANCE_M),
        "tilt": bool(row["box_max_tilt_deg"] < TILT_LIMIT_DEG),
        "e1_during_lift": lift_e1 is not None and meets("max_abs_e1_rad", lift_e1),
        "e1_whole_run": meets("max_abs_e1_rad", row["max_abs_e1_rad"]),
    }
    return row


def fair_gains(setup: TransportSetup, outcomes: dict[str, RunOutcome]) -> dict[str, Any]:
    """Each fair-gains run, the tuned PD and the paper's gains with the same box model."""
    result = {}
    for name, out in outcomes.items():
        run = out.run
        if run.gains != "fair":
            continue
        peers = {"fair": name}
        for role, ctrl, gains in (("pd", "pd", "configured"), ("paper_gains", "blf", "configured")):
            same = [
                n
                for n, o in outcomes.items()
                if o.run.controller == ctrl
                and o.run.gains == gains
                and o.run.box_model == run.box_model
            ]
            if same:
                peers[role] = same[0]
        rows = {n: lift_figures(setup, outcomes[n]) for n in peers.values()}
        done = {n: r for n, r in rows.items() if r["outcome"] == "ok"}
        winner = min(done, key=lambda n: done[n]["max_abs_e1_rad"]) if done else "none"
        result[name] = {"box_model": run.box_model, "peers": peers, "runs": rows, "winner": winner}
    return result


def unknown_box(setup: TransportSetup, outcomes: dict[str, RunOutcome]) -> dict[str, Any]:
    """Each run that weighed the box: estimate vs the true mass, the lift vs the targets."""
    true_kg = setup.cfg.box.mass_kg
    result = {}
    for name, out in outcomes.items():
        if out.run.box_model != "estimated":
            continue
        est = out.estimated_mass_kg
        shares = [float(x) for e in out.load_estimates for x in e.share_kg]
        result[name] = {
            "true_mass_kg": true_kg,
            "estimated_mass_kg": round(est, 4) if np.isfinite(est) else None,
            "estimate_error_percent": round(100 * (est - true_kg) / true_kg, 3)
            if np.isfinite(est)
            else None,
            "estimated_share_per_arm_kg": [round(x, 4) for x in shares],
            "estimated_at_s": round(out.load_estimates[0].time_s, 3)
            if out.load_estimates
            else None,
            "targets": {
                "rise_m": f"{LIFT_TARGET_M:.3f} ± {LIFT_TOLERANCE_M:.3f}",
                "tilt_deg": f"< {TILT_LIMIT_DEG:g}",
                "max_abs_e1_rad": f"< {E1_BOUND_RAD:g}",
            },
            **lift_figures(setup, out),
        }
    return result


def lift_vs_paper(setup: TransportSetup, outcomes: dict[str, RunOutcome]) -> dict[str, Any]:
    """Is this motion faster than the paper's (Figure 10: about 4 s to 14 s), and which runs
    lift within the paper's error bounds (and the box targets)? For the report's verdict row
    "lifts faster than the paper within its bounds"."""
    paper_s = paper.TRANSPORT.motion_end_s - paper.TRANSPORT.motion_start_s
    motion_s = float(setup.timing.intervals_s.sum())
    runs = {}
    for name, out in outcomes.items():
        row = lift_figures(setup, out)
        within = {k: False for k in PAPER_CLAIMS}
        if out.completed:
            lift = out.t >= setup.reference.motion_start_s
            errs = arm_errors(setup, out).values()
            for key in PAPER_CLAIMS:  # the worst arm
                within[key] = meets(key, max(claim_value(e, key, lift) for e in errs))
        runs[name] = {
            **row,
            "within_paper_bounds": bool(all(within.values()) and row["meets"]["rise"]),
            "paper_bounds_met": within,
        }
    faster = motion_s < paper_s
    ok = [n for n, r in runs.items() if r["within_paper_bounds"]]
    return {
        "motion_time_s": round(motion_s, 4),
        "paper_motion_time_s": paper_s,
        "intervals_source": setup.timing.source,
        "faster_than_paper": bool(faster),
        "runs_within_paper_bounds": ok,
        "lifts_faster_than_paper_within_bounds": bool(faster and ok),
        "runs": runs,
    }


def verdicts(setup: TransportSetup, outcomes: dict[str, RunOutcome]) -> dict[str, Any]:
    """The summary's ``fair_gains``, ``unknown_box`` and ``lift_vs_paper`` entries."""
    return {
        "fair_gains": fair_gains(setup, outcomes),
        "unknown_box": unknown_box(setup, outcomes),
        "lift_vs_paper": lift_vs_paper(setup, outcomes),
    }
