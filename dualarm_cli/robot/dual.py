"""The dual-arm robot of paper §5.1: two iiwa 14 arms, left (master) and right (slave)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from dualarm_cli.numerics import inv_se3, matmul
from dualarm_cli.robot.model import Arm, translation
from dualarm_cli.robot.spec import DualArmSpec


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
        return matmul(inv_se3(self.left.fk(self.q_left_start)), self.right.fk(self.q_right_start))


def build_dual_arm(cfg: DualArmSpec | None = None) -> DualArm:
    """Loads the arm model twice, at the configured bases (default: the paper's set-up)."""
    cfg = cfg or DualArmSpec()
    return DualArm(
        left=Arm(cfg.model_file, translation(cfg.left_base_xyz_m)),
        right=Arm(cfg.model_file, translation(cfg.right_base_xyz_m)),
        q_left_start=np.array(cfg.q_left_start_rad, float),
        q_right_start=np.array(cfg.q_right_start, float),
    )
