robot:
  model_file: iiwa14.xml
  left_base_xyz_m:
  - 0.0
  - 0.0
  - 0.0
  right_base_xyz_m:
  - 0.5
  - 0.0
  - 0.0
  q_left_start_rad:
  - -1.768
  - -0.321
  - 0.0
  - 1.588
  - 0.0
  - -1.233
  - -1.768
  q_right_start_rad: null
planner:
  displacement_m:
  - 0.0
  - 0.0
  - 0.3
  n_steps: 50
  nominal_duration_s: 10.0
  dt_velocity_s: 0.001
  dt_acceleration_s: 0.01
  slave_method: exact
  ik:
    tolerance: 1.0e-10
    max_iterations: 200
    damping: 1.0e-10
    max_step_rad: 0.2
trajectory:
  max_velocity_rad_s: 0.4
  max_acceleration_rad_s2: 1.0
  weight_time: 1.0
  weight_jerk: 1.0
  weight_velocity: 1.0
  weight_acceleration: 1.0
  samples_per_interval: 10
  check_samples_per_interval: 200
  feasibility_margin: 0.0001
  static_joint_tolerance_rad: 1.0e-09
optimizer:
  algorithm: improved
  scheme: 1
  feature_probabilities: null
  population_size: 30
  generations: 100
  crossover_probability: 0.6
  mutation_probability_start: 0.2
  mutation_probability_end: 0.001
  mutation_form: printed
  tournament_max_copies: 2
  elite_retention: 0.5
  newton_iterations: 3
  newton_mode: printed
  newton_step_s: 1.0e-06
  individual_targets: all
  individual_steps:
  - 2
  - 4
  - 6
  - 8
  elite_rule: share
  feature_reading: index
  newton_early_stop: false
  max_evaluations: 0
  interval_bounds_s:
  - 0.05
  - 1.0
  gradient:
    starts: 1
    max_iterations: 1000
    tolerance: 1.0e-10
  cma:
    sigma0: 0.3
    population_size: 30
  evaluation_budget: 75000
  settings: {}
experiment:
  name: table1
  table: table1
  runs:
  - label: improved
    algorithm: improved
    scheme: 1
    newton_mode: printed
    settings: null
  - label: ESGA
    algorithm: esga
    scheme: null
    newton_mode: null
    settings: null
  - label: SGA
    algorithm: sga
    scheme: null
    newton_mode: null
    settings: null
  - label: improved (minimize)
    algorithm: improved
    scheme: 1
    newton_mode: minimize
    settings: null
  extra_runs: []
  trials: 5
  jobs: 2
references:
  gradient: true
  cma: true
  toppra: true
  toppra_grid_points: 1000
  peers:
    methods:
    - es_log
    - de
    - dual_annealing
    - random_search
    budget: matched
    budget_run: null
    bootstrap_resamples: 2000
    bootstrap_seed: 0
    confidence: 0.95
    es_offspring: 10
    es_sigma0: 0.3
    de_popsize: 15
    random_batch: 1000
  front: true
  front_weights: 25
  front_max_iterations: 3000
  front_decades:
  - 3.0
  - 5.0
seed: 0
