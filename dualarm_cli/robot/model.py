"""Pinocchio model of one iiwa 14 arm, loaded from the project's MJCF (paper §2, §5.1).

The same MJCF file is what MuJoCo simulates; Pinocchio reads it with
``pin.buildModelFromMJCF`` and makes a frame of the ``flange`` site. An :class:`Arm` holds
the Pinocchio model, its scratch data and the base pose ``T_world_base``; its methods are
thin, shape-checked wrappers returning numpy arrays in world or flange (``LOCAL``) frames.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np
import pinocchio as pin

from dualarm_cli.errors import ModelError
from dualarm_cli.numerics import inv_se3, matmul, norm
from dualarm_cli.robot.iiwa14_data import N_JOINTS
from dualarm_cli.runtime.mujoco_import import mujoco

MODEL_DIR = Path(__file__).parent / "models"
FLANGE = "flange"
NQ = N_JOINTS


#: Largest model file read [bytes]: an arm's MJCF is a few kilobytes.
MAX_MODEL_BYTES = 1 << 20


def resolve_model_file(name: str | Path) -> Path:
    """A packaged model name (``iiwa14.xml``) or a path to an MJCF file, checked to parse.

    Raises:
        ModelError: the file is missing, not UTF-8 text, too large, or not an MJCF that
            MuJoCo can load (one line naming the file and the parser's first line).
    """
    p = Path(name)
    for candidate in (p, MODEL_DIR / p):
        if candidate.is_file():
            path = candidate.resolve()
            stat = path.stat()
            _check_mjcf(str(path), stat.st_mtime_ns, stat.st_size)
            return path
    packaged = sorted(f.name for f in MODEL_DIR.glob("*.xml"))
    raise ModelError(
        f"model file {str(name)!r} not found; packaged models are: {', '.join(packaged)}"
    )


@lru_cache(maxsize=32)
def _check_mjcf(path: str, mtime_ns: int, size: int) -> None:
    """Parses the MJCF once per file version; every failure is one line naming it."""
    del mtime_ns  # part of the cache key only
    if size > MAX_MODEL_BYTES:
        raise ModelError(f"{path}: model file is {size} bytes; at most {MAX_MODEL_BYTES} are read")
    try:
        Path(path).read_bytes().decode("utf-8")
    except UnicodeDecodeError:
        raise ModelError(f"{path}: not a text (UTF-8) MJCF file") from None
    try:
        mujoco.MjModel.from_xml_path(path)
    except Exception as exc:  # MuJoCo's parser raises ValueError with a multi-line text
        lines = [ln.strip() for ln in str(exc).strip().splitlines() if ln.strip()]
        first = " ".join(lines[:2]) if lines else type(exc).__name__
        raise ModelError(f"{path}: not a valid MJCF model ({first})") from None


@dataclass(frozen=True)
class ArmLimits:
    """Joint limits read from the MJCF, each shape (7,).

    Attributes:
        q_lower, q_upper: Position limits [rad].
        dq_max: Velocity limits [rad/s] (custom numeric ``velocity_limit_rad_s``).
        tau_max: Torque limits [N·m] (the motors' ``ctrlrange``).
    """

    q_lower: np.ndarray
    q_upper: np.ndarray
    dq_max: np.ndarray
    tau_max: np.ndarray


def read_limits(path: Path) -> ArmLimits:
    """Reads the joint, velocity and torque limits of an arm MJCF through MuJoCo."""
    m = mujoco.MjModel.from_xml_path(str(path))
    vel_id = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_NUMERIC, "velocity_limit_rad_s")
    if vel_id < 0 or m.nu != NQ:
        raise ModelError(f"{path}: needs 7 motors and a 'velocity_limit_rad_s' numeric")
    adr = m.numeric_adr[vel_id]
    return ArmLimits(
        q_lower=m.jnt_range[:NQ, 0].copy(),
        q_upper=m.jnt_range[:NQ, 1].copy(),
        dq_max=m.numeric_data[adr : adr + NQ].copy(),
        tau_max=m.actuator_ctrlrange[:, 1].copy(),
    )


def se3(T: np.ndarray) -> pin.SE3:
    return pin.SE3(T[:3, :3].copy(), T[:3, 3].copy())


def vector_norm(v: np.ndarray) -> float:
    """``‖v‖ = sqrt(v · v)`` of a float vector (:func:`dualarm_cli.numerics.norm`: the same
    bits on every CPU): IK and the replay of a lift call it at every iteration or state."""
    return norm(v)


def translation(xyz) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = xyz
    return T


class Arm:
    """One arm: Pinocchio model, scratch data and the pose of its base in the world.

    Args:
        model_file: Packaged model name or MJCF path.
        T_world_base: Base pose in the world frame, (4, 4).
    """

    def __init__(
        self, model_file: str | Path = "iiwa14.xml", T_world_base: np.ndarray | None = None
    ) -> None:
        self.model_file = resolve_model_file(model_file)
        try:
            self.model = pin.buildModelFromMJCF(str(self.model_file))
        except Exception as exc:  # Pinocchio's MJCF parser: one line naming the file
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            raise ModelError(f"{self.model_file}: Pinocchio cannot load it ({first})") from None
        if self.model.nq != NQ or not self.model.existFrame(FLANGE):
            raise ModelError(f"{self.model_file}: needs 7 joints and a '{FLANGE}' site")
        self.data = self.model.createData()
        self.flange_id = self.model.getFrameId(FLANGE)
        self.T_world_base = np.eye(4) if T_world_base is None else np.asarray(T_world_base, float)
        self.limits = read_limits(self.model_file)

    @functools.cached_property
    def T_base_world(self) -> np.ndarray:
        """``T_world_base⁻¹`` (4, 4), inverted once (IK maps every target through it)."""
        return inv_se3(self.T_world_base)

    def fk(self, q: np.ndarray) -> np.ndarray:
        """Flange pose ``T_world_flange`` (4, 4) at joints ``q`` [rad] (7,)."""
        pin.framesForwardKinematics(self.model, self.data, np.asarray(q, float))
        return matmul(self.T_world_base, self.data.oMf[self.flange_id].homogeneous)

    def jacobian_local(self, q: np.ndarray) -> np.ndarray:
        """Body Jacobian of the flange (6, 7), rows (v, ω) in the flange frame."""
        return pin.computeFrameJacobian(
            self.model, self.data, np.asarray(q, float), self.flange_id, pin.LOCAL
        )

    def flange_twist_accel(self, q, dq, ddq) -> tuple[np.ndarray, np.ndarray]:
        """Body twist (6,) and its time derivative (6,) of the flange, rows (v, ω).

        Pinocchio's ``LOCAL`` spatial acceleration is exactly d/dt of the body twist.
        """
        pin.forwardKinematics(
            self.model,
            self.data,
            np.asarray(q, float),
            np.asarray(dq, float),
            np.asarray(ddq, float),
        )
        v = pin.getFrameVelocity(self.model, self.data, self.flange_id, pin.LOCAL).vector
        a = pin.getFrameAcceleration(self.model, self.data, self.flange_id, pin.LOCAL).vector
        return v.copy(), a.copy()

    def mass_matrix(self, q: np.ndarray) -> np.ndarray:
        """Joint-space inertia (7, 7) [kg·m²], including the rotors' armature."""
        M = pin.crba(self.model, self.data, np.asarray(q, float))
        return np.triu(M) + np.triu(M, 1).T

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Gravity torques (7,) [N·m]."""
        return pin.computeGeneralizedGravity(self.model, self.data, np.asarray(q, float)).copy()

    def inverse_dynamics(self, q, dq, ddq) -> np.ndarray:
        """RNEA torques (7,) [N·m] for joints, velocities and accelerations, armature included."""
        return pin.rnea(
            self.model,
            self.data,
            np.asarray(q, float),
            np.asarray(dq, float),
            np.asarray(ddq, float),
        ).copy()

    def within_limits(self, q: np.ndarray, margin: float = 0.0) -> bool:
        q = np.asarray(q)
        return bool(
            np.all(q >= self.limits.q_lower + margin) and np.all(q <= self.limits.q_upper - margin)
        )
