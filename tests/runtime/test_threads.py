"""One BLAS thread per trial process: in pool workers and inline trials.

Each check first raises this process's BLAS limit above one, so a worker that merely
inherited this process's setting (fork) or an inline trial run without the limit would
report more than one thread and fail the test.
"""

from __future__ import annotations

import numpy as np
import pytest
from optimize_support import make_task
from threadpoolctl import threadpool_info, threadpool_limits

from dualarm_cli.runtime.parallel import open_executor
from dualarm_cli.stages import trials


def blas_threads(_: object = None) -> int:
    """The largest thread count of the BLAS libraries loaded in the calling process."""
    import scipy.linalg  # noqa: F401  (scipy ships its own OpenBLAS besides numpy's)

    counts = [i["num_threads"] for i in threadpool_info() if i["user_api"] == "blas"]
    assert counts, "no BLAS library found by threadpoolctl"
    return max(counts)


@pytest.fixture
def two_blas_threads():
    """This process at two BLAS threads for the test (skipped where BLAS caps it at one)."""
    with threadpool_limits(limits=2, user_api="blas"):
        if blas_threads() < 2:
            pytest.skip("BLAS runs one thread here whatever the limit (one core?)")
        yield


def test_each_pool_worker_reports_one_blas_thread(two_blas_threads):
    with open_executor(jobs=2) as pool:
        counts = list(pool.map(blas_threads, range(4)))
    assert counts == [1, 1, 1, 1]
    assert blas_threads() == 2  # the parent's own setting is left alone


def test_an_inline_trial_runs_under_one_blas_thread(two_blas_threads, monkeypatch):
    monkeypatch.setattr(trials, "run_trial", blas_threads)
    assert trials.run_trials([make_task(np.zeros((3, 7)))], jobs=1) == [1]
    assert blas_threads() == 2  # restored after the trials
