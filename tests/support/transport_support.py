"""The shortened lift of the transport tests, run once per session in a fresh interpreter.

``dualarm transport`` with both required laws (the proposed law and PD) is the expensive
run that the figure, box and default-backend tests all read. It runs as a user runs it: a
new ``python -m dualarm_cli.cli`` with ``MUJOCO_GL`` removed and no display, so the same
run also shows that the package picks a headless backend by itself (test_render.py). The
consumers are in the ``short_lift`` xdist group, so one worker runs it (make test uses
``--dist loadgroup``).
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path
from typing import NamedTuple

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXPERIMENT = str(ROOT / "experiments/transport.yaml")
#: Table 2's best intervals, a frozen copy of results/optimize/table2/best_intervals.csv.
INTERVALS = str(ROOT / "tests/data/best_intervals.csv")
#: One run of a very short lift (the master path 6.7× faster than optimized, short holds,
#: no rendering): what the library and installed-wheel tests lift.
TINY_LIFT = [
    "motion.time_scale=0.15",
    "motion.hold_before_s=0.5",
    "motion.hold_after_s=0.2",
    "box.settle_s=0.2",
    "box.load_ramp_start_s=0.1",
    "box.load_ramp_s=0.3",
    "render.enabled=false",
    "baseline_run=null",
    "runs=[{name: blf, controller: blf}]",
]
#: A shortened lift: 1 s hold (the box share taken up from 0.1 to 0.7 s), the full 0.3 m
#: master path 2.5× faster than optimized (≈ 4.8 s), 1 s hold.
SHORT = [
    f"motion.intervals_csv={INTERVALS}",
    "motion.time_scale=0.4",
    "motion.hold_before_s=1.0",
    "motion.hold_after_s=1.0",
    "box.settle_s=0.2",
    "box.load_ramp_start_s=0.1",
    "box.load_ramp_s=0.6",
    "render.strip_frames=4",
    "render.strip_width=240",
    "render.strip_height=180",
    "render.gif_width=160",
    "render.gif_height=120",
    "render.gif_speedup=5",
]
TWO_RUNS = ["runs=[{name: blf, controller: blf}, {name: pd, controller: pd}]"]
#: Marks the tests that read :func:`short_lift`.
SHORT_LIFT_GROUP = pytest.mark.xdist_group("short_lift")


def sets(items: list[str]) -> list[str]:
    """``--set`` before each override."""
    return [arg for item in items for arg in ("--set", item)]


class Lift(NamedTuple):
    """A finished ``dualarm transport`` process and its run folder."""

    process: subprocess.CompletedProcess
    out: Path


@pytest.fixture(scope="session")
def short_lift(tmp_path_factory) -> Lift:
    """The short lift, proposed law and PD, rendered with MUJOCO_GL unset and no display."""
    out = tmp_path_factory.mktemp("tp") / "transport"
    env = {
        k: v for k, v in os.environ.items() if k not in ("MUJOCO_GL", "DISPLAY", "WAYLAND_DISPLAY")
    }
    env["DUALARM_CACHE"] = "off"
    args = [sys.executable, "-m", "dualarm_cli.cli", "transport", "--config", EXPERIMENT]
    args += ["--out", str(out), "--quiet", *sets(SHORT), *sets(TWO_RUNS)]
    res = subprocess.run(
        args, capture_output=True, text=True, env=env, check=False, timeout=900, cwd=ROOT
    )
    return Lift(res, out)
