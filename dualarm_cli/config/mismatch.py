"""Config of the plant-mismatch cases (beyond the paper; :mod:`dualarm_cli.sim.plant_mismatch`).

Each case changes the simulated arm only — link masses and inertias, joint friction, a
control delay, the weighing's torque sensor — while every controller keeps the nominal
model. Shared by the ``control`` stage's robustness table and the ``transport`` lift.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

from pydantic import AfterValidator, Field, model_validator

from dualarm_cli.config.base import CrossFieldError, StrictModel, Vec7, within
from dualarm_cli.config.common import RunName

if TYPE_CHECKING:
    from dualarm_cli.sim.plant_mismatch import PlantMismatch


def non_negative(v: tuple[float, ...]) -> tuple[float, ...]:
    """Validator: every entry ≥ 0."""
    if any(x < 0 for x in v):
        raise ValueError("every entry must be ≥ 0")
    return v


Friction7 = Annotated[Vec7, AfterValidator(non_negative), AfterValidator(within(50.0, "N·m"))]
Bias7 = Annotated[Vec7, AfterValidator(within(50.0, "N·m"))]
_ZERO7 = (0.0,) * 7


class MismatchCaseConfig(StrictModel):
    """One plant that differs from the controllers' model (neutral fields by default)."""

    name: RunName
    link_mass_scale: float = Field(
        1.0, ge=0.5, le=1.5, description="Each arm link's mass and inertia in the plant × this."
    )
    coulomb_friction_nm: Friction7 = Field(
        _ZERO7, description="Plant's Coulomb friction per joint (MuJoCo frictionloss) [N·m]."
    )
    viscous_damping_nms_rad: Friction7 = Field(
        _ZERO7, description="Viscous damping added to the plant's joints [N·m·s/rad]."
    )
    delay_steps: int = Field(
        0, ge=0, le=10, description="Control steps between measurement and applied torque."
    )
    torque_bias_nm: Bias7 = Field(
        _ZERO7, description="Bias of the torque sensor the box's weighing reads [N·m]."
    )
    torque_noise_std_nm: float = Field(
        0.0, ge=0, le=50, description="Std of that sensor's white noise [N·m]."
    )

    @model_validator(mode="after")
    def _not_nominal(self) -> MismatchCaseConfig:
        if (
            self.link_mass_scale == 1.0
            and not any(self.coulomb_friction_nm)
            and not any(self.viscous_damping_nms_rad)
            and self.delay_steps == 0
            and not any(self.torque_bias_nm)
            and self.torque_noise_std_nm == 0
        ):
            raise ValueError(f"mismatch case {self.name!r} changes nothing in the plant")
        return self

    def to_mismatch(self) -> PlantMismatch:
        from dualarm_cli.sim.plant_mismatch import PlantMismatch

        return PlantMismatch(
            self.name,
            self.link_mass_scale,
            tuple(self.coulomb_friction_nm),
            tuple(self.viscous_damping_nms_rad),
            self.delay_steps,
            tuple(self.torque_bias_nm),
            self.torque_noise_std_nm,
        )


def _default_cases() -> list[MismatchCaseConfig]:
    return [
        MismatchCaseConfig(name="links_plus_10pct", link_mass_scale=1.1),
        MismatchCaseConfig(name="links_minus_10pct", link_mass_scale=0.9),
        MismatchCaseConfig(
            name="joint_friction",
            coulomb_friction_nm=(2.0, 2.0, 1.0, 1.0, 0.5, 0.2, 0.2),
            viscous_damping_nms_rad=(2.0, 2.0, 1.0, 1.0, 0.5, 0.2, 0.2),
        ),
        MismatchCaseConfig(name="delay_1_step", delay_steps=1),
        MismatchCaseConfig(
            name="torque_sensor",
            torque_bias_nm=(0.5, 0.5, 0.3, 0.3, 0.2, 0.1, 0.1),
            torque_noise_std_nm=0.5,
        ),
    ]


class MismatchConfig(StrictModel):
    """The plant-mismatch cases and the runs they are run for."""

    enabled: bool = Field(
        False,
        description="Run the cases (the reproduce profiles switch them on: a stage run alone "
        "stays as long as before).",
    )
    runs: list[RunName] = Field(
        ["blf", "blf_fair_pid", "pd", "computed_torque"],
        min_length=1,
        description="Runs simulated on each mismatched plant.",
    )
    cases: list[MismatchCaseConfig] = Field(default_factory=_default_cases, max_length=20)

    @model_validator(mode="after")
    def _distinct(self) -> MismatchConfig:
        names = [c.name for c in self.cases]
        if len(set(names)) != len(names):
            raise CrossFieldError(f"mismatch case names repeat: {names}", "cases")
        if len(set(self.runs)) != len(self.runs):
            raise CrossFieldError(f"mismatch runs repeat: {self.runs}", "runs")
        return self

    def check_runs(self, known: list[str], where: str) -> None:
        """Raises if a listed run is not one of ``known`` (the stage's run names)."""
        unknown = [r for r in self.runs if r not in known]
        if self.enabled and unknown:
            raise CrossFieldError(
                f"{where}.runs {unknown} are not runs; runs are: {', '.join(known)}",
                f"{where}.runs",
                "runs",
            )
