"""Benchmark of the transport stage: real-time factor of the whole lift (issue 5).

For the proposed controller and PD on the default experiment (both arms as one 14-joint
slot, the default), and for the proposed controller with one slot per arm, the median over
``repeats`` of simulated time over wall time of the closed loop — controllers, checks,
logging and the box-state recorder in the loop; the reference, the replay of the box and
rendering excluded — against MuJoCo stepping the same prepared scene (welds engaged) for
the same number of steps with zero torque. Also the time to build both arms' reference
(the slave's IK at every control step). The issue's target: ≥ 20× on one core (the
paper's Gazebo ran at 0.92–0.97×).
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np
import pandas as pd

from dualarm_cli import paper
from dualarm_cli._mujoco import mujoco
from dualarm_cli.bench import COLUMNS
from dualarm_cli.config.base import load_config
from dualarm_cli.config.transport import TransportStageConfig
from dualarm_cli.pipeline.transport import prepare
from dualarm_cli.pipeline.transport_run import run_transport, scene_for

EXPERIMENT = Path("experiments/transport.yaml")
TARGET = 20.0


def _zero_torque_rtf(setup) -> float:
    cfg, ref = setup.cfg, setup.reference
    scene = scene_for(cfg, ref.q_left[0], ref.q_right[0])
    steps = setup.settings.n_steps * setup.settings.substeps
    started = time.perf_counter()
    for _ in range(steps):
        mujoco.mj_step(scene.model, scene.data)
    return steps * scene.model.opt.timestep / (time.perf_counter() - started)


def _config(overrides: list[str]) -> TransportStageConfig:
    path = EXPERIMENT if EXPERIMENT.is_file() else Path(__file__).parents[2] / EXPERIMENT
    root = path.resolve().parents[1]
    cfg = load_config(TransportStageConfig, path, overrides)
    csv = cfg.motion.intervals_csv
    if csv is not None and not Path(csv).is_file() and (root / csv).is_file():
        cfg = load_config(
            TransportStageConfig, path, [*overrides, f"motion.intervals_csv={root / csv}"]
        )
    return cfg


def run(repeats: int) -> pd.DataFrame:
    """Rows of :data:`dualarm_cli.bench.COLUMNS` for the transport section."""
    cfg = _config([])
    started = time.perf_counter()
    setup = prepare(cfg)
    prepare_s = time.perf_counter() - started
    per_arm = prepare(_config(["simulation.stacked_arms=false"]))
    runs = {r.name: r for r in cfg.runs}
    duration, n = float(setup.reference.t[-1]), setup.settings.n_steps
    base = float(np.median([_zero_torque_rtf(setup) for _ in range(repeats)]))
    gazebo = "-".join(f"{x:g}" for x in paper.GAZEBO_REAL_TIME_FACTOR) + "x"
    rows = []
    for label, s, name in (
        ("blf", setup, cfg.proposed_run),
        ("pd", setup, cfg.baseline_run or "pd"),
        ("blf_one_slot_per_arm", per_arm, cfg.proposed_run),
    ):
        rtf = float(
            np.median([run_transport(s, runs[name]).real_time_factor for _ in range(repeats)])
        )
        rows.append(
            {
                "section": "transport",
                "benchmark": f"rtf_lift_{duration:.1f}s_{label}",
                "median": rtf,
                "unit": "x real time",
                "baseline": "mujoco_zero_torque",
                "baseline_median": base,
                "ratio": rtf / base,
                "note": f"target >= {TARGET:g}x ({'met' if rtf >= TARGET else 'NOT met'}); "
                f"{n} control steps at {cfg.simulation.control_rate_hz:g} Hz, both arms, "
                f"1 core, rendering excluded; paper (Gazebo) {gazebo}",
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
