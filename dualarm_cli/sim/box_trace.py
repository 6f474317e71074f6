"""What the box and the grasp did during a transport run (paper §6, Figures 9–10(g)).

During the run :class:`StateRecorder` only copies MuJoCo's state (``qpos``, ``qvel``,
``ctrl``) every few control steps into preallocated arrays: cheap enough to leave the
real-time factor alone. Afterwards :func:`replay` recomputes, at each recorded state, with
one ``mj_forward``: the box's centre and tilt, the force each weld applies to the box, the
internal (squeeze) force of the grasp, the support's contact force (the load transfer),
each weld's violation and both flanges' positions. The recorded states also drive the
rendered frames (Figure 9, the animation).
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from dualarm_cli.numerics import matvec
from dualarm_cli.robot.model import vector_norm
from dualarm_cli.runtime.mujoco_import import mujoco
from dualarm_cli.sim.dual_scene import SIDES, SceneIndex, box_pose, grasp_forces, squeeze_force


class StateRecorder:
    """Copies ``(time, qpos, qvel, ctrl)`` every ``every`` control steps (``on_step`` hook).

    The runner calls ``on_step(k, data)`` after the physics step of control step ``k``;
    call :meth:`record` once before the run for the initial state.

    Args:
        model: The scene. n_steps: Control steps of the run. every: Decimation (≥ 1).
    """

    def __init__(self, model: mujoco.MjModel, n_steps: int, every: int) -> None:
        self.every = max(1, int(every))
        size = n_steps // self.every + 2
        self.t = np.zeros(size)
        self.qpos = np.zeros((size, model.nq))
        self.qvel = np.zeros((size, model.nv))
        self.ctrl = np.zeros((size, model.nu))
        self.count = 0

    def record(self, data: mujoco.MjData) -> None:
        i = self.count
        if i < len(self.t):
            self.t[i] = data.time
            self.qpos[i] = data.qpos
            self.qvel[i] = data.qvel
            self.ctrl[i] = data.ctrl
            self.count = i + 1

    def on_step(self, k: int, data: mujoco.MjData) -> None:
        self.record(data)

    def states(self) -> RecordedStates:
        n = self.count
        return RecordedStates(
            self.t[:n].copy(), self.qpos[:n].copy(), self.qvel[:n].copy(), self.ctrl[:n].copy()
        )


class RecordedStates(NamedTuple):
    """Recorded MuJoCo states: times [s] (m,), qpos (m, nq), qvel (m, nv), ctrl (m, nu)."""

    t: np.ndarray
    qpos: np.ndarray
    qvel: np.ndarray
    ctrl: np.ndarray


class BoxTrace(NamedTuple):
    """The box and the grasp at the recorded states, world frame.

    Attributes:
        t: Times [s] (m,).
        centre_m: Box centre [m] (m, 3). tilt_deg: Angle of the box's z axis from the
            world's [deg] (m,).
        weld_force_n: Force of each weld on the box [N], ``{side: (m, 3)}``.
        squeeze_n: Internal force along the grasp line [N] (m,), + = compression.
        support_force_n: Normal force of the support on the box [N] (m,).
        weld_gap_m: Translational violation of each weld [m], ``{side: (m,)}``.
        weld_twist_deg: Rotational violation of each weld [deg], ``{side: (m,)}``.
        flange_m: Flange positions [m], ``{side: (m, 3)}``.
    """

    t: np.ndarray
    centre_m: np.ndarray
    tilt_deg: np.ndarray
    weld_force_n: dict[str, np.ndarray]
    squeeze_n: np.ndarray
    support_force_n: np.ndarray
    weld_gap_m: dict[str, np.ndarray]
    weld_twist_deg: dict[str, np.ndarray]
    flange_m: dict[str, np.ndarray]


def weld_violation(m: mujoco.MjModel, d: mujoco.MjData, weld: int) -> tuple[float, float]:
    """Translational [m] and rotational [deg] violation of one body–body weld.

    Translational: distance between the anchor on body 2 (``eq_data[0:3]``) and its
    partner point on body 1 (``eq_data[3:6]``). Rotational: angle of
    ``q_rel⁻¹ (q1⁻¹ q2)`` with ``q_rel = eq_data[6:10]``.
    """
    b1, b2 = m.eq_obj1id[weld], m.eq_obj2id[weld]
    p1 = d.xpos[b1] + matvec(d.xmat[b1].reshape(3, 3), m.eq_data[weld, 3:6])
    p2 = d.xpos[b2] + matvec(d.xmat[b2].reshape(3, 3), m.eq_data[weld, 0:3])
    q1_inv, rel, err, rel_inv = np.zeros(4), np.zeros(4), np.zeros(4), np.zeros(4)
    mujoco.mju_negQuat(q1_inv, d.xquat[b1])
    mujoco.mju_mulQuat(rel, q1_inv, d.xquat[b2])
    mujoco.mju_negQuat(rel_inv, m.eq_data[weld, 6:10])
    mujoco.mju_mulQuat(err, rel_inv, rel)
    angle = 2.0 * np.arctan2(vector_norm(err[1:]), abs(err[0]))
    return vector_norm(p1 - p2), float(np.degrees(angle))


def support_force(
    m: mujoco.MjModel, d: mujoco.MjData, idx: SceneIndex, box_geoms: frozenset | None = None
) -> float:
    """Sum of the normal forces [N] of every contact between the support and the box.

    ``box_geoms``: the box's geom ids, if already looked up (:func:`box_geom_ids`).
    """
    box = box_geom_ids(m, idx) if box_geoms is None else box_geoms
    f6, total = np.zeros(6), 0.0
    for i in range(d.ncon):
        c = d.contact[i]
        pair = {int(c.geom1), int(c.geom2)}
        if idx.support_geom in pair and pair & box:
            mujoco.mj_contactForce(m, d, i, f6)
            total += f6[0]
    return float(total)


def box_geom_ids(m: mujoco.MjModel, idx: SceneIndex) -> frozenset:
    """Ids of the box's geoms."""
    return frozenset(np.flatnonzero(m.geom_bodyid == idx.box_body).tolist())


def replay(
    m: mujoco.MjModel, idx: SceneIndex, states: RecordedStates, eq_active: np.ndarray
) -> BoxTrace:
    """Box, grasp and flanges at every recorded state (one ``mj_forward`` each).

    Args:
        m: The scene as it was run (weld anchors and the support's pose live in the model).
        idx: Its indices. states: The recorded states.
        eq_active: Which equality constraints were active during the run (nequality,).
    """
    d = mujoco.MjData(m)
    d.eq_active[:] = eq_active
    n = len(states.t)
    centre, tilt = np.zeros((n, 3)), np.zeros(n)
    force = {s: np.zeros((n, 3)) for s in SIDES}
    gap, twist = {s: np.zeros(n) for s in SIDES}, {s: np.zeros(n) for s in SIDES}
    flange = {s: np.zeros((n, 3)) for s in SIDES}
    squeeze, support = np.zeros(n), np.zeros(n)
    box_geoms = box_geom_ids(m, idx)
    for i in range(n):
        d.time = states.t[i]
        d.qpos[:], d.qvel[:], d.ctrl[:] = states.qpos[i], states.qvel[i], states.ctrl[i]
        mujoco.mj_forward(m, d)
        centre[i], tilt[i] = box_pose(d, idx)
        f = grasp_forces(m, d, idx)
        for side in SIDES:
            force[side][i] = f[side]
            gap[side][i], twist[side][i] = weld_violation(m, d, idx.welds[side])
            flange[side][i] = d.site_xpos[idx.arms[side].flange_site]
        squeeze[i] = squeeze_force(m, d, idx, f)
        support[i] = support_force(m, d, idx, box_geoms)
    return BoxTrace(states.t.copy(), centre, tilt, force, squeeze, support, gap, twist, flange)
