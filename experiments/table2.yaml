# Table 2 and Figure 6 of the paper: 3 trials of each feature-selection scheme of eq (13),
# with eq (12) as printed and with the safeguarded 1-D Newton minimization (not in the paper).
robot: ../configs/robot.yaml
planner: ../configs/planner.yaml
trajectory: ../configs/trajectory.yaml
optimizer: ../configs/optimizer.yaml
experiment:
  name: table2
  table: table2
  trials: 3
  jobs: 2
  runs:
    - {label: scheme 1, algorithm: improved, scheme: 1}
    - {label: scheme 2, algorithm: improved, scheme: 2}
    - {label: scheme 3, algorithm: improved, scheme: 3}
    - {label: scheme 1 (minimize), algorithm: improved, scheme: 1, newton_mode: minimize}
    - {label: scheme 2 (minimize), algorithm: improved, scheme: 2, newton_mode: minimize}
    - {label: scheme 3 (minimize), algorithm: improved, scheme: 3, newton_mode: minimize}
references:
  gradient: true
  cma: true
  toppra: true
  peers:                  # beyond the paper: simple methods at the improved GA's budget
    methods: [es_log, de, dual_annealing, random_search]
    budget: matched       # the median evaluations of the first improved run's trials
  front: true             # the time–jerk front of eq (9) and the peer table of trajectories
seed: 0
