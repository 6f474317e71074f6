"""Bench rows of the optimize section: a worker's first trial.

* The first improved-GA trial in a worker process forked from a parent that loaded the
  compiled kernels first (:func:`dualarm_cli.stages.trials.warm_kernels`, what
  :func:`dualarm_cli.stages.trials.run_trials` does before its local pool starts),
  against its later trials in that worker, and the same in a worker forked from a parent
  that had not (the kernels loaded by the worker's first trial). CPU seconds of the
  worker (``time.process_time``), so other processes on the machine do not enter.

:func:`first_trial_rows` gives them (``repeats`` later trials per worker); the optimize
section appends them.
"""

from __future__ import annotations

import subprocess
import sys

import numpy as np

from benchmarks.optimize import _row

_WORKER = """
import sys, time
from concurrent.futures import ProcessPoolExecutor
import numpy as np
from dualarm_cli.config.plan import PlanStageConfig
from dualarm_cli.optimize.esga import improved
from dualarm_cli.optimize.params import GAParams
from dualarm_cli.optimize.result import Bounds
from dualarm_cli.runtime.parallel import fork_context
from dualarm_cli.stages.plan import compute_plan
from dualarm_cli.stages.trials import warm_kernels
from dualarm_cli.trajectory.fitness import make_fitness

Q = compute_plan(PlanStageConfig()).waypoints.q_left

def trials(n):
    fit, out = make_fitness(Q), []
    for seed in range(n):
        t0 = time.process_time()
        improved(fit, Bounds.uniform(50, 0.05, 1.0), GAParams(), np.random.default_rng(seed))
        out.append(time.process_time() - t0)
    return out

if __name__ == "__main__":
    if sys.argv[1] == "warm":
        warm_kernels()
    with ProcessPoolExecutor(1, mp_context=fork_context()) as ex:
        print(*ex.submit(trials, int(sys.argv[2])).result())
"""


def _worker_trials(parent: str, n: int) -> list[float]:
    out = subprocess.run(
        [sys.executable, "-c", _WORKER, parent, str(n)], capture_output=True, text=True, check=True
    )
    return [float(v) for v in out.stdout.split()]


def first_trial_rows(repeats: int) -> list[dict]:
    """First trial of a forked worker over its later ones, parent warmed and not."""
    rows = []
    for parent in ("warm", "cold"):
        t = _worker_trials(parent, max(repeats, 2) + 1)
        first, later = t[0], float(np.median(t[1:]))
        rows.append(
            _row(
                f"improved: first trial in a worker, parent {parent}",
                first,
                "cpu s",
                "later trials in that worker",
                later,
                first / later,
                "kernels loaded in the parent before the fork"
                if parent == "warm"
                else "the worker's first trial loads the kernels (numba's disk cache)",
            )
        )
    return rows
