"""Config of the dual-arm robot (paper §5.1): model file, base poses, start poses, IK."""

from __future__ import annotations

from pydantic import Field, field_validator, model_validator

from dualarm_cli import paper
from dualarm_cli.config.base import CrossFieldError, JointAngles7, Position3, StrictModel
from dualarm_cli.robot.spec import DualArmSpec, IKSettings


class RobotConfig(StrictModel):
    """Two iiwa 14 arms; the left is the master (paper §2, §5.1)."""

    model_file: str = Field(
        "iiwa14.xml",
        description="Single-arm MJCF, a name in the package's robot/models or a path.",
    )
    left_base_xyz_m: Position3 = Field(paper.LEFT_BASE_XYZ_M, description="Left base in world [m].")
    right_base_xyz_m: Position3 = Field(
        paper.RIGHT_BASE_XYZ_M, description="Right base in world [m]."
    )
    q_left_start_rad: JointAngles7 = Field(
        paper.Q_LEFT_START_RAD,
        description="Start joints of the master arm [rad] (paper §5.1).",
    )
    q_right_start_rad: JointAngles7 | None = Field(
        None, description="Start joints of the slave arm [rad]; default −q_left (paper §5.1)."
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

    tolerance: float = Field(1e-10, gt=0, le=1e-3, description="Stop when ‖log6 error‖ ≤ this.")
    max_iterations: int = Field(200, ge=1, le=100_000)
    damping: float = Field(1e-10, ge=0, le=1.0, description="Levenberg damping λ² (unitless).")
    max_step_rad: float = Field(
        0.2, gt=0, le=3.2, description="Largest joint step per iteration [rad]."
    )

    def to_settings(self) -> IKSettings:
        """The library's :class:`~dualarm_cli.robot.ik.IKSettings` of these values."""
        return IKSettings(**self.model_dump())
