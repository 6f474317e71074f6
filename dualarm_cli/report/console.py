"""Terminal summary of a finished stage: at most 15 lines, our figures beside the paper's.

What was run, the headline numbers with the paper's beside them (from
:mod:`dualarm_cli.paper`), and where the files went; the full detail stays in the run's
``summary.json``. Every row is one line whatever the terminal's width (a cell too long
for it ends in an ellipsis), so the table is at most :data:`MAX_LINES` lines: a title,
the header, its rule and :data:`MAX_ROWS` rows. ``reproduce`` ends with the verdicts per
claim group and the whole run's wall time. The only module that prints besides the CLI.
"""

from __future__ import annotations

from typing import Any

from rich import box
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from dualarm_cli import paper

MAX_LINES = 15
#: Rows of the table: the title, the header and the rule under it take three lines.
MAX_ROWS = MAX_LINES - 3
#: Widest value column [characters] kept whole at the expense of the names' column.
MAX_VALUE_WIDTH = 28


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
    # two verdict rows and the files' row stay; the runs share the rest
    room = MAX_ROWS - 3
    shown = list(runs.items()) if len(runs) <= room else list(runs.items())[: room - 1]
    for name, r in shown:
        rows.append(
            (
                f"{name}: max |e1| [rad], status",
                f"{_g(r.get('max_abs_e1_rad'), 3)}, {r.get('status', '')}",
                "",
            )
        )
    if len(shown) < len(runs):
        rows.append((f"… {len(runs) - len(shown)} more runs", "tracking.md", ""))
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


def _reproduce(s: dict[str, Any]) -> list[tuple[str, str, str]]:
    rows = []
    for group, counts in (s.get("verdicts") or {}).items():
        n = sum(counts.values())
        tally = ", ".join(f"{k} {counts[k]}" for k in sorted(counts, key=_HOLDS_ORDER))
        rows.append((f"{group}: {n} claim{'s' if n != 1 else ''}", tally, ""))
    rows = rows[: MAX_ROWS - 3]
    if "total_wall_s" in s:
        steps = [k.removesuffix("_wall_s") for k in s if k.endswith("_wall_s")]
        steps = [k for k in steps if k != "total"]
        slowest = max(steps, key=lambda k: s[f"{k}_wall_s"], default=None)
        rows.append(("full run wall time [s]", _g(s["total_wall_s"]), ""))
        if slowest:
            rows.append((f"slowest step: {slowest} [s]", _g(s[f"{slowest}_wall_s"]), ""))
    if "report" in s:
        rows.append(("verdicts and every table", str(s["report"]), ""))
    return rows


def _HOLDS_ORDER(word: str) -> tuple[int, str]:
    order = {"yes": 0, "partly": 1, "no": 2}
    return order.get(word, 3), word


BUILDERS = {
    "optimize": _optimize,
    "control": _control,
    "transport": _transport,
    "reproduce": _reproduce,
}
#: The columns' headers: ours beside the paper's, or (reproduce) claims and how they hold.
HEADERS = {"reproduce": ("claims", "hold", "")}


def summary_rows(summary: dict[str, Any]) -> list[tuple[str, str, str]]:
    """(figure, ours, paper) rows of a stage's summary, at most :data:`MAX_ROWS` − 1."""
    stage = str(summary.get("stage", ""))
    rows = BUILDERS.get(stage, _generic)(summary)
    return rows[: MAX_ROWS - 1]


def print_summary(console: Console, summary: dict[str, Any], written: list[str] = ()) -> None:
    """Prints the stage's verdict lines and where its files went (≤ MAX_LINES lines).

    The paper's column is left out when no row has a paper value.
    """
    stage = str(summary.get("stage", "summary"))
    title = stage if "profile" not in summary else f"{stage} ({summary['profile']})"
    rows = summary_rows(summary)
    if written:
        rows = [*rows[: MAX_ROWS - 1], ("written to", ", ".join(written), "")]
    headers = HEADERS.get(stage, ("figure", "ours", "paper"))
    n_cols = 3 if any(r[2] for r in rows) else 2
    cells = [[str(c) for c in r[:n_cols]] for r in rows]
    widths = _widths(console.width, list(headers[:n_cols]), cells)
    table = Table(title=title, box=box.SIMPLE_HEAD, show_edge=False, pad_edge=False)
    for i, (header, width) in enumerate(zip(headers, widths, strict=False)):
        table.add_column(header, justify="left" if i == 0 else "right", no_wrap=True, width=width)
    for row in cells:  # units like [m] are not markup
        table.add_row(*(escape(_fit(c, w)) for c, w in zip(row, widths, strict=True)))
    console.print(table)


#: Characters between two columns (the padding either side of the invisible rule).
GAP = 3


def _widths(total: int, headers: list[str], cells: list[list[str]]) -> list[int]:
    """Column widths that fit ``total`` characters: each value column as wide as its
    content up to :data:`MAX_VALUE_WIDTH`, the names' column the rest (one line per row:
    a longer cell ends in an ellipsis rather than wrapping)."""
    natural = [max(len(h), *(len(r[i]) for r in cells)) for i, h in enumerate(headers)]
    values = [min(w, MAX_VALUE_WIDTH) for w in natural[1:]]
    room = total - sum(values) - GAP * (len(headers) - 1)
    return [max(8, min(natural[0], room)), *values]


def _fit(text: str, width: int) -> str:
    return text if len(text) <= width else text[: width - 1] + "…"
