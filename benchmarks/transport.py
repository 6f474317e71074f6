"""Benchmark of the transport stage: real-time factor of the whole lift.

For the proposed controller and PD on the default experiment (both arms as one 14-joint
slot, the default), and for the proposed controller with one slot per arm, the median over
``repeats`` of simulated time over wall time of the closed loop — controllers, checks,
logging and the box-state recorder in the loop; the reference, the replay of the box and
rendering excluded — against MuJoCo stepping the same prepared scene (welds engaged) for
the same number of steps with zero torque, each run paired with its own zero-torque run.
Also the time to build both arms' reference (the slave's IK at every control step).

The target (:mod:`benchmarks.targets`) is the share of MuJoCo's own rate on the same scene,
which carries from one machine to another (the paper's Gazebo ran at 0.92–0.97× real
time). ``blf_numpy_reference`` is the same
lift with the NumPy law and checks (``DUALARM_KERNEL=numpy``): the loop before the compiled
step, measured side by side.
"""

from __future__ import annotations

import os
import time
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd

from benchmarks import COLUMNS
from dualarm_cli import paper
from dualarm_cli.config.base import load_config
from dualarm_cli.config.transport import TransportStageConfig
from dualarm_cli.runtime.kernel_switch import ENV
from dualarm_cli.runtime.mujoco_import import mujoco
from dualarm_cli.stages.transport.run import prepare
from dualarm_cli.stages.transport.simulate import run_transport, scene_for

EXPERIMENT = Path("experiments/transport.yaml")


def _zero_torque_rtf(setup) -> float:
    cfg, ref = setup.cfg, setup.reference
    scene = scene_for(cfg, ref.q_left[0], ref.q_right[0])
    steps = setup.settings.n_steps * setup.settings.substeps
    started = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(scene.model, scene.data)
    return steps * scene.model.opt.timestep / (time.perf_counter() - started)


def _config(overrides: list[str]) -> TransportStageConfig:
    path = EXPERIMENT if EXPERIMENT.is_file() else Path(__file__).parents[1] / EXPERIMENT
    root = path.resolve().parents[1]
    cfg = load_config(TransportStageConfig, path, overrides)
    csv = cfg.motion.intervals_csv
    if csv is not None and not Path(csv).is_file() and (root / csv).is_file():
        cfg = load_config(
            TransportStageConfig, path, [*overrides, f"motion.intervals_csv={root / csv}"]
        )
    return cfg


def run(repeats: int) -> pd.DataFrame:
    """Rows of :data:`benchmarks.COLUMNS` for the transport section.

    Each measured run follows its own zero-torque run of the same scene, so a change of the
    machine's load shifts both sides of a pair alike; ``ratio`` is the median of the pairs'
    ratios, ``median`` and ``baseline_median`` the medians of each side.
    """
    cfg = _config([])
    started = time.perf_counter()
    setup = prepare(cfg)
    prepare_s = time.perf_counter() - started
    per_arm = prepare(_config(["simulation.stacked_arms=false"]))
    runs = {r.name: r for r in cfg.runs}
    duration, n = float(setup.reference.t[-1]), setup.settings.n_steps
    cases = (
        ("blf", setup, cfg.proposed_run),
        ("pd", setup, cfg.baseline_run or "pd"),
        ("blf_one_slot_per_arm", per_arm, cfg.proposed_run),
        ("blf_numpy_reference", setup, cfg.proposed_run),
    )
    run_transport(setup, runs[cfg.proposed_run])  # compiles (or loads) the kernels first
    # each run right after its own zero-torque run: the ratio of a pair sees the same load
    zero, rtf = [], {label: [] for label, _, _ in cases}
    ratio = {label: [] for label, _, _ in cases}
    for _ in range(repeats):
        for label, s, name in cases:
            z = _zero_torque_rtf(setup)
            with _backend("numpy" if label.endswith("numpy_reference") else "numba"):
                r = run_transport(s, runs[name]).real_time_factor
            zero.append(z)
            rtf[label].append(r)
            ratio[label].append(r / z)
    base = float(np.median(zero))
    gazebo = "-".join(f"{x:g}" for x in paper.GAZEBO_REAL_TIME_FACTOR) + "x"
    rows = []
    for label, _, _ in cases:
        med, pair = float(np.median(rtf[label])), float(np.median(ratio[label]))
        rows.append(
            {
                "section": "transport",
                "benchmark": f"rtf_lift_{duration:.1f}s_{label}",
                "median": med,
                "unit": "x real time",
                "baseline": "mujoco_zero_torque",
                "baseline_median": base,
                "ratio": pair,
                "note": f"{n} control steps at {cfg.simulation.control_rate_hz:g} Hz, both arms, "
                f"logging and state recorder in the loop, 1 core, rendering excluded; "
                f"paper (Gazebo) {gazebo}",
            }
        )
    rows.append(
        {
            "section": "transport",
            "benchmark": "reference_both_arms",
            "median": prepare_s,
            "unit": "s",
            "baseline": "",
            "baseline_median": np.nan,
            "ratio": np.nan,
            "note": f"plan + slave IK and exact twist map at all {n} control steps (once)",
        }
    )
    return pd.DataFrame(rows, columns=COLUMNS)


@contextmanager
def _backend(name: str):
    """``DUALARM_KERNEL`` set to ``name`` inside the block (read when a run starts)."""
    old = os.environ.get(ENV)
    os.environ[ENV] = name
    try:
        yield
    finally:
        if old is None:
            os.environ.pop(ENV, None)
        else:
            os.environ[ENV] = old
