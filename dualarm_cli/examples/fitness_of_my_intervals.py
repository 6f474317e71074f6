"""Example (a): the eq (9) fitness of your own 50 time intervals (paper §3.1, §5.2).

``python -m dualarm_cli.examples.fitness_of_my_intervals`` prints it and its parts.
"""

import numpy as np

import dualarm_cli as da


def main():
    waypoints = da.compute_plan().waypoints.q_left  # (51, 7): the master's IK waypoints
    fitness = da.make_fitness(waypoints)  # the paper's limits and weights
    intervals = np.full(50, 0.2)  # your 50 intervals [s]
    print(fitness(intervals), fitness.parts(intervals))


if __name__ == "__main__":
    main()
