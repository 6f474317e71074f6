"""Start-up cost (``python -m benchmarks --only startup``).

Each figure is the median wall time of fresh interpreters, interleaved with its baseline
in the same loop so both see the same machine load: ``import dualarm_cli`` against
``import numpy`` (the public API must stay cheap: it loads neither MuJoCo nor pydantic),
and ``dualarm --help`` against ``python -c pass``.
"""

from __future__ import annotations

import subprocess
import sys
import time

import numpy as np
import pandas as pd


def _wall(args: list[str]) -> float:
    start = time.perf_counter()
    subprocess.run(args, check=True, capture_output=True)
    return time.perf_counter() - start


def _paired(cmd: list[str], base: list[str], repeats: int) -> tuple[float, float]:
    ours, theirs = [], []
    for _ in range(max(repeats, 3)):
        ours.append(_wall(cmd))
        theirs.append(_wall(base))
    return float(np.median(ours)), float(np.median(theirs))


def run(repeats: int) -> pd.DataFrame:
    """Medians over ``repeats`` fresh interpreters; columns of ``benchmarks.COLUMNS``."""
    py = sys.executable
    imp, numpy_imp = _paired([py, "-c", "import dualarm_cli"], [py, "-c", "import numpy"], repeats)
    helped, bare = _paired([py, "-m", "dualarm_cli.cli", "--help"], [py, "-c", "pass"], repeats)
    rows = [
        (
            "import dualarm_cli (fresh interpreter)",
            imp,
            "s",
            "import numpy",
            numpy_imp,
            imp / numpy_imp,
            "the library alone: no stage, figure or simulation module",
        ),
        (
            "dualarm --help (fresh interpreter)",
            helped,
            "s",
            "python -c pass",
            bare,
            helped / bare,
            "typer and rich only; no stage module is imported",
        ),
    ]
    df = pd.DataFrame(
        rows,
        columns=["benchmark", "median", "unit", "baseline", "baseline_median", "ratio", "note"],
    )
    df.insert(0, "section", "startup")
    return df
