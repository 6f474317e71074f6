"""Example (d): your own master trajectory ``t, q1 … q7`` into the transport stage (§2, §6).

Writes a minimum-jerk joint-space move of the master (left) arm from the paper's start
pose to the pose whose flange is 0.3 m higher (the last waypoint of ``dualarm plan``),
sampled every ``dt_s``; the slave still follows through the grasp. Then, from any
folder::

    python -m dualarm_cli.examples.master_trajectory master.csv
    dualarm transport --set motion.master_csv=master.csv --set motion.intervals_csv=null

The stage checks the file before simulating (start pose, joint ranges, velocity and
acceleration limits) and fails with the row, joint and value of the first violation.
"""

import sys

import numpy as np
import pandas as pd

import dualarm_cli as da


def write_master_csv(path, duration_s=6.0, dt_s=0.1):
    waypoints = da.compute_plan().waypoints.q_left  # IK of the paper's 0.3 m lift
    Q_START, Q_LIFTED = waypoints[0], waypoints[-1]
    t = np.linspace(0.0, duration_s, round(duration_s / dt_s) + 1)
    s = t / duration_s
    blend = 10 * s**3 - 15 * s**4 + 6 * s**5  # minimum jerk: rest to rest
    q = Q_START + blend[:, None] * (Q_LIFTED - Q_START)
    table = pd.DataFrame(q, columns=[f"q{j}" for j in range(1, 8)])
    table.insert(0, "t", t)
    table.to_csv(path, index=False)


if __name__ == "__main__":
    write_master_csv(sys.argv[1] if len(sys.argv) > 1 else "master.csv")
