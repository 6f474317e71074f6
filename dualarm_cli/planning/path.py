"""The master arm's Cartesian path, paper §5.1 eq (30) with its typo corrected.

``p_i = p_0 + i (p_f − p_0) / N`` for ``i = 0..N``, orientation held at the start's.
(The printed eq (30) drops the ``i``; without it every waypoint after the first would be
the same point. See ``docs/decisions.md``.)
"""

from __future__ import annotations

import numpy as np


def master_path(T_world_left0: np.ndarray, displacement_m, n_steps: int) -> np.ndarray:
    """Straight-line flange poses of the master arm.

    Args:
        T_world_left0: Start pose of the left flange, (4, 4).
        displacement_m: ``p_f − p_0`` [m], (3,).
        n_steps: N, the number of equal steps.

    Returns:
        Poses ``T_world_left_i``, shape (N + 1, 4, 4).
    """
    s = np.arange(n_steps + 1) / n_steps
    poses = np.broadcast_to(T_world_left0, (n_steps + 1, 4, 4)).copy()
    poses[:, :3, 3] = T_world_left0[:3, 3] + s[:, None] * np.asarray(displacement_m, float)
    return poses
