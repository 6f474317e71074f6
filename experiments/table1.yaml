# Table 1 and Figure 5 of the paper: 5 trials of improved, ESGA and SGA (paper §5.2).
# "improved (minimize)" is the same algorithm with the f'/f'' Newton step (not in the paper).
robot: ../configs/robot.yaml
planner: ../configs/planner.yaml
trajectory: ../configs/trajectory.yaml
optimizer: ../configs/optimizer.yaml
experiment:
  name: table1
  table: table1
  trials: 5
  jobs: 2
  runs:
    - {label: improved, algorithm: improved, scheme: 1, newton_mode: printed}
    - {label: ESGA, algorithm: esga}
    - {label: SGA, algorithm: sga}
    - {label: improved (minimize), algorithm: improved, scheme: 1, newton_mode: minimize}
references:
  gradient: true
  cma: true
  toppra: true
  peers:                  # beyond the paper: simple methods at the improved GA's budget
    methods: [es_log, de, dual_annealing, random_search]
    budget: matched       # the median evaluations of the first improved run's trials
  front: true             # the time–jerk front of eq (9) and the peer table of trajectories
seed: 0
