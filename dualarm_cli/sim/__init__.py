"""MuJoCo scenes and the closed-loop runner (paper §6).

:mod:`dualarm_cli.runtime.mujoco_import` is imported first: it imports MuJoCo behind the GL
guard, so a ``MUJOCO_GL`` this machine cannot honour disables rendering instead of the import.
"""

from dualarm_cli.runtime import mujoco_import  # noqa: F401  (first: the guarded MuJoCo import)
from dualarm_cli.sim.perturbations import SensorNoise, joint_disturbance, sensor_noise
from dualarm_cli.sim.runner import BlowUpError, SimResult, SimSettings, SlotLog, SlotTask, simulate
from dualarm_cli.sim.scene import ArmSlot, Payload, arm_slot, build_model, set_armature

__all__ = [
    "ArmSlot",
    "BlowUpError",
    "Payload",
    "SensorNoise",
    "SimResult",
    "SimSettings",
    "SlotLog",
    "SlotTask",
    "arm_slot",
    "build_model",
    "joint_disturbance",
    "sensor_noise",
    "set_armature",
    "simulate",
]
