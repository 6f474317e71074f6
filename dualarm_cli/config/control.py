"""Config of the ``control`` stage (paper §4, eqs 14–21; §6 single-arm test; robustness cases).

Sections: ``controllers`` (gains of the barrier PD, PD and computed torque), ``reference``
and ``bounds`` (the §6 test: ``θd = sin t``, ``(0.2 θd − 3, 1.2 θd + 0.8)``), ``simulation``
(20 s, 1 ms, 1 kHz control), ``runs`` (which controller variants to compare), and
``robustness`` (disturbance, unknown payload, sensor noise). Every range is validated.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Literal

import numpy as np
from pydantic import AfterValidator, Field, model_validator

from dualarm_cli import paper
from dualarm_cli.config.base import CrossFieldError, PositiveVec7, StrictModel, Vec3, Vec7, within
from dualarm_cli.config.common import (
    BaseRunConfig,
    RunName,
    check_control_period,
    check_fair_gains,
    check_proposed,
    check_runs,
)
from dualarm_cli.config.mismatch import MismatchConfig, non_negative
from dualarm_cli.config.robot import RobotConfig

if TYPE_CHECKING:  # the library is imported when a config is converted, not when loaded
    from dualarm_cli.control.blf_pd import BLFGains
    from dualarm_cli.control.computed_torque import ComputedTorqueGains
    from dualarm_cli.control.pd import PDGains
    from dualarm_cli.control.reference import AffineBounds

_G, _T = paper.GAINS, paper.SINGLE_ARM


NonNegVec7 = Annotated[Vec7, AfterValidator(non_negative), AfterValidator(within(1e4, ""))]
Torque7 = Annotated[Vec7, AfterValidator(within(1e4, "N·m"))]


class BLFConfig(StrictModel):
    """Barrier-Lyapunov PD of eqs (15)–(21); defaults are the paper's §6 gains."""

    k1: float = Field(_G.k1, gt=0, le=1e3, description="k_1i of α, eq (15) [1/s].")
    beta: float = Field(_G.beta, gt=0, le=1e3, description="β_i of s_i, eq (15) [1/s²].")
    k2: float = Field(_G.k2, gt=0.5, le=1e4, description="K_2i of eq (21) [1/s]; > 0.5 (eq 24).")
    k3: float = Field(_G.k3, ge=0, le=1e4, description="Adaptive-law factor k3 (rate) [1/s²].")
    k4: float = Field(_G.k4, ge=0, le=1e4, description="Adaptive-law factor k4 (leakage) [1/s].")
    kf_scale: float = Field(
        _G.kf_scale, gt=0, le=100, description="K_f = kf_scale · diag(kf_diag)."
    )
    kf_diag: PositiveVec7 = Field(
        _G.kf_diag,
        description="Diagonal pattern of K_f [kg·m² / kf_scale].",
    )
    p: int = Field(1, ge=1, le=8, description="Barrier exponent p (integer, Lemma 1).")
    adaptive_law: Literal["sigma", "integral", "pd_terms", "none"] = Field(
        "sigma", description="Reading of the garbled adaptive term; see docs/control.md."
    )
    barrier_gain: float = Field(1.0, gt=0, le=1e6, description="c_b on A [rad²/s²]; paper: 1.")
    xi_max: float = Field(1.0 - 1e-6, gt=0.5, lt=1.0, description="Clip of |ξ| (finite torque).")

    @property
    def kf(self) -> tuple[float, ...]:
        return tuple(self.kf_scale * x for x in self.kf_diag)

    def to_gains(self, copies: int = 1) -> BLFGains:
        """The library's gains, for ``copies`` arms side by side (per-joint arrays tiled:
        a 14-joint slot for two arms)."""
        from dualarm_cli.control.blf_pd import BLFGains

        n = len(self.kf_diag) * copies
        return BLFGains(
            k1=np.full(n, self.k1),
            beta=np.full(n, self.beta),
            k2=np.full(n, self.k2),
            kf=np.tile(np.array(self.kf), copies),
            k3=self.k3,
            k4=self.k4,
            p=self.p,
            adaptive_law=self.adaptive_law,
            barrier_gain=self.barrier_gain,
            xi_max=self.xi_max,
        )


class PDConfig(StrictModel):
    """Joint PD baseline: pole placement on the arm's inertia, or explicit gains."""

    tuning: Literal["pole_placement", "explicit"] = "pole_placement"
    bandwidth_rad_s: float = Field(10.0, gt=0, le=500, description="ω of pole placement [rad/s].")
    damping_ratio: float = Field(1.0, gt=0, le=10, description="ζ of pole placement.")
    kp_nm_rad: PositiveVec7 | None = Field(None, description="Explicit stiffness [N·m/rad].")
    kd_nms_rad: PositiveVec7 | None = Field(None, description="Explicit damping [N·m·s/rad].")

    @model_validator(mode="after")
    def _gains_match_tuning(self) -> PDConfig:
        explicit = self.kp_nm_rad is not None and self.kd_nms_rad is not None
        given = self.kp_nm_rad is not None or self.kd_nms_rad is not None
        if self.tuning == "explicit" and not explicit:
            raise CrossFieldError(
                "tuning 'explicit' needs both kp_nm_rad and kd_nms_rad", "tuning", "kp_nm_rad"
            )
        if self.tuning == "pole_placement" and given:
            raise CrossFieldError(
                "kp_nm_rad/kd_nms_rad are only used with tuning 'explicit'", "kp_nm_rad", "tuning"
            )
        return self

    def explicit_gains(self) -> PDGains | None:
        """The explicit gains (inertia NaN: not designed), or ``None`` for pole placement."""
        from dualarm_cli.control.pd import PDGains

        if self.tuning != "explicit":
            return None
        kp, kd = np.array(self.kp_nm_rad), np.array(self.kd_nms_rad)
        return PDGains(kp, kd, np.full(len(kp), np.nan))


class ComputedTorqueConfig(StrictModel):
    """Computed torque: error dynamics ë + 2ζω ė + ω² e = 0 with a perfect model."""

    bandwidth_rad_s: float = Field(10.0, gt=0, le=500, description="ω [rad/s].")
    damping_ratio: float = Field(1.0, gt=0, le=10, description="ζ.")
    include_damping: bool = Field(True, description="Compensate the MJCF's joint damping.")

    def to_gains(self) -> ComputedTorqueGains:
        from dualarm_cli.control.computed_torque import ComputedTorqueGains

        return ComputedTorqueGains(self.bandwidth_rad_s, self.damping_ratio, self.include_damping)


class ControllersConfig(StrictModel):
    blf: BLFConfig = BLFConfig()
    pd: PDConfig = PDConfig()
    computed_torque: ComputedTorqueConfig = ComputedTorqueConfig()


class ReferenceConfig(StrictModel):
    """``θd = offset + A sin(ω t + φ)`` on every joint (§6: A = 1 rad, ω = 1 rad/s)."""

    amplitude_rad: float = Field(_T.amplitude_rad, ge=0, le=3.2)
    frequency_rad_s: float = Field(_T.frequency_rad_s, gt=0, le=100)
    offset_rad: float = Field(0.0, ge=-3.2, le=3.2)
    phase_rad: float = Field(0.0, ge=-7, le=7)


class BoundsConfig(StrictModel):
    """Output bounds ``k_low = g_l θd + o_l``, ``k_high = g_h θd + o_h`` (§6: 0.2, −3, 1.2, 0.8)."""

    lower_gain: float = Field(_T.lower_gain, ge=-10, le=10)
    lower_offset_rad: float = Field(_T.lower_offset_rad, ge=-10, le=10)
    upper_gain: float = Field(_T.upper_gain, ge=-10, le=10)
    upper_offset_rad: float = Field(_T.upper_offset_rad, ge=-10, le=10)

    def to_bounds(self) -> AffineBounds:
        from dualarm_cli.control.reference import AffineBounds

        return AffineBounds(
            self.lower_gain, self.lower_offset_rad, self.upper_gain, self.upper_offset_rad
        )


class SimulationConfig(StrictModel):
    """MuJoCo run of the single-arm test."""

    duration_s: float = Field(20.0, gt=0, le=3600, description="Simulated time [s].")
    timestep_s: float = Field(0.001, gt=0, le=0.01, description="MuJoCo step [s].")
    control_rate_hz: float = Field(1000.0, gt=0, le=100_000, description="Controller rate [Hz].")
    initial_state: Literal["on_reference", "rest"] = Field(
        "on_reference", description="Start at (θd(0), θ̇d(0)) or at (θd(0), 0)."
    )
    joint_limit_margin_rad: float = Field(
        0.0, ge=0, le=0.5, description="Allowed excursion past a joint limit [rad]."
    )
    log_every: int = Field(10, ge=1, le=10_000, description="Decimation of the CSV time series.")
    armature_kgm2: NonNegVec7 | None = Field(
        None, description="Override of the plant's reflected rotor inertia [kg·m²]."
    )

    @model_validator(mode="after")
    def _rates_consistent(self) -> SimulationConfig:
        period = check_control_period(self.timestep_s, self.control_rate_hz)
        if period > self.duration_s:
            raise CrossFieldError(
                "duration_s must be at least one control period", "duration_s", "control_rate_hz"
            )
        return self

    @property
    def substeps(self) -> int:
        return round(1.0 / (self.control_rate_hz * self.timestep_s))


class RunConfig(BaseRunConfig):
    """One controller variant (built-in or plug-in) on the nominal scene."""

    pd_gains: Literal["tuned", "blf_linear"] = Field(
        "tuned", description="pd only: controllers.pd gains, or the barrier PD's linear part."
    )

    @model_validator(mode="after")
    def _pd_only(self) -> RunConfig:
        if self.controller != "pd" and self.pd_gains != "tuned":
            raise CrossFieldError(
                "pd_gains applies to controller 'pd' only", "pd_gains", "controller"
            )
        return self


class DisturbanceConfig(StrictModel):
    """External joint torque ``a sin(ω t) + b [t ≥ t_step]`` (default: 5 % of the limits)."""

    sine_amplitude_nm: NonNegVec7 = (16.0, 16.0, 8.8, 8.8, 5.5, 2.0, 2.0)
    sine_frequency_rad_s: float = Field(2.0, gt=0, le=1000)
    step_nm: Torque7 = (16.0, 16.0, 8.8, 8.8, 5.5, 2.0, 2.0)
    step_time_s: float = Field(10.0, ge=0, le=3600)

    @model_validator(mode="after")
    def _not_zero(self) -> DisturbanceConfig:
        if not any(self.sine_amplitude_nm) and not any(self.step_nm):
            raise ValueError("the disturbance is zero; set sine_amplitude_nm or step_nm")
        return self


class PayloadConfig(StrictModel):
    """Unknown payloads at the flange: a solid sphere fixed to ``body``."""

    masses_kg: list[Annotated[float, Field(ge=0, le=100)]] = Field([0.0, 5.0, 10.0], min_length=1)
    body: str = Field("link7", min_length=1, description="Body the payload is fixed to.")
    com_in_body_m: Annotated[Vec3, AfterValidator(within(1.0, "m"))] = Field(
        (0.0, 0.0, 0.05), description="Centre in the body frame [m]."
    )
    radius_m: float = Field(0.05, gt=0, le=1)

    @model_validator(mode="after")
    def _distinct(self) -> PayloadConfig:
        if len(set(self.masses_kg)) != len(self.masses_kg):
            raise ValueError("masses_kg must not repeat a mass")
        return self


class NoiseConfig(StrictModel):
    """White Gaussian noise on the measured joint state."""

    q_std_rad: float = Field(5e-4, ge=0, le=0.1)
    dq_std_rad_s: float = Field(0.02, ge=0, le=10)

    @model_validator(mode="after")
    def _not_zero(self) -> NoiseConfig:
        if self.q_std_rad == 0 and self.dq_std_rad_s == 0:
            raise ValueError("both noise levels are zero; set q_std_rad or dq_std_rad_s")
        return self


class RobustnessConfig(StrictModel):
    """Cases beyond the paper, each run for the listed runs."""

    enabled: bool = True
    runs: list[RunName] = Field(
        [
            "pd",
            "pd_matched",
            "blf",
            "blf_fair",
            "blf_fair_pid",
            "blf_fair_barrier_only",
            "blf_fair_neither",
            "computed_torque",
        ],
        min_length=1,
    )
    disturbance: DisturbanceConfig = DisturbanceConfig()
    payload: PayloadConfig = PayloadConfig()
    noise: NoiseConfig = NoiseConfig()
    mismatch: MismatchConfig = MismatchConfig()
    include_extra_runs: bool = Field(
        True, description="Run the cases for every run of extra_runs too."
    )


def _default_runs() -> list[RunConfig]:
    return [
        RunConfig(name="pd", controller="pd", label="PD (pole placement) + g(q)"),
        RunConfig(name="blf", controller="blf", label="proposed (BLF-PD) + g(q)"),
        RunConfig(name="computed_torque", controller="computed_torque", label="computed torque"),
        RunConfig(
            name="pd_matched",
            controller="pd",
            pd_gains="blf_linear",
            label="PD with the proposed law's linear gains + g(q)",
        ),
        RunConfig(
            name="blf_as_printed",
            controller="blf",
            gravity_compensation=False,
            required=False,
            label="proposed, as printed (no gravity model)",
        ),
        RunConfig(
            name="pd_no_gravity",
            controller="pd",
            gravity_compensation=False,
            required=False,
            label="PD without gravity model",
        ),
        RunConfig(
            name="blf_fair",
            controller="blf",
            gains="fair",
            label="proposed at the tuned PD's linear gains + g(q)",
        ),
        RunConfig(
            name="blf_fair_pid",
            controller="blf",
            gains="fair",
            blf_terms="adaptive_only",
            label="PID: the PD's gains + the law's leaky integral + g(q)",
        ),
        RunConfig(
            name="blf_fair_barrier_only",
            controller="blf",
            gains="fair",
            blf_terms="barrier_only",
            label="the law at the PD's gains, barrier only + g(q)",
        ),
        RunConfig(
            name="blf_fair_neither",
            controller="blf",
            gains="fair",
            blf_terms="neither",
            label="the law at the PD's gains, neither term + g(q)",
        ),
        RunConfig(
            name="blf_fair_no_gravity",
            controller="blf",
            gains="fair",
            gravity_compensation=False,
            required=False,
            label="proposed at the PD's linear gains, no gravity model",
        ),
    ]


class ControlStageConfig(StrictModel):
    """Everything ``dualarm control`` reads."""

    robot: RobotConfig = RobotConfig()
    controllers: ControllersConfig = ControllersConfig()
    reference: ReferenceConfig = ReferenceConfig()
    bounds: BoundsConfig = BoundsConfig()
    simulation: SimulationConfig = SimulationConfig()
    runs: list[RunConfig] = Field(default_factory=_default_runs, min_length=1)
    extra_runs: list[RunConfig] = Field(
        default_factory=list,
        max_length=20,
        description="Runs added after runs (e.g. a plugged-in controller beside the defaults).",
    )
    baseline_run: RunName = Field("pd", description="Figure 8(a)–(b).")
    proposed_run: RunName = Field("blf", description="Figure 8(c)–(d); must be a blf run.")
    model_based_run: RunName | None = Field("computed_torque", description="Extra figure.")
    robustness: RobustnessConfig = RobustnessConfig()
    seed: int = Field(0, ge=0, description="Seed of the sensor noise.")

    @property
    def all_runs(self) -> list[RunConfig]:
        """``runs`` then ``extra_runs``: every run of the stage, in table order."""
        return [*self.runs, *self.extra_runs]

    @property
    def robustness_runs(self) -> list[str]:
        """Names of the runs the robustness cases are run for."""
        extra = [r.name for r in self.extra_runs] if self.robustness.include_extra_runs else []
        return [*self.robustness.runs, *(n for n in extra if n not in self.robustness.runs)]

    @model_validator(mode="after")
    def _names_and_bounds(self) -> ControlStageConfig:
        fields = ("baseline_run", "proposed_run", "model_based_run")
        by_name = check_runs(self.all_runs, {f: getattr(self, f) for f in fields})
        check_proposed(by_name, self.proposed_run)
        check_fair_gains(self.all_runs, self.controllers.pd.tuning)
        names = list(by_name)
        unknown = [r for r in self.robustness.runs if r not in by_name]
        if unknown:
            raise CrossFieldError(
                f"robustness.runs {unknown} are not runs; runs are: {', '.join(names)}",
                "robustness.runs",
                "runs",
            )
        self.robustness.mismatch.check_runs(names, "robustness.mismatch")
        self._check_bounds_contain_reference()
        return self

    def _check_bounds_contain_reference(self) -> None:
        ref, b = self.reference, self.bounds
        for q_d in (ref.offset_rad - ref.amplitude_rad, ref.offset_rad + ref.amplitude_rad):
            ka = (1.0 - b.lower_gain) * q_d - b.lower_offset_rad
            kb = (b.upper_gain - 1.0) * q_d + b.upper_offset_rad
            if ka <= 0 or kb <= 0:
                raise CrossFieldError(
                    f"bounds must contain the reference (lower < θd < upper): at "
                    f"θd = {q_d:g} rad, k_a = {ka:.4g}, k_b = {kb:.4g} rad",
                    "bounds",
                    "reference",
                )
