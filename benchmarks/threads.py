"""One improved-GA trial, quiet and beside a busy process (``--only threads``).

Each trial is run the way ``dualarm optimize --jobs 1`` runs it: in this process under
:func:`dualarm_cli.runtime.parallel.one_blas_thread` (pool workers get the same limit from
:func:`~dualarm_cli.runtime.parallel.limit_worker_threads`). The "loaded" runs share the machine
with one CPU-bound process, a pure-Python busy loop started for the run and stopped after
it. Quiet and loaded runs alternate in one loop, so both see the same background load from
anything else on the machine; the figures are medians. On a machine with two or more cores
the loaded trial should stay within 1.5× the quiet one (:mod:`benchmarks.targets`); the
last row, in the same loop, shows what the limit buys: a loaded trial with BLAS at its
default thread count. The note gives the load average: on a machine already busy with
other work, no figure here is a quiet one.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import time
from collections.abc import Callable

import numpy as np
import pandas as pd

from dualarm_cli.runtime.parallel import one_blas_thread

SECTION = "threads"


def _busy(stop, ready) -> None:
    """Spins one core until ``stop`` is set (the concurrent CPU-bound process)."""
    ready.set()
    x = 0
    while not stop.is_set():
        for _ in range(10_000):
            x = (x * 31 + 7) % 1_000_003


class _BusyProcess:
    """A context that keeps one other process busy on one core while the block runs."""

    def __init__(self) -> None:
        ctx = mp.get_context("spawn")  # a fresh interpreter: no inherited BLAS threads
        self.stop, self.ready = ctx.Event(), ctx.Event()
        self.proc = ctx.Process(target=_busy, args=(self.stop, self.ready), daemon=True)

    def __enter__(self) -> _BusyProcess:
        self.proc.start()
        if not self.ready.wait(60):
            raise RuntimeError("the busy process did not start within 60 s")
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop.set()
        self.proc.join(10)
        if self.proc.is_alive():
            self.proc.kill()
            self.proc.join()


def _trial() -> Callable[[], float]:
    """One improved-GA trial at the paper's settings (GAParams defaults), timed [s]."""
    from dualarm_cli.optimize.esga import improved
    from dualarm_cli.optimize.params import GAParams
    from dualarm_cli.optimize.result import Bounds
    from dualarm_cli.stages.plan import compute_plan
    from dualarm_cli.trajectory.fitness import make_fitness

    q = compute_plan().waypoints.q_left
    fitness = make_fitness(q)
    bounds, params = Bounds.uniform(50, 0.05, 1.0), GAParams()

    def once() -> float:
        start = time.perf_counter()
        improved(fitness, bounds, params, np.random.default_rng(0))
        return time.perf_counter() - start

    return once


def _limited(once: Callable[[], float]) -> float:
    with one_blas_thread():
        return once()


def _loaded(run: Callable[[], float]) -> float:
    with _BusyProcess():
        return run()


def run(repeats: int) -> pd.DataFrame:
    """Medians of ``repeats`` interleaved quiet and loaded trials; ``bench.COLUMNS``."""
    once = _trial()
    _limited(once)  # warm-up: first-call costs (imports, caches) stay out of the figures
    quiet, loaded, unlimited = [], [], []
    for _ in range(max(repeats, 3)):
        quiet.append(_limited(once))
        loaded.append(_loaded(lambda: _limited(once)))
        unlimited.append(_loaded(once))
    background = os.getloadavg()[0]  # other users' load, which no interleaving removes
    q, lo, un = (float(np.median(v)) for v in (quiet, loaded, unlimited))
    ratio = lo / q
    cores = os.cpu_count() or 1
    rows = [
        (
            "improved trial, one busy process beside it (1 BLAS thread, in-process)",
            lo,
            "s",
            "same trial, quiet",
            q,
            ratio,
            f"{cores} cores, load average {background:.1f} at the end",
        ),
        (
            "improved trial, one busy process beside it, BLAS at its default threads",
            un,
            "s",
            "same, 1 BLAS thread",
            lo,
            un / lo,
            "what the thread limit saves under load (interleaved with the rows above)",
        ),
    ]
    df = pd.DataFrame(
        rows,
        columns=["benchmark", "median", "unit", "baseline", "baseline_median", "ratio", "note"],
    )
    df.insert(0, "section", SECTION)
    return df
