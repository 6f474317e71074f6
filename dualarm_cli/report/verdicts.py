"""Does the paper hold? One row per claim, computed from a results folder.

Each claim of the paper that the project checks — Table 1's median best fitness per
algorithm and its ordering, Table 2's median per scheme and "scheme 2 is the best",
Figure 8's "PD errors are far larger", every transport error bound per arm, the 10 kg
lift and the simulation speed — becomes a :class:`Verdict`: the paper's value (from
:mod:`dualarm_cli.paper`), ours (from the run's tables and summaries), whether it holds
(``yes``, ``partly``, ``no``, or ``—`` when the stage was not run) and the docs section
that explains a difference. ``REPORT.md``'s first table, the README's "Paper versus
project" table and the stages' console lines are all this one list.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pandas as pd

from dualarm_cli import paper
from dualarm_cli.report.mismatch_rows import control_mismatch_rows, transport_mismatch_rows
from dualarm_cli.report.verdict_rows import MISSING, Verdict, _csv, _fmt, _json

#: A median within this factor of the paper's (lower is better) holds; within PARTLY, partly.
WITHIN, PARTLY = 1.10, 1.25
#: "Far larger": the baseline's max |e1| at least this many times the proposed law's.
FAR = 2.0
#: A measured figure this close to its claim's bound (relative) is flagged as marginal.
NEAR = 0.05
PARTLY_WORD = "partly"


def _level(ours: float, target: float) -> str:
    """``yes`` when ours is at or below the paper's level (within WITHIN), lower is better."""
    if ours != ours:
        return MISSING
    if ours <= target * WITHIN:
        return "yes"
    return "partly" if ours <= target * PARTLY else "no"


def fitness_rows(root: Path, table: str) -> list[Verdict]:
    """Median best fitness per paper run of Table 1 or 2, and the paper's ordering claim."""
    runs = paper.TABLE1_RUNS if table == "table1" else paper.TABLE2_RUNS
    label = "Table 1" if table == "table1" else "Table 2"
    df = _csv(root / "optimize" / table / f"{table}.csv")
    docs = f"docs/optimize.md#{label.lower().replace(' ', '-')}"
    med = df.groupby("run")["best_fitness"].median() if df is not None else pd.Series(dtype=float)
    rows = []
    for run in runs:
        target = paper.TABLES[run].median_best
        ours = float(med.get(run, float("nan")))
        best_alt = [
            (r, float(v)) for r, v in med.items() if r.startswith(f"{run} (") and "(ref" not in r
        ]
        alt = "; " + ", ".join(f"{r}: {_fmt(v)}" for r, v in best_alt) if best_alt else ""
        rows.append(
            Verdict(
                f"{label}: median best fitness, {run} (eq 12 as printed)",
                _fmt(target),
                _fmt(ours) + alt,
                _level(ours, target),
                docs,
            )
        )
    if table == "table1" and df is not None and set(runs) <= set(df["run"]):
        tests = df.pivot_table(index="test", columns="run", values="best_fitness")
        order = bool(((tests["improved"] < tests["ESGA"]) & (tests["ESGA"] < tests["SGA"])).all())
        rows.append(
            Verdict(
                "Table 1: improved < ESGA < SGA in every test",
                "yes",
                "yes" if order else "no",
                "yes" if order else "no",
                docs,
            )
        )
    if table == "table2" and df is not None and set(runs) <= set(df["run"]):
        best = min(runs, key=lambda r: float(med[r]))
        rows.append(
            Verdict(
                "Table 2: scheme 2 has the best median",
                "scheme 2",
                best,
                "yes" if best == "scheme 2" else "no",
                docs,
            )
        )
    if df is None:
        rows = [r._replace(ours=MISSING, holds=MISSING) for r in rows]
    return rows


def control_rows(root: Path) -> list[Verdict]:
    """Figure 8: PD errors 'far larger' than the proposed law's (named runs)."""
    s = _json(root / "control" / "summary.json")
    docs = "docs/control.md#6-versus-the-papers-figure-8"
    if not s or "runs" not in s:
        return [
            Verdict(
                "Figure 8: PD errors far larger than the proposed law's",
                "yes",
                MISSING,
                MISSING,
                docs,
            )
        ]
    base, prop = s.get("baseline_run", "pd"), s.get("proposed_run", "blf")
    runs = s["runs"]
    e_base = runs.get(base, {}).get("max_abs_e1_rad", float("nan"))
    e_prop = runs.get(prop, {}).get("max_abs_e1_rad", float("nan"))
    ratio = e_base / e_prop if e_prop else float("nan")
    holds = "yes" if ratio >= FAR else ("partly" if ratio > 1 else "no")
    return [
        Verdict(
            f"Figure 8: PD ({base}) errors far larger than the proposed law's ({prop})",
            "yes",
            f"max |e1| {_fmt(e_base, 3)} vs {_fmt(e_prop, 3)} rad ({_fmt(ratio, 2)}×)",
            holds if ratio == ratio else MISSING,
            docs,
        )
    ]


def near_bound(value: float, bound: float) -> bool:
    """Whether ``value`` lies within :data:`NEAR` (relative) of the claim's ``bound``."""
    return bool(value == value and abs(value - bound) <= NEAR * abs(bound))


def fmt_beside(value: float, bound: float, digits: int = 4) -> str:
    """``value`` with enough digits (up to 8) not to print as ``bound`` unless it is."""
    for d in range(digits, 9):
        text = f"{value:.{d}g}"
        if value == bound or float(text) != bound:
            return text
    return text


def _over_trials(best: str, trials: dict[str, Any]) -> tuple[str, str]:
    """``ours`` and ``holds`` of a claim measured on every GA trial's lift."""
    k, n = int(trials["holds"]), int(trials["trials"])
    span = f"{_fmt(trials['min'], 3)}–{_fmt(trials['max'], 3)}"
    holds = "yes" if k == n else ("no" if k == 0 else PARTLY_WORD)
    runs = trials.get("runs")
    which = f" ({' + '.join(runs)})" if runs else ""
    return f"{best}; holds in {k} of {n} trials{which}, {span}", holds


def transport_rows(root: Path) -> list[Verdict]:
    """Each error bound of §6 per arm of the proposed run, and the 10 kg lift."""
    claims = _csv(root / "transport" / "claims.csv")
    s = _json(root / "transport" / "summary.json") or {}
    docs = "docs/transport.md#against-the-papers-claims"
    prop = s.get("proposed_run", "blf")
    t = paper.TRANSPORT
    bounds = [
        ("max_abs_e1_rad", "max |e1|", f"< {t.max_position_error_rad:g} rad"),
        ("max_abs_e2_rad_s", "max |e2|", f"≤ {t.max_velocity_error_rad_s:g} rad/s"),
        ("mean_abs_e2_rad_s", "mean |e2|", f"< {t.mean_velocity_error_rad_s:g} rad/s"),
    ]
    limits = {
        "max_abs_e1_rad": t.max_position_error_rad,
        "max_abs_e2_rad_s": t.max_velocity_error_rad_s,
        "mean_abs_e2_rad_s": t.mean_velocity_error_rad_s,
    }
    over = s.get("over_trials") or {}
    which = "median trial" if "median trial" in str(s.get("intervals_source")) else "best trial"
    rows = []
    for arm in ("left", "right"):
        for key, name, bound in bounds:
            hit = None
            if claims is not None:
                sel = claims[(claims["run"] == prop) & (claims["arm"] == arm)]
                sel = sel[sel["quantity"] == key]
                hit = sel.iloc[0] if len(sel) else None
            ours = _fmt(float(hit["ours"]), 3) if hit is not None else MISSING
            met = str(hit["met"]).lower() == "true" if hit is not None else None
            holds = MISSING if met is None else ("yes" if met else "no")
            trials = over.get(f"{arm}/{key}")
            if hit is not None:
                value = float(hit["ours"])
                # near the bound, digits enough that 0.0039996 does not print as 0.004
                near = near_bound(value, limits[key])
                notes = ([which] if trials else []) + (
                    [f"within {NEAR:.0%} of the bound"] if near else []
                )
                ours = (fmt_beside(value, limits[key]) if near else _fmt(value, 3)) + (
                    f" ({', '.join(notes)})" if notes else ""
                )
                if trials:  # the claim over every GA trial, not one
                    ours, holds = _over_trials(ours, trials)
            rows.append(
                Verdict(f"10 kg lift, {arm} arm ({prop}): {name}", bound, ours, holds, docs)
            )
    rise, tilt = s.get("proposed_box_height_change_m"), s.get("proposed_box_max_tilt_deg")
    ok = s.get("proposed_lift_within_target"), s.get("proposed_tilt_within_target")
    lift = paper.LIFT_DISPLACEMENT_M[2]
    rows.append(
        Verdict(
            f"10 kg box lifted {lift:g} m by both arms ({prop})",
            f"{lift:g} m",
            MISSING if rise is None else f"{_fmt(rise, 4)} m, tilt {_fmt(tilt, 2)}°",
            MISSING if rise is None else ("yes" if all(ok) else "no"),
            "docs/transport.md#against-our-own-box-targets",
        )
    )
    return rows


def speed_rows(root: Path) -> list[Verdict]:
    """Simulation speed against the paper's Gazebo, as a coarse bucket (timings vary)."""
    timings = _json(root / "transport" / "timings.json") or {}
    runs = (timings.get("summary.json") or {}).get("runs") or {}
    factors = [v.get("real_time_factor") for v in runs.values() if isinstance(v, dict)]
    factors = [f for f in factors if isinstance(f, int | float)]
    lo, hi = paper.GAZEBO_REAL_TIME_FACTOR
    if not factors:
        ours, holds = MISSING, MISSING
    else:
        slowest = min(factors)
        bucket = max((b for b in (1, 3, 10, 30, 100) if slowest >= b), default=None)
        ours = f"> {bucket}× real time (slowest run)" if bucket else "below real time"
        holds = "yes (faster)" if slowest >= hi else "no"
    return [
        Verdict(
            "simulation of the dual-arm lift, speed",
            f"Gazebo {lo:g}–{hi:g}× real time",
            ours,
            holds,
            "docs/transport.md#8-speed",
        )
    ]


def beyond_rows(root: Path) -> list[Verdict]:
    """Beyond the paper: the law at the tuned PD's linear gains, the box lifted with its
    mass unknown (weighed during the hold), and the fastest motion lifted."""
    rows = []
    c = (_json(root / "control" / "summary.json") or {}).get("fair_gains") or {}
    for name, f in c.items():
        peers = f.get("peers", {})
        # only the cases both laws ran in (the plant-mismatch cases run neither the law at
        # the PD's gains nor, in every profile, each of its peers)
        cases = {
            k: v
            for k, v in f.get("cases", {}).items()
            if peers.get("fair") in v and peers.get("pd") in v
        }
        wins = [w for w in f.get("fair_wins_in", []) if w in cases]
        nominal = cases.get("nominal", {})
        e_fair = (nominal.get(peers.get("fair"), {}) or {}).get("max_abs_e1_rad")
        e_pd = (nominal.get(peers.get("pd"), {}) or {}).get("max_abs_e1_rad")
        rows.append(
            Verdict(
                f"beyond: the law at the tuned PD's linear gains ({name}) beats that PD "
                "(the law also has a leaky integral the PD lacks)",
                "—",
                f"in {len(wins)} of {len(cases)} cases; nominal max |e1| "
                f"{_fmt(e_fair, 3)} vs {_fmt(e_pd, 3)} rad",
                "yes" if cases and len(wins) == len(cases) else ("partly" if wins else "no"),
                "docs/control.md#7-the-law-at-the-tuned-pds-gains-fair-gains",
            )
        )
    ab = (_json(root / "control" / "summary.json") or {}).get("ablation") or {}
    for name, a in ab.items():
        cases = a.get("cases", {})
        gains = {c: e.get("barrier_gain") for c, e in cases.items()}
        helped = [c for c, g in gains.items() if g is not None and g > 0]
        shown = ", ".join(f"{c} {g:+.1%}" for c, g in gains.items() if g is not None)
        rows.append(
            Verdict(
                f"beyond: the barrier term on top of the fair PID ({name} against "
                f"{a.get('variants', {}).get('adaptive_only')}: same gains, same leaky integral)",
                "—",
                f"max |e1| lower in {len(helped)} of {len(gains)} cases ({shown})",
                "yes" if gains and len(helped) == len(gains) else ("partly" if helped else "no"),
                "docs/control.md#7-the-law-at-the-tuned-pds-gains-fair-gains",
            )
        )
    t = (_json(root / "transport" / "summary.json") or {}).get("unknown_box") or {}
    for name, u in t.items():
        meets = u.get("meets") or {}
        rows.append(
            Verdict(
                f"beyond: 10 kg box lifted with its mass unknown ({name}, weighed in the hold)",
                "robust to it (claimed)",
                f"estimate {_fmt(u.get('estimated_mass_kg'))} kg of {_fmt(u.get('true_mass_kg'))}; "
                + ", ".join(f"{k} {'met' if v else 'missed'}" for k, v in meets.items()),
                "yes"
                if meets and all(meets.values())
                else ("partly" if any(meets.values()) else "no"),
                "docs/transport.md#6-the-box-weighed-its-mass-unknown-to-the-controllers",
            )
        )
    fast = (_json(root / "transport_fastest" / "summary.json") or {}).get("lift_vs_paper")
    if fast:
        ok = fast.get("runs_within_paper_bounds") or []
        rows.append(
            Verdict(
                "beyond: the box lifted faster than the paper, within its error bounds",
                f"{_fmt(fast.get('paper_motion_time_s'))} s of motion",
                f"{_fmt(fast.get('motion_time_s'))} s; within the bounds: "
                + (", ".join(ok) if ok else "no run"),
                "yes" if fast.get("lifts_faster_than_paper_within_bounds") else "no",
                "docs/transport.md#7-the-fastest-lift",
            )
        )
    return rows


def readings_rows(root: Path) -> list[Verdict]:
    """The best reading of §3.2–3.3 for Table 1 and Table 2 (``results/readings``)."""
    from dualarm_cli.errors import DualarmError
    from dualarm_cli.report.readings import best_readings

    try:
        best = best_readings(root)
    except DualarmError:
        return []
    rows = []
    for table, label in (("table1", "Table 1"), ("table2", "Table 2")):
        v = best.get(table)
        if v is None:
            continue
        ours = ", ".join(f"scheme {s}: {_fmt(m)}" for s, m in v.medians.items())
        paper_text = ", ".join(f"{_fmt(m)}" for m in v.paper_medians.values())
        rows.append(
            Verdict(
                f"{label} by the best reading of §3.2 ({v.reading}; "
                "all readings: readings/readings.md)",
                paper_text,
                ours,
                "yes" if v.reproduces else "no",
                "docs/optimize.md#readings-of-3233",
            )
        )
    return rows


def verdicts(root: Path) -> list[Verdict]:
    """Every claim's row for the results folder ``root``."""
    from dualarm_cli.report.peer_verdicts import peer_rows

    root = Path(root)
    return [
        *fitness_rows(root, "table1"),
        *fitness_rows(root, "table2"),
        *readings_rows(root),
        *peer_rows(root),
        *control_rows(root),
        *transport_rows(root),
        *speed_rows(root),
        *beyond_rows(root),
        *control_mismatch_rows(root, Verdict),
        *transport_mismatch_rows(root, Verdict),
    ]


def markdown(rows: list[Verdict], docs_prefix: str = "") -> str:
    """The verdict table as Markdown; ``docs_prefix`` makes the links relative to a file."""
    lines = ["| claim | paper | ours | holds | why |", "|---|---|---|---|---|"]
    for r in rows:
        page = r.docs.partition("#")[0]  # the page as the text, the link to its section
        link = f"[{page}]({docs_prefix}{r.docs})" if r.docs else ""
        cells = [c.replace("|", "\\|") for c in (r.claim, r.paper, r.ours)]
        lines.append(f"| {cells[0]} | {cells[1]} | {cells[2]} | **{r.holds}** | {link} |")
    return "\n".join(lines) + "\n"
