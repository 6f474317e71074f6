"""One factory of a run's controller for the control and transport stages (paper §4, §6).

Both stages describe a run the same way (a controller name or ``module:attribute``, its
``settings``, gravity compensation; transport adds a box model). Here the configs become
what the library needs: the box models of each arm (:mod:`dualarm_cli.robot.payload`),
the tuned PD gains, a :class:`~dualarm_cli.control.plugin.ControllerContext`, and the
controller itself through the registry (:func:`dualarm_cli.plugins.registry.get_controller`), so
a plug-in controller is built exactly where a built-in is. Plug-ins are resolved and
their torque probed before any simulation: a bad one is one :class:`PluginError` line.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import replace
from importlib.metadata import entry_points
from typing import Any, NamedTuple

import numpy as np

from dualarm_cli.config.common import BaseRunConfig
from dualarm_cli.config.control import ControllersConfig, PDConfig
from dualarm_cli.control.base import JointController
from dualarm_cli.control.checked import CheckedController
from dualarm_cli.control.fair_gains import fair_gains
from dualarm_cli.control.pd import PDGains, tune_pd
from dualarm_cli.control.plugin import ControllerContext
from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.errors import PluginError
from dualarm_cli.plugins import registry
from dualarm_cli.robot.model import Arm
from dualarm_cli.robot.payload import StackedArms, arm_with_payload, box_share
from dualarm_cli.runtime.plugin_calls import plugin_call
from dualarm_cli.sim.dual_scene import SIDES

#: Configurations sampled along the reference to tune PD (pole placement, worst inertia).
PD_DESIGN_SAMPLES = 200


def resolve_controllers(runs: Iterable[BaseRunConfig]) -> dict[str, Any]:
    """Every run's factory, imported and checked now (before any simulation).

    Raises:
        PluginError: A controller string names no module, attribute or callable
            ``(context, settings)``; the message names the string.
    """
    return {run.controller: registry.get_controller(run.controller) for run in runs}


def controller_modules(runs: Iterable[BaseRunConfig]) -> tuple[str, ...]:
    """Modules outside the package whose code the runs' controllers run (cache keys)."""
    names = set()
    for run in runs:
        spec = run.controller
        # The module the string names and the one defining the factory (a re-export differs).
        found = {getattr(registry.get_controller(spec), "__module__", None)}
        if ":" in spec:
            found.add(spec.partition(":")[0])
        found.update(
            ep.value.partition(":")[0]
            for ep in entry_points(group=registry.CONTROLLER_GROUP)
            if ep.name == spec
        )
        names.update(m for m in found if m and m.split(".")[0] != "dualarm_cli")
    return tuple(sorted(names))


def tuned_pd_gains(p: PDConfig, arm: Arm, q_samples: np.ndarray) -> PDGains:
    """Explicit gains, or pole placement on this arm's inertia (any load included)."""
    explicit = p.explicit_gains()
    if explicit is not None:
        return explicit
    return tune_pd(arm, q_samples, p.bandwidth_rad_s, p.damping_ratio)


def design_samples(reference: JointReference) -> np.ndarray:
    """The reference's joints thinned to about :data:`PD_DESIGN_SAMPLES` configurations."""
    return reference.q[:: max(1, len(reference.t) // PD_DESIGN_SAMPLES)]


class BoxModels(NamedTuple):
    """Per side: the arm alone and with its share of the box; stacked versions of both."""

    bare: dict[str, Arm]
    loaded: dict[str, Arm]
    bare_stacked: StackedArms
    loaded_stacked: StackedArms


def box_models(
    arms: dict[str, Arm],
    box_model: str,
    box_mass_kg: float,
    T_flange_box: dict[str, np.ndarray],
    box_inertia_kgm2: np.ndarray,
) -> BoxModels:
    """What each arm's model knows of the box (``none``, ``half_at_grasp``, ``half_at_centre``)."""
    loaded = {
        side: arm_with_payload(
            arms[side], box_share(box_model, box_mass_kg, T_flange_box[side], box_inertia_kgm2)
        )
        for side in SIDES
    }
    return BoxModels(
        arms,
        loaded,
        StackedArms(arms["left"], arms["right"]),
        StackedArms(loaded["left"], loaded["right"]),
    )


def with_terms(gains, terms: str):
    """The barrier law's gains with only ``terms`` of its barrier term A and adaptive term
    v̂ kept (``both``, ``barrier_only``, ``adaptive_only``, ``neither``): the ablation."""
    if terms in ("adaptive_only", "neither"):
        gains = replace(gains, barrier_gain=0.0)
    if terms in ("barrier_only", "neither"):
        gains = replace(gains, adaptive_law="none")
    return gains


def make_context(
    run: BaseRunConfig,
    controllers: ControllersConfig,
    arms: Sequence[Arm],
    model: Any,
    reference: JointReference,
    bounds: ErrorBounds | None,
    control_dt_s: float,
    pd_gains: PDGains,
) -> ControllerContext:
    """The context of one run on one slot of ``len(arms)`` arms (joints in arm order).

    A run with ``gains: fair`` gets the barrier PD's gains mapped from ``pd_gains``
    (:func:`~dualarm_cli.control.fair_gains.fair_gains`) on these ``bounds``.
    """
    blf_gains = controllers.blf.to_gains(len(arms))
    if run.gains == "fair":
        blf_gains = fair_gains(blf_gains, pd_gains, bounds)
    blf_gains = with_terms(blf_gains, getattr(run, "blf_terms", "both"))
    return ControllerContext(
        run_name=run.name,
        arms=tuple(arms),
        model=model,
        dof=sum(a.model.nv for a in arms),
        control_dt_s=float(control_dt_s),
        gravity=model if run.gravity_compensation else None,
        reference=reference,
        bounds=bounds,
        tau_max=np.concatenate([a.limits.tau_max for a in arms]),
        blf_gains=blf_gains,
        pd_gains=pd_gains,
        computed_torque=controllers.computed_torque.to_gains(),
    )


def build_controller(run: BaseRunConfig, context: ControllerContext) -> JointController:
    """The run's controller from its factory; a plug-in's is probed, then wrapped so that
    every later call is checked too (:class:`~dualarm_cli.control.checked.CheckedController`)."""
    factory = registry.get_controller(run.controller)
    if registry.is_builtin("controller", run.controller):
        return factory(context, dict(run.settings))
    with plugin_call(run.controller, "the factory"):
        ctrl = factory(context, dict(run.settings))
    return probe(run.controller, ctrl, context)


def probe(spec: str, ctrl: Any, context: ControllerContext) -> CheckedController:
    """Checks a plug-in's controller: ``start``/``torque`` exist and ``torque`` gives
    ``dof`` finite values on the reference's first sample (``start`` runs again later).

    Returns:
        The controller wrapped in its checks.

    Raises:
        PluginError: One line naming ``spec`` and what was expected.
    """
    expected = "an object with start(reference, bounds, dt) and torque(k, q, dq)"
    if not (callable(getattr(ctrl, "start", None)) and callable(getattr(ctrl, "torque", None))):
        kind = type(ctrl).__name__
        raise PluginError(spec, f"the factory returned a {kind}; expected {expected}")
    checked = CheckedController(spec, ctrl, context.dof)
    ref = context.reference
    checked.start(ref, context.bounds, context.control_dt_s)
    tau = checked.torque(0, ref.q[0].copy(), ref.dq[0].copy())
    if not np.all(np.isfinite(tau)):
        raise PluginError(
            spec, f"torque() at step 0 returned {tau}; expected {context.dof} finite torques [N·m]"
        )
    return checked
