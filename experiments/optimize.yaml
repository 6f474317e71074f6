# dualarm optimize: the improved algorithm (paper §3.2), with the gradient, CMA-ES and toppra references.
robot: ../configs/robot.yaml
planner: ../configs/planner.yaml
trajectory: ../configs/trajectory.yaml
optimizer: ../configs/optimizer.yaml
experiment:
  name: default      # results/optimize/default unless --out says otherwise
  table: none
  trials: 3
  jobs: 2
references:
  gradient: true
  cma: false       # CMA-ES at the GA's budget takes longer than the GA trials: in Tables 1-2; --set references.cma=true
  toppra: true
seed: 0
