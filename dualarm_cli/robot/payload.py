"""What each arm's model knows of the box it carries, and both arms as one Pinocchio model (§6).

The transport of paper §6 puts a 10 kg box between the two flanges; the controllers of §4
see only their own arm. How much of the box an arm's model contains is a choice (see
``docs/transport.md``), expressed here as a rigid payload fixed to the last link (whose
frame is the flange, DH frame 7):

* ``none``: the box is unknown to both controllers (each feels about half of it as a
  disturbance);
* ``half_at_grasp``: half the box's mass as a point mass at the grasp point (the flange).
  For two vertical forces at the flanges this is the *non-squeezing* split of the box's
  weight: the minimum-norm pair of flange wrenches that balances it (no moments, no
  internal force);
* ``half_at_centre``: half the box (half its mass and inertia) at the box's centre, i.e.
  each arm models "half the box"; together the two models are exactly the box.

:func:`stack_arms` appends the right arm's model to the left's, so one 14-joint model gives
both arms' gravity (or inverse dynamics) in one call: the chains are independent, so its
result is the two arms' results side by side (tested bit for bit).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from dualarm_cli.errors import ModelError
from dualarm_cli.numerics import inv_se3, matmul
from dualarm_cli.robot.model import NQ, Arm

BOX_MODELS: tuple[str, ...] = ("none", "half_at_grasp", "half_at_centre")
#: Pinocchio index of the flange link's joint (0 is the universe, the arm's joints are 1…NQ).
LAST_JOINT = NQ


@dataclass(frozen=True)
class FlangePayload:
    """A rigid payload fixed to the flange link, in the flange frame (DH frame 7).

    Attributes:
        mass_kg: Mass [kg], > 0.
        com_in_flange_m: Centre of mass in the flange frame [m], (3,).
        inertia_in_flange_kgm2: Rotational inertia about the centre of mass, axes of the
            flange frame [kg·m²], (3, 3) symmetric positive semi-definite.
    """

    mass_kg: float
    com_in_flange_m: np.ndarray
    inertia_in_flange_kgm2: np.ndarray


def box_share(
    box_model: str,
    box_mass_kg: float,
    T_flange_box: np.ndarray,
    box_inertia_kgm2: np.ndarray,
) -> FlangePayload | None:
    """The part of the box one arm's model carries (``None`` for ``none``).

    Args:
        box_model: ``none``, ``half_at_grasp`` or ``half_at_centre``.
        box_mass_kg: Mass of the whole box [kg].
        T_flange_box: Pose of the box's centre in this arm's flange frame, (4, 4).
        box_inertia_kgm2: The box's inertia about its centre in its own axes [kg·m²], (3, 3).

    Raises:
        ModelError: Unknown ``box_model`` (the message lists the allowed ones).
    """
    if box_model not in BOX_MODELS:
        raise ModelError(
            f"unknown box model {box_model!r}; box models are: {', '.join(BOX_MODELS)}"
        )
    if box_model == "none":
        return None
    half = 0.5 * float(box_mass_kg)
    if box_model == "half_at_grasp":
        return FlangePayload(half, np.zeros(3), np.zeros((3, 3)))
    R = np.asarray(T_flange_box, float)[:3, :3]
    inertia = matmul(matmul(R, 0.5 * np.asarray(box_inertia_kgm2, float)), R.T)
    return FlangePayload(half, np.asarray(T_flange_box, float)[:3, 3].copy(), inertia)


def arm_with_payload(arm: Arm, payload: FlangePayload | None) -> Arm:
    """A fresh :class:`Arm` (same file and base) whose last link also carries ``payload``.

    The payload is added to the Pinocchio inertia of joint 7's body, so gravity, the mass
    matrix and RNEA all include it; ``None`` returns an unchanged copy.
    """
    out = Arm(arm.model_file, arm.T_world_base)
    if payload is None:
        return out
    if payload.mass_kg <= 0:
        raise ModelError(f"payload mass must be > 0 kg, got {payload.mass_kg}")
    extra = pin.Inertia(
        float(payload.mass_kg),
        np.asarray(payload.com_in_flange_m, float),
        np.asarray(payload.inertia_in_flange_kgm2, float),
    )
    out.model.inertias[LAST_JOINT] = out.model.inertias[LAST_JOINT] + extra
    out.data = out.model.createData()
    return out


class StackedArms:
    """Left and right arm as one 14-joint Pinocchio model (left joints first).

    Offers what the controllers use of an :class:`Arm` for gravity or inverse dynamics:
    ``model`` and ``data`` (armature and damping carried over from both arms).

    Args:
        left, right: The two arms (each possibly with a payload).
    """

    def __init__(self, left: Arm, right: Arm) -> None:
        child = right.model.copy()
        for frame in child.frames:
            frame.name = "right_" + frame.name
        for i in range(1, child.njoints):
            child.names[i] = "right_" + child.names[i]
        T_left_right = matmul(inv_se3(left.T_world_base), right.T_world_base)
        placement = pin.SE3(T_left_right[:3, :3].copy(), T_left_right[:3, 3].copy())
        self.model = pin.appendModel(left.model, child, 0, placement)
        self.model.armature = np.concatenate([left.model.armature, right.model.armature])
        self.model.damping = np.concatenate([left.model.damping, right.model.damping])
        self.data = self.model.createData()
        self.left, self.right = left, right

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques of both arms [N·m] (14,) at joints ``q`` [rad] (14,)."""
        return pin.computeGeneralizedGravity(self.model, self.data, np.asarray(q, float)).copy()
