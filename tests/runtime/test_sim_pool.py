"""Items of a stage in worker processes: the same results, in item order, errors kept."""

from __future__ import annotations

import os
import time

import numpy as np
import pytest

from dualarm_cli.errors import DualarmError
from dualarm_cli.runtime.pool import JOBS_ENV, default_jobs, map_shared, result, shared_pool


def _scaled(shared: np.ndarray, item: int) -> tuple[int, int, np.ndarray]:
    time.sleep(0.02 * (6 - item))  # the later items finish first
    return item, os.getpid(), shared * item


class _TwoFieldsError(Exception):
    """A plug-in's own error that pickle cannot carry back: its init takes two arguments
    and it holds a callable (the two-argument init alone was seen to round-trip in some
    full-suite runs, so the callable makes the case certain)."""

    def __init__(self, spec: str, detail: str) -> None:
        super().__init__(f"{spec}: {detail}")
        self.hook = lambda: None


def _fails(shared, item: int):
    if item == 2:
        raise _TwoFieldsError("mypkg:ctrl", "torque() returned shape (3,)")
    if item == 3:
        raise ValueError(f"bad item {item}")
    return item


def test_items_in_workers_give_the_serial_results_in_item_order():
    shared = np.arange(5.0)
    seen = []
    serial = map_shared(_scaled, shared, list(range(6)), jobs=1)
    parallel = map_shared(_scaled, shared, list(range(6)), 2, lambda i, r: seen.append(i))
    assert [r[0] for r in parallel] == list(range(6)) and sorted(seen) == list(range(6))
    for (_, _, a), (_, _, b) in zip(serial, parallel, strict=True):
        assert a.tobytes() == b.tobytes()
    assert {r[1] for r in serial} == {os.getpid()}
    assert os.getpid() not in {r[1] for r in parallel}  # really elsewhere


_ERRORS_SCRIPT = """
import sys
sys.path.insert(0, sys.argv[1])
import pytest
from dualarm_cli.errors import DualarmError
from dualarm_cli.runtime.pool import map_shared
from test_sim_pool import _TwoFieldsError, _fails
with pytest.raises(DualarmError, match=r"mypkg:ctrl: torque\\(\\) returned shape \\(3,\\)"):
    map_shared(_fails, None, [0, 1, 2], jobs=2)
with pytest.raises(ValueError, match="bad item 3"):
    map_shared(_fails, None, [3, 4], jobs=2)
with pytest.raises(_TwoFieldsError):  # in this process the error keeps its type
    map_shared(_fails, None, [2], jobs=1)
print("errors ok")
"""


def test_a_worker_error_comes_back_with_its_message():
    """In a fresh interpreter, as the CLI forks its workers: a pytest-xdist worker runs
    threads of its own, and a fork of a threaded process may die before it answers."""
    import subprocess
    import sys
    from pathlib import Path

    out = subprocess.run(
        [sys.executable, "-c", _ERRORS_SCRIPT, str(Path(__file__).parent)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0 and "errors ok" in out.stdout, out.stderr[-2000:]


def test_submitted_items_run_inline_or_in_workers():
    shared = np.ones(3)
    for jobs in (1, 2):
        with shared_pool(shared, jobs) as pool:
            futures = [pool.submit(_scaled, k) for k in range(3)]
            values = [result(f)[2] for f in futures]
        assert pool.inline == (jobs == 1)
        assert [v.tolist() for v in values] == [[k, k, k] for k in range(3)]


def test_jobs_come_from_the_environment_or_the_cores(monkeypatch):
    monkeypatch.setenv(JOBS_ENV, "3")
    assert default_jobs() == 3
    monkeypatch.delenv(JOBS_ENV)
    assert default_jobs() == len(os.sched_getaffinity(0))
    for bad in ("0", "two", "-1"):
        monkeypatch.setenv(JOBS_ENV, bad)
        with pytest.raises(DualarmError, match=JOBS_ENV):
            default_jobs()
