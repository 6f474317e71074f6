"""Wall time of the README's commands (``python -m benchmarks --only commands``).

Each command runs in a fresh process with the result cache off (a cold run) and a
temporary output folder, median of ``repeats`` (the long ones once), beside ``python -c
pass`` as the start-up baseline: ``dualarm --help``, the headline ``dualarm optimize
--scheme 2`` and ``dualarm reproduce --profile ci`` (the full profile, several minutes
with the readings sweep, is timed by ``make reproduce`` itself). ``make bench``
writes them into the README's timing table (:func:`readme_rows`).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pandas as pd

#: The headline command's target [s] (start-up included).
HEADLINE_TARGET_S = 4.0


def _wall(args: list[str], cwd: Path, cache: str = "off") -> float:
    env = {**os.environ, "DUALARM_CACHE": cache, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    start = time.perf_counter()
    subprocess.run(args, check=True, capture_output=True, cwd=cwd, env=env)
    return time.perf_counter() - start


def run(repeats: int) -> pd.DataFrame:
    """Medians of cold runs; columns of ``benchmarks.COLUMNS``."""
    py = sys.executable
    cli = [py, "-m", "dualarm_cli.cli"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp)
        bare = float(np.median([_wall([py, "-c", "pass"], tmp_path) for _ in range(3)]))
        commands = [
            ("dualarm --help", [*cli, "--help"], max(repeats, 3), None),
            (
                "dualarm optimize --scheme 2 (cold, 2 jobs)",
                [*cli, "optimize", "--scheme", "2", "--quiet", "--out", str(tmp_path / "o")],
                max(1, repeats // 2),
                HEADLINE_TARGET_S,
            ),
            (
                "dualarm reproduce --profile ci (cold)",
                [*cli, "reproduce", "--profile", "ci", "--quiet", "--results", str(tmp_path / "c")],
                1,
                None,
            ),
        ]
        for name, args, n, target in commands:
            t = float(np.median([_wall(args, tmp_path) for _ in range(n)]))
            note = f"{n} run(s), cache off"
            if target is not None:
                note += f"; target ≤ {target:g} s: {'met' if t <= target else 'missed'}"
            rows.append((name, t, "s", "python -c pass", bare, t / bare, note))
        # the same headline command again with its trials in the result cache
        cache = str(tmp_path / "cache")
        headline = commands[1][1]
        _wall(headline, tmp_path, cache)
        t = float(np.median([_wall(headline, tmp_path, cache) for _ in range(max(repeats, 3))]))
        rows.append(
            (
                "dualarm optimize --scheme 2 (trials cached)",
                t,
                "s",
                "python -c pass",
                bare,
                t / bare,
                f"{max(repeats, 3)} run(s) after one that filled the cache: start-up, plan, "
                "figures and tables",
            )
        )
    df = pd.DataFrame(
        rows,
        columns=["benchmark", "median", "unit", "baseline", "baseline_median", "ratio", "note"],
    )
    df.insert(0, "section", "commands")
    return df


README_BEGIN, README_END = "<!-- timings:begin -->", "<!-- timings:end -->"


def readme_rows(table: pd.DataFrame) -> str:
    """The README's timing table from the bench table (commands and the key figures)."""
    keep = table[
        table["section"].isin(["commands", "startup"])
        | table["benchmark"].str.contains("per trial|evaluations|real time", case=False, regex=True)
    ]
    lines = ["| what | median here | baseline | ratio | note |", "|---|---|---|---|---|"]
    for _, r in keep.iterrows():
        base = (
            "" if pd.isna(r["baseline_median"]) else f"{r['baseline']}: {r['baseline_median']:.4g}"
        )
        ratio = "" if pd.isna(r["ratio"]) else f"{r['ratio']:.3g}×"
        lines.append(
            f"| {r['benchmark']} | {r['median']:.4g} {r['unit']} | {base} | {ratio} | {r['note']} |"
        )
    return "\n".join(lines) + "\n"


def write_readme(readme: Path, table: pd.DataFrame) -> bool:
    """Rewrites the README's block between the timing markers; False when it has none."""
    from dualarm_cli.runtime.files import replace_between_markers

    return replace_between_markers(readme, README_BEGIN, README_END, readme_rows(table))
