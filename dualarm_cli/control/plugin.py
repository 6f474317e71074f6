"""The controller plugin protocol and the three built-in factories (paper §4, §6).

A controller enters the control and transport stages as a *factory*: a callable
``factory(context, settings)`` that the registry (:mod:`dualarm_cli.plugins.registry`) finds by a
built-in name (``blf``, ``pd``, ``computed_torque``), an entry point of the group
``dualarm.controllers``, or a ``module:attribute`` string in a run's ``controller`` field.

* ``context`` is a :class:`ControllerContext`: the Pinocchio model(s) of the plant the
  controller drives (what the run's model knows of any load included), the joint count,
  the control period, the gravity model (or ``None`` when the run turns gravity
  compensation off), the run's name, the reference and bounds on the control grid, and
  the gains the built-ins use (barrier PD, tuned PD, computed torque).
* ``settings`` is the run's ``settings:`` mapping from the config (``{}`` when absent).

It returns an object with the methods of
:class:`~dualarm_cli.control.base.JointController`: ``start(reference, bounds, dt)``
(called before the run; it must reset every state) and ``torque(k, q, dq)`` returning
``dof`` torques [N·m]. ``name`` and ``uses_barrier`` are optional attributes (default the
run's name and ``False``). A plug-in's ``torque`` is probed once on the reference before
any simulation, so a wrong shape is a one-line error, not a crash mid-run.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from typing import Any, Protocol

import numpy as np
import pinocchio as pin

from dualarm_cli.control.blf_pd import BLFController, BLFGains
from dualarm_cli.control.computed_torque import ComputedTorqueController, ComputedTorqueGains
from dualarm_cli.control.pd import PDController, PDGains
from dualarm_cli.control.reference import ErrorBounds, JointReference


class PinocchioModel(Protocol):
    """What a controller may use of an arm: Pinocchio's ``model`` and its ``data``."""

    model: pin.Model
    data: pin.Data


@dataclass(frozen=True)
class ControllerContext:
    """What a controller factory gets to build the controller of one run.

    Attributes:
        run_name: The run's name (use it as the controller's ``name``).
        arms: The Pinocchio arm(s) of the slot, in joint order (one arm, or left then
            right when both arms share one slot), each with the run's load model.
        model: One Pinocchio model over all ``dof`` joints (the arm, or both stacked) for
            gravity and inverse dynamics in one call.
        dof: Joints the controller drives (7 per arm).
        control_dt_s: Control period [s].
        gravity: The model whose ``g(q)`` is to be added, or ``None`` (run without
            gravity compensation).
        reference: Desired motion on the control grid, arrays (n, dof).
        bounds: Error bounds of eq (14) on the same grid, or ``None``.
        tau_max: Torque limits [N·m] (dof,).
        blf_gains: The barrier PD's gains (``controllers.blf``), (dof,) arrays.
        pd_gains: The PD gains of the run (``controllers.pd`` tuned on ``arms``, or the
            run's ``pd_gains`` choice), (dof,) arrays.
        computed_torque: The computed-torque outer loop (``controllers.computed_torque``).
    """

    run_name: str
    arms: tuple[Any, ...]
    model: PinocchioModel
    dof: int
    control_dt_s: float
    gravity: PinocchioModel | None
    reference: JointReference
    bounds: ErrorBounds | None
    tau_max: np.ndarray
    blf_gains: BLFGains
    pd_gains: PDGains
    computed_torque: ComputedTorqueGains

    def gravity_torque(self, q: np.ndarray) -> np.ndarray:
        """``g(q)`` [N·m] (dof,) of :attr:`gravity`, zeros when it is ``None``."""
        if self.gravity is None:
            return np.zeros(self.dof)
        return pin.computeGeneralizedGravity(self.gravity.model, self.gravity.data, q)


def blf(context: ControllerContext, settings: dict[str, Any]) -> BLFController:
    """The barrier-Lyapunov PD of eq (21) with ``context.blf_gains``."""
    return BLFController(context.blf_gains, context.gravity, context.run_name)


def pd(context: ControllerContext, settings: dict[str, Any]) -> PDController:
    """Joint PD with ``context.pd_gains`` (+ ``g(q)`` unless gravity is off)."""
    return PDController(context.pd_gains, context.gravity, context.run_name)


def computed_torque(
    context: ControllerContext, settings: dict[str, Any]
) -> ComputedTorqueController:
    """Computed torque on ``context.model`` (always the full model, gravity included)."""
    return ComputedTorqueController(
        context.model, **asdict(context.computed_torque), name=context.run_name
    )
