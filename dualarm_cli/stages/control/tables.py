"""Tables and summary of the ``control`` stage (paper §6, Figure 8; robustness; stability).

Pure functions from the stage's results to :class:`pandas.DataFrame` rows and the summary
dict; :mod:`dualarm_cli.stages.control.run` writes them.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Any

import numpy as np
import pandas as pd

from dualarm_cli.control.blf_pd import BLFGains, barrier_rate
from dualarm_cli.control.discrete_stability import scan
from dualarm_cli.control.fair_gains import fair_gains
from dualarm_cli.control.metrics import errors, headline
from dualarm_cli.robot.model import NQ, Arm
from dualarm_cli.stages.control.types import ControlResult, ControlSetup, RunOutcome
from dualarm_cli.stages.outcome import outcome

JOINTS = [f"j{i}" for i in range(1, NQ + 1)]
ARMATURE_SCALES = (1.0, 0.5, 0.1, 0.05, 0.0)


def _status(out: RunOutcome) -> str:
    return "ok" if out.completed else f"failed ({out.failure_kind})"


def _row(out: RunOutcome) -> dict[str, Any]:
    return {
        **headline(out.metrics),
        "status": _status(out),
        "simulated_s": round(float(out.log.t[-1]) if len(out.log.t) else 0.0, 3),
        "real_time_factor": round(out.real_time_factor, 1),
        "failure": out.failure,
        "outcome": run_outcome(out),
    }


def run_outcome(out: RunOutcome) -> str:
    """``ok`` or the stop named with its reason, time and joint."""
    return outcome(out.failure_kind, out.failure_time_s, out.failure_joint)


def tracking_table(res: ControlResult, labels: dict[str, str]) -> pd.DataFrame:
    """One row per nominal run: the worst joint of each metric."""
    rows = [{"run": name, "label": labels[name], **_row(out)} for name, out in res.nominal.items()]
    return pd.DataFrame(rows)


def per_joint_table(outcomes: Iterable[RunOutcome]) -> pd.DataFrame:
    rows = []
    for out in outcomes:
        m = out.metrics
        for j in range(NQ):
            rows.append(
                {
                    "case": out.case,
                    "run": out.run,
                    "joint": j + 1,
                    "max_abs_e1_rad": m.max_abs_e1[j],
                    "rms_e1_rad": m.rms_e1[j],
                    "max_abs_e2_rad_s": m.max_abs_e2[j],
                    "mean_abs_e2_rad_s": m.mean_abs_e2[j],
                    "min_barrier_margin_rad": m.min_margin[j],
                    "peak_torque_nm": m.peak_torque[j],
                    "saturated_fraction": m.saturated_fraction_per_joint[j],
                }
            )
    return pd.DataFrame(rows)


def robustness_table(outcomes: Iterable[RunOutcome]) -> pd.DataFrame:
    """One row per (case, run)."""
    return pd.DataFrame([{"case": o.case, "run": o.run, **_row(o)} for o in outcomes])


def stability_table(setup: ControlSetup, gains: BLFGains) -> pd.DataFrame:
    """Spectral radius of the sampled loop at the control rate vs the plant's armature.

    The barrier PD is linearized at ``e1 = 0`` with the largest ``s`` of the run and the
    stiffest barrier (smallest ``k``): ``K_p = K_f (k2 (k1 + s) + c_b / k²)``, ``K_d = K_f k2``.
    """
    b = setup.bounds
    c = gains.k1 + barrier_rate(b.ka, b.kb, b.dka, b.dkb, gains.beta).max(axis=0)
    k_min = np.minimum(b.ka.min(axis=0), b.kb.min(axis=0))
    loops = {
        "blf (linearized)": (
            gains.kf * (gains.k2 * c + gains.barrier_gain / k_min**2),
            gains.kf * gains.k2,
        ),
        "pd": (setup.pd_gains.kp, setup.pd_gains.kd),
    }
    arm = Arm(setup.arm.model_file)
    base = np.array(setup.cfg.simulation.armature_kgm2 or arm.model.armature, float)
    q = setup.reference.q[:: max(1, len(setup.reference.q) // 64)]
    rows = []
    for scale in ARMATURE_SCALES:
        arm.model.armature[:] = base * scale
        Ms = np.array([arm.mass_matrix(x) for x in q])
        for name, (kp, kd) in loops.items():
            s = scan(Ms, kp, kd, setup.settings.control_dt_s, arm.model.damping)
            rows.append(
                {
                    "armature_scale": scale,
                    "armature_j6_j7_kgm2": base[6] * scale,
                    "loop": name,
                    "spectral_radius_max": s.worst,
                    "stable": bool(s.worst < 1.0),
                    "max_h_kd_over_m": float(s.velocity_ratio.max()),
                    "worst_joint": s.worst_joint,
                }
            )
    return pd.DataFrame(rows)


def gravity_table(
    setup: ControlSetup, gains: BLFGains, nominal: dict[str, RunOutcome]
) -> pd.DataFrame:
    """Can the law as printed hold the arm? Static sag estimate vs measured errors."""
    ref, b, arm = setup.reference, setup.bounds, setup.arm
    q = ref.q[:: max(1, len(ref.q) // 400)]
    g = np.abs(np.array([arm.gravity(x) for x in q])).max(axis=0)
    c = gains.k1 + np.sqrt(gains.beta)
    stiffness = gains.kf * (gains.k2 * c + gains.barrier_gain / b.kb.max(axis=0) ** 2)
    df = pd.DataFrame(
        {
            "joint": np.arange(1, NQ + 1),
            "peak_gravity_torque_nm": g,
            "blf_stiffness_nm_rad": stiffness,
            "static_sag_estimate_rad": g / stiffness,
            "k_a_min_rad": b.ka.min(axis=0),
            "k_b_min_rad": b.kb.min(axis=0),
        }
    )
    for name, out in nominal.items():
        df[f"max_abs_e1_{name}_rad"] = out.metrics.max_abs_e1
    return df


def timeseries(out: RunOutcome, reference, every: int) -> pd.DataFrame:
    """Decimated errors and applied torques of one run (the last logged row always kept)."""
    log = out.log
    idx = np.arange(0, len(log.t), every)
    if len(log.t) and idx[-1] != len(log.t) - 1:
        idx = np.append(idx, len(log.t) - 1)
    e1, e2 = errors(log.q, log.dq, reference)
    tau = np.clip(log.tau_cmd, -log.tau_max, log.tau_max)
    cols = {"t_s": log.t[idx]}
    for name, arr in (("e1", e1), ("e2", e2), ("tau", tau), ("q", log.q)):
        for j in range(NQ):
            cols[f"{name}_j{j + 1}"] = arr[idx, j]
    return pd.DataFrame(cols)


def summary(res: ControlResult, labels: dict[str, str]) -> dict[str, Any]:
    cfg = res.setup.cfg
    keep = (
        "max_abs_e1_rad",
        "rms_e1_rad",
        "max_abs_e2_rad_s",
        "mean_abs_e2_rad_s",
        "min_barrier_margin_rad",
        "peak_torque_nm",
        "saturated_fraction",
    )
    runs = {}
    for name, out in res.nominal.items():
        h = headline(out.metrics)
        runs[name] = {
            "status": _status(out),
            "outcome": run_outcome(out),
            **{k: round(h[k], 6) for k in keep},
            "real_time_factor": round(out.real_time_factor, 1),
        }
    robust: dict[str, dict[str, Any]] = {}
    for o in res.robustness:
        robust.setdefault(o.case, {})[o.run] = {
            "status": _status(o),
            "outcome": run_outcome(o),
            "max_abs_e1_rad": round(float(o.metrics.max_abs_e1.max()), 6),
            "min_barrier_margin_rad": round(float(o.metrics.min_margin.min()), 6),
        }
    proposed = res.nominal[cfg.proposed_run]
    failures = [o.failure for o in list(res.nominal.values()) + res.robustness if o.failure]
    return {
        "stage": "control",
        "proposed_run": cfg.proposed_run,
        "baseline_run": cfg.baseline_run,
        "barrier_held_by_proposed": bool(
            proposed.completed and proposed.metrics.min_margin.min() > 0
        ),
        "runs": runs,
        "robustness": robust,
        "pd_gains": {
            "kp_nm_rad": res.setup.pd_gains.kp.round(3).tolist(),
            "kd_nms_rad": res.setup.pd_gains.kd.round(3).tolist(),
        },
        "fair_gains": fair_gains_comparison(res),
        "ablation": ablation(res),
        "failures": failures,
    }


def _entry(o: RunOutcome) -> dict[str, Any]:
    return {
        "outcome": run_outcome(o),
        "max_abs_e1_rad": round(float(o.metrics.max_abs_e1.max()), 6),
        "min_barrier_margin_rad": round(float(o.metrics.min_margin.min()), 6),
    }


def _winner(entries: dict[str, dict[str, Any]]) -> str:
    """The run that finished inside the bounds with the smallest max |e1| (``none``)."""
    held = {n: e for n, e in entries.items() if e["outcome"] == "ok"}
    held = {n: e for n, e in held.items() if e["min_barrier_margin_rad"] > 0}
    return min(held, key=lambda n: held[n]["max_abs_e1_rad"]) if held else "none"


def fair_gains_comparison(res: ControlResult) -> dict[str, Any]:
    """Each ``gains: fair`` run against the tuned PD and the law at its configured gains
    (same gravity setting) in every case both ran: max |e1|, margin, outcome, winner."""
    setup, cfg = res.setup, res.setup.cfg
    out: dict[str, Any] = {}
    for fair in (r for r in cfg.all_runs if r.gains == "fair" and r.blf_terms == "both"):
        peers = {"fair": fair.name}
        for role, pick in (
            ("pd", lambda r: r.controller == "pd" and r.pd_gains == "tuned"),
            ("paper_gains", lambda r: r.controller == "blf" and r.gains == "configured"),
        ):
            same = [
                r
                for r in cfg.all_runs
                if pick(r) and r.gravity_compensation == fair.gravity_compensation
            ]
            if same:
                peers[role] = same[0].name
        cases = {"nominal": {n: _entry(res.nominal[n]) for n in peers.values()}}
        for o in res.robustness:
            if o.run in peers.values():
                cases.setdefault(o.case, {})[o.run] = _entry(o)
        for entries in cases.values():
            entries["winner"] = _winner(entries)
        gains = fair_gains(cfg.controllers.blf.to_gains(), setup.pd_gains, setup.bounds)
        out[fair.name] = {
            "peers": peers,
            "mapping": "K_f = PD design inertia, k2 = K_d / K_f, k1 = K_p / K_d - mean(s)",
            "gains": {
                "kf_kgm2": np.round(gains.kf, 4).tolist(),
                "k2_1_s": np.round(gains.k2, 4).tolist(),
                "k1_1_s": np.round(gains.k1, 4).tolist(),
            },
            "cases": cases,
            "fair_wins_in": [c for c, e in cases.items() if e["winner"] == fair.name],
        }
    return out


#: The ablation's variants of the law, by ``blf_terms``: what each keeps beyond K2 e2.
TERMS = ("both", "barrier_only", "adaptive_only", "neither")


def ablation(res: ControlResult) -> dict[str, Any]:
    """The law at the PD's gains with each of its two terms on or off, case by case.

    For each full ``gains: fair`` run, the fair runs with the same gravity setting and each
    other ``blf_terms`` are its variants; per case their max |e1| [rad] and outcome, and
    what the barrier term adds on top of the PID (``adaptive_only``, the law's leaky
    integral kept): ``barrier_gain = 1 − e(both) / e(adaptive_only)`` (> 0: the barrier
    lowers the error). Only cases every variant ran are kept.
    """
    cfg = res.setup.cfg
    out: dict[str, Any] = {}
    for full in (r for r in cfg.all_runs if r.gains == "fair" and r.blf_terms == "both"):
        variants = {"both": full.name}
        for r in cfg.all_runs:
            same = r.gains == "fair" and r.gravity_compensation == full.gravity_compensation
            if same and r.blf_terms != "both":
                variants.setdefault(r.blf_terms, r.name)
        if "adaptive_only" not in variants:
            continue
        by_case: dict[str, dict[str, Any]] = {"nominal": {}}
        for term, name in variants.items():
            by_case["nominal"][term] = _entry(res.nominal[name])
        for o in res.robustness:
            for term, name in variants.items():
                if o.run == name:
                    by_case.setdefault(o.case, {})[term] = _entry(o)
        cases = {}
        for case, entries in by_case.items():
            if set(entries) != set(variants):
                continue
            e_both = entries["both"]["max_abs_e1_rad"]
            e_pid = entries["adaptive_only"]["max_abs_e1_rad"]
            cases[case] = {
                **entries,
                "barrier_gain": round(1.0 - e_both / e_pid, 4) if e_pid > 0 else None,
                "winner": _winner({variants[t]: e for t, e in entries.items()}),
            }
        out[full.name] = {"variants": variants, "cases": cases}
    return out


def ablation_table(res: ControlResult) -> pd.DataFrame:
    """:func:`ablation` as rows: run, case, terms, the variant's run, max |e1|, outcome."""
    rows = []
    for full, a in ablation(res).items():
        for case, entries in a["cases"].items():
            for term in (t for t in TERMS if t in entries):
                e = entries[term]
                rows.append(
                    {
                        "law": full,
                        "case": case,
                        "terms": term,
                        "run": a["variants"][term],
                        "max_abs_e1_rad": e["max_abs_e1_rad"],
                        "min_barrier_margin_rad": e["min_barrier_margin_rad"],
                        "outcome": e["outcome"],
                        "barrier_gain": entries["barrier_gain"],
                    }
                )
    return pd.DataFrame(rows)
