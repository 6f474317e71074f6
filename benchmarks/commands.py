"""Wall time of the README's commands (``python -m benchmarks --only commands``).

Each command runs in a fresh process with the result cache off (a cold run) and a
temporary output folder, median of ``repeats`` (the long ones once), beside ``python -c
pass`` as the start-up baseline: ``dualarm --help``; the headline ``dualarm optimize
--scheme 2``, with the compiled kernels' on-disk cache warm and, once, empty (the first run
after an install: Numba compiles and writes its cache); the full ``dualarm reproduce`` and
the test suite as ``make test`` runs it (``long=False`` leaves these two out). ``make
bench`` writes them into the README's timing table (:func:`readme_rows`).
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

#: The checkout the bench runs from (``make test`` runs its tests).
ROOT = Path(__file__).resolve().parents[1]


def _wall(args: list[str], cwd: Path, cache: str = "off", **extra: str) -> float:
    env = {
        **os.environ,
        "DUALARM_CACHE": cache,
        "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"),
        **extra,
    }
    start = time.perf_counter()
    subprocess.run(args, check=True, capture_output=True, cwd=cwd, env=env)
    return time.perf_counter() - start


def run(repeats: int, long: bool = True) -> pd.DataFrame:
    """Medians of cold runs; columns of ``benchmarks.COLUMNS``."""
    py = sys.executable
    cli = [py, "-m", "dualarm_cli.cli"]
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        tmp_path = Path(tmp)
        bare = float(np.median([_wall([py, "-c", "pass"], tmp_path) for _ in range(3)]))
        headline = [*cli, "optimize", "--scheme", "2", "--quiet", "--out", str(tmp_path / "o")]
        # (name, command, runs, working folder, extra environment)
        commands = [
            ("dualarm --help", [*cli, "--help"], max(repeats, 3), tmp_path, {}),
            (
                "dualarm optimize --scheme 2 (cold, 2 jobs)",
                headline,
                max(1, repeats // 2),
                tmp_path,
                {},
            ),
            # an empty Numba cache folder: what the first command after an install pays
            (
                "dualarm optimize --scheme 2 (first run after an install)",
                headline,
                1,
                tmp_path,
                {"NUMBA_CACHE_DIR": str(tmp_path / "numba-empty")},
            ),
        ]
        if long:
            full = [*cli, "reproduce", "--quiet", "--results", str(tmp_path / "full")]
            tests = [
                py,
                "-m",
                "pytest",
                "-q",
                "-n",
                "2",
                "--dist",
                "loadgroup",
                "-p",
                "no:cacheprovider",
            ]
            commands += [
                ("dualarm reproduce (full profile, cold)", full, 1, tmp_path, {}),
                ("make test (after the install)", tests, 1, ROOT, {}),
            ]
        for name, args, n, cwd, extra in commands:
            t = float(np.median([_wall(args, cwd, **extra) for _ in range(n)]))
            rows.append((name, t, "s", "python -c pass", bare, t / bare, f"{n} run(s), cache off"))
        # the same headline command again with its trials in the result cache
        cache = str(tmp_path / "cache")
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
    """The README's timing table from the bench table: the commands, every row with a
    target, and the trials' and the fitness's rates."""
    keep = table[
        table["section"].isin(["commands", "startup"])
        | (table["target"] != "")
        | table["benchmark"].str.contains("per trial|evaluations", case=False, regex=True)
    ]
    lines = [
        "| what | median here | baseline | ratio | target | met | note |",
        "|---|---|---|---|---|---|---|",
    ]
    for _, r in keep.iterrows():
        base = (
            "" if pd.isna(r["baseline_median"]) else f"{r['baseline']}: {r['baseline_median']:.4g}"
        )
        ratio = "" if pd.isna(r["ratio"]) else f"{r['ratio']:.3g}×"
        lines.append(
            f"| {r['benchmark']} | {r['median']:.4g} {r['unit']} | {base} | {ratio} "
            f"| {r['target']} | {r['met']} | {r['note']} |"
        )
    return "\n".join(lines) + "\n"


def write_readme(readme: Path, table: pd.DataFrame) -> bool:
    """Rewrites the README's block between the timing markers; False when it has none."""
    from dualarm_cli.runtime.files import replace_between_markers

    return replace_between_markers(readme, README_BEGIN, README_END, readme_rows(table))
