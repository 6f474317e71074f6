"""Runs every benchmark section and writes one table (``make bench``)."""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from pathlib import Path

import pandas as pd

from benchmarks import COLUMNS, SECTIONS
from dualarm_cli.runtime.files import atomic_write_text, markdown_table

#: Every figure is measured on one core: BLAS (and numba) limited to one thread.
SINGLE_THREAD = {
    "OPENBLAS_NUM_THREADS": "1",
    "OMP_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMBA_NUM_THREADS": "1",
}


def _single_threaded() -> None:
    """Re-executes this command with :data:`SINGLE_THREAD` in the environment unless set:
    BLAS reads it once, when NumPy is first imported, which ``import dualarm_cli`` did."""
    if all(os.environ.get(k) == v for k, v in SINGLE_THREAD.items()):
        return
    env = {**os.environ, **SINGLE_THREAD}
    os.execve(sys.executable, [sys.executable, "-m", "benchmarks", *sys.argv[1:]], env)


def main() -> None:
    _single_threaded()
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=Path("results/bench"))
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--only", choices=SECTIONS, action="append")
    parser.add_argument(
        "--readme", type=Path, default=None, help="README whose timing table to rewrite."
    )
    args = parser.parse_args()
    load_start = os.getloadavg()[0]
    frames = []
    for name in args.only or SECTIONS:
        try:
            section = importlib.import_module(f"benchmarks.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"benchmarks.{name}":
                raise
            continue
        print(f"bench: {name} ...", flush=True)
        frames.append(section.run(args.repeats))
    table = (
        pd.concat(frames, ignore_index=True)[COLUMNS] if frames else pd.DataFrame(columns=COLUMNS)
    )
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "bench.csv", table.to_csv(index=False))
    header = (
        f"Machine: {os.cpu_count()} cores. Medians of {args.repeats} repeats (at least 7 for "
        "the fitness rates), each interleaved with its baseline in the same process. "
        "Single-thread: BLAS limited to one thread (OPENBLAS_NUM_THREADS=OMP_NUM_THREADS="
        "MKL_NUM_THREADS=NUMBA_NUM_THREADS=1). Load average (1 min) at the start "
        f"{load_start:.1f}, at the end {os.getloadavg()[0]:.1f}: absolute times are this "
        "machine's at that load; the ratios are against baselines run beside them.\n\n"
    )
    atomic_write_text(args.out / "bench.md", header + markdown_table(table, ".4g"))
    print(markdown_table(table, ".4g"))
    if args.readme is not None and not args.only:
        from benchmarks.commands import write_readme

        if write_readme(args.readme, table):
            print(f"bench: timing table of {args.readme} rewritten")


if __name__ == "__main__":
    main()
