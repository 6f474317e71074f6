"""What the ``control`` stage's modules share: the cases, the setup, the outcomes (§6).

Only types: :mod:`dualarm_cli.stages.control.run` computes them and
:mod:`dualarm_cli.stages.control.tables` reads them, neither importing the other.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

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
    """Every nominal run by name, then the robustness runs in order."""

    setup: ControlSetup
    nominal: dict[str, RunOutcome]
    robustness: list[RunOutcome]
