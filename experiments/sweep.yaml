# dualarm sweep: the improved algorithm (paper §3.2) over seeds × schemes of eq (13) × the jerk
# weight w2 of eq (9). 18 trials at the paper's GA settings: about 30 s with 2 local jobs.
#   dualarm sweep                                   # -> results/sweep/
#   dualarm sweep --scheduler tcp://127.0.0.1:8786  # on a running Dask cluster
robot: ../configs/robot.yaml
planner: ../configs/planner.yaml
trajectory: ../configs/trajectory.yaml
optimizer: ../configs/optimizer.yaml
experiment:
  name: sweep
  trials: 1          # per grid point; trial t of seed s uses SeedSequence(s).spawn(...)[t]
  jobs: 2
references:
  gradient: false    # the sweep table holds GA trials only
  cma: false
  toppra: false
seed: 0
sweep:
  axes:              # dotted config key -> values; the grid is their product
    seed: [0, 1]
    optimizer.scheme: [1, 2, 3]
    trajectory.weight_jerk: [0.5, 1.0, 2.0]
