"""The compiled PD and computed-torque arithmetic against the NumPy lines it replaces.

The control tables of both backends must be the same to the last bit (the CI compares
its emulated machines' outputs bit for bit), so the compiled law is compared with
``DUALARM_KERNEL=numpy`` by equality, not by a tolerance.
"""

from __future__ import annotations

import numpy as np
import pytest

from dualarm_cli.control import PDController, PDGains, sinusoid_reference
from dualarm_cli.control.computed_torque import ComputedTorqueController
from dualarm_cli.runtime.kernel_switch import ENV


def _torques(make, backend: str, monkeypatch, rng_seed: int = 3) -> np.ndarray:
    monkeypatch.setenv(ENV, backend)  # read by start()
    ref = sinusoid_reference(np.linspace(0, 2, 41), 7)
    ctrl = make()
    ctrl.start(ref, None, 0.05)
    rng = np.random.default_rng(rng_seed)
    out = []
    for k in range(41):
        q, dq = ref.q[k] + rng.normal(0, 0.1, 7), ref.dq[k] + rng.normal(0, 0.5, 7)
        out.append(ctrl.torque(k, q, dq).copy())  # the compiled law reuses its buffer
    return np.array(out)


@pytest.mark.parametrize("with_gravity", [False, True])
def test_compiled_pd_gives_the_numpy_bits(arm, monkeypatch, with_gravity):
    rng = np.random.default_rng(1)
    gains = PDGains(rng.uniform(10, 900, 7), rng.uniform(1, 60, 7), np.full(7, np.nan))

    def make():
        return PDController(gains, arm if with_gravity else None)

    compiled = _torques(make, "numba", monkeypatch)
    reference = _torques(make, "numpy", monkeypatch)
    assert np.array_equal(compiled, reference)


@pytest.mark.parametrize("include_damping", [False, True])
def test_compiled_computed_torque_gives_the_numpy_bits(arm, monkeypatch, include_damping):
    def make():
        return ComputedTorqueController(arm, 12.0, 0.9, include_damping=include_damping)

    compiled = _torques(make, "numba", monkeypatch)
    reference = _torques(make, "numpy", monkeypatch)
    assert np.array_equal(compiled, reference)
