# Table 1 of the paper (experiments/table1.yaml) plus scipy's differential evolution
# (dualarm_cli/examples/de_plugin.py) as one more row. From the project folder:
#   dualarm optimize --config examples/table1_with_de.yaml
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
  extra_runs:
    - {label: DE (scipy), algorithm: "dualarm_cli.examples.de_plugin:solve", settings: {popsize: 15}}
references:
  gradient: true
  cma: true
  toppra: true
seed: 0
