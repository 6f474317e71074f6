"""Independent runs of a stage in worker processes that share the stage's set-up (paper §6).

The control stage's runs (every controller, then every robustness case) and the
transport stage's lifts are independent: each is a pure function of the stage's shared
set-up (reference, bounds, noise, models) and of its own item (run and case). So are
their outputs (each figure from its arrays, each rendered frame from its state).
:func:`map_shared` computes ``fn(shared, item)`` for every item, in this process
(``jobs = 1``), in ``jobs`` worker processes, or on the workers of a Dask cluster
(``scheduler``), and returns the results in item order; a local worker gets ``shared``
once, when it starts (inherited through ``fork`` where the platform has it, else pickled
once per worker), a Dask worker once per cluster (scattered with ``broadcast=True``), and
each item then costs only its own arguments.

Results do not depend on ``jobs``: every item carries or derives all it needs (the noise
of the robustness cases is drawn once into ``shared``), and MuJoCo, Pinocchio and the
compiled kernels give the same bits in any process. Each worker runs with one
BLAS/OpenMP thread (:func:`dualarm_cli.runtime.parallel.limit_worker_threads`).
"""

from __future__ import annotations

import logging
import os
import pickle
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from typing import Any, TypeVar

from dualarm_cli.errors import DualarmError
from dualarm_cli.runtime.parallel import (
    InlineExecutor,
    WorkerLostError,
    check_scheduler,
    completed,
    connect_scheduler,
    fork_context,
    ignore_interrupts,
    limit_worker_threads,
    stop_workers,
)

log = logging.getLogger(__name__)
S = TypeVar("S")
T = TypeVar("T")
R = TypeVar("R")

#: Environment variable with the number of worker processes of the simulation stages.
JOBS_ENV = "DUALARM_SIM_JOBS"

_shared: Any = None  # a worker's copy of the shared set-up (set by _start_worker)


def default_jobs() -> int:
    """``$DUALARM_SIM_JOBS``, else the cores this process may use.

    Raises:
        DualarmError: The variable is set but not an integer ≥ 1.
    """
    value = os.environ.get(JOBS_ENV, "").strip()
    if value:
        try:
            jobs = int(value)
        except ValueError:
            jobs = 0
        if jobs < 1:
            raise DualarmError(f"{JOBS_ENV}={value!r}: expected a whole number of processes ≥ 1")
        return jobs
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # no affinity on this platform
        return max(1, os.cpu_count() or 1)


def _start_worker(shared: Any) -> None:
    global _shared
    ignore_interrupts()
    limit_worker_threads()
    _shared = shared


def _call(task: tuple[Callable[[Any, Any], Any], Any]) -> Any:
    """Runs one item in a worker; a failure that cannot be pickled back is re-raised as a
    :class:`DualarmError` with the same message (the CLI prints either as one line)."""
    fn, item = task
    try:
        return fn(_shared, item)
    except Exception as exc:
        try:
            pickle.loads(pickle.dumps(exc))
        except Exception:
            raise DualarmError(str(exc)) from None
        raise


def _call_with(task: tuple[Callable[[Any, Any], Any], Any, Any]) -> Any:
    """Runs one item on a Dask worker, ``shared`` handed in with it (a scattered future
    the scheduler resolves to the worker's copy)."""
    fn, shared, item = task
    return fn(shared, item)


class SharedPool:
    """Where the items of one stage run: ``submit(fn, item)`` gives a future of
    ``fn(shared, item)``, computed at once in this process when ``jobs == 1``."""

    def __init__(self, executor: Executor, shared: Any) -> None:
        self.executor, self.shared = executor, shared
        self.inline = isinstance(executor, InlineExecutor)

    def submit(self, fn: Callable[[Any, T], R], item: T) -> Future:
        if self.inline:
            return self.executor.submit(fn, self.shared, item)
        return self.executor.submit(_call, (fn, item))


@contextmanager
def shared_pool(shared: Any, jobs: int) -> Iterator[SharedPool]:
    """A :class:`SharedPool` of ``jobs`` workers each holding ``shared`` (inline for 1).

    On an interruption, queued items are dropped and running ones not waited for.
    """
    if jobs < 1:
        raise DualarmError(f"jobs must be ≥ 1, got {jobs}")
    if jobs == 1:
        yield SharedPool(InlineExecutor(), shared)
        return
    executor = ProcessPoolExecutor(
        max_workers=jobs, mp_context=fork_context(), initializer=_start_worker, initargs=(shared,)
    )
    clean = False
    try:
        yield SharedPool(executor, shared)
        clean = True
    finally:
        stop_workers(executor, clean)


def result(future: Future) -> Any:
    """``future.result()``, a dead worker named as :class:`WorkerLostError`."""
    try:
        return future.result()
    except BrokenProcessPool as exc:
        raise WorkerLostError(str(exc) or "a worker process died") from None


def map_shared(
    fn: Callable[[S, T], R],
    shared: S,
    items: Sequence[T],
    jobs: int = 1,
    on_result: Callable[[int, R], None] | None = None,
    scheduler: str | None = None,
) -> list[R]:
    """``[fn(shared, item) for item in items]``, in ``jobs`` processes or on a Dask cluster.

    Args:
        fn: A module-level function (workers receive it by reference).
        shared: What every item needs; passed to each worker once.
        items: The independent items (picklable when ``jobs > 1``).
        jobs: Worker processes; 1 (or a single item) runs here, in item order.
        on_result: Called as ``on_result(index, result)`` in this process as each item
            finishes (in completion order), e.g. to store it in a cache.
        scheduler: Address of a Dask scheduler (``tcp://HOST:PORT``); ``jobs`` is then
            ignored and the items run on its workers, which must import ``fn``'s module.

    Returns:
        The results in item order.

    Raises:
        DualarmError: A malformed address or no Dask scheduler answering there.
    """
    out: list[Any] = [None] * len(items)
    if scheduler and items:
        for i, value in _on_cluster(fn, shared, items, check_scheduler(scheduler)):
            out[i] = value
            if on_result is not None:
                on_result(i, value)
        return out
    jobs = max(1, min(jobs, len(items)))
    with shared_pool(shared, jobs) as pool:
        if pool.inline:  # one at a time, so an interruption keeps every finished item
            for i, item in enumerate(items):
                out[i] = fn(shared, item)
                if on_result is not None:
                    on_result(i, out[i])
            return out
        for i, value in completed(pool.executor, _call, [(fn, item) for item in items]):
            out[i] = value
            if on_result is not None:
                on_result(i, value)
    return out


def _on_cluster(
    fn: Callable[[Any, Any], Any], shared: Any, items: Sequence[Any], scheduler: str
) -> Iterator[tuple[int, Any]]:
    """``(index, fn(shared, item))`` from the Dask cluster at ``scheduler``, as each finishes."""
    client = connect_scheduler(scheduler)
    log.info("running %d items on the Dask cluster at %s", len(items), scheduler)
    try:
        # the set-up once per worker, not once per item (it holds the sampled reference)
        [remote] = client.scatter([shared], broadcast=True, hash=False)
        executor = client.get_executor(pure=False)
        yield from completed(executor, _call_with, [(fn, remote, item) for item in items])
    finally:
        client.close()
