"""Trials through the Executor interface: independent of jobs and of the executor."""

from __future__ import annotations

from concurrent.futures import ThreadPoolExecutor

import numpy as np
from optimize_support import make_task

from dualarm_cli.stages.trials import InlineExecutor, run_trials, trial_seeds

pytest_plugins = ["optimize_support"]


def tasks(waypoints):
    seeds = trial_seeds(5, 2)
    return [
        make_task(waypoints, a, a, t, seeds[t], generations=4)
        for a in ("esga", "improved")
        for t in range(2)
    ]


def test_jobs_do_not_change_results(waypoints):
    one = run_trials(tasks(waypoints), jobs=1)
    two = run_trials(tasks(waypoints), jobs=2)
    threads = run_trials(tasks(waypoints), executor=ThreadPoolExecutor(2))
    for a, b, c in zip(one, two, threads, strict=True):
        assert a.label == b.label and a.trial == b.trial
        assert np.array_equal(a.result.best, b.result.best)
        assert np.array_equal(a.result.history_mean, c.result.history_mean)


def test_seeds_differ_by_trial_and_repeat():
    a, b = trial_seeds(0, 2), trial_seeds(0, 2)
    assert a[0].generate_state(2).tolist() == b[0].generate_state(2).tolist()
    assert a[0].generate_state(2).tolist() != a[1].generate_state(2).tolist()


def test_inline_executor_passes_exceptions():
    fut = InlineExecutor().submit(lambda: 1 / 0)
    assert isinstance(fut.exception(), ZeroDivisionError)


class RecordingExecutor(ThreadPoolExecutor):
    """One thread; records the order in which trials are submitted."""

    def __init__(self):
        super().__init__(1)
        self.order = []

    def submit(self, fn, task, *args, **kwargs):
        self.order.append(task.algorithm)
        return super().submit(fn, task, *args, **kwargs)


def test_costly_methods_start_first_and_results_keep_task_order(waypoints, monkeypatch):
    from dualarm_cli.optimize import builtins

    monkeypatch.setattr(builtins.esga, "relative_cost", 3.0, raising=False)
    ex = RecordingExecutor()
    got = run_trials(tasks(waypoints), executor=ex)
    assert ex.order == ["esga", "esga", "improved", "improved"]
    ex.order.clear()
    ts = tasks(waypoints)[::-1]  # improved first in the task list, esga still submitted first
    got = run_trials(ts, executor=ex)
    assert ex.order == ["esga", "esga", "improved", "improved"]
    assert [(o.label, o.trial) for o in got] == [(t.label, t.trial) for t in ts]
    ex.shutdown()


def test_meanwhile_runs_once_after_every_trial_is_submitted(waypoints):
    ex = RecordingExecutor()
    seen = []
    out = run_trials(tasks(waypoints), executor=ex, meanwhile=lambda: seen.append(len(ex.order)))
    assert seen == [4] and len(out) == 4
    inline = []
    run_trials(tasks(waypoints)[:1], jobs=1, meanwhile=lambda: inline.append(1))
    assert inline == [1]
    nothing = []
    run_trials([], jobs=2, meanwhile=lambda: nothing.append(1))  # no trial to run
    assert nothing == [1]
