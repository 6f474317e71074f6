"""A plugged-in controller behind a checked boundary (the protocol of :mod:`.plugin`).

The closed loop hands each torque to compiled code (:mod:`dualarm_cli.sim.step_kernel`),
which trusts the array's dtype and length. A plugin's ``torque`` may return anything at any
step, so :class:`CheckedController` converts every result to a C-contiguous float64 array
and checks its shape before the runner sees it, and turns whatever ``start`` or ``torque``
raises into one :class:`~dualarm_cli.errors.PluginError` naming the plugin, the call, the
step and the time. Non-finite torques pass: the runner stops the run there as a blow-up.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from dualarm_cli.control.reference import ErrorBounds, JointReference
from dualarm_cli.errors import PluginError
from dualarm_cli.runtime.plugin_calls import failure, plugin_call, real_array


class CheckedController:
    """Wraps a plugin's controller; ``name``, ``uses_barrier`` and any other attribute
    are the plugin's own.

    Args:
        spec: The plugin's name or ``module:attribute`` string (named by every error).
        inner: The object its factory returned (``start`` and ``torque`` checked to exist).
        dof: Torques each call must return.
    """

    def __init__(self, spec: str, inner: Any, dof: int) -> None:
        self._spec, self._inner, self._dof, self._dt = spec, inner, int(dof), 0.0

    def __getattr__(self, attr: str) -> Any:
        if attr.startswith("_"):  # never forward private names (pickling probes them)
            raise AttributeError(attr)
        return getattr(self._inner, attr)

    def start(self, reference: JointReference, bounds: ErrorBounds | None, dt: float) -> None:
        """The plugin's ``start``; any exception it raises is one :class:`PluginError`."""
        self._dt = float(dt)
        with plugin_call(self._spec, "start()"):
            self._inner.start(reference, bounds, dt)

    def torque(self, k: int, q: np.ndarray, dq: np.ndarray) -> np.ndarray:
        """The plugin's torque at step ``k`` [N·m] (dof,), float64, C-contiguous.

        The plugin gets copies of ``q`` and ``dq`` [rad], [rad/s] (dof,): the runner's
        are views of the simulator's state.

        Raises:
            PluginError: ``torque`` raised, or returned something other than ``dof`` real
                numbers; the message names the step and time.
            PluginInterrupt: ``torque`` raised ``KeyboardInterrupt``.
        """
        try:
            out = self._inner.torque(k, q.copy(), dq.copy())
        except (Exception, SystemExit, KeyboardInterrupt) as exc:
            raise failure(self._spec, self._call(k), exc) from None
        tau = real_array(out)
        if tau is None or tau.shape != (self._dof,):
            what = f"shape {tau.shape}" if tau is not None else _kind(out)
            raise PluginError(
                self._spec,
                f"{self._call(k)} returned {what}; expected {self._dof} finite torques [N·m]",
            )
        return tau

    def _call(self, k: int) -> str:
        return f"torque() at step {k} (t = {k * self._dt:.4g} s)"


def _kind(value: Any) -> str:
    """What a value is, for a message: its type, and an array's dtype."""
    dtype = getattr(value, "dtype", None)
    return f"{type(value).__name__} of {dtype}" if dtype is not None else type(value).__name__
