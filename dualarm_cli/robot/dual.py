"""The dual-arm robot of paper §5.1: two iiwa 14 arms, left (master) and right (slave)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm_cli import paper
from dualarm_cli.robot.model import Arm, translation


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
class DualArm:
    """Both arms and their start joints.

    Attributes:
        left, right: The master and slave arms, each with its ``T_world_base``.
        q_left_start, q_right_start: Start joints [rad], (7,) each.
    """

    left: Arm
    right: Arm
    q_left_start: np.ndarray
    q_right_start: np.ndarray

    @property
    def T_left_right(self) -> np.ndarray:
        """Fixed grasp ``T_left_right = T_world_left⁻¹ T_world_right`` at the start (eq 3)."""
        return np.linalg.inv(self.left.fk(self.q_left_start)) @ self.right.fk(self.q_right_start)


def build_dual_arm(cfg: DualArmSpec | None = None) -> DualArm:
    """Loads the arm model twice, at the configured bases (default: the paper's set-up)."""
    cfg = cfg or DualArmSpec()
    return DualArm(
        left=Arm(cfg.model_file, translation(cfg.left_base_xyz_m)),
        right=Arm(cfg.model_file, translation(cfg.right_base_xyz_m)),
        q_left_start=np.array(cfg.q_left_start_rad, float),
        q_right_start=np.array(cfg.q_right_start, float),
    )
