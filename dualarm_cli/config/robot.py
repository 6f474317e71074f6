"""Config of the dual-arm robot (paper §5.1): model file, base poses, start poses, IK."""

from __future__ import annotations

from pydantic import Field, field_validator, model_validator

from dualarm_cli.config.base import (
    CrossFieldError,
    JointAngles7,
    Position3,
    StrictModel,
    default_of,
)
from dualarm_cli.robot.spec import DualArmSpec, IKSettings


class RobotConfig(StrictModel):
    """Two iiwa 14 arms; the left is the master (paper §2, §5.1)."""

    model_file: str = Field(
        default_of(DualArmSpec, "model_file"),
        description="Single-arm MJCF, a name in the package's robot/models or a path.",
    )
    left_base_xyz_m: Position3 = Field(
        default_of(DualArmSpec, "left_base_xyz_m"), description="Left base in world [m]."
    )
    right_base_xyz_m: Position3 = Field(
        default_of(DualArmSpec, "right_base_xyz_m"), description="Right base in world [m]."
    )
    q_left_start_rad: JointAngles7 = Field(
        default_of(DualArmSpec, "q_left_start_rad"),
        description="Start joints of the master arm [rad] (paper §5.1).",
    )
    q_right_start_rad: JointAngles7 | None = Field(
        default_of(DualArmSpec, "q_right_start_rad"),
        description="Start joints of the slave arm [rad]; default −q_left (paper §5.1).",
    )

    @field_validator("model_file")
    @classmethod
    def _model_loads(cls, v: str) -> str:
        from dualarm_cli.errors import ModelError
        from dualarm_cli.robot.model import resolve_model_file

        try:
            resolve_model_file(v)
        except ModelError as exc:
            raise ValueError(str(exc)) from None
        return v

    @model_validator(mode="after")
    def _distinct_bases(self) -> RobotConfig:
        if self.left_base_xyz_m == self.right_base_xyz_m:
            raise CrossFieldError(
                "left_base_xyz_m and right_base_xyz_m must differ",
                "left_base_xyz_m",
                "right_base_xyz_m",
            )
        return self

    @property
    def q_right_start(self) -> tuple[float, ...]:
        return self.q_right_start_rad or tuple(-q for q in self.q_left_start_rad)

    def to_spec(self) -> DualArmSpec:
        """The library's :class:`~dualarm_cli.robot.dual.DualArmSpec` of these values."""
        return DualArmSpec(**self.model_dump())


class IKConfig(StrictModel):
    """Damped least squares on the SE(3) error (Pinocchio ``log6``)."""

    tolerance: float = Field(
        default_of(IKSettings, "tolerance"),
        gt=0,
        le=1e-3,
        description="Stop when ‖log6 error‖ ≤ this.",
    )
    max_iterations: int = Field(default_of(IKSettings, "max_iterations"), ge=1, le=100_000)
    damping: float = Field(
        default_of(IKSettings, "damping"),
        ge=0,
        le=1.0,
        description="Levenberg damping λ² (unitless).",
    )
    max_step_rad: float = Field(
        default_of(IKSettings, "max_step_rad"),
        gt=0,
        le=3.2,
        description="Largest joint step per iteration [rad].",
    )

    def to_settings(self) -> IKSettings:
        """The library's :class:`~dualarm_cli.robot.ik.IKSettings` of these values."""
        return IKSettings(**self.model_dump())
