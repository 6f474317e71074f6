"""REPORT.md's section on the time–jerk front and the peer table of trajectories.

Reads ``optimize/table1`` (else ``optimize/table2``): ``front.csv``, ``peer_trajectories.csv``,
``figure_front.png`` and the ``front`` entry of ``summary.json``, written by
:mod:`dualarm_cli.stages.optimize.front`. Every sentence's numbers come from those files.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from dualarm_cli.optimize.front import GAP_SHARE, level_set_dominated
from dualarm_cli.report.provenance import provenance
from dualarm_cli.runtime.files import markdown_table


def _g(x: float) -> str:
    return f"{x:.4g}"


def _position(table: str, p: dict) -> str:
    """One sentence: where a paper table's best value lies against the front."""
    lo, hi = p["dominated_t_f_range_s"]
    yes = level_set_dominated(p)
    dominated = (
        f"every pair on its level set that the front reaches is dominated by a front "
        f"point or a slower copy of one, but for slivers under {100 * GAP_SHARE:g} % "
        f"between sampled weights: "
        f"**{'yes' if yes else 'no'}** "
        f"({_g(100 * p['dominated_share'])} % of the reachable t range, t_f from {_g(lo)} "
        f"to {_g(hi)} s; {_g(100 * p['beyond_front_share'])} % of the level set is faster "
        "or smoother than any front point)"
    )
    return (
        f"* {table.replace('table', 'Table ')}'s best, f = {p['paper_best']:g}, is "
        f"{_g(p['ratio'])} × the front's smallest f at the paper's weights "
        f"({_g(p['front_min_fitness'])}); {dominated}.\n"
    )


def section_front(root: Path) -> str:
    """The section, or an empty string when no optimize run wrote a front."""
    folder = next(
        (
            f"optimize/{n}"
            for n in ("table1", "table2")
            if (root / "optimize" / n / "front.csv").is_file()
        ),
        None,
    )
    if folder is None:
        return ""
    s = json.loads((root / folder / "summary.json").read_text())["front"]
    front = pd.read_csv(root / folder / "front.csv")
    peers = pd.read_csv(root / folder / "peer_trajectories.csv")
    at = s["at_paper_weight"]
    toppra = s["toppra_time_optimal_t_f"]
    lines = [
        "### The time–jerk front and the trajectories side by side (beyond the paper)\n\n",
        provenance(root, folder),
        f"Files: `{folder}/front.csv`, `{folder}/peer_trajectories.csv`, "
        f"`{folder}/figure_front.png`, the `front` entry of `{folder}/summary.json`. "
        f"The gradient optimizer minimized eq (9) for {s['weights']} jerk weights w2 from "
        f"{_g(s['weight_range'][0])} to {_g(s['weight_range'][1])} (w1, n, m kept), each "
        "started from its neighbour's optimum and scaled onto the limits like every trial "
        f"(docs/optimize.md). t_f spans {_g(s['t_f_range_s'][0])}–{_g(s['t_f_range_s'][1])} s"
        f" and ∫jerk² {_g(s['jerk_integral_range'][0])}–{_g(s['jerk_integral_range'][1])};"
        f" monotone (larger w2: longer, smoother): **{'yes' if s['monotone'] else 'no'}**. "
        f"At the paper's weights the front is at t_f = {_g(at['t_f'])} s, ∫jerk² = "
        f"{_g(at['jerk_integral'])}, f = {_g(at['fitness'])}"
        + (f"; toppra's time-optimal t_f is {_g(toppra)} s" if toppra is not None else "")
        + ".\n\n",
        *(_position(t, p) for t, p in s["paper_best_against_front"].items()),
        "\n",
        markdown_table(front, ".4g"),
        "\nThe trajectories of each method's best trial and of the waypoints timed by toppra "
        "(peaks on a dense resampling; |v|, |a| as fractions of the limits, 1 = on the limit):"
        "\n\n",
        markdown_table(peers, ".4g"),
        "\n",
    ]
    rel = f"{folder}/figure_front.png"
    lines.append(f"![time–jerk front]({rel})\n\n" if (root / rel).is_file() else "")
    return "".join(lines)
