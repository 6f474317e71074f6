"""Config of eq (9)'s fitness (paper §3.1, eqs 8–9): the joint limits, the four weights,
the sampling of the penalties and the denser re-check of the limits.

Shared by the ``optimize`` and ``transport`` stages (``trajectory:`` of their configs);
it converts into the numeric core's :class:`~dualarm_cli.trajectory.fitness.FitnessSettings`.
Every range is validated; a bad value is a one-line ConfigError.
"""

from __future__ import annotations

from pydantic import Field, model_validator

from dualarm_cli.config.base import CrossFieldError, StrictModel, default_of
from dualarm_cli.trajectory.fitness import FitnessSettings


class TrajectoryConfig(StrictModel):
    """Fitness of eq (9): ``f = w1 t_f² + w2 ∫jerk² + n Pv + m Pa``, Pv and Pa the squared
    excesses over Vmax and Amax (the reading of ``docs/decisions.md``)."""

    max_velocity_rad_s: float = Field(
        default_of(FitnessSettings, "max_velocity_rad_s"), gt=0, le=100, description="Vmax [rad/s]."
    )
    max_acceleration_rad_s2: float = Field(
        default_of(FitnessSettings, "max_acceleration_rad_s2"),
        gt=0,
        le=1000,
        description="Amax [rad/s²].",
    )
    weight_time: float = Field(
        default_of(FitnessSettings, "weight_time"),
        ge=0,
        le=1e6,
        description="w1, multiplies t_f² [1/s²].",
    )
    weight_jerk: float = Field(
        default_of(FitnessSettings, "weight_jerk"),
        ge=0,
        le=1e6,
        description="w2, multiplies ∫jerk² dt.",
    )
    weight_velocity: float = Field(
        default_of(FitnessSettings, "weight_velocity"),
        ge=0,
        le=1e9,
        description="n, multiplies Pv.",
    )
    weight_acceleration: float = Field(
        default_of(FitnessSettings, "weight_acceleration"),
        ge=0,
        le=1e9,
        description="m, multiplies Pa.",
    )
    samples_per_interval: int = Field(
        default_of(FitnessSettings, "samples_per_interval"),
        ge=2,
        le=1000,
        description="Dense fixed sampling of Pv, Pa: fractions k/K, k = 0…K−1, of every interval.",
    )
    check_samples_per_interval: int = Field(
        default_of(FitnessSettings, "check_samples_per_interval"),
        ge=2,
        le=100_000,
        description="Denser sampling used to check and report the limits of a result.",
    )
    feasibility_margin: float = Field(
        default_of(FitnessSettings, "feasibility_margin"),
        ge=0,
        le=0.1,
        description="Relative extra time scaling when a result is scaled onto the limits.",
    )
    static_joint_tolerance_rad: float = Field(
        default_of(FitnessSettings, "static_joint_tolerance_rad"),
        ge=0,
        le=1e-3,
        description="Joints whose waypoints span less than this [rad] are left out of the "
        "fitness (their terms are below 1e-12).",
    )

    @model_validator(mode="after")
    def _check_denser(self) -> TrajectoryConfig:
        if self.check_samples_per_interval < self.samples_per_interval:
            raise CrossFieldError(
                "check_samples_per_interval must be ≥ samples_per_interval",
                "check_samples_per_interval",
                "samples_per_interval",
            )
        return self

    def to_settings(self) -> FitnessSettings:
        """The library's :class:`~dualarm_cli.trajectory.fitness.FitnessSettings`."""
        return FitnessSettings(**self.model_dump())
