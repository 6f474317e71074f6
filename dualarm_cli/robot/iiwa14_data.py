"""Published figures of the KUKA LBR iiwa 14 R820 used to build the project's model (paper §5.1).

Sources, each figure traced to one of them:

* Kinematics: the standard Denavit–Hartenberg table of the published iiwa 14 link lengths
  (paper §5.1 builds its model with the Robotics Toolbox and prints no table): all
  ``a_i = 0``, ``d = (0.36, 0, 0.42, 0, 0.40, 0, 0.126)`` m. With it the paper's start
  poses put both flanges straight down, 0.3 m apart (``docs/decisions.md``).
* Link masses, centres of mass and inertias: the open iiwa 14 description distributed with
  Drake (``iiwa14_no_collision.urdf``), which agrees with KUKA's CAD masses to within the
  cables and covers that the CAD leaves out. Summed from the compiled model: 25.61 kg of
  moving links plus the 5.0 kg base, 30.61 kg in all (KUKA's data sheet: 29.9 kg). These
  are expressed in that description's link frames; :data:`URDF_JOINTS` gives those frames
  so that the builder can move each inertia into the DH frame of the link.
* Joint position, velocity and torque limits: KUKA's LBR iiwa brochure (axis data table),
  as also reproduced in the Drake description: ±170°, ±120°, ±170°, ±120°, ±170°, ±120°,
  ±175°; 85, 85, 100, 75, 130, 135, 135 °/s; 320, 320, 176, 176, 110, 40, 40 N·m.
* Joint damping: 0.5 N·m·s/rad per joint, the viscous figure of the same open description.
* Reflected rotor inertia (MJCF ``armature``): an engineering estimate, ``J_rotor · N²`` with
  the harmonic-drive ratio N = 160 quoted for the iiwa and rotor inertias of 1.5e-5 (axes
  1–2), 1.2e-5 (3–4), 0.9e-5 (5) and 0.8e-5 kg·m² (6–7) typical of frameless servo motors
  of those torque classes. The wrist figure (≈0.2 kg·m²) matters: without it the paper's
  velocity gain (``K_f·k2`` up to 48 N·m·s/rad) makes the 1 kHz discrete loop of the
  light distal links unstable (see ``docs/model.md``).
"""

from __future__ import annotations

import numpy as np

#: Standard DH parameters, one row per joint: (d [m], a [m], alpha [rad]).
DH_TABLE: tuple[tuple[float, float, float], ...] = (
    (0.36, 0.0, -np.pi / 2),
    (0.0, 0.0, np.pi / 2),
    (0.42, 0.0, np.pi / 2),
    (0.0, 0.0, -np.pi / 2),
    (0.40, 0.0, -np.pi / 2),
    (0.0, 0.0, np.pi / 2),
    (0.126, 0.0, 0.0),
)

#: Link inertials in the open description's link frames: (mass [kg], com [m], diag inertia [kg·m²]).
URDF_INERTIALS: tuple[tuple[float, tuple[float, ...], tuple[float, ...]], ...] = (
    (5.76, (0.0, -0.03, 0.12), (0.033, 0.0333, 0.0123)),
    (6.35, (0.0003, 0.059, 0.042), (0.0305, 0.0304, 0.011)),
    (3.5, (0.0, 0.03, 0.13), (0.025, 0.0238, 0.0076)),
    (3.5, (0.0, 0.067, 0.034), (0.017, 0.0164, 0.006)),
    (3.5, (0.0001, 0.021, 0.076), (0.01, 0.0087, 0.00449)),
    (1.8, (0.0, 0.0006, 0.0004), (0.0049, 0.0047, 0.0036)),
    (1.2, (0.0, 0.0, 0.02), (0.001, 0.001, 0.001)),
)

#: Joint origins of the open description: (xyz [m], rpy [rad]) of link i in link i-1.
#: With all joints at zero both chains stand straight up in the same physical pose.
URDF_JOINTS: tuple[tuple[tuple[float, ...], tuple[float, ...]], ...] = (
    ((0.0, 0.0, 0.1575), (0.0, 0.0, 0.0)),
    ((0.0, 0.0, 0.2025), (np.pi / 2, 0.0, np.pi)),
    ((0.0, 0.2045, 0.0), (np.pi / 2, 0.0, np.pi)),
    ((0.0, 0.0, 0.2155), (np.pi / 2, 0.0, 0.0)),
    ((0.0, 0.1845, 0.0), (-np.pi / 2, np.pi, 0.0)),
    ((0.0, 0.0, 0.2155), (np.pi / 2, 0.0, 0.0)),
    ((0.0, 0.081, 0.0), (-np.pi / 2, np.pi, 0.0)),
)

#: Joints of one arm: the one definition the package uses (``robot.model.NQ``).
N_JOINTS = 7

Q_LIMIT_DEG = np.array([170.0, 120.0, 170.0, 120.0, 170.0, 120.0, 175.0])
DQ_LIMIT_DEG_S = np.array([85.0, 85.0, 100.0, 75.0, 130.0, 135.0, 135.0])
TAU_LIMIT_NM = np.array([320.0, 320.0, 176.0, 176.0, 110.0, 40.0, 40.0])
DAMPING_NMS_RAD = np.full(7, 0.5)
GEAR_RATIO = 160.0
ROTOR_INERTIA_KGM2 = np.array([1.5e-5, 1.5e-5, 1.2e-5, 1.2e-5, 0.9e-5, 0.8e-5, 0.8e-5])
ARMATURE_KGM2 = ROTOR_INERTIA_KGM2 * GEAR_RATIO**2

#: Base link (link 0) of the open description, fixed to the world.
BASE_INERTIAL = (5.0, (-0.1, 0.0, 0.07), (0.05, 0.06, 0.03))
