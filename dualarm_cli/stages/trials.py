"""Running independent optimizer trials (paper §5.2) through one executor interface.

Every method, built-in or plugged in, is resolved by name through
:mod:`dualarm_cli.plugins.registry` and called through the optimizer protocol
(:mod:`dualarm_cli.optimize.protocol`); its result is then re-checked on dense sampling
and scaled onto the limits (:mod:`dualarm_cli.optimize.feasible`).

Each trial gets its own ``numpy.random.Generator`` from a ``SeedSequence`` spawned from
the config seed by trial index (the same index gets the same seed in every run, like the
paper's reuse of scheme 1 = improved in Tables 1–2), so results do not depend on how many
worker processes run them, nor in which order. Where they run is
:func:`dualarm_cli.runtime.parallel.open_executor` (inline, ``jobs`` local processes, or a Dask
cluster); any other executor can be passed in. With a
:class:`~dualarm_cli.runtime.cache.ResultCache`, a trial already done (same optimizer and fitness
config, waypoints and seed, and the same code: the modules the method's call reaches)
is loaded instead of run, and each finished trial is stored as soon as it comes back.
Trials run with one BLAS/OpenMP thread per process, in this process as in the workers,
so ``jobs`` trials at once use ``jobs`` cores.
"""

from __future__ import annotations

import dataclasses
import functools
import logging
from collections.abc import Callable, Iterator, Mapping, Sequence
from concurrent.futures import Executor
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

import numpy as np

from dualarm_cli import paper
from dualarm_cli.errors import DualarmError
from dualarm_cli.optimize import newton, operators
from dualarm_cli.optimize.feasible import FeasibleResult, make_feasible
from dualarm_cli.optimize.result import Bounds, OptimizerResult
from dualarm_cli.plugins import registry
from dualarm_cli.plugins.optimizer_call import call_optimizer
from dualarm_cli.runtime.cache import CacheKey, ResultCache, make_key
from dualarm_cli.runtime.kernel_switch import use_numba
from dualarm_cli.runtime.parallel import (
    InlineExecutor,
    check_scheduler,
    completed,
    fork_context,
    ignore_interrupts,
    one_blas_thread,
    open_executor,
)
from dualarm_cli.trajectory import kernel_api
from dualarm_cli.trajectory.fitness import FitnessParts, FitnessSettings, make_fitness

log = logging.getLogger(__name__)
CACHE_STAGE = "optimize.trial"
__all__ = ["InlineExecutor", "TrialOutcome", "TrialTask", "run_trial", "run_trials", "trial_key"]


@dataclass(frozen=True)
class TrialTask:
    """One trial to run: which method with which settings, on which waypoints and seed.

    Attributes:
        label, trial: Row of the table and test index (0-based).
        algorithm: Registry name or ``module:attribute`` of the optimizer.
        settings: The settings mapping handed to it (JSON values).
        fitness: Limits, weights and sampling of eq (9).
        waypoints: Master waypoints [rad], (n + 1, 7).
        seed: The trial's SeedSequence.
        interval_bounds_s: (lower, upper) of every interval [s].
        budget: Evaluation budget handed to the method.
    """

    label: str
    trial: int
    algorithm: str
    settings: Mapping[str, Any]
    fitness: FitnessSettings
    waypoints: np.ndarray
    seed: np.random.SeedSequence
    interval_bounds_s: tuple[float, float] = paper.INTERVAL_BOUNDS_S
    budget: int = 0


@dataclass(frozen=True)
class TrialOutcome:
    """A finished trial: the optimizer's result and the reported, feasible trajectory.

    Attributes:
        label, trial: Which row and test.
        result: As the optimizer returned it (``best_fitness`` may include penalties).
        feasible: The reported intervals after the time scaling onto the limits.
        parts: Eq (9) parts of the reported intervals.
    """

    label: str
    trial: int
    result: OptimizerResult
    feasible: FeasibleResult
    parts: FitnessParts


def trial_seeds(seed: int, trials: int) -> list[np.random.SeedSequence]:
    """SeedSequences of trials 0 … trials−1 spawned from the config seed."""
    return np.random.SeedSequence(seed).spawn(trials)


def run_trial(task: TrialTask) -> TrialOutcome:
    """Runs one trial (a top-level function, so worker processes can receive it)."""
    fitness = make_fitness(task.waypoints, task.fitness)
    lo, hi = task.interval_bounds_s
    bounds = Bounds.uniform(fitness.n_intervals, lo, hi)
    solve = registry.get_optimizer(task.algorithm)
    rng = np.random.default_rng(task.seed)
    result = call_optimizer(task.algorithm, solve, fitness, bounds, rng, task.budget, task.settings)
    feasible = make_feasible(fitness, result.best)
    return TrialOutcome(task.label, task.trial, result, feasible, fitness.parts(feasible.intervals))


def trial_key(task: TrialTask) -> CacheKey:
    """Cache key of a trial: method, settings, fitness, bounds, budget, waypoints, seed, and
    the code the call reaches (this module and the method's own module, followed through
    their imports); not its label."""
    method_module = registry.get_optimizer(task.algorithm).__module__
    return make_key(
        CACHE_STAGE,
        {
            "algorithm": task.algorithm,
            "settings": dict(task.settings),
            "fitness": dataclasses.asdict(task.fitness),
            "bounds": list(task.interval_bounds_s),
            "budget": task.budget,
            "waypoints": task.waypoints,
        },
        task.seed,
        (__name__, method_module),
    )


def run_trials(
    tasks: Sequence[TrialTask],
    jobs: int = 1,
    executor: Executor | None = None,
    progress: Callable[[], None] | None = None,
    cache: ResultCache | None = None,
    scheduler: str | None = None,
    meanwhile: Callable[[], object] | None = None,
) -> list[TrialOutcome]:
    """Runs the tasks not already in the cache; outcomes come back in task order.

    Args:
        tasks: The trials.
        jobs: Local worker processes when neither an executor nor a scheduler is given.
        executor: Any ``concurrent.futures.Executor``; it is not shut down here.
        progress: Called once per trial, loaded or finished.
        cache: Where finished trials are looked up and stored; ``None`` = no cache.
        scheduler: Address of a Dask scheduler (``tcp://HOST:PORT``) to run on.
        meanwhile: Called once in this process while the trials run (after they are
            submitted), e.g. a reference that needs no trial; also when none is to run.
    """
    if jobs < 1:
        raise DualarmError(f"jobs must be ≥ 1, got {jobs}")
    if scheduler:
        check_scheduler(scheduler)
    cache = cache or ResultCache(None)
    out: list[TrialOutcome | None] = [None] * len(tasks)
    keys = [trial_key(t) for t in tasks] if cache.enabled else []
    for i, key in enumerate(keys):
        hit = cache.load(key, TrialOutcome, functools.partial(outcome_problem, tasks[i]))
        if hit is not None:
            out[i] = dataclasses.replace(hit, label=tasks[i].label, trial=tasks[i].trial)
            if progress is not None:
                progress()
    # costliest first (an optimizer's ``relative_cost``, default 1): with the longest
    # trials started early the workers run out of work together
    todo = sorted(
        (i for i, o in enumerate(out) if o is None), key=lambda i: -relative_cost(tasks[i])
    )
    if cache.enabled:
        log.info("%d of %d trials loaded from %s", len(tasks) - len(todo), len(tasks), cache.root)
    if todo:
        # The limit matters for inline trials (jobs = 1), whose batched fitness runs here;
        # pool workers set their own (parallel.limit_worker_threads).
        with _executor(executor, jobs, scheduler) as ex, one_blas_thread():
            for j, outcome in completed(ex, _run, [tasks[i] for i in todo], meanwhile):
                i = todo[j]
                out[i] = outcome
                if cache.enabled:
                    cache.store(keys[i], outcome)
                if progress is not None:
                    progress()
    elif meanwhile is not None:
        meanwhile()
    return out  # type: ignore[return-value]


def outcome_problem(task: TrialTask, outcome: TrialOutcome) -> str | None:
    """Why a cached outcome does not fit its task (shapes, finite intervals), or ``None``.

    Args:
        task: The trial the outcome was stored for; ``waypoints`` (N + 1, 7).
        outcome: The outcome read from the cache.
    """
    n = len(task.waypoints) - 1
    for name, x in (("best", outcome.result.best), ("feasible", outcome.feasible.intervals)):
        if x.shape != (n,) or x.dtype.kind != "f" or not np.all(np.isfinite(x) & (x > 0)):
            return f"{name} intervals of shape {x.shape}; expected {n} finite intervals > 0 s"
    for name, x in outcome.parts._asdict().items():
        number = np.asarray(x) if isinstance(x, float | int | np.ndarray) else np.empty(0)
        if number.size != 1 or number.dtype.kind not in "fi" or not np.isfinite(number).all():
            return f"fitness part {name} is {x!r}; expected one finite number"
    return None


def relative_cost(task: TrialTask) -> float:
    """The method's ``relative_cost`` attribute (a plugin may set one), else 1."""
    cost = getattr(registry.get_optimizer(task.algorithm), "relative_cost", 1.0)
    return float(cost) if isinstance(cost, int | float) and cost > 0 else 1.0


def _run(task: TrialTask) -> TrialOutcome:
    """Looks ``run_trial`` up at call time (so it can be replaced in tests)."""
    return run_trial(task)


def warm_kernels() -> None:
    """Loads the compiled kernels a trial calls (fitness, gradient, tournament, the Newton
    pass's bookkeeping) in this process, from numba's disk cache, and makes their first
    calls.

    After an install the cache is empty and each kernel compiles, the fitness longest: a
    forked helper compiles the others meanwhile (each writes its own cache entries), and
    this process then loads them, or compiles what the helper could not. With the others
    on disk already (every later start) there is no helper: loading them takes
    milliseconds.
    """
    if not use_numba():
        return
    from dualarm_cli.runtime.jit import on_disk  # numba, from here on

    helper = None
    if not all(on_disk(k) for k in _all_but_the_fitness()):
        helper = fork_context().Process(target=_warm_helper, daemon=True)
        helper.start()
    try:
        kernel_api.warm()
    except BaseException:  # Ctrl-C (or a failure) here: no compile left running behind it
        if helper is not None:
            helper.kill()
        raise
    finally:
        if helper is not None:
            helper.join()
    _warm_all_but_the_fitness()


def _all_but_the_fitness() -> tuple:
    """The compiled kernels :func:`_warm_all_but_the_fitness` loads."""
    from dualarm_cli.optimize import newton_kernel
    from dualarm_cli.optimize.operators_kernel import tournament_compiled
    from dualarm_cli.trajectory.kernel_gradient import _value_gradient_rows

    return _value_gradient_rows, tournament_compiled, newton_kernel.step, newton_kernel.take


def _warm_all_but_the_fitness() -> None:
    kernel_api.warm(gradient=True, fitness=False)
    operators.warm()
    newton.warm()


def _warm_helper() -> None:
    ignore_interrupts()  # Ctrl-C is the parent's
    _warm_all_but_the_fitness()


@contextmanager
def _executor(executor: Executor | None, jobs: int, scheduler: str | None) -> Iterator[Executor]:
    if executor is not None:
        yield executor
        return
    if jobs > 1 and not scheduler:
        # local workers are forked from this process: loaded here once, the compiled
        # kernels are theirs from the start instead of each worker's first trial loading them
        warm_kernels()
    with open_executor(jobs, scheduler) as ex:
        yield ex
