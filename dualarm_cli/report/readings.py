"""Readings of the improved algorithm (paper §3.2–3.3, eqs 12–13) against Tables 1 and 2.

The text of §3.2–3.3 admits several readings of the individual optimization: the Newton
step of eq (12) (as printed, minimizing, minimizing on log-intervals), who is optimized
and when (Steps 2, 4, 6, 8), the elite rule of Step 9, eq (13) as an index or a value,
early stopping of the iterations and an evaluation budget. ``experiments/readings.yaml``
runs each of them as a case of ``dualarm sweep``; this module turns the sweep table into
``readings.csv/md`` (median, range and evaluations per trial, per reading and scheme,
beside the paper's), draws ``figure_readings`` and answers, from a results folder, which
reading comes closest to Table 1 (scheme 1 against the improved median) and to Table 2
(the three schemes against theirs). It reads tables only and imports no stage.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
import pandas as pd

from dualarm_cli import paper
from dualarm_cli.errors import DualarmError

READINGS_CSV = Path("readings") / "readings.csv"
SCHEME_AXIS = "optimizer.scheme"
DEFAULT_READING = "default"


def _paper_row(scheme: int) -> paper.PaperRow:
    return paper.TABLES[f"scheme {scheme}"]


def readings_table(sweep: pd.DataFrame, default_scheme: int = 1) -> pd.DataFrame:
    """Median, range and evaluations per trial of every reading × scheme of a sweep table.

    Args:
        sweep: The tidy sweep table (one row per grid point × trial) with ``best_fitness``,
            ``evaluations``, ``time_s``, ``algorithm`` and, when swept, ``case`` and
            ``optimizer.scheme``.
        default_scheme: The scheme of eq (13) when the sweep does not vary it.

    Returns:
        One row per (reading, scheme), in the sweep's order: ``reading``, ``algorithm``,
        ``scheme``, ``trials``, ``median/min/max_best_fitness``, ``median_evaluations``,
        ``median_time_s``, the paper's Table 2 median and range for that scheme, whether
        the median is inside that range, and the reading's ``reproduces`` verdict (Table 1,
        Table 2, both or neither; ESGA and SGA rows: ``reference``).
    """
    df = sweep.copy()
    df["reading"] = df.get("case", DEFAULT_READING)
    df["scheme"] = df[SCHEME_AXIS].astype(int) if SCHEME_AXIS in df else default_scheme
    rows = []
    for (reading, scheme), g in df.groupby(["reading", "scheme"], sort=False):
        ref = _paper_row(int(scheme))
        median = float(g["best_fitness"].median())
        rows.append(
            {
                "reading": reading,
                "algorithm": g["algorithm"].iloc[0],
                "scheme": int(scheme),
                "trials": len(g),
                "median_best_fitness": median,
                "min_best_fitness": float(g["best_fitness"].min()),
                "max_best_fitness": float(g["best_fitness"].max()),
                "median_evaluations": float(g["evaluations"].median()),
                "median_time_s": float(g["time_s"].median()),
                "paper_median": ref.median_best,
                "paper_min": min(ref.best),
                "paper_max": max(ref.best),
                "in_paper_range": bool(min(ref.best) <= median <= max(ref.best)),
            }
        )
    table = pd.DataFrame(rows)
    table["reproduces"] = table["reading"].map(
        {r: _reproduces(table, r) for r in table["reading"].unique()}
    )
    return table


class ReadingVerdict(NamedTuple):
    """How close one reading comes to one of the paper's tables.

    Attributes:
        table: ``table1`` or ``table2``.
        reading: The reading's name (a case of ``experiments/readings.yaml``).
        medians: Our median best fitness per scheme compared.
        paper_medians: The paper's medians of those schemes.
        relative_error: Largest |ours − paper| / paper over the schemes compared.
        reproduces: Every compared median lies inside the paper's range of tests.
        source: The readings table it was read from.
    """

    table: str
    reading: str
    medians: dict[int, float]
    paper_medians: dict[int, float]
    relative_error: float
    reproduces: bool
    source: Path


#: Schemes each table compares; Table 1's improved row is scheme 1 (same tests).
TABLE_SCHEMES = {"table1": (1,), "table2": (1, 2, 3)}


def _paper_reference(table: str, scheme: int) -> paper.PaperRow:
    return paper.TABLES["improved"] if table == "table1" else _paper_row(scheme)


def _judge(readings: pd.DataFrame, reading: str, table: str, source: Path) -> ReadingVerdict | None:
    rows = readings[readings["reading"] == reading].set_index("scheme")
    schemes = TABLE_SCHEMES[table]
    if not set(schemes) <= set(rows.index):
        return None
    medians = {s: float(rows.loc[s, "median_best_fitness"]) for s in schemes}
    refs = {s: _paper_reference(table, s) for s in schemes}
    errors = [abs(medians[s] - refs[s].median_best) / refs[s].median_best for s in schemes]
    inside = all(min(refs[s].best) <= medians[s] <= max(refs[s].best) for s in schemes)
    return ReadingVerdict(
        table,
        reading,
        medians,
        {s: refs[s].median_best for s in schemes},
        float(max(errors)),
        bool(inside),
        source,
    )


def _reproduces(readings: pd.DataFrame, reading: str) -> str:
    rows = readings[readings["reading"] == reading]
    if (rows["algorithm"] != "improved").any():
        return "reference"
    ok = {}
    for table in TABLE_SCHEMES:
        v = _judge(readings, reading, table, Path())
        ok[table] = v is not None and v.reproduces
    if all(ok.values()):
        return "both"
    return {"table1": "Table 1", "table2": "Table 2"}.get(
        next((t for t, hit in ok.items() if hit), ""), "neither"
    )


def best_for_table(readings: pd.DataFrame, table: str, source: Path) -> ReadingVerdict | None:
    """The improved-algorithm reading closest to ``table`` (``table1`` or ``table2``).

    Readings that reproduce the table (every compared median inside the paper's range)
    come first, then the smallest relative error; ``None`` when no reading has every
    scheme the table needs.
    """
    if table not in TABLE_SCHEMES:
        raise DualarmError(f"table must be one of {sorted(TABLE_SCHEMES)}, got {table!r}")
    improved = readings[readings["algorithm"] == "improved"]
    verdicts = [_judge(improved, r, table, source) for r in improved["reading"].unique()]
    verdicts = [v for v in verdicts if v is not None]
    if not verdicts:
        return None
    return min(verdicts, key=lambda v: (not v.reproduces, v.relative_error))


def best_readings(results: Path) -> dict[str, ReadingVerdict | None]:
    """The best reading for Table 1 and for Table 2 from ``<results>/readings/readings.csv``.

    Args:
        results: A results folder (``make reproduce`` writes ``readings/`` into it).

    Returns:
        ``{"table1": verdict, "table2": verdict}`` (``None`` where no reading covers the
        schemes a table needs, e.g. the CI profile's scheme-1-only grid for Table 2).

    Raises:
        DualarmError: The readings table is missing or lacks its columns.
    """
    source = Path(results) / READINGS_CSV
    if not source.is_file():
        raise DualarmError(
            f"{source}: no readings table; run `dualarm sweep --config "
            "experiments/readings.yaml` (or `make reproduce`)"
        )
    readings = pd.read_csv(source)
    needed = {"reading", "algorithm", "scheme", "median_best_fitness"}
    if not needed <= set(readings.columns):
        raise DualarmError(f"{source}: columns {sorted(needed - set(readings.columns))} missing")
    return {t: best_for_table(readings, t, source) for t in TABLE_SCHEMES}


def implied_budget(readings: pd.DataFrame) -> dict[str, float] | None:
    """Evaluations per improved trial that the paper's timings imply.

    The paper's ESGA trial (no Newton) takes the median of its Table 1 times; ours spends
    the ESGA reading's median evaluations on the same population and generations, which
    gives the authors' evaluations per second; times the improved trials' time range.
    ``None`` without an ESGA reading.
    """
    esga = readings[readings["algorithm"] == "esga"]
    if esga.empty:
        return None
    evaluations = float(esga["median_evaluations"].median())
    rate = evaluations / float(np.median(paper.TABLES["ESGA"].time_s))
    low, high = paper.TABLES["improved"].time_range_s
    return {
        "esga_evaluations": evaluations,
        "paper_evaluations_per_s": rate,
        "improved_evaluations_low": rate * low,
        "improved_evaluations_high": rate * high,
    }


#: What each part of a reading's name means (a name joins parts with "+", "@" a budget).
READING_PARTS = {
    "printed": "eq (12) as printed, x − f/f′, at steps 2, 4, 6, 8 (the default)",
    "minimize": "Newton minimization step x − f′/f″",
    "minimize_log": "the same step on log-intervals",
    "mu_plus_lambda": "Step 9: best of parents ∪ offspring",
    "value": "eq (13)'s max{x} read as the largest value",
    "value_no_newton": "the value reading, no Newton iterations",
    "early_stop": "Newton stops at the first step that does not improve",
    "offspring_only": "Step 2 on the crossover/mutation offspring only",
    "best_half": "Step 2 on the better half of the population",
    "steps_6_8": "Step 2 at steps 6 and 8 only",
    "9k": "@9k: a budget of 9 000 fitness evaluations",
    "esga": "ESGA: no individual optimization (the reference)",
}


def reading_key(names: list[str]) -> list[str]:
    """One line per part of the reading names ``names`` (``a+b@9k``): what it means; a
    part without an entry in :data:`READING_PARTS` is listed as it is."""
    parts = dict.fromkeys(
        part for name in names for part in name.replace("@", "+").split("+") if part
    )
    return [
        READING_PARTS[p] if p == "9k" else f"{p}: {READING_PARTS.get(p, 'see readings.yaml')}"
        for p in parts
    ]


def figure_readings(readings: pd.DataFrame):
    """Median best fitness (eq 9) per reading and scheme, with its trials' range as a bar;
    the paper's medians (Table 2; scheme 1 is Table 1's improved median) as dashed lines
    and its ranges of tests as bands."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(dict.fromkeys(readings["reading"]))
    schemes = sorted(readings["scheme"].unique())
    colors = dict(zip(schemes, ("tab:blue", "tab:orange", "tab:green"), strict=False))
    key = reading_key(names)
    fig, ax = plt.subplots(figsize=(max(6.0, 0.75 * len(names) + 2), 4.6 + 0.1 * len(key)))
    width = 0.7 / max(len(schemes), 1)
    for k, s in enumerate(schemes):
        ref = _paper_row(int(s))
        ax.axhspan(min(ref.best), max(ref.best), color=colors[s], alpha=0.08)
        ax.axhline(ref.median_best, color=colors[s], ls="--", lw=1, label=f"paper, scheme {s}")
        rows = readings[readings["scheme"] == s].set_index("reading").reindex(names)
        x = np.arange(len(names)) + (k - (len(schemes) - 1) / 2) * width
        med = rows["median_best_fitness"].to_numpy(float)
        err = np.vstack([med - rows["min_best_fitness"], rows["max_best_fitness"] - med])
        ax.errorbar(
            x, med, yerr=err, fmt="o", ms=4, capsize=2, color=colors[s], label=f"scheme {s}"
        )
    ax.set_xticks(range(len(names)), names, rotation=35, ha="right", fontsize=8)
    ax.set(ylabel="best fitness (eq 9): median, range of trials", title="Readings of §3.2–3.3")
    ax.grid(alpha=0.3, axis="y")
    ax.legend(fontsize=7, ncol=2)
    # the key of the names' parts, in two columns under the axes
    half = (len(key) + 1) // 2
    for col, lines in enumerate((key[:half], key[half:])):
        fig.text(0.02 + 0.5 * col, 0.01, "\n".join(lines), fontsize=7, va="bottom", ha="left")
    fig.tight_layout(rect=(0, 0.02 + 0.024 * half, 1, 1))
    return fig


def write_readings(run: Any, sweep: pd.DataFrame, default_scheme: int) -> dict[str, Any]:
    """Writes ``readings.csv/md`` and ``figure_readings`` into the sweep's run folder.

    Returns:
        For ``summary.json``: the best reading per table and the implied budget.
    """
    readings = readings_table(sweep, default_scheme)
    run.write_table("readings", readings)
    run.save_figure("figure_readings", figure_readings(readings))
    out: dict[str, Any] = {"implied_budget": implied_budget(readings)}
    for table in TABLE_SCHEMES:
        v = best_for_table(readings, table, Path("readings.csv"))
        out[f"best_{table}"] = (
            None
            if v is None
            else {
                "reading": v.reading,
                "medians": {str(k): m for k, m in v.medians.items()},
                "relative_error": v.relative_error,
                "reproduces": v.reproduces,
            }
        )
    return out
