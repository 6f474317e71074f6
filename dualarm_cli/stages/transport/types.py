"""What the ``transport`` stage's modules share: timing, setup, per-run outcomes (§6).

Only types: :mod:`dualarm_cli.stages.transport.run` and
:mod:`dualarm_cli.stages.transport.simulate` compute them,
:mod:`dualarm_cli.stages.transport.tables` reads them, none importing another for them.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import pandas as pd

from dualarm_cli.config.transport import TransportRunConfig, TransportStageConfig
from dualarm_cli.control.load_estimate import LoadEstimate
from dualarm_cli.control.pd import PDGains
from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.planning.timeline import DualReference
from dualarm_cli.robot.dual import DualArm
from dualarm_cli.sim.box_trace import BoxTrace, RecordedStates
from dualarm_cli.sim.runner import SimSettings


class MasterTiming(NamedTuple):
    """The master's knots in time and where they came from.

    Attributes:
        intervals_s: The N intervals after ``motion.time_scale`` [s] (N,).
        source: ``file <path>``, ``optimized on the spot …`` or ``master_csv <path>``.
        fitness: Eq (9) of the intervals before scaling. peak_velocity_rad_s,
        peak_acceleration_rad_s2: The master's peaks after scaling (check sampling).
        waypoints: The master joints at the knots [rad] (N + 1, 7): the eq (30) plan, or
            the samples of ``motion.master_csv``.
        warnings: Limit violations let through by ``motion.allow_limit_violations``.
    """

    intervals_s: np.ndarray
    source: str
    fitness: float
    peak_velocity_rad_s: float
    peak_acceleration_rad_s2: float
    waypoints: np.ndarray
    warnings: tuple[str, ...] = ()


class TransportSetup(NamedTuple):
    """What every run shares: the arms, the reference of both, bounds and timing.

    Attributes:
        cfg: The config. dual: Both Pinocchio arms. timing: The master's intervals.
        reference: Both arms' desired motion on the control grid.
        joint_ref, bounds: Per side, the reference and the error bounds of eq (14).
        settings: Steps and control period of the runner.
    """

    cfg: TransportStageConfig
    dual: DualArm
    timing: MasterTiming
    reference: DualReference
    joint_ref: dict[str, JointReference]
    bounds: dict[str, ErrorBounds]
    settings: SimSettings


class ArmLog(NamedTuple):
    """One arm's part of a run, one row per control step (true state before the torque).

    Attributes:
        q, dq: Joints [rad], [rad/s] (n, 7). tau_cmd: Commanded torques [N·m] (n, 7).
        tau_max: Torque limits [N·m] (7,).
    """

    q: np.ndarray
    dq: np.ndarray
    tau_cmd: np.ndarray
    tau_max: np.ndarray

    @property
    def tau(self) -> np.ndarray:
        """Applied (clipped) torques [N·m] (n, 7)."""
        return np.clip(self.tau_cmd, -self.tau_max, self.tau_max)


class RunOutcome(NamedTuple):
    """A finished (or failed) transport run.

    Attributes:
        run: Its config. t: Control-step times [s] (n,). arms: ``{side: ArmLog}``.
        states: Recorded MuJoCo states. trace: The box and grasp at those states.
        failure: ``""`` when completed, else the blow-up message (arm and joint named).
        failure_kind, failure_time_s: Kind (``barrier``, ``joint_limit``, …) and time [s].
        real_time_factor: Simulated over wall time of the loop (rendering excluded).
        pd_gains: The PD gains used per arm (pd runs), else ``None``.
        load_estimates: ``box_model: estimated``: what each slot's estimator weighed
            (:class:`~dualarm_cli.control.load_estimate.LoadEstimate`, one per slot).
        reference_shift: ``box_model: estimated``: per side the weighing motion added to
            the reference (``δθ``, ``δθ̇``, (n, 7) each, [rad], [rad/s]); ``None``: none.
    """

    run: TransportRunConfig
    t: np.ndarray
    arms: dict[str, ArmLog]
    states: RecordedStates
    trace: BoxTrace
    failure: str
    failure_kind: str
    failure_time_s: float
    real_time_factor: float
    pd_gains: dict[str, PDGains] | None
    load_estimates: tuple[LoadEstimate, ...] = ()
    reference_shift: dict[str, tuple[np.ndarray, np.ndarray]] | None = None

    @property
    def estimated_mass_kg(self) -> float:
        """The weighed box mass [kg] (the slots' shares added), NaN when not weighed."""
        if not self.load_estimates:
            return float("nan")
        return float(sum(e.mass_kg for e in self.load_estimates))

    @property
    def completed(self) -> bool:
        return not self.failure


class TransportResult(NamedTuple):
    """What :func:`~dualarm_cli.stages.transport.run.compute_transport` computes.

    Attributes:
        setup: What every run shares (:class:`TransportSetup`): ``setup.timing`` the
            master's intervals [s] (N,) and their source, ``setup.joint_ref["left"]`` and
            ``["right"]`` each a :class:`~dualarm_cli.control.reference.JointReference`
            (``t`` [s] (n,), ``q`` [rad], ``dq`` [rad/s], ``ddq`` [rad/s²] (n, 7), row
            ``k`` the control step ``k``), ``setup.bounds`` the eq (14) error bounds.
        outcomes: Every run by name (:class:`RunOutcome`): ``t`` [s] (n,),
            ``arms[side]`` an :class:`ArmLog` (``q``, ``dq``, ``tau_cmd`` (n, 7), row ``k``
            the state at control step ``k`` before its torque), ``trace`` the box.
        over_trials: The proposed run's claims lifted on every GA trial, one row per trial
            (:mod:`dualarm_cli.stages.transport.trials`; ``None``: not asked).
        mismatch: The lifts on a plant that is not the model, one row per case × run
            (:mod:`dualarm_cli.stages.transport.mismatch`; ``None``: not asked).
    """

    setup: TransportSetup
    outcomes: dict[str, RunOutcome]
    over_trials: pd.DataFrame | None = None
    mismatch: pd.DataFrame | None = None

    def errors(self, run: str) -> dict:
        """One run's ``e1 = θ − θd`` [rad], ``e2 = θ̇ − θ̇d`` [rad/s] and applied torque
        [N·m], each (n, 7), per side (``left``, ``right``), at every control step."""
        from dualarm_cli.stages.transport.tables import arm_errors

        return arm_errors(self.setup, self.outcomes[run])

    def tables(self) -> dict[str, pd.DataFrame]:
        """The stage's tables by file name, equal to the CSVs it writes (which round floats
        to 10 significant digits): ``transport``, ``claims``, ``timeseries/<run>``,
        ``timeseries/<run>_box`` and, when asked, ``over_trials`` and ``mismatch``
        (docs/transport.md)."""
        from dualarm_cli.stages.transport.outputs import result_tables

        return result_tables(self)

    def figures(self) -> dict:
        """Figure 10 (a)–(f) (proposed and PD), 10(g) and the load transfer as matplotlib
        figures by file name, nothing written (close them with ``plt.close``)."""
        from dualarm_cli.stages.transport.outputs import result_figures

        return result_figures(self)
