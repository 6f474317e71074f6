"""MuJoCo scenes for the closed-loop runs: model loading, unknown payloads, arm slots (§6).

A scene is any MJCF holding one or more iiwa 14 arms whose joints and motors are named
``<prefix>joint1..7`` and ``<prefix>motor1..7``: the single arm (``iiwa14.xml``, prefix
``""``) and the dual-arm scene (``dual_arm_scene.xml``, prefixes ``left_``/``right_``).
An :class:`ArmSlot` is the index map of one arm in the compiled model. Payloads are rigid
bodies added to a named body through :class:`mujoco.MjSpec` before compiling, so the
simulated plant carries a mass the controllers' Pinocchio model does not know.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dualarm_cli.errors import ModelError
from dualarm_cli.robot.model import NQ, resolve_model_file
from dualarm_cli.runtime.mujoco_import import mujoco


@dataclass(frozen=True)
class Payload:
    """A solid sphere rigidly fixed to a body of the scene.

    Attributes:
        body: Name of the body it is fixed to (``link7`` is the flange link).
        mass_kg: Mass [kg], > 0.
        com_in_body_m: Its centre in the body frame [m], (3,).
        radius_m: Radius of the sphere [m] (sets the inertia 2/5 m r²).
    """

    body: str
    mass_kg: float
    com_in_body_m: tuple[float, float, float] = (0.0, 0.0, 0.05)
    radius_m: float = 0.05


@dataclass(frozen=True)
class ArmSlot:
    """Where one 7-joint arm lives in a compiled model.

    Attributes:
        prefix: Name prefix of its joints and motors.
        qpos, dof, act: Slices into ``qpos``, ``qvel``/``qfrc_*`` and ``ctrl``.
        q_lower, q_upper: Joint position limits [rad], (7,).
        tau_max: Torque limits [N·m] (upper end of each motor's ``ctrlrange``), (7,).
    """

    prefix: str
    qpos: slice
    dof: slice
    act: slice
    q_lower: np.ndarray
    q_upper: np.ndarray
    tau_max: np.ndarray


def _contiguous(idx: list[int], what: str, prefix: str) -> slice:
    if idx != list(range(idx[0], idx[0] + len(idx))):
        raise ModelError(f"{what} of arm prefix {prefix!r} are not contiguous: {idx}")
    return slice(idx[0], idx[0] + len(idx))


def arm_slot(model: mujoco.MjModel, prefix: str = "") -> ArmSlot:
    """Finds the arm with the given prefix in ``model``.

    Raises:
        ModelError: A joint or motor is missing, not a hinge, or the indices are not
            contiguous; the message names it and the prefixes present.
    """
    joints, motors = [], []
    for i in range(1, NQ + 1):
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, f"{prefix}joint{i}")
        a = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{prefix}motor{i}")
        if j < 0 or a < 0:
            names = [model.joint(k).name for k in range(model.njnt)]
            found = sorted({n[: -len("joint1")] for n in names if n.endswith("joint1")})
            raise ModelError(
                f"no joint/motor '{prefix}joint{i}'/'{prefix}motor{i}' in the model; "
                f"arm prefixes present: {', '.join(repr(p) for p in found)}"
            )
        if model.jnt_type[j] != mujoco.mjtJoint.mjJNT_HINGE or model.actuator_trnid[a, 0] != j:
            raise ModelError(f"'{prefix}motor{i}' must drive the hinge '{prefix}joint{i}'")
        joints.append(j)
        motors.append(a)
    qpos = _contiguous([int(model.jnt_qposadr[j]) for j in joints], "qpos", prefix)
    dof = _contiguous([int(model.jnt_dofadr[j]) for j in joints], "dofs", prefix)
    act = _contiguous(motors, "motors", prefix)
    return ArmSlot(
        prefix,
        qpos,
        dof,
        act,
        model.jnt_range[joints, 0].copy(),
        model.jnt_range[joints, 1].copy(),
        model.actuator_ctrlrange[motors, 1].copy(),
    )


def build_model(
    model_file: str | Path, payloads: Sequence[Payload] = (), timestep_s: float | None = None
) -> mujoco.MjModel:
    """Compiles a scene with the given payloads added.

    Args:
        model_file: Packaged model name or MJCF path.
        payloads: Bodies to fix to named bodies of the scene (mass > 0 each).
        timestep_s: Overrides the MJCF's ``timestep`` when given [s].
    """
    spec = mujoco.MjSpec.from_file(str(resolve_model_file(model_file)))
    for i, p in enumerate(payloads):
        parent = spec.body(p.body)
        if parent is None:
            raise ModelError(f"payload body {p.body!r} not in {model_file}")
        if p.mass_kg <= 0:
            raise ModelError(f"payload mass must be > 0 kg, got {p.mass_kg}")
        body = parent.add_body()
        body.name = f"payload{i}_{p.body}"
        body.pos, body.ipos, body.iquat = list(p.com_in_body_m), [0.0] * 3, [1.0, 0, 0, 0]
        inertia = 0.4 * p.mass_kg * p.radius_m**2
        body.mass, body.inertia, body.explicitinertial = p.mass_kg, [inertia] * 3, True
        geom = body.add_geom()
        geom.type, geom.size = mujoco.mjtGeom.mjGEOM_SPHERE, [p.radius_m, 0.0, 0.0]
        geom.contype, geom.conaffinity, geom.mass = 0, 0, 0.0
        geom.rgba = [0.2, 0.7, 0.3, 1.0]
    model = spec.compile()
    if timestep_s is not None:
        model.opt.timestep = float(timestep_s)
    return model


def set_armature(model: mujoco.MjModel, slot: ArmSlot, armature_kgm2: Sequence[float]) -> None:
    """Overrides the reflected rotor inertia of one arm's joints in a compiled model [kg·m²]."""
    values = np.asarray(armature_kgm2, float)
    if values.shape != (NQ,) or (values < 0).any():
        raise ModelError(f"armature needs 7 values ≥ 0 kg·m², got {values.tolist()}")
    model.dof_armature[slot.dof] = values
