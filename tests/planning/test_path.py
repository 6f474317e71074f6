"""Eq (30) as ruled: equal steps, fixed orientation."""

from __future__ import annotations

import numpy as np

from dualarm_cli.planning.path import master_path


def test_equal_steps_fixed_orientation():
    T0 = np.eye(4)
    T0[:3, :3] = np.diag([-1.0, 1.0, -1.0])
    T0[:3, 3] = [0.1, 0.5, 0.5]
    P = master_path(T0, (0.0, 0.0, 0.3), 50)
    assert P.shape == (51, 4, 4)
    np.testing.assert_allclose(P[0], T0)
    np.testing.assert_allclose(P[-1, :3, 3], [0.1, 0.5, 0.8])
    steps = np.diff(P[:, :3, 3], axis=0)
    np.testing.assert_allclose(steps, np.tile([0.0, 0.0, 0.006], (50, 1)), atol=1e-15)
    np.testing.assert_array_equal(P[:, :3, :3], np.broadcast_to(T0[:3, :3], (51, 3, 3)))
