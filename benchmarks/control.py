"""Benchmark of the control stage: real-time factor of the 20 s single-arm run.

For each controller of the default experiment, the median over ``repeats`` of simulated
time over wall time of the nominal run (controller in the loop, every check on), against
the baseline of MuJoCo stepping the same model for the same number of steps with zero
torque (one such run beside each run of a controller), and the median cost of one
controller call outside the loop (for the proposed law also with its NumPy reference,
``DUALARM_KERNEL=numpy``).
"""

from __future__ import annotations

import os
import time
from pathlib import Path

import numpy as np
import pandas as pd

from benchmarks import COLUMNS
from dualarm_cli.config.base import load_config
from dualarm_cli.config.control import ControlStageConfig
from dualarm_cli.runtime.kernel_switch import ENV
from dualarm_cli.runtime.mujoco_import import mujoco
from dualarm_cli.sim import build_model
from dualarm_cli.stages.control.run import Case, build_controller, prepare, run_case

EXPERIMENT = Path("experiments/control.yaml")
RUNS = ("pd", "blf", "computed_torque")


def _zero_torque_rtf(cfg: ControlStageConfig, n: int) -> float:
    model = build_model(cfg.robot.model_file, (), cfg.simulation.timestep_s)
    data = mujoco.MjData(model)
    started = time.perf_counter()
    for _ in range(n * cfg.simulation.substeps):
        mujoco.mj_step(model, data)
    return n * cfg.simulation.substeps * cfg.simulation.timestep_s / (time.perf_counter() - started)


def _step_cost_us(setup, run, calls: int = 5000, backend: str = "numba") -> float:
    old = os.environ.get(ENV)
    os.environ[ENV] = backend  # read by the controller's start()
    try:
        ctrl = build_controller(setup, run)
        ctrl.start(setup.reference, setup.bounds, setup.settings.control_dt_s)
    finally:
        if old is None:
            os.environ.pop(ENV, None)
        else:
            os.environ[ENV] = old
    q, dq = setup.reference.q[0] + 0.01, setup.reference.dq[0].copy()
    started = time.perf_counter()
    for k in range(calls):
        ctrl.torque(k, q, dq)
    return (time.perf_counter() - started) / calls * 1e6


def run(repeats: int) -> pd.DataFrame:
    """Rows of :data:`benchmarks.COLUMNS` for the control section."""
    path = EXPERIMENT if EXPERIMENT.is_file() else Path(__file__).parents[1] / EXPERIMENT
    cfg = load_config(ControlStageConfig, path)
    setup = prepare(cfg)
    runs = {r.name: r for r in cfg.runs}
    n = setup.settings.n_steps
    rows = []
    for name in RUNS:
        # each run paired with a zero-torque run beside it, so that a drift of the
        # machine's speed (a shared host's neighbours) hits both
        rtfs, bases = [], []
        for _ in range(repeats):
            bases.append(_zero_torque_rtf(cfg, n))
            rtfs.append(run_case(setup, runs[name], Case("nominal")).real_time_factor)
        rtf, base = float(np.median(rtfs)), float(np.median(bases))
        rows.append(
            {
                "section": "control",
                "benchmark": f"rtf_{cfg.simulation.duration_s:g}s_{name}",
                "median": rtf,
                "unit": "x real time",
                "baseline": "mujoco_zero_torque",
                "baseline_median": base,
                "ratio": rtf / base,
                "note": f"{n} control steps at {cfg.simulation.control_rate_hz:g} Hz, 1 core",
            }
        )
        cost = float(np.median([_step_cost_us(setup, runs[name]) for _ in range(repeats)]))
        rows.append(
            {
                "section": "control",
                "benchmark": f"step_cost_{name}",
                "median": cost,
                "unit": "us/call",
                "baseline": "mj_step",
                "baseline_median": 1e6 * cfg.simulation.timestep_s / base,
                "ratio": cost * base * 1e-6 / cfg.simulation.timestep_s,
                "note": "controller call outside the loop",
            }
        )
        if name == "blf":  # the NumPy reference of the compiled law, beside it
            ref = float(
                np.median(
                    [_step_cost_us(setup, runs[name], backend="numpy") for _ in range(repeats)]
                )
            )
            rows.append(
                {
                    "section": "control",
                    "benchmark": "step_cost_blf_numpy_reference",
                    "median": ref,
                    "unit": "us/call",
                    "baseline": "step_cost_blf",
                    "baseline_median": cost,
                    "ratio": ref / cost,
                    "note": "DUALARM_KERNEL=numpy: the law's ~25 ufunc calls per step",
                }
            )
    return pd.DataFrame(rows, columns=COLUMNS)
