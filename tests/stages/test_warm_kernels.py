"""What a trial pool loads before it forks (``stages.trials.warm_kernels``): on an empty
numba cache a forked helper compiles every kernel but the fitness, which this process
compiles meanwhile, and this process then loads the helper's work instead of compiling it."""

from __future__ import annotations

import os
import subprocess
import sys

import pytest

SCRIPT = """
from dualarm_cli.stages import trials
from dualarm_cli.trajectory import kernel_api

real = kernel_api.warm
def warm(gradient=False, fitness=True):  # the fitness's own compile left out: seconds
    if gradient or not fitness:
        real(gradient, fitness)
kernel_api.warm = warm
trials.warm_kernels()
from dualarm_cli.optimize import newton_kernel
from dualarm_cli.optimize.operators_kernel import tournament_compiled
from dualarm_cli.trajectory.kernel_gradient import _value_gradient_rows
for k in (_value_gradient_rows, tournament_compiled, newton_kernel.step, newton_kernel.take):
    print(sum(k.stats.cache_hits.values()), sum(k.stats.cache_misses.values()))
"""


@pytest.mark.heavy
def test_the_parent_loads_what_the_helper_compiled(tmp_path):
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba"), "DUALARM_KERNEL": "numba"}
    res = subprocess.run(
        [sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=600, env=env
    )
    assert res.returncode == 0, res.stderr
    # each kernel: one load from the disk cache here, no compile here
    assert res.stdout.split() == ["1", "0"] * 4, res.stdout


def test_an_interrupted_warm_up_stops_its_helper_at_once(monkeypatch):
    """Ctrl-C while the fitness compiles: the helper (here one that would take 60 s) is
    stopped, not waited for."""
    import time

    from dualarm_cli.stages import trials
    from dualarm_cli.trajectory import kernel_api

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    from dualarm_cli.runtime import jit

    monkeypatch.setenv("DUALARM_KERNEL", "numba")
    monkeypatch.setattr(jit, "on_disk", lambda kernel: False)  # as after an install
    monkeypatch.setattr(trials, "_warm_all_but_the_fitness", lambda: time.sleep(60))
    monkeypatch.setattr(kernel_api, "warm", interrupted)
    started = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        trials.warm_kernels()
    assert time.monotonic() - started < 10


def test_no_helper_once_the_kernels_are_on_disk(monkeypatch):
    """Every start after the first: the other kernels load in milliseconds, no fork."""
    from dualarm_cli.stages import trials

    monkeypatch.setenv("DUALARM_KERNEL", "numba")
    trials.warm_kernels()  # fills the cache if this process is the first
    monkeypatch.setattr(trials, "fork_context", lambda: pytest.fail("a helper was started"))
    trials.warm_kernels()
