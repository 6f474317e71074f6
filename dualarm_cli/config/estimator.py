"""Config of the weighing of an unknown box (``box_model: estimated``; paper §6, beyond it).

:class:`EstimatorConfig` is the ``box.estimate`` section of the ``transport`` stage: when
the estimator (:mod:`dualarm_cli.control.load_estimate`) takes the load up, weighs it and
hands it to the model during the hold before the lift. Every range is validated.
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from dualarm_cli.config.base import CrossFieldError, StrictModel


class EstimatorConfig(StrictModel):
    """``box_model: estimated``: the arms weigh the box during the hold, then model it
    (:mod:`dualarm_cli.control.load_estimate`); the box's mass is known to no controller."""

    lift_start_s: float = Field(0.1, ge=0, le=600, description="Lift-off ramp starts [s].")
    lift_s: float = Field(0.6, gt=0, le=60, description="Duration of the lift-off ramp [s].")
    lift_height_m: float = Field(
        0.0015, gt=0, le=0.05, description="Flange rise while weighing [m]."
    )
    integral_rate_rad_s: float = Field(
        6.0, gt=0, le=20, description="ω_i of the weighing's integral k_I = K_zz ω_i [rad/s]."
    )
    measure_start_s: float = Field(2.8, ge=0, le=600, description="Torques averaged from [s].")
    measure_s: float = Field(0.4, gt=0, le=60, description="Averaging window [s].")
    feed_s: float = Field(0.6, gt=0, le=60, description="Hand-over to the model [s].")
    force_rate_n_s: float = Field(
        30.0,
        ge=0,
        le=1000,
        description="> 0: the load is taken up by a vertical force ramping at this rate "
        "[N/s] per flange, the reference held until the box leaves its support; 0: by the "
        "integral against a rising reference.",
    )
    lift_detect_m: float = Field(
        2e-4, gt=0, le=0.01, description="Flange rise that says the box is off its support [m]."
    )
    offset_fade_start_s: float = Field(
        4.0, ge=0, le=600, description="force_rate_n_s > 0: the lift-off offset lowered from [s]."
    )
    offset_fade_s: float = Field(1.0, gt=0, le=60, description="... over this long [s].")
    load_feedforward: Literal["gravity", "dynamics"] = Field(
        "dynamics",
        description="The estimated load in the gravity model only, or also its inertial "
        "torques along the reference (RNEA with the load minus without).",
    )

    @model_validator(mode="after")
    def _ordered(self) -> EstimatorConfig:
        if self.lift_start_s + self.lift_s > self.measure_start_s:
            raise CrossFieldError(
                f"the weighing starts at measure_start_s = {self.measure_start_s:g} s, before "
                f"the lift-off ramp ends at {self.lift_start_s + self.lift_s:g} s",
                "measure_start_s",
                "lift_start_s",
                "lift_s",
            )
        if self.force_rate_n_s > 0 and self.offset_fade_start_s < self.end_s:
            raise CrossFieldError(
                f"the lift-off offset is lowered from offset_fade_start_s = "
                f"{self.offset_fade_start_s:g} s, before the hand-over ends at {self.end_s:g} s",
                "offset_fade_start_s",
                "feed_s",
            )
        return self

    @property
    def end_s(self) -> float:
        return self.measure_start_s + self.measure_s + self.feed_s

    def to_timing(self):
        from dualarm_cli.control.load_estimate import EstimatorTiming

        return EstimatorTiming(**self.model_dump())
