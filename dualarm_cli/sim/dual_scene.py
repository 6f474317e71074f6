"""The dual-arm transport scene of paper §6 in MuJoCo: indices, start state, grasp, box metrics.

The scene file attaches the project's single-arm MJCF twice (prefixes ``left_``/``right_``)
and adds a 10 kg box on a support. The grasp is two weld equality constraints, flange link
to box. They are engaged with the relative pose measured at that instant, so the weld
starts with zero violation whatever the start pose; until then they are inactive.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from dualarm_cli.errors import ModelError
from dualarm_cli.numerics import dot, matvec, norm
from dualarm_cli.robot.model import MODEL_DIR
from dualarm_cli.runtime.mujoco_import import mujoco

SCENE_XML = MODEL_DIR / "dual_arm_scene.xml"
#: The two arm slots of the dual-arm scene, master first (their name prefixes' stems).
SIDES = ("left", "right")


@dataclass(frozen=True)
class ArmIndex:
    """Where one arm lives in the scene's arrays.

    Attributes:
        qpos, dof, actuators: Indices into ``qpos``, ``qvel`` and ``ctrl``, (7,) each.
        flange_site: Site id of the flange; ``link7``: body id of the last link.
    """

    qpos: np.ndarray
    dof: np.ndarray
    actuators: np.ndarray
    flange_site: int
    link7: int


@dataclass(frozen=True)
class SceneIndex:
    """Indices of both arms, the box and the grasp in the dual-arm scene."""

    arms: dict[str, ArmIndex]
    box_body: int
    box_qpos: int
    box_dof: int
    box_grasp_sites: dict[str, int]
    welds: dict[str, int]
    support_geom: int
    box_half_height_m: float


def _id(m: mujoco.MjModel, kind: mujoco.mjtObj, name: str) -> int:
    i = mujoco.mj_name2id(m, kind, name)
    if i < 0:
        raise ModelError(f"scene has no {kind.name.removeprefix('mjOBJ_').lower()} named {name!r}")
    return i


def load_scene(path: Path = SCENE_XML) -> tuple[mujoco.MjModel, SceneIndex]:
    """Loads the dual-arm scene and resolves every index the transport stage needs."""
    m = mujoco.MjModel.from_xml_path(str(path))
    arms = {}
    for side in SIDES:
        joints = [_id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{side}_joint{i}") for i in range(1, 8)]
        arms[side] = ArmIndex(
            qpos=np.array([m.jnt_qposadr[j] for j in joints]),
            dof=np.array([m.jnt_dofadr[j] for j in joints]),
            actuators=np.array(
                [_id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{side}_motor{i}") for i in range(1, 8)]
            ),
            flange_site=_id(m, mujoco.mjtObj.mjOBJ_SITE, f"{side}_flange"),
            link7=_id(m, mujoco.mjtObj.mjOBJ_BODY, f"{side}_link7"),
        )
    box = _id(m, mujoco.mjtObj.mjOBJ_BODY, "box")
    box_joint = _id(m, mujoco.mjtObj.mjOBJ_JOINT, "box_free")
    box_geom = _id(m, mujoco.mjtObj.mjOBJ_GEOM, "box_geom")
    index = SceneIndex(
        arms=arms,
        box_body=box,
        box_qpos=int(m.jnt_qposadr[box_joint]),
        box_dof=int(m.jnt_dofadr[box_joint]),
        box_grasp_sites={s: _id(m, mujoco.mjtObj.mjOBJ_SITE, f"box_{s}_grasp") for s in SIDES},
        welds={s: _id(m, mujoco.mjtObj.mjOBJ_EQUALITY, f"{s}_grasp") for s in SIDES},
        support_geom=_id(m, mujoco.mjtObj.mjOBJ_GEOM, "support"),
        box_half_height_m=float(m.geom_size[box_geom][2]),
    )
    return m, index


def set_start_state(
    m: mujoco.MjModel, d: mujoco.MjData, idx: SceneIndex, q_left: np.ndarray, q_right: np.ndarray
) -> None:
    """Puts the arms at their start joints and the box under the flanges, on its support.

    The box is centred between the flanges with its top face at their height; the support
    is moved so that its top face meets the box's bottom face.
    """
    mujoco.mj_resetData(m, d)
    d.qpos[idx.arms["left"].qpos] = q_left
    d.qpos[idx.arms["right"].qpos] = q_right
    mujoco.mj_kinematics(m, d)
    p_l, p_r = d.site_xpos[idx.arms["left"].flange_site], d.site_xpos[idx.arms["right"].flange_site]
    centre = (p_l + p_r) / 2 - np.array([0.0, 0.0, idx.box_half_height_m])
    d.qpos[idx.box_qpos : idx.box_qpos + 3] = centre
    d.qpos[idx.box_qpos + 3 : idx.box_qpos + 7] = (1.0, 0.0, 0.0, 0.0)
    bottom = centre[2] - idx.box_half_height_m
    half = m.geom_size[idx.support_geom][2] = bottom / 2
    m.geom_pos[idx.support_geom] = (centre[0], centre[1], half)
    mujoco.mj_forward(m, d)


def engage_grasp(m: mujoco.MjModel, d: mujoco.MjData, idx: SceneIndex) -> None:
    """Activates both welds at the current relative pose of flange link and box."""
    for side in SIDES:
        e, b1 = idx.welds[side], idx.arms[side].link7
        R1 = d.xmat[b1].reshape(3, 3)
        q1_inv, rel_quat = np.zeros(4), np.zeros(4)
        mujoco.mju_negQuat(q1_inv, d.xquat[b1])
        mujoco.mju_mulQuat(rel_quat, q1_inv, d.xquat[idx.box_body])
        m.eq_data[e, 0:3] = 0.0  # anchor at the box's origin
        m.eq_data[e, 3:6] = matvec(R1.T, d.xpos[idx.box_body] - d.xpos[b1])
        m.eq_data[e, 6:10] = rel_quat
        d.eq_active[e] = 1
    mujoco.mj_forward(m, d)


def box_pose(d: mujoco.MjData, idx: SceneIndex) -> tuple[np.ndarray, float]:
    """Box centre [m] (3,) and its tilt [deg]: the angle of its z axis from the world's."""
    R = d.xmat[idx.box_body].reshape(3, 3)
    tilt = float(np.degrees(np.arccos(np.clip(R[2, 2], -1.0, 1.0))))
    return d.xpos[idx.box_body].copy(), tilt


#: The equality rows' type as a plain int: comparing an int array with MuJoCo's enum
#: object goes through Python objects (tens of µs per call); the values are the same.
_EQUALITY = int(mujoco.mjtConstraint.mjCNSTR_EQUALITY)


def grasp_forces(m: mujoco.MjModel, d: mujoco.MjData, idx: SceneIndex) -> dict[str, np.ndarray]:
    """World-frame force [N] (3,) that each weld applies to the box, from its constraint rows.

    The generalized force of a weld's rows, ``J_rowsᵀ f_rows``, restricted to the box's
    free-joint translational dofs (world-frame linear velocity), is the force on the box.
    Requires the scene's dense Jacobian (``option jacobian="dense"``).
    """
    nefc = d.nefc
    J = d.efc_J[: nefc * m.nv].reshape(nefc, m.nv)
    equality = d.efc_type[:nefc] == _EQUALITY
    ids, force = d.efc_id[:nefc], d.efc_force[:nefc]
    out = {}
    for side in SIDES:
        rows = equality & (ids == idx.welds[side])
        f = matvec(J[rows].T, force[rows])
        out[side] = f[idx.box_dof : idx.box_dof + 3].copy()
    return out


def squeeze_force(
    m: mujoco.MjModel,
    d: mujoco.MjData,
    idx: SceneIndex,
    forces: dict[str, np.ndarray] | None = None,
) -> float:
    """Internal force of the grasp [N]: ``(f_L − f_R)/2`` along the left-to-right grasp line.

    Positive when the flanges push the box together (compression), negative when they
    pull it apart. ``forces``: :func:`grasp_forces` of this state, if already computed.
    """
    f = grasp_forces(m, d, idx) if forces is None else forces
    p_l = d.site_xpos[idx.box_grasp_sites["left"]]
    p_r = d.site_xpos[idx.box_grasp_sites["right"]]
    e = (p_r - p_l) / norm(p_r - p_l)
    return float(dot(f["left"] - f["right"], e) / 2.0)
