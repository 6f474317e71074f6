"""Plain settings of the robot and its inverse kinematics (paper §2.1, §5.1).

Light on purpose (no Pinocchio, no MuJoCo): the configs convert into these without
loading a model, and ``dualarm_cli.robot.dual`` / ``dualarm_cli.robot.ik`` consume them.
"""

from __future__ import annotations

from dataclasses import dataclass

from dualarm_cli import paper


@dataclass(frozen=True)
class DualArmSpec:
    """Where the two arms stand and start (paper §5.1; defaults are the paper's).

    Attributes:
        model_file: Single-arm MJCF: a name in the package's ``robot/models`` or a path.
        left_base_xyz_m, right_base_xyz_m: Bases in the world frame [m].
        q_left_start_rad: Start joints of the master arm [rad], 7 values.
        q_right_start_rad: Start joints of the slave [rad]; ``None`` = −q_left (§5.1).
    """

    model_file: str = "iiwa14.xml"
    left_base_xyz_m: tuple[float, ...] = paper.LEFT_BASE_XYZ_M
    right_base_xyz_m: tuple[float, ...] = paper.RIGHT_BASE_XYZ_M
    q_left_start_rad: tuple[float, ...] = paper.Q_LEFT_START_RAD
    q_right_start_rad: tuple[float, ...] | None = None

    @property
    def q_right_start(self) -> tuple[float, ...]:
        return self.q_right_start_rad or tuple(-q for q in self.q_left_start_rad)


@dataclass(frozen=True)
class IKSettings:
    """Damped least squares on the SE(3) error.

    Attributes:
        tolerance: Stop when ‖log6 error‖ ≤ this (m and rad, as a twist norm).
        max_iterations: Iterations before giving up.
        damping: Levenberg damping λ² (unitless).
        max_step_rad: Largest joint step per iteration [rad].
    """

    tolerance: float = 1e-10
    max_iterations: int = 200
    damping: float = 1e-10
    max_step_rad: float = 0.2
