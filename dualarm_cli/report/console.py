"""Terminal summary of a finished stage: at most 15 lines, our figures beside the paper's.

What was run, the headline numbers with the paper's beside them (from
:mod:`dualarm_cli.paper`), and where the files went; the full detail stays in the run's
``summary.json``. The only module that prints besides the CLI.
"""

from __future__ import annotations

from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table

from dualarm_cli import paper

MAX_LINES = 15


def _g(x: Any, digits: int = 4) -> str:
    return f"{x:.{digits}g}" if isinstance(x, int | float) else ("—" if x is None else str(x))


def _optimize(s: dict[str, Any]) -> list[tuple[str, str, str]]:
    rows = []
    for run, med in (s.get("median_best_fitness") or {}).items():
        if "(reference)" in run or run.endswith(" (peer)"):
            continue
        row = paper.TABLES.get(run)
        if row is None and run.startswith("improved scheme "):
            row = paper.TABLES.get(run.replace("improved ", ""))
        rows.append((f"{run}: median best fitness", _g(med), _g(row.median_best) if row else "—"))
    for key, name in (("gradient", "gradient (adjoint)"), ("cma", "CMA-ES")):
        if key in s:
            ref = s[key]
            rows.append(
                (
                    f"{name}: best fitness, t_f [s]",
                    f"{_g(ref['best_fitness'])}, {_g(ref['t_f'], 3)}",
                    "—",
                )
            )
    rows += _peers(s.get("peers") or {})
    if "toppra" in s:
        rows.append(
            ("toppra: time-optimal t_f [s] (a bound)", _g(s["toppra"]["time_optimal_t_f"], 3), "—")
        )
    if s.get("deterministic_runs"):
        rows.append(("deterministic, run once", ", ".join(s["deterministic_runs"]), ""))
    rows.append(
        (
            "best trajectory: run, test, f, t_f [s]",
            f"{s.get('best_run')}, {s.get('best_test')}, {_g(s.get('best_fitness'))}, "
            f"{_g(s.get('t_f'), 3)}",
            "",
        )
    )
    return rows


def _peers(p: dict[str, Any]) -> list[tuple[str, str, str]]:
    """One row: the best equal-budget peer's median and the budget (peers.csv has all)."""
    peers = {k: v for k, v in (p.get("rows") or {}).items() if v.get("kind") == "peer"}
    if not peers:
        return []
    name, best = min(peers.items(), key=lambda kv: kv[1]["median"])
    return [
        (
            f"best of {len(peers)} peers, {p.get('budget')} evals",
            f"{name.removesuffix(' (peer)')} {_g(best['median'])}",
            "—",
        )
    ]


def _control(s: dict[str, Any]) -> list[tuple[str, str, str]]:
    runs = s.get("runs") or {}
    rows = []
    for name, r in list(runs.items())[: MAX_LINES - 5]:
        rows.append(
            (
                f"{name}: max |e1| [rad], status",
                f"{_g(r.get('max_abs_e1_rad'), 3)}, {r.get('status', '')}",
                "",
            )
        )
    held = s.get("barrier_held_by_proposed")
    rows.append(("barrier held by the proposed law", "yes" if held else "no", "yes"))
    base, prop = runs.get(s.get("baseline_run"), {}), runs.get(s.get("proposed_run"), {})
    if base and prop:
        pd_larger = base.get("max_abs_e1_rad", 0) > prop.get("max_abs_e1_rad", 0)
        rows.append(
            (
                "PD errors larger than the proposed law's",
                "yes" if pd_larger else "no",
                "yes (far larger)",
            )
        )
    return rows


def _transport(s: dict[str, Any]) -> list[tuple[str, str, str]]:
    t = paper.TRANSPORT
    prop = (s.get("runs") or {}).get(s.get("proposed_run"), {})
    rows = [("master trajectory", str(s.get("intervals_source", ""))[:60], "")]
    for key, bound in (
        ("max_abs_e1_rad", f"< {t.max_position_error_rad:g}"),
        ("max_abs_e2_rad_s", f"≤ {t.max_velocity_error_rad_s:g}"),
        ("mean_abs_e2_rad_s", f"< {t.mean_velocity_error_rad_s:g}"),
    ):
        if key in prop:
            rows.append((f"{s.get('proposed_run')}: {key}", _g(prop[key], 3), bound))
    rows.append(
        (
            "box rise [m], max tilt [°]",
            f"{_g(s.get('proposed_box_height_change_m'))}, "
            f"{_g(s.get('proposed_box_max_tilt_deg'), 2)}",
            f"{paper.LIFT_DISPLACEMENT_M[2]:g}, —",
        )
    )
    failed = s.get("failures") or []
    if failed:
        rows.append(("runs that stopped early", ", ".join(map(str, failed))[:60], ""))
    rows.append(("rendering", str(s.get("rendering", ""))[:60], ""))
    return rows


def _generic(s: dict[str, Any]) -> list[tuple[str, str, str]]:
    out = []
    for k, v in s.items():
        if k == "stage" or isinstance(v, dict | list):
            continue
        out.append((k, _g(v), ""))
    return out


BUILDERS = {"optimize": _optimize, "control": _control, "transport": _transport}


def summary_rows(summary: dict[str, Any]) -> list[tuple[str, str, str]]:
    """(figure, ours, paper) rows of a stage's summary, at most MAX_LINES − 1 of them."""
    stage = str(summary.get("stage", ""))
    rows = BUILDERS.get(stage, _generic)(summary)
    return rows[: MAX_LINES - 1]


def print_summary(console: Console, summary: dict[str, Any], written: list[str] = ()) -> None:
    """Prints the stage's verdict lines and where its files went (≤ MAX_LINES rows)."""
    table = Table(title=str(summary.get("stage", "summary")), show_header=True)
    table.add_column("figure")
    table.add_column("ours", justify="right")
    table.add_column("paper", justify="right")
    rows = summary_rows(summary)
    if written:
        rows = [*rows[: MAX_LINES - 1], ("written to", ", ".join(written), "")]
    for row in rows:
        table.add_row(*(escape(str(c)) for c in row))  # units like [m] are not markup
    console.print(table)
