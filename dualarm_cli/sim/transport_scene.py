"""The transport scene of paper §6 set up for a run: solver, box, grasp, arm slots.

Builds on :mod:`dualarm_cli.sim.dual_scene` (the two arms, the 10 kg box on its support,
the two welds). What a transport run adds:

* the integrator and constraint-solver settings (stated in the config and the manifest);
* the box's mass (its inertia scaled with it), and its settling onto the support with
  the arms held still (a soft contact carries load only once it is slightly compressed;
  without this the run would start with the box dropping a fraction of a millimetre);
* the grasp: both welds engaged at the start pose with zero violation, then (default)
  re-anchored at the grasp points on the box's top face under each flange, and given a
  stiffness. A soft weld is a spring–damper about its anchor; anchoring it where the
  flange holds the box puts the grasp's compliance where a gripper's is (see
  ``docs/transport.md`` for why that matters for the load split);
* :func:`both_arms_slot`: both arms as one 14-joint slot of the runner (their joints,
  dofs and motors are contiguous, left first), so one controller call serves both arms.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np

from dualarm_cli.errors import ModelError
from dualarm_cli.numerics import inv_se3, matmul, matvec
from dualarm_cli.runtime.mujoco_import import mujoco
from dualarm_cli.sim.dual_scene import (
    SIDES,
    SceneIndex,
    engage_grasp,
    load_scene,
    set_start_state,
)
from dualarm_cli.sim.scene import ArmSlot, arm_slot

INTEGRATORS = {
    "implicitfast": mujoco.mjtIntegrator.mjINT_IMPLICITFAST,
    "implicit": mujoco.mjtIntegrator.mjINT_IMPLICIT,
    "euler": mujoco.mjtIntegrator.mjINT_EULER,
    "rk4": mujoco.mjtIntegrator.mjINT_RK4,
}
SOLVERS = {
    "newton": mujoco.mjtSolver.mjSOL_NEWTON,
    "cg": mujoco.mjtSolver.mjSOL_CG,
    "pgs": mujoco.mjtSolver.mjSOL_PGS,
}


@dataclass(frozen=True)
class SolverSettings:
    """MuJoCo's time stepping and constraint solver.

    Attributes:
        timestep_s: Physics step [s]. integrator: A key of :data:`INTEGRATORS`.
        solver: A key of :data:`SOLVERS`. iterations: Solver iterations per step (max).
        tolerance: Solver tolerance (relative cost decrease).
    """

    timestep_s: float = 0.001
    integrator: str = "implicitfast"
    solver: str = "newton"
    iterations: int = 100
    tolerance: float = 1e-8


@dataclass(frozen=True)
class GraspSettings:
    """The two welds that hold the box.

    Attributes:
        anchor: ``grasp_site`` (the box's top face under each flange) or ``box_origin``
            (the box's centre, as :func:`~dualarm_cli.sim.dual_scene.engage_grasp` sets it).
        timeconst_s, dampratio: The welds' ``solref`` (time constant [s], damping ratio).
        solimp: The welds' ``solimp`` (d0, d_width, width [m]).
    """

    anchor: Literal["grasp_site", "box_origin"] = "grasp_site"
    timeconst_s: float = 0.002
    dampratio: float = 1.0
    solimp: tuple[float, float, float] = (0.95, 0.99, 0.001)


class TransportScene:
    """A compiled dual-arm scene in its start state with the grasp engaged.

    Attributes:
        model, data: MuJoCo model and state (box on its support, welds active).
        index: Indices of the arms, box, welds and support.
        T_flange_box: Pose of the box centre in each flange frame at the start, (4, 4).
        box_inertia_kgm2: The box's inertia about its centre, its own axes, (3, 3).
    """

    def __init__(self, model, data, index, T_flange_box, box_inertia_kgm2) -> None:
        self.model, self.data, self.index = model, data, index
        self.T_flange_box, self.box_inertia_kgm2 = T_flange_box, box_inertia_kgm2

    @property
    def box_mass_kg(self) -> float:
        return float(self.model.body_mass[self.index.box_body])


def _pose(xpos: np.ndarray, xmat: np.ndarray) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = xmat.reshape(3, 3), xpos
    return T


def anchor_at_grasp_sites(m: mujoco.MjModel, d: mujoco.MjData, idx: SceneIndex) -> None:
    """Moves each weld's anchor to the box's grasp site, keeping the current relative pose.

    A weld holds its anchor point on body 2 (the box, ``eq_data[0:3]``) on a point fixed in
    body 1 (the flange link, ``eq_data[3:6]``); both are set to the grasp site's present
    position, so the weld still starts with zero violation.
    """
    for side in SIDES:
        e, link, site = idx.welds[side], idx.arms[side].link7, idx.box_grasp_sites[side]
        R_link = d.xmat[link].reshape(3, 3)
        m.eq_data[e, 0:3] = m.site_pos[site]
        m.eq_data[e, 3:6] = matvec(R_link.T, d.site_xpos[site] - d.xpos[link])
    mujoco.mj_forward(m, d)


def settle_box(m: mujoco.MjModel, d: mujoco.MjData, idx: SceneIndex, duration_s: float) -> None:
    """Lets the free box come to rest on its support while both arms are held in place.

    Each physics step the arms' joints are put back where they were, at rest; afterwards
    the box's velocity is zeroed and the time reset to 0.
    """
    arm_q = np.concatenate([idx.arms[s].qpos for s in SIDES])
    arm_v = np.concatenate([idx.arms[s].dof for s in SIDES])
    q_hold = d.qpos[arm_q].copy()
    for _ in range(round(duration_s / m.opt.timestep)):
        mujoco.mj_step(m, d)
        d.qpos[arm_q], d.qvel[arm_v] = q_hold, 0.0
    d.qvel[:] = 0.0
    d.time = 0.0
    mujoco.mj_forward(m, d)


def build_transport_scene(
    q_left: np.ndarray,
    q_right: np.ndarray,
    box_mass_kg: float,
    solver: SolverSettings,
    grasp: GraspSettings,
    settle_s: float = 0.5,
) -> TransportScene:
    """Loads the scene, applies the settings, puts arms and box at the start, grasps.

    Args:
        q_left, q_right: Start joints of both arms [rad], (7,) each.
        box_mass_kg: Mass of the box [kg] (> 0); its inertia is scaled from the scene's.
        solver, grasp: Solver and grasp settings.
        settle_s: How long the box settles on its support before the grasp closes [s].

    Raises:
        ModelError: An unknown integrator, solver or anchor, or a weld time constant below
            two physics steps (MuJoCo would silently stiffen it to that).
    """
    for name, value, table in (
        ("integrator", solver.integrator, INTEGRATORS),
        ("solver", solver.solver, SOLVERS),
    ):
        if value not in table:
            raise ModelError(f"unknown {name} {value!r}; {name}s are: {', '.join(table)}")
    if grasp.anchor not in ("grasp_site", "box_origin"):
        raise ModelError(f"unknown anchor {grasp.anchor!r}; anchors are: grasp_site, box_origin")
    if grasp.timeconst_s < 2 * solver.timestep_s:
        raise ModelError(
            f"weld time constant {grasp.timeconst_s:g} s is below 2 × timestep "
            f"{solver.timestep_s:g} s"
        )
    if box_mass_kg <= 0:
        raise ModelError(f"box mass must be > 0 kg, got {box_mass_kg}")
    m, idx = load_scene()
    m.opt.timestep = solver.timestep_s
    m.opt.integrator = INTEGRATORS[solver.integrator]
    m.opt.solver = SOLVERS[solver.solver]
    m.opt.iterations, m.opt.tolerance = solver.iterations, solver.tolerance
    scale = box_mass_kg / m.body_mass[idx.box_body]
    m.body_mass[idx.box_body] = box_mass_kg
    m.body_inertia[idx.box_body] *= scale
    for side in SIDES:
        m.eq_solref[idx.welds[side]] = (grasp.timeconst_s, grasp.dampratio)
        m.eq_solimp[idx.welds[side], :3] = grasp.solimp
    d = mujoco.MjData(m)
    set_start_state(m, d, idx, np.asarray(q_left, float), np.asarray(q_right, float))
    settle_box(m, d, idx, settle_s)
    engage_grasp(m, d, idx)
    if grasp.anchor == "grasp_site":
        anchor_at_grasp_sites(m, d, idx)
    T_world_box = _pose(d.xpos[idx.box_body], d.xmat[idx.box_body])
    T_flange_box = {
        side: matmul(
            inv_se3(
                _pose(
                    d.site_xpos[idx.arms[side].flange_site],
                    d.site_xmat[idx.arms[side].flange_site],
                )
            ),
            T_world_box,
        )
        for side in SIDES
    }
    inertia = np.diag(m.body_inertia[idx.box_body])
    return TransportScene(m, d, idx, T_flange_box, inertia)


def both_arms_slot(model: mujoco.MjModel) -> ArmSlot:
    """Both arms as one 14-joint slot (left joints 1–7, then right joints 1–7).

    Raises:
        ModelError: The right arm's indices do not directly follow the left arm's.
    """
    left, right = arm_slot(model, "left_"), arm_slot(model, "right_")
    for what in ("qpos", "dof", "act"):
        a, b = getattr(left, what), getattr(right, what)
        if a.stop != b.start:
            raise ModelError(f"right arm {what} do not follow the left arm's: {a} then {b}")
    return ArmSlot(
        "left_+right_",
        slice(left.qpos.start, right.qpos.stop),
        slice(left.dof.start, right.dof.stop),
        slice(left.act.start, right.act.stop),
        np.concatenate([left.q_lower, right.q_lower]),
        np.concatenate([left.q_upper, right.q_upper]),
        np.concatenate([left.tau_max, right.tau_max]),
    )
