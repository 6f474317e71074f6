"""The bench's targets table and its load gate (benchmarks/targets.py, benchmarks/load.py)."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

from benchmarks.load import LoadMonitor, _descendants
from benchmarks.targets import TARGETS, Target, with_targets


def _table(rows):
    return pd.DataFrame(rows, columns=["benchmark", "median", "ratio"])


def test_targets_mark_met_missed_and_blank():
    t = with_targets(
        _table(
            [
                ("improved: seconds per trial", 0.25, 0.1),
                ("dualarm optimize --scheme 2 (cold, 2 jobs)", 2.5, 9.0),
                ("rtf_20s_blf", 40.0, 0.45),
                ("rtf_lift_16.9s_blf_numpy_reference", 5.0, 0.1),
                ("something without a target", 1.0, np.nan),
            ]
        )
    )
    assert list(t["met"]) == ["met", "missed", "missed", "", ""]
    assert t["target"].iloc[0] == "≤ 0.3 s"
    assert t["target"].iloc[2] == "≥ 0.7 of the baseline"


def test_a_target_on_a_missing_value_is_blank():
    t = with_targets(_table([("rtf_20s_pd", 30.0, np.nan)]))
    assert t["met"].iloc[0] == "" and t["target"].iloc[0] != ""


def test_every_target_names_a_row_the_sections_write():
    """A renamed benchmark would silently lose its target: the names are checked against
    the sections' sources."""
    from pathlib import Path

    sources = "".join(p.read_text() for p in Path("benchmarks").glob("*.py"))
    for t in TARGETS:
        stem = t.benchmark.rstrip("*")
        assert stem in sources, t.benchmark


def test_prefix_target():
    assert Target("rtf_*", "ratio", ">=", 0.7).matches("rtf_lift_3s_pd")
    assert not Target("rtf_*", "ratio", ">=", 0.7).matches("step_cost_pd")


def test_descendants_follow_the_tree():
    procs = {1: (0, 0), 10: (1, 5), 11: (10, 5), 12: (11, 1), 20: (1, 3)}
    assert _descendants(10, procs) == {10, 11, 12}


def test_gate_counts_foreign_cpu_and_not_our_own(monkeypatch):
    """Two synthetic /proc readings 1 s apart: our child used a whole core, a stranger
    0.8 of one, a process born in between 0.3; only the stranger and the newborn count."""
    import os

    import benchmarks.load as load

    me, tick = os.getpid(), os.sysconf("SC_CLK_TCK")
    readings = iter(
        [
            {me: (1, 100), 90001: (me, 50), 90002: (1, 40)},
            {
                me: (1, 100 + tick),
                90001: (me, 50 + tick),
                90002: (1, 40 + 0.8 * tick),
                90003: (1, 0.3 * tick),
            },
        ]
    )
    clock = iter([100.0, 101.0])
    monkeypatch.setattr(load, "_proc_times", lambda: next(readings))
    monkeypatch.setattr(load.time, "monotonic", lambda: next(clock))
    mon = LoadMonitor.__new__(LoadMonitor)
    mon.samples, mon.section, mon._tick, mon._t0, mon._last = [], "x", tick, 100.0, None
    assert mon.sample() is None
    s = mon.sample()
    assert s.other_cores == pytest.approx(1.1)
    assert mon.busy(cores=2) and not mon.busy(cores=4)


def test_our_own_children_are_in_our_tree():
    from benchmarks.load import _proc_times

    child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(2)"])
    try:
        import os

        assert child.pid in _descendants(os.getpid(), _proc_times())
    finally:
        child.kill()
        child.wait()
