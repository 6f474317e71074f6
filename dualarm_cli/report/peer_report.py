"""The peers' section of ``REPORT.md``: the improved GA (paper §3.2–3.3) against simple
methods at its own evaluation budget, per table, with each run's provenance.

Reads ``optimize/<table>/summary.json`` (``peers``: the budget, its source and every row's
median, range, bootstrap interval and evaluations) and ``timings.json`` (the time per
trial) and draws nothing: the
convergence figure is the optimize stage's ``figure_convergence``.
"""

from __future__ import annotations

import json
from pathlib import Path

import pandas as pd

from dualarm_cli.report.provenance import provenance
from dualarm_cli.runtime.files import markdown_table

COLUMNS = ["run", "trials", "median", "min", "max", "ci", "evaluations", "time_s"]


def _times(folder: Path) -> dict[str, float]:
    """Median time per trial by run, from the folder's ``timings.json`` (where every
    timing of ``summary.json`` goes, so that the summary stays deterministic)."""
    path = folder / "timings.json"
    if not path.is_file():
        return {}
    doc = json.loads(path.read_text(encoding="utf-8"))
    rows = ((doc.get("summary.json") or {}).get("peers") or {}).get("rows") or {}
    return {run: r.get("time_s") for run, r in rows.items()}


def _rows(peers: dict, times: dict[str, float]) -> pd.DataFrame:
    rows = []
    for run, r in (peers.get("rows") or {}).items():
        lo, hi = r["ci"]
        rows.append(
            {
                "run": run,
                "trials": r["trials"],
                "median": r["median"],
                "min": r["min"],
                "max": r["max"],
                "ci": f"{lo:.4g}–{hi:.4g}",
                "evaluations": round(r["evaluations"]),
                "time_s": times.get(run, float("nan")),
            }
        )
    return pd.DataFrame(rows, columns=COLUMNS)


def section_peers(root: Path) -> str:
    """``### Peers at the improved GA's budget`` for every table whose run has peers."""
    parts = []
    for name in ("table1", "table2"):
        path = root / "optimize" / name / "summary.json"
        if not path.is_file():
            continue
        peers = json.loads(path.read_text(encoding="utf-8")).get("peers") or {}
        if not any(r.get("kind") == "peer" for r in (peers.get("rows") or {}).values()):
            continue
        label = name.replace("table", "Table ")
        parts.append(
            f"### {label}: peers at the improved GA's budget (beyond the paper)\n\n"
            + provenance(root, f"optimize/{name}")
            + f"Each peer trial had {peers['budget']} evaluations ({peers['budget_source']}), "
            "on the GAs' trial seeds. Median, range and a bootstrap interval of the median "
            "(ci) of the reported eq (9) value over the trials; evaluations and time_s [s] "
            "are medians per trial (docs/optimize.md, 'Peers at the improved GA's budget').\n\n"
            + markdown_table(_rows(peers, _times(path.parent)), ".4g")
            + "\n"
        )
        rel = f"optimize/{name}/figure_convergence.png"
        if (root / rel).is_file():
            parts.append(f"![convergence per evaluation, {label}]({rel})\n\n")
    return "".join(parts)
