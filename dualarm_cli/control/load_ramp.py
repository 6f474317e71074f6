"""Taking up a grasped load: the load's gravity term faded into a controller's model (§6).

In the transport of paper §6 the box rests on a support when the grasp closes; the arms
take its weight before the lift starts. A controller whose gravity model includes its
share of the box (:mod:`dualarm_cli.robot.payload`) would, from the first step, push the
box up with that share while the support still carries it. :class:`LoadRamp` wraps such a
controller and removes the not-yet-taken part of the load's gravity,

    τ = τ_inner(q, θ̇) − (1 − σ(t)) (ĝ_with_load(q) − ĝ_arm(q)),

with ``σ`` rising smoothly (``3x² − 2x³``, zero slope at both ends, so the torque has no
kink) from 0 at ``start_s`` to 1 at ``start_s + duration_s``. After the ramp the inner
controller runs unchanged (one comparison of overhead per step).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.errors import ModelError


def smoothstep(x: np.ndarray) -> np.ndarray:
    """``3x² − 2x³`` on ``x`` clipped to [0, 1]: 0 → 1 with zero slope at both ends."""
    x = np.clip(np.asarray(x, float), 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def load_share(t: np.ndarray, start_s: float, duration_s: float) -> np.ndarray:
    """σ(t) [-] (n,): the share of the load the controller models at times ``t`` [s] (n,).

    ``duration_s = 0`` gives a step at ``start_s``.
    """
    t = np.asarray(t, float)
    if duration_s < 0:
        raise ModelError(f"load ramp duration must be ≥ 0 s, got {duration_s}")
    if duration_s == 0:
        return (t >= start_s).astype(float)
    return smoothstep((t - start_s) / duration_s)


class LoadRamp:
    """A joint controller whose modelled load is faded in over a ramp.

    Args:
        inner: The controller, built with the model *including* the load as its gravity.
        with_load, without_load: Objects with Pinocchio ``model`` and ``data`` of the arm(s)
            with and without the load (an :class:`~dualarm_cli.robot.model.Arm` or
            :class:`~dualarm_cli.robot.payload.StackedArms`), same joint count as ``inner``.
        start_s, duration_s: When the ramp starts and how long it lasts [s].
    """

    def __init__(self, inner, with_load, without_load, start_s: float, duration_s: float):
        if with_load.model.nv != without_load.model.nv:
            raise ModelError("the models with and without the load must have the same joints")
        self.inner, self.with_load, self.without_load = inner, with_load, without_load
        self.start_s, self.duration_s = float(start_s), float(duration_s)
        # optional on a plug-in controller (dualarm_cli.control.plugin)
        self.name = getattr(inner, "name", "")
        self.uses_barrier = getattr(inner, "uses_barrier", False)

    def start(self, reference: JointReference, bounds: ErrorBounds | None, dt: float) -> None:
        self.inner.start(reference, bounds, dt)
        self.missing = 1.0 - load_share(reference.t, self.start_s, self.duration_s)
        done = np.flatnonzero(self.missing <= 0.0)
        self.k_end = int(done[0]) if len(done) else len(reference.t)

    def torque(self, k: int, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        tau = self.inner.torque(k, q, dq)
        if k < self.k_end:
            w, o = self.with_load, self.without_load
            g_load = pin.computeGeneralizedGravity(w.model, w.data, q) - (
                pin.computeGeneralizedGravity(o.model, o.data, q)
            )
            tau -= self.missing[k] * g_load
        return tau
