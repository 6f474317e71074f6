"""Config of the ``plan`` stage (paper §2, §5.1, eq 30 read as in ``docs/decisions.md``)."""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AfterValidator, Field, model_validator

from dualarm_cli import paper
from dualarm_cli.config.base import CrossFieldError, StrictModel, Vec3, within
from dualarm_cli.config.robot import IKConfig, RobotConfig


class PlannerConfig(StrictModel):
    """Master path and slave derivation.

    The master flange moves by ``displacement_m`` in ``n_steps`` equal steps, orientation
    fixed: ``p_i = p_0 + i (p_f − p_0) / N`` (eq 30 with the ``i`` its print drops).
    """

    displacement_m: Annotated[Vec3, AfterValidator(within(2.0, "m"))] = Field(
        paper.LIFT_DISPLACEMENT_M, description="p_f − p_0 of the master flange [m]."
    )
    n_steps: int = Field(
        paper.PATH_STEPS, ge=6, le=10_000, description="N; N + 1 waypoints; ≥ 6 for a quintic."
    )
    nominal_duration_s: float = Field(
        10.0, gt=0, le=1000, description="t_f of the uniform timing used before optimization [s]."
    )
    dt_velocity_s: float = Field(1e-3, gt=0, le=0.1, description="Δt of eq (5) [s].")
    dt_acceleration_s: float = Field(
        1e-2, gt=0, le=0.5, description="Δt_a of eq (7) [s]; larger than Δt, as the paper asks."
    )
    slave_method: Literal["exact", "differential"] = Field(
        "exact", description="How slave velocities/accelerations are derived: exact or eqs (4)–(7)."
    )
    ik: IKConfig = IKConfig()

    @model_validator(mode="after")
    def _steps_ordered(self) -> PlannerConfig:
        if self.dt_acceleration_s <= self.dt_velocity_s:
            raise CrossFieldError(
                "dt_acceleration_s must be larger than dt_velocity_s (paper eq 7)",
                "dt_acceleration_s",
                "dt_velocity_s",
            )
        if not any(self.displacement_m):
            raise ValueError("displacement_m must not be all zero")
        return self


class PlanStageConfig(StrictModel):
    """Everything ``dualarm plan`` reads."""

    robot: RobotConfig = RobotConfig()
    planner: PlannerConfig = PlannerConfig()
    seed: int = Field(0, ge=0, description="Unused by plan (deterministic); kept for the manifest.")
