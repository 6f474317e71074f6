"""Verdict rows of the plant-mismatch cases (beyond the paper; :mod:`.verdicts`).

Each case changes the simulated arm only (link inertias, joint friction, a one-step delay,
the weighing's torque sensor) while the controllers keep the nominal model:

* control stage (``robustness`` of ``control/summary.json``, cases ``plant_*``): does the
  proposed law hold its barrier, and its max |e1| beside the fair PID, PD and computed
  torque;
* transport (``plant_mismatch`` of ``transport/summary.json``): is the lift within the
  paper's 0.004 rad (during the lift) for the proposed law, or only for another run, and
  what the weighing of the unknown box makes of the mismatched arm.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from dualarm_cli import paper

PROPOSED, FAIR_PID = "blf", "blf_fair_pid"
E1_BOUND_RAD = paper.TRANSPORT.max_position_error_rad
CONTROL_DOCS = "docs/control.md#11-a-plant-that-is-not-the-model"
TRANSPORT_DOCS = "docs/transport.md#12-a-plant-that-is-not-the-model"


def _json(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}


def _fmt(x: Any) -> str:
    return "—" if x is None else f"{float(x):.4g}"


def control_mismatch_rows(root: Path, verdict) -> list:
    """One row per ``plant_*`` case of the control stage's robustness table."""
    robust = _json(root / "control" / "summary.json").get("robustness") or {}
    rows = []
    for case, runs in robust.items():
        if not case.startswith("plant_"):
            continue
        law = runs.get(PROPOSED) or {}
        held = law.get("outcome") == "ok" and (law.get("min_barrier_margin_rad") or 0) > 0
        errors = ", ".join(f"{n} {_fmt(r.get('max_abs_e1_rad'))}" for n, r in runs.items())
        pid = (runs.get(FAIR_PID) or {}).get("max_abs_e1_rad")
        if law.get("max_abs_e1_rad") is not None and pid:
            errors += f"; the law's {float(law['max_abs_e1_rad']) / pid:.2g}× the fair PID's"
        rows.append(
            verdict(
                f"beyond: the proposed law holds its barrier on a plant that is not its model "
                f"({case.removeprefix('plant_')}, single-arm test)",
                "—",
                f"max |e1| [rad]: {errors}",
                ("yes" if held else "no") if law else "—",
                CONTROL_DOCS,
            )
        )
    return rows


def transport_mismatch_rows(root: Path, verdict) -> list:
    """One row per case of the lift on a mismatched plant, the weighed box's estimate in it."""
    cases = _json(root / "transport" / "summary.json").get("plant_mismatch") or {}
    rows = []
    for case, runs in cases.items():
        lift = {n: r.get("max_abs_e1_during_lift_rad") for n, r in runs.items()}
        within = [n for n, e in lift.items() if e is not None and e < E1_BOUND_RAD]
        weighed = [
            f"{n} weighs {_fmt(r['estimated_mass_kg'])} kg ({_fmt(r['estimate_error_percent'])} %)"
            for n, r in runs.items()
            if r.get("estimated_mass_kg") is not None
        ]
        ours = "max |e1| during the lift [rad]: " + ", ".join(
            f"{n} {_fmt(e)}" for n, e in lift.items()
        )
        holds = "yes" if PROPOSED in within else ("partly" if within else "no")
        rows.append(
            verdict(
                "beyond: the 10 kg lift within the paper's max |e1| on a plant that is not "
                f"the model ({case})",
                "—",
                ours + ("; " + "; ".join(weighed) if weighed else ""),
                holds if lift else "—",
                TRANSPORT_DOCS,
            )
        )
    return rows
