"""A plant that is not the controller's model: wrong link inertias, friction, delay, sensors.

Beyond the paper (robustness cases): the paper's laws (§4) and its §6 test assume the
controller's model of the arm (its gravity ``g(q)``, inertia ``M(q)``) is the arm. Here
only the simulated plant is changed, the controllers keep the nominal Pinocchio model:

* **link inertias**: every moving link's mass and rotational inertia in the MuJoCo model ×
  ``link_mass_scale`` (the arm's bodies only, not a payload or the box);
* **joint friction**: Coulomb friction (MuJoCo ``dof_frictionloss`` [N·m]) and extra viscous
  damping (``dof_damping`` [N·m·s/rad]) on the plant's joints;
* **control delay**: the torque applied over a control step is the one computed from the
  previous step's measurement (:class:`DelayedController`), a 1-sample transport delay;
* **torque sensing**: the weighing of an unknown box
  (:mod:`dualarm_cli.control.load_estimate`) reads joint torques; :func:`torque_sensor_error`
  is the bias plus white noise its sensor adds (drawn from a seeded Generator).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.errors import ModelError
from dualarm_cli.runtime.mujoco_import import mujoco
from dualarm_cli.sim.scene import ArmSlot


@dataclass(frozen=True)
class PlantMismatch:
    """How the plant differs from the controller's model (all neutral by default).

    Attributes:
        name: Case name (tables, logs).
        link_mass_scale: Factor on each arm link's mass and inertia in the plant (> 0).
        coulomb_nm: Coulomb friction per joint [N·m], (7,) ≥ 0.
        viscous_nms_rad: Viscous damping added per joint [N·m·s/rad], (7,) ≥ 0.
        delay_steps: Control steps between measurement and applied torque (≥ 0).
        torque_bias_nm: Bias of the estimator's joint-torque sensor [N·m], (7,).
        torque_noise_nm: Std of its white noise [N·m] (≥ 0).
    """

    name: str
    link_mass_scale: float = 1.0
    coulomb_nm: tuple[float, ...] = field(default=(0.0,) * 7)
    viscous_nms_rad: tuple[float, ...] = field(default=(0.0,) * 7)
    delay_steps: int = 0
    torque_bias_nm: tuple[float, ...] = field(default=(0.0,) * 7)
    torque_noise_nm: float = 0.0

    @property
    def senses_torque(self) -> bool:
        """Whether the torque sensor is imperfect (only the box's weighing reads it)."""
        return any(self.torque_bias_nm) or self.torque_noise_nm > 0


def link_bodies(model: mujoco.MjModel, slot: ArmSlot) -> np.ndarray:
    """The MuJoCo bodies moved by the slot's joints (one per joint, in joint order)."""
    return np.asarray(model.dof_bodyid[slot.dof], int)


def perturb_plant(model: mujoco.MjModel, slots: list[ArmSlot], mismatch: PlantMismatch) -> None:
    """Changes the compiled plant in place: link inertias and joint friction of each slot.

    The per-arm vectors (7,) are tiled over a slot of several arms (14 joints stacked).

    Raises:
        ModelError: A scale ≤ 0, a negative friction, or vectors of the wrong length.
    """
    m = mismatch
    if not m.link_mass_scale > 0:
        raise ModelError(f"link_mass_scale must be > 0, got {m.link_mass_scale}")
    for slot in slots:
        n = slot.dof.stop - slot.dof.start
        coulomb, viscous = (
            _tiled(v, n, what)
            for v, what in ((m.coulomb_nm, "coulomb_nm"), (m.viscous_nms_rad, "viscous"))
        )
        if (coulomb < 0).any() or (viscous < 0).any():
            raise ModelError("friction and damping must be ≥ 0")
        bodies = link_bodies(model, slot)
        model.body_mass[bodies] *= m.link_mass_scale
        model.body_inertia[bodies] *= m.link_mass_scale
        model.dof_frictionloss[slot.dof] += coulomb
        model.dof_damping[slot.dof] += viscous


def _tiled(values, n: int, what: str) -> np.ndarray:
    v = np.asarray(values, float)
    if len(v) == 0 or n % len(v):
        raise ModelError(f"{what} has {len(v)} values; a slot of {n} joints needs 7 per arm")
    return np.tile(v, n // len(v))


def torque_sensor_error(
    rng: np.random.Generator, n: int, dof: int, mismatch: PlantMismatch
) -> np.ndarray | None:
    """Bias + white noise of the joint-torque sensor on the control grid [N·m], (n, dof),
    or ``None`` for a perfect sensor (per-arm bias (7,) tiled over ``dof``)."""
    if not mismatch.senses_torque:
        return None
    bias = _tiled(mismatch.torque_bias_nm, dof, "torque_bias_nm")
    return bias + mismatch.torque_noise_nm * rng.standard_normal((n, dof))


class DelayedController:
    """A controller whose torque reaches the plant ``steps`` control steps late.

    At step k the inner controller computes from the measurement at k; the torque applied
    is the one computed at ``k − steps`` (the first one held until then). Other attributes
    (``estimate``, ``reference_shift``, ``gravity`` …) are the inner controller's.
    """

    def __init__(self, inner, steps: int) -> None:
        if steps < 0:
            raise ModelError(f"delay must be ≥ 0 control steps, got {steps}")
        self.inner, self.steps = inner, int(steps)
        self.name = getattr(inner, "name", "")
        self.uses_barrier = getattr(inner, "uses_barrier", False)

    def __getattr__(self, item: str):
        return getattr(self.__dict__["inner"], item)

    def start(self, reference: JointReference, bounds: ErrorBounds | None, dt: float) -> None:
        self.inner.start(reference, bounds, dt)
        self._queue: list[np.ndarray] = []

    def torque(self, k: int, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        tau = np.array(self.inner.torque(k, q, dq), dtype=float)
        self._queue.append(tau)
        if len(self._queue) > self.steps + 1:
            self._queue.pop(0)
        return self._queue[0]
