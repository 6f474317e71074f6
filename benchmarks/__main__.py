"""Runs every benchmark section and writes one table (``make bench``).

The machine's load is sampled throughout (:mod:`benchmarks.load`); each row carries its
section's load and its target (:mod:`benchmarks.targets`). When other processes took more
than half of each core at any sample, the table is still written, headed as taken on a
busy machine, but the README's timing table is left as it was: its figures are quoted.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from pathlib import Path

import pandas as pd

from benchmarks import COLUMNS, SECTIONS
from benchmarks.load import BUSY_PER_CORE, LoadMonitor
from benchmarks.targets import with_targets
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
    parser.add_argument(
        "--quick",
        action="store_true",
        help="Leave out the full reproduce and the test suite (the long command rows).",
    )
    args = parser.parse_args()
    cores = os.cpu_count() or 1
    monitor = LoadMonitor().start()
    frames = []
    for name in args.only or SECTIONS:
        try:
            section = importlib.import_module(f"benchmarks.{name}")
        except ModuleNotFoundError as exc:
            if exc.name != f"benchmarks.{name}":
                raise
            continue
        print(f"bench: {name} ...", flush=True)
        monitor.section = name
        monitor.sample()  # one sample at each section's start, whatever the period
        frame = (
            section.run(args.repeats, long=False)
            if args.quick and name == "commands"
            else (section.run(args.repeats))
        )
        monitor.sample()
        frame["load"] = monitor.summary(name)
        frames.append(frame)
    monitor.stop()
    columns = [*COLUMNS, "load"]
    table = (
        pd.concat(frames, ignore_index=True)[columns] if frames else pd.DataFrame(columns=columns)
    )
    table = with_targets(table)
    busy = monitor.busy(cores)
    args.out.mkdir(parents=True, exist_ok=True)
    atomic_write_text(args.out / "bench.csv", table.to_csv(index=False))
    loads = [s.load_1min for s in monitor.samples] or [os.getloadavg()[0]]
    others = max((s.other_cores for s in monitor.samples), default=0.0)
    header = (
        f"Machine: {cores} cores. Medians of {args.repeats} repeats (at least 7 for "
        "the fitness rates), each interleaved with its baseline in the same process. "
        "Single-thread: BLAS limited to one thread (OPENBLAS_NUM_THREADS=OMP_NUM_THREADS="
        "MKL_NUM_THREADS=NUMBA_NUM_THREADS=1). Load sampled every "
        f"{monitor.period_s:g} s ({len(monitor.samples)} samples): 1-min load average "
        f"{min(loads):.1f}–{max(loads):.1f} (the bench's own processes included), other "
        f"processes at most {others:.2f} cores.\n\n"
    )
    if busy:
        worst = max(busy, key=lambda s: s.other_cores)
        header = (
            f"**Taken on a busy machine**: other processes used {worst.other_cores:.2f} of "
            f"{cores} cores during `{worst.section}` (limit {BUSY_PER_CORE:g} per core); "
            "absolute figures are not quotable, ratios against the baselines beside them "
            "are.\n\n" + header
        )
    atomic_write_text(args.out / "bench.md", header + markdown_table(table, ".4g"))
    print(markdown_table(table, ".4g"))
    if args.readme is not None and not args.only:
        from benchmarks.commands import write_readme

        if busy:
            print(
                f"bench: the machine was busy ({len(busy)} sample(s) with other processes "
                f"above {BUSY_PER_CORE:g} per core): the timing table of {args.readme} was "
                "not rewritten"
            )
        elif write_readme(args.readme, table):
            print(f"bench: timing table of {args.readme} rewritten")


if __name__ == "__main__":
    main()
