"""Example (c): your own controller in the control stage's comparison (paper §4, §6).

A plug-in controller is a factory ``make(context, settings)`` returning an object with
``start(reference, bounds, dt)`` and ``torque(k, q, dq)`` (see
:mod:`dualarm_cli.control.plugin`). This one is the stage's tuned PD plus a velocity
feed-forward ``K_v θ̇d`` (it offsets the joints' viscous friction along the reference)
and gravity. Run it beside the built-ins from any folder::

    dualarm control --set 'extra_runs=[{name: ff_pd, settings: {kv: 2.0},
        controller: "dualarm_cli.examples.my_controller:make"}]'

or, in the checkout, with ``--config examples/my_controller.yaml`` (``settings: {kv: 2.0}``
is passed to :func:`make`).
"""

import numpy as np


class FeedForwardPD:
    """τ = −K_p (θ − θd) − K_d (θ̇ − θ̇d) + K_v θ̇d + g(q)."""

    def __init__(self, context, kv):
        self.name, self.context, self.kv = context.run_name, context, np.full(context.dof, kv)

    def start(self, reference, bounds, dt):
        self.ref = reference

    def torque(self, k, q, dq):
        g, r = self.context.pd_gains, self.ref
        tau = -g.kp * (q - r.q[k]) - g.kd * (dq - r.dq[k]) + self.kv * r.dq[k]
        return tau + self.context.gravity_torque(q)


def make(context, settings):
    return FeedForwardPD(context, float(settings.get("kv", 0.0)))
