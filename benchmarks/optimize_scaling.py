"""Bench rows of the optimize section: the kernel's first call and cost against waypoints.

* First call of the compiled kernel in a fresh process (``import numba`` and the call),
  with an empty on-disk cache (the first run after an install: compilation) and with the
  cache that run wrote (every later start), against a fresh process that only imports
  the package.
* The first improved-GA trial in a fresh process (kernels loaded from the warm cache inside
  it, as a new worker does) against a second trial in the same process.
* One evaluation (batched population of 30) and one improved-GA trial against the number
  of waypoints, 51, 101, 201, 401 through the planner's step count, with the interval box
  scaled by 50/n so that the range of durations stays that of the paper.
  Both should grow linearly in n: the note gives the cost per interval relative to 51
  waypoints.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

import numpy as np

from dualarm_cli import paper
from dualarm_cli.config.plan import PlannerConfig, PlanStageConfig
from dualarm_cli.optimize.esga import improved
from dualarm_cli.optimize.params import GAParams
from dualarm_cli.optimize.result import Bounds
from dualarm_cli.trajectory.fitness import FitnessSettings, make_fitness

WAYPOINTS = (51, 101, 201, 401)

_FIRST_CALL = """
import time
t0 = time.perf_counter()
import numpy as np
from dualarm_cli.trajectory.fitness import make_fitness
q = np.linspace(0.0, 1.0, 51)[:, None] * np.array([1.0, -0.5, 0.3])
fit = make_fitness(q)
t1 = time.perf_counter()
fit(np.full((30, 50), 0.3))
print(t1 - t0, time.perf_counter() - t1)
"""


_FIRST_TRIAL = """
import numpy as np
from dualarm_cli.config.plan import PlanStageConfig
from dualarm_cli.optimize.esga import improved
from dualarm_cli.optimize.params import GAParams
from dualarm_cli.optimize.result import Bounds
from dualarm_cli.stages.plan import compute_plan
from dualarm_cli.trajectory.fitness import make_fitness
q = compute_plan(PlanStageConfig()).waypoints.q_left
bounds = Bounds.uniform(50, 0.05, 1.0)
walls = [improved(make_fitness(q), bounds, GAParams(), np.random.default_rng(s)).wall_time_s
         for s in (0, 1)]
print(*walls)
"""


def first_trial_row(repeats: int) -> dict:
    """The first improved trial of a fresh process against its second (median of runs)."""
    firsts, seconds = [], []
    for _ in range(max(3, repeats // 2)):
        out = subprocess.run(
            [sys.executable, "-c", _FIRST_TRIAL], capture_output=True, text=True, check=True
        )
        first, second = (float(v) for v in out.stdout.split())
        firsts.append(first)
        seconds.append(second)
    first, second = float(np.median(firsts)), float(np.median(seconds))
    return {
        "benchmark": "improved: first trial in a fresh process",
        "median": first,
        "unit": "s",
        "baseline": "the second trial in that process",
        "baseline_median": second,
        "ratio": first / second,
        "note": f"{len(firsts)} fresh processes; the compiled kernels loaded from the warm "
        "on-disk cache inside the first trial, as in a new worker",
    }


def _fresh_process(cache_dir: str) -> tuple[float, float]:
    """(import seconds, first-call seconds) of a new interpreter using ``cache_dir``."""
    env = {**os.environ, "NUMBA_CACHE_DIR": cache_dir}
    out = subprocess.run(
        [sys.executable, "-c", _FIRST_CALL], env=env, capture_output=True, text=True, check=True
    )
    first_import, first_call = (float(v) for v in out.stdout.split())
    return first_import, first_call


def first_call_rows() -> list[dict]:
    """The kernel's first call, empty cache and warm cache, in fresh processes."""
    with tempfile.TemporaryDirectory() as cache_dir:
        cold = _fresh_process(cache_dir)
        warm = [_fresh_process(cache_dir) for _ in range(3)]
    warm_call = float(np.median([w[1] for w in warm]))
    imports = float(np.median([cold[0], *(w[0] for w in warm)]))
    rows = []
    for label, value, note in (
        (
            "kernel first call, empty on-disk cache",
            cold[1],
            "the first run after an install: import numba + compile + write the cache",
        ),
        (
            "kernel first call, warm on-disk cache",
            warm_call,
            "every later start: import numba + load the cached machine code; "
            "median of 3 fresh processes",
        ),
    ):
        rows.append(
            {
                "benchmark": label,
                "median": value,
                "unit": "s",
                "baseline": "import dualarm_cli.trajectory.fitness (fresh process)",
                "baseline_median": imports,
                "ratio": value / imports,
                "note": note,
            }
        )
    return rows


def scaling_rows(repeats: int) -> list[dict]:
    """Cost of one evaluation and of one improved trial against the waypoint count.

    The counts are measured in turn within each repeat, so that load drifts hit all alike.
    """
    from dualarm_cli.stages.plan import compute_plan

    cfg = GAParams()
    lo, hi = paper.INTERVAL_BOUNDS_S
    cases = {}
    for count in WAYPOINTS:
        n = count - 1
        q = compute_plan(PlanStageConfig(planner=PlannerConfig(n_steps=n))).waypoints.q_left
        fit = make_fitness(q, FitnessSettings())
        bounds = Bounds.uniform(n, lo * 50 / n, hi * 50 / n)
        pop = bounds.sample(np.random.default_rng(0), 30)
        fit(pop)
        cases[count] = (fit, bounds, pop)
    evals = {c: [] for c in WAYPOINTS}
    trials = {c: [] for c in WAYPOINTS}
    for r in range(repeats):
        for count, (fit, bounds, pop) in cases.items():
            t0 = time.perf_counter()
            for _ in range(20):
                fit(pop)
            evals[count].append(1e6 * (time.perf_counter() - t0) / 600)
            trials[count].append(improved(fit, bounds, cfg, np.random.default_rng(r)).wall_time_s)
    rows = []
    first = WAYPOINTS[0]
    for label, unit, data in (
        ("one evaluation (batch of 30)", "us", evals),
        ("one improved trial", "s", trials),
    ):
        med = {c: float(np.median(v)) for c, v in data.items()}
        for count in WAYPOINTS:
            per_interval = (med[count] / (count - 1)) / (med[first] / (first - 1))
            rows.append(
                {
                    "benchmark": f"{label}, {count} waypoints",
                    "median": med[count],
                    "unit": unit,
                    "baseline": f"same, {first} waypoints",
                    "baseline_median": med[first],
                    "ratio": med[count] / med[first],
                    "note": f"cost per interval {per_interval:.2f}x that at {first} waypoints "
                    f"(1.00 = linear); interval box scaled by 50/{count - 1}",
                }
            )
    return rows
