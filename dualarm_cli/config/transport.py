"""Config of the ``transport`` stage: the 10 kg dual-arm lift (paper §4.3, §6).

Sections: ``robot`` and ``planner`` (the master path and the slave derivation, as
``plan``), ``trajectory`` and ``optimizer`` (used only when the master's time intervals are
computed on the spot), ``motion`` (where the intervals come from, the holds), ``controllers``
and ``bounds`` (the §6 gains and output bounds, "the other control parameters remain
unchanged"), ``simulation`` (MuJoCo's step, integrator and solver), ``grasp`` (the welds),
``box`` (its mass and how the controllers take up its weight), ``runs`` (controller × box
model) and ``render`` (Figure 9 and the animation). Every range is validated.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from dualarm_cli import paper
from dualarm_cli.config.base import CrossFieldError, Position3, StrictModel, Vec3
from dualarm_cli.config.common import (
    BaseRunConfig,
    RunName,
    check_control_period,
    check_fair_gains,
    check_proposed,
    check_runs,
)
from dualarm_cli.config.control import BoundsConfig, ControllersConfig
from dualarm_cli.config.estimator import EstimatorConfig
from dualarm_cli.config.mismatch import MismatchConfig
from dualarm_cli.config.optimize import OptimizerConfig
from dualarm_cli.config.plan import PlannerConfig
from dualarm_cli.config.robot import RobotConfig
from dualarm_cli.config.trajectory import TrajectoryConfig

BoxModelName = Literal["none", "half_at_grasp", "half_at_centre", "estimated"]


class MotionConfig(StrictModel):
    """Hold, the master trajectory (and its slave), hold (paper §6 timeline).

    The master's motion is the clamped quintic through the eq (30) waypoints at time
    intervals (``intervals_csv``, or optimized on the spot), or a user's own joint
    trajectory sampled in time (``master_csv``, columns ``t, q1 … q7``).
    """

    intervals_csv: str | None = Field(
        None,
        description="CSV with an 'interval_s' column of the N master intervals [s] (as "
        "'optimize' writes best_intervals.csv), relative to the working directory; "
        "null: optimize on the spot with the optimizer section and the seed.",
    )
    trial_intervals_csv: str | None = Field(
        None,
        description="CSV of every GA trial's intervals, columns run, test, index, interval_s "
        "(as 'optimize' writes trial_intervals.csv): the proposed run is also lifted on each "
        "trial and its claims reported over the trials (over_trials.csv); null: not done.",
    )
    gradient_intervals_csv: str | None = Field(
        None,
        description="CSV with an 'interval_s' column of the gradient optimizer's intervals "
        "(as 'optimize' writes gradient_intervals.csv): lifted beside the GA trials (run "
        "'gradient') and counted with them; null: not lifted.",
    )
    lifted_trial: Literal["intervals_csv", "median"] = Field(
        "intervals_csv",
        description="The main lift (every run, Figures 9–10, the tables): intervals_csv's "
        "intervals, or 'median': the trial of median fitness among the winning scheme's "
        "trials of trial_intervals_csv (optimize's trials.csv beside it ranks them).",
    )
    counted_trials: Literal["best_scheme", "all"] = Field(
        "best_scheme",
        description="Which lifts over_trials' 'holds in k of n' counts: the trials of the "
        "scheme whose trial won (optimize's summary.json beside trial_intervals_csv names "
        "it) and the gradient optimum, or every trial lifted.",
    )
    master_csv: str | None = Field(
        None,
        description="CSV of the master's joints sampled in time, columns t [s], q1 … q7 "
        "[rad]; used instead of the eq (30) path (then intervals_csv must be null). Checked "
        "before simulating: start pose, joint ranges, velocity and acceleration limits.",
    )
    start_tolerance_rad: float = Field(
        1e-3,
        ge=0,
        le=0.1,
        description="master_csv: largest allowed |q(t0) − robot.q_left_start_rad| [rad].",
    )
    allow_limit_violations: bool = Field(
        False,
        description="master_csv: run a trajectory outside the joint, velocity or acceleration "
        "limits anyway (a warning in summary.json) instead of failing.",
    )
    optimize_trials: int = Field(
        1,
        ge=1,
        le=100,
        description="On-the-spot optimization: trials 0…n−1 of the seed (as 'optimize' runs "
        "them); the best is lifted.",
    )
    time_scale: float = Field(
        1.0, gt=0.05, le=20, description="Every interval × this (< 1: a faster, shorter lift)."
    )
    hold_before_s: float = Field(
        paper.TRANSPORT.motion_start_s, ge=0, le=600, description="Rest before the motion [s]."
    )
    # The paper's Figure 10 shows a rest after the motion without timing it: as long as before.
    hold_after_s: float = Field(
        paper.TRANSPORT.motion_start_s, ge=0, le=600, description="Rest after the motion [s]."
    )

    @model_validator(mode="after")
    def _csv_name(self) -> MotionConfig:
        csvs = ("intervals_csv", "master_csv", "trial_intervals_csv", "gradient_intervals_csv")
        for field in csvs:
            value = getattr(self, field)
            if value is not None and not value.endswith(".csv"):
                raise ValueError(f"{field} must name a .csv file, got {value!r}")
        if self.master_csv is not None and self.intervals_csv is not None:
            raise CrossFieldError(
                "set either intervals_csv or master_csv (the other to null)",
                "intervals_csv",
                "master_csv",
            )
        if self.gradient_intervals_csv is not None and self.trial_intervals_csv is None:
            raise CrossFieldError(
                "gradient_intervals_csv is lifted beside the GA trials; set "
                "trial_intervals_csv too",
                "gradient_intervals_csv",
                "trial_intervals_csv",
            )
        if self.lifted_trial == "median" and self.trial_intervals_csv is None:
            raise CrossFieldError(
                "lifted_trial 'median' picks one of trial_intervals_csv's trials; set it",
                "lifted_trial",
                "trial_intervals_csv",
            )
        if self.master_csv is not None and self.trial_intervals_csv is not None:
            raise CrossFieldError(
                "trial_intervals_csv lifts GA trials of the eq (30) path; with master_csv "
                "set it to null",
                "trial_intervals_csv",
                "master_csv",
            )
        return self


class TransportSimulationConfig(StrictModel):
    """MuJoCo's time stepping and solver for the lift, and what is logged."""

    timestep_s: float = Field(0.001, gt=0, le=0.01, description="Physics step [s].")
    control_rate_hz: float = Field(1000.0, gt=0, le=100_000, description="Controller rate [Hz].")
    integrator: Literal["implicitfast", "implicit", "euler", "rk4"] = "implicitfast"
    solver: Literal["newton", "cg", "pgs"] = "newton"
    iterations: int = Field(100, ge=1, le=10_000, description="Solver iterations per step (max).")
    tolerance: float = Field(1e-8, ge=0, le=1e-2, description="Solver tolerance.")
    joint_limit_margin_rad: float = Field(0.0, ge=0, le=0.5, description="Allowed overshoot.")
    stacked_arms: bool = Field(
        True,
        description="Both arms as one 14-joint slot (one controller call per step); false: one "
        "slot per arm. Same results (the laws are per joint), the stacked loop is faster.",
    )
    record_every: int = Field(
        10, ge=1, le=1000, description="Box/grasp/frames state every this many control steps."
    )
    log_every: int = Field(10, ge=1, le=10_000, description="Decimation of the CSV time series.")

    @model_validator(mode="after")
    def _rates_consistent(self) -> TransportSimulationConfig:
        check_control_period(self.timestep_s, self.control_rate_hz)
        return self

    @property
    def substeps(self) -> int:
        return round(1.0 / (self.control_rate_hz * self.timestep_s))


class GraspConfig(StrictModel):
    """The two welds (flange link ↔ box) that make the grasp rigid."""

    anchor: Literal["grasp_site", "box_origin"] = Field(
        "grasp_site", description="Where each weld acts: under its flange, or at the box centre."
    )
    weld_timeconst_s: float = Field(
        0.002, gt=0, le=1, description="solref time constant [s]; ≥ 2 × timestep."
    )
    weld_dampratio: float = Field(1.0, gt=0, le=10, description="solref damping ratio.")
    weld_solimp: Vec3 = Field(
        (0.95, 0.99, 0.001), description="solimp (d0, d_width, width [m]) of the welds."
    )

    @model_validator(mode="after")
    def _solimp(self) -> GraspConfig:
        d0, dw, width = self.weld_solimp
        if not (0 < d0 < 1 and 0 < dw < 1):
            raise ValueError("weld_solimp d0 and d_width must lie in (0, 1)")
        if width <= 0:
            raise ValueError("weld_solimp width must be > 0 m")
        return self


class BoxConfig(StrictModel):
    """The box (paper §6: 10 kg) and how the controllers take up its weight."""

    mass_kg: float = Field(paper.BOX_MASS_KG, gt=0, le=40, description="Mass of the box [kg].")
    settle_s: float = Field(
        0.5, ge=0, le=10, description="Box settles on its support, arms held, before t = 0 [s]."
    )
    load_ramp_start_s: float = Field(
        1.0, ge=0, le=600, description="When the modelled box share starts to fade in [s]."
    )
    load_ramp_s: float = Field(
        2.0, ge=0, le=600, description="Duration of the fade-in [s]; 0: a step at the start."
    )
    estimate: EstimatorConfig = EstimatorConfig()


class TransportRunConfig(BaseRunConfig):
    """One controller (built-in or plug-in) on both arms with one model of the box."""

    box_model: BoxModelName = Field(
        "half_at_grasp", description="What each arm's model knows of the box."
    )

    @model_validator(mode="after")
    def _consistent(self) -> TransportRunConfig:
        if not self.gravity_compensation and self.box_model != "none":
            raise CrossFieldError(
                "box_model needs gravity_compensation: true (it lives in g(q))",
                "box_model",
                "gravity_compensation",
            )
        return self


class CameraConfig(StrictModel):
    """MuJoCo free camera of the rendered frames."""

    lookat_m: Position3 = Field((0.25, 0.45, 0.6), description="Point looked at [m].")
    distance_m: float = Field(1.9, gt=0, le=20)
    azimuth_deg: float = Field(-120.0, ge=-360, le=360)
    elevation_deg: float = Field(-20.0, ge=-90, le=90)


class RenderConfig(StrictModel):
    """Figure 9 (a strip of frames) and the animation, from MuJoCo's offscreen renderer."""

    enabled: bool = True
    run: RunName | None = Field(None, description="Run to render; default the proposed run.")
    strip_frames: int = Field(6, ge=2, le=20, description="Frames in Figure 9.")
    strip_width: int = Field(480, ge=64, le=960, description="Pixels per Figure 9 frame.")
    strip_height: int = Field(360, ge=48, le=720)
    animation: bool = Field(True, description="Write transport.gif of the whole run.")
    gif_width: int = Field(320, ge=64, le=960)
    gif_height: int = Field(240, ge=48, le=720)
    gif_fps: float = Field(10.0, gt=0, le=50, description="Frames per second of the GIF.")
    gif_speedup: float = Field(2.0, gt=0, le=50, description="Simulated seconds per GIF second.")
    camera: CameraConfig = CameraConfig()


def _default_runs() -> list[TransportRunConfig]:
    return [
        TransportRunConfig(name="blf", controller="blf", label="proposed (BLF-PD), half box"),
        TransportRunConfig(name="pd", controller="pd", label="PD (pole placement), half box"),
        TransportRunConfig(
            name="blf_fair",
            controller="blf",
            gains="fair",
            label="proposed at the tuned PD's linear gains, half box",
        ),
        TransportRunConfig(
            name="blf_box_unknown",
            controller="blf",
            box_model="none",
            required=False,
            label="proposed, box unknown",
        ),
        TransportRunConfig(
            name="blf_fair_box_unknown",
            controller="blf",
            gains="fair",
            box_model="none",
            required=False,
            label="proposed at PD's linear gains, box unknown",
        ),
        TransportRunConfig(
            name="blf_fair_box_estimated",
            controller="blf",
            gains="fair",
            box_model="estimated",
            required=False,
            label="proposed at PD's linear gains, box weighed",
        ),
        TransportRunConfig(
            name="blf_fair_pid",
            controller="blf",
            gains="fair",
            blf_terms="adaptive_only",
            required=False,
            label="PID: the PD's gains + the law's leaky integral, half box",
        ),
        TransportRunConfig(
            name="pd_box_unknown",
            controller="pd",
            box_model="none",
            required=False,
            label="PD, box unknown",
        ),
        TransportRunConfig(
            name="computed_torque",
            controller="computed_torque",
            required=False,
            label="computed torque, half box",
        ),
    ]


class TransportStageConfig(StrictModel):
    """Everything ``dualarm transport`` reads."""

    robot: RobotConfig = RobotConfig()
    planner: PlannerConfig = PlannerConfig()
    trajectory: TrajectoryConfig = TrajectoryConfig()
    optimizer: OptimizerConfig = OptimizerConfig(scheme=3, newton_mode="minimize")
    motion: MotionConfig = MotionConfig()
    controllers: ControllersConfig = ControllersConfig()
    bounds: BoundsConfig = BoundsConfig()
    simulation: TransportSimulationConfig = TransportSimulationConfig()
    grasp: GraspConfig = GraspConfig()
    box: BoxConfig = BoxConfig()
    runs: list[TransportRunConfig] = Field(default_factory=_default_runs, min_length=1)
    extra_runs: list[TransportRunConfig] = Field(
        default_factory=list,
        max_length=20,
        description="Runs added after runs (e.g. a plugged-in controller beside the defaults).",
    )
    proposed_run: RunName = Field("blf", description="Figure 10 (a)–(f); must be a blf run.")
    baseline_run: RunName | None = Field("pd", description="Figure 10 (a)–(f) of the baseline.")
    render: RenderConfig = RenderConfig()
    mismatch: MismatchConfig = MismatchConfig(
        runs=["blf", "blf_fair_pid", "pd", "computed_torque", "blf_fair_box_estimated"]
    )
    seed: int = Field(
        0,
        ge=0,
        le=2**63 - 1,
        description="Seed of an on-the-spot optimization and of the torque sensor's noise.",
    )

    @property
    def all_runs(self) -> list[TransportRunConfig]:
        """``runs`` then ``extra_runs``: every lift of the stage, in table order."""
        return [*self.runs, *self.extra_runs]

    @model_validator(mode="after")
    def _consistent(self) -> TransportStageConfig:
        refs = {
            "proposed_run": self.proposed_run,
            "baseline_run": self.baseline_run,
            "render.run": self.render.run,
        }
        check_proposed(check_runs(self.all_runs, refs), self.proposed_run)
        self.mismatch.check_runs([r.name for r in self.all_runs], "mismatch")
        check_fair_gains(self.all_runs, self.controllers.pd.tuning)
        ramp_end = self.box.load_ramp_start_s + self.box.load_ramp_s
        if ramp_end > self.motion.hold_before_s + 1e-12:
            raise CrossFieldError(
                f"the box's load ramp ends at {ramp_end:g} s, after the lift starts at "
                f"motion.hold_before_s = {self.motion.hold_before_s:g} s",
                "box.load_ramp_s",
                "box.load_ramp_start_s",
                "motion.hold_before_s",
            )
        estimated = [r.name for r in self.all_runs if r.box_model == "estimated"]
        if estimated and self.box.estimate.end_s > self.motion.hold_before_s + 1e-12:
            raise CrossFieldError(
                f"runs {estimated} weigh the box until {self.box.estimate.end_s:g} s, after "
                f"the lift starts at motion.hold_before_s = {self.motion.hold_before_s:g} s",
                "box.estimate",
                "motion.hold_before_s",
            )
        if self.grasp.weld_timeconst_s < 2 * self.simulation.timestep_s - 1e-15:
            raise CrossFieldError(
                f"grasp.weld_timeconst_s = {self.grasp.weld_timeconst_s:g} s must be at least "
                f"2 × simulation.timestep_s = {2 * self.simulation.timestep_s:g} s (MuJoCo "
                "would silently stiffen it)",
                "grasp.weld_timeconst_s",
                "simulation.timestep_s",
            )
        return self

    @property
    def render_run(self) -> str:
        return self.render.run or self.proposed_run
