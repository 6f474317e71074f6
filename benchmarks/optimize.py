"""Benchmarks of the optimize stage (``python -m benchmarks --only optimize``).

Measured side by side in one process, on one core (BLAS limited to one thread by
``python -m benchmarks``), every figure the median of ``repeats`` runs, each run of
the measured code interleaved with one of its baseline so that load drifts hit both:

* eq (9) evaluations per second: the compiled kernel (:mod:`dualarm_cli.trajectory.kernel`)
  and the NumPy reference, for a batched population of 30 and for one vector (the Newton
  steps' case), against scipy ``make_interp_spline`` one vector at a time;
* the kernel's first call in a fresh process, with an empty and with a warm on-disk cache;
* seconds per trial of each algorithm at the paper's settings (the improved GA also with
  the NumPy fitness, same seed), the gradient optimizer, CMA-ES with the improved GA's
  budget;
* how one evaluation and one improved trial grow with the number of waypoints
  (:mod:`.optimize_scaling`).

The targets live in :mod:`benchmarks.targets`.
"""

from __future__ import annotations

import time

import numpy as np
import pandas as pd
from scipy.interpolate import make_interp_spline

from benchmarks.optimize_scaling import first_call_rows, first_trial_row, scaling_rows
from dualarm_cli import paper
from dualarm_cli.config.plan import PlanStageConfig
from dualarm_cli.optimize.builtins import cma_es
from dualarm_cli.optimize.esga import esga, improved
from dualarm_cli.optimize.gradient import gradient
from dualarm_cli.optimize.params import CMAParams, GAParams, GradientParams
from dualarm_cli.optimize.result import Bounds
from dualarm_cli.optimize.sga import sga
from dualarm_cli.trajectory.fitness import (
    GAUSS_NODES,
    GAUSS_WEIGHTS,
    FitnessSettings,
    make_fitness,
    sample_fractions,
)

ALGORITHMS = {"improved": improved, "esga": esga, "sga": sga}


def _paper_time(run: str) -> str:
    lo, hi = paper.TABLES[run].time_range_s
    return f"paper {lo:g}–{hi:g} s"


PAPER_TIME = {
    "improved": _paper_time("improved"),
    "esga": _paper_time("ESGA"),
    "sga": _paper_time("SGA"),
}
#: The best eq (9) value known (the gradient optimizer's): its row says how close it got.
BEST_KNOWN_F = 16.808


def scipy_fitness(h: np.ndarray, q: np.ndarray, cfg: FitnessSettings) -> float:
    """Eq (9) for one vector with scipy's B-spline (the one-at-a-time baseline)."""
    t = np.concatenate([[0.0], np.cumsum(h)])
    z = np.zeros(q.shape[1])
    sp = make_interp_spline(t, q, k=5, bc_type=([(1, z), (2, z)], [(1, z), (2, z)]))
    s = sample_fractions(cfg.samples_per_interval)
    ts = (t[:-1, None] + h[:, None] * s).ravel()
    pv = np.sum(np.maximum(np.abs(sp(ts, 1)) - cfg.max_velocity_rad_s, 0) ** 2)
    pa = np.sum(np.maximum(np.abs(sp(ts, 2)) - cfg.max_acceleration_rad_s2, 0) ** 2)
    tg = (t[:-1, None] + h[:, None] * GAUSS_NODES).ravel()
    w = (h[:, None] * GAUSS_WEIGHTS).ravel()
    s2 = float(np.sum(w[:, None] * sp(tg, 3) ** 2))
    return t[-1] ** 2 + s2 + pv + pa


def interleaved(fns: dict, repeats: int) -> dict[str, float]:
    """Median seconds of each callable, the callables run in turn ``repeats`` times."""
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            t0 = time.perf_counter()
            fn()
            times[k].append(time.perf_counter() - t0)
    return {k: float(np.median(v)) for k, v in times.items()}


def _row(benchmark, median, unit, baseline="", base=np.nan, ratio=np.nan, note=""):
    return {
        "benchmark": benchmark,
        "median": median,
        "unit": unit,
        "baseline": baseline,
        "baseline_median": base,
        "ratio": ratio,
        "note": note,
    }


def fitness_rows(fit, q_moving, cfg: FitnessSettings, repeats: int) -> list[dict]:
    """Evaluations per second of the kernel and the NumPy reference against scipy."""
    pop = Bounds.uniform(fit.n_intervals, 0.05, 1.0).sample(np.random.default_rng(0), 30)
    fit(pop)  # compiled (or read from the on-disk cache) before timing
    calls = 40
    t = interleaved(
        {
            "kernel30": lambda: [fit(pop) for _ in range(calls)],
            "kernel1": lambda: [fit(x) for x in pop],
            "numpy30": lambda: [fit.parts_reference(pop) for _ in range(4)],
            "numpy1": lambda: [fit.parts_reference(x) for x in pop[:10]],
            "scipy": lambda: [scipy_fitness(x, q_moving, cfg) for x in pop],
        },
        max(repeats, 7),
    )
    scipy_rate = 30 / t["scipy"]
    rates = {
        "kernel30": 30 * calls / t["kernel30"],
        "kernel1": 30 / t["kernel1"],
        "numpy30": 120 / t["numpy30"],
        "numpy1": 10 / t["numpy1"],
    }
    base = ("scipy make_interp_spline, one at a time", scipy_rate)
    k30, k1 = rates["kernel30"], rates["kernel1"]
    return [
        _row(
            "fitness evaluations, batched population of 30 (compiled kernel)",
            k30,
            "1/s",
            *base,
            k30 / scipy_rate,
            "the GA's populations",
        ),
        _row(
            "fitness evaluations, one vector per call (compiled kernel)",
            k1,
            "1/s",
            *base,
            k1 / scipy_rate,
            "the Newton steps' case",
        ),
        _row(
            "fitness evaluations, batched population of 30 (NumPy reference)",
            rates["numpy30"],
            "1/s",
            *base,
            rates["numpy30"] / scipy_rate,
            "DUALARM_KERNEL=numpy; banded LAPACK solve of the whole population",
        ),
        _row(
            "fitness evaluations, one vector per call (NumPy reference)",
            rates["numpy1"],
            "1/s",
            *base,
            rates["numpy1"] / scipy_rate,
            "DUALARM_KERNEL=numpy",
        ),
    ]


class _TimedFitness:
    """The fitness with the seconds spent inside it summed (the rest is the GA's own)."""

    def __init__(self, fit):
        self.fit, self.model, self.seconds = fit, fit, 0.0

    def __call__(self, x):
        t0 = time.perf_counter()
        out = self.fit(x)
        self.seconds += time.perf_counter() - t0
        return out


def _trial_profile(fit, bounds: Bounds, cfg: GAParams, improved_t: float) -> dict:
    """Where one improved trial's time goes: the compiled fitness against the rest."""
    timed = _TimedFitness(fit)
    res = ALGORITHMS["improved"](timed, bounds, cfg, np.random.default_rng(0))
    share = timed.seconds / res.wall_time_s
    return _row(
        "improved trial: seconds inside the fitness",
        timed.seconds,
        "s",
        "the same trial",
        res.wall_time_s,
        share,
        f"{share:.0%} in the fitness ({res.evaluations / timed.seconds:.0f} evaluations/s "
        f"there), {1 - share:.0%} in the GA's and the Newton passes' NumPy bookkeeping",
    )


def trial_rows(fit, bounds: Bounds, repeats: int) -> list[dict]:
    """Seconds per trial at the paper's settings; the improved GA also on the NumPy path."""
    cfg = GAParams()
    rows, budget, improved_t = [], None, np.nan

    def reference(pop):
        return fit.parts_reference(pop).total

    runs, base = [], []
    for r in range(repeats):  # interleaved: compiled, then the NumPy reference, same seed
        runs.append(ALGORITHMS["improved"](fit, bounds, cfg, np.random.default_rng(r)))
        if r < 3:
            base.append(ALGORITHMS["improved"](reference, bounds, cfg, np.random.default_rng(r)))
    improved_t = float(np.median([x.wall_time_s for x in runs]))
    base_t = float(np.median([x.wall_time_s for x in base]))
    budget = int(np.median([x.evaluations for x in runs]))
    rows.append(
        _row(
            "improved: seconds per trial",
            improved_t,
            "s",
            "improved trial, NumPy reference fitness",
            base_t,
            improved_t / base_t,
            f"median best fitness {np.median([x.best_fitness for x in runs]):.1f}; "
            f"{budget} evaluations; {PAPER_TIME['improved']}",
        )
    )
    rows.append(_trial_profile(fit, bounds, cfg, improved_t))
    for name in ("esga", "sga"):
        res = [ALGORITHMS[name](fit, bounds, cfg, np.random.default_rng(r)) for r in range(repeats)]
        t = float(np.median([x.wall_time_s for x in res]))
        rows.append(
            _row(
                f"{name}: seconds per trial",
                t,
                "s",
                "improved trial",
                improved_t,
                t / improved_t,
                f"median best fitness {np.median([x.best_fitness for x in res]):.1f}; "
                f"{int(np.median([x.evaluations for x in res]))} evaluations; {PAPER_TIME[name]}",
            )
        )
    grad = [gradient(fit, bounds, GradientParams(), None) for _ in range(min(repeats, 3))]
    t = float(np.median([g.wall_time_s for g in grad]))
    f = grad[0].best_fitness
    close = f <= BEST_KNOWN_F * 1.001
    rows.append(
        _row(
            "gradient (default settings: 1 start to convergence): seconds per run",
            t,
            "s",
            "improved trial",
            improved_t,
            t / improved_t,
            f"best fitness {f:.3f}, {'within' if close else 'not within'} 0.1 % of "
            f"{BEST_KNOWN_F}; {grad[0].evaluations} evaluations",
        )
    )
    # the library's CMA-ES, as the cma reference runs it
    # one run: pycma's own bookkeeping, not the fitness, is most of its time
    cma_runs = [cma_es(fit, bounds, CMAParams(), np.random.default_rng(0), budget)]
    t = float(np.median([c.wall_time_s for c in cma_runs]))
    rows.append(
        _row(
            "cma-es: seconds per run (improved's budget)",
            t,
            "s",
            "improved trial",
            improved_t,
            t / improved_t,
            f"best fitness {cma_runs[0].best_fitness:.1f}; budget {budget} evaluations; 1 run; "
            f"{cma_runs[0].evaluations / t:.0f} evaluations/s",
        )
    )
    return rows


def run(repeats: int) -> pd.DataFrame:
    """Medians over ``repeats``; columns of :data:`benchmarks.COLUMNS`."""
    from benchmarks.optimize_workers import first_trial_rows as worker_rows
    from dualarm_cli.stages.plan import compute_plan

    q = compute_plan(PlanStageConfig()).waypoints.q_left
    tcfg = FitnessSettings()
    fit = make_fitness(q, tcfg)
    bounds = Bounds.uniform(50, 0.05, 1.0)
    rows = [
        *fitness_rows(fit, q[:, fit.moving], tcfg, repeats),
        *first_call_rows(),
        *trial_rows(fit, bounds, repeats),
        first_trial_row(repeats),
        *worker_rows(repeats),
        *scaling_rows(repeats),
    ]
    df = pd.DataFrame(rows)
    df.insert(0, "section", "optimize")
    return df
