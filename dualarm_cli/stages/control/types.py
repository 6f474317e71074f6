"""What the ``control`` stage's modules share: the cases, the setup, the outcomes (§6).

Only types: :mod:`dualarm_cli.stages.control.run` computes them and
:mod:`dualarm_cli.stages.control.tables` reads them, neither importing the other.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd

from dualarm_cli.config.control import ControlStageConfig
from dualarm_cli.control.metrics import TrackingMetrics
from dualarm_cli.control.pd import PDGains
from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.robot.model import Arm
from dualarm_cli.sim.perturbations import SensorNoise
from dualarm_cli.sim.runner import SimSettings, SlotLog


class Case(NamedTuple):
    """One plant condition: ``nominal`` or a robustness case (``mismatch``: the name of a
    ``robustness.mismatch`` case, the plant differing from the controllers' model)."""

    name: str
    payload_kg: float = 0.0
    disturbance: bool = False
    noise: bool = False
    mismatch: str = ""


class RunOutcome(NamedTuple):
    """One simulated run and its metrics.

    Attributes:
        case, run: Case and run names. log: The (possibly partial) log.
        metrics: Tracking metrics over the logged steps.
        failure: ``""`` when completed, else the blow-up message.
        failure_kind, failure_time_s, failure_joint: Its kind, time [s] and joint (1-based).
        real_time_factor: Simulated over wall time.
    """

    case: str
    run: str
    log: SlotLog
    metrics: TrackingMetrics
    failure: str
    failure_kind: str
    failure_time_s: float
    failure_joint: int
    real_time_factor: float

    @property
    def completed(self) -> bool:
        return not self.failure


class ControlSetup(NamedTuple):
    """What every run shares: the Pinocchio arm, the grid, reference, bounds and PD gains."""

    cfg: ControlStageConfig
    arm: Arm
    settings: SimSettings
    reference: JointReference
    bounds: ErrorBounds
    pd_gains: PDGains
    noise: SensorNoise
    disturbance: np.ndarray


class ControlResult(NamedTuple):
    """What :func:`~dualarm_cli.stages.control.run.compute_control` computes.

    Attributes:
        setup: What every run shares (:class:`ControlSetup`): ``reference`` a
            :class:`~dualarm_cli.control.reference.JointReference` (``t`` [s] (n,),
            ``q`` [rad], ``dq`` [rad/s], ``ddq`` [rad/s²] (n, 7), row ``k`` the control
            step ``k``), ``bounds`` the barrier's error bounds, ``pd_gains`` the tuned PD's
            (``kp``, ``kd``: (7,) vectors).
        nominal: Every run by name (:class:`RunOutcome`), case ``nominal``.
        robustness: The robustness runs' other cases (disturbance, payloads, sensor noise),
            in order.
    """

    setup: ControlSetup
    nominal: dict[str, RunOutcome]
    robustness: list[RunOutcome]

    def tables(self) -> dict[str, pd.DataFrame]:
        """The stage's tables by file name, equal to the CSVs it writes (10 significant
        digits there): ``tracking``, ``tracking_per_joint``, ``robustness``, ``ablation``,
        ``stability``, ``gravity``, ``timeseries/<case>/<run>`` (docs/control.md)."""
        from dualarm_cli.stages.control.outputs import result_tables

        return result_tables(self)

    def figures(self) -> dict:
        """Figure 8, the error figure of every run and their companions as matplotlib
        figures by file name, nothing written (close them with ``plt.close``)."""
        from dualarm_cli.stages.control.outputs import result_figures

        return result_figures(self)
