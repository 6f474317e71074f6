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
  algorithm: gradient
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
motion:
  intervals_csv: results/optimize/table2/gradient_intervals.csv
  trial_intervals_csv: null
  gradient_intervals_csv: null
  lifted_trial: intervals_csv
  counted_trials: best_scheme
  master_csv: null
  start_tolerance_rad: 0.001
  allow_limit_violations: false
  optimize_trials: 3
  time_scale: 1.0
  hold_before_s: 4.0
  hold_after_s: 4.0
controllers:
  blf:
    k1: 0.1
    beta: 0.2
    k2: 30.0
    k3: 5.0
    k4: 1.0
    kf_scale: 0.4
    kf_diag:
    - 3.0
    - 4.0
    - 4.0
    - 4.0
    - 4.0
    - 3.0
    - 2.0
    p: 1
    adaptive_law: sigma
    barrier_gain: 1.0
    xi_max: 0.999999
  pd:
    tuning: pole_placement
    bandwidth_rad_s: 10.0
    damping_ratio: 1.0
    kp_nm_rad: null
    kd_nms_rad: null
  computed_torque:
    bandwidth_rad_s: 10.0
    damping_ratio: 1.0
    include_damping: true
bounds:
  lower_gain: 0.2
  lower_offset_rad: -3.0
  upper_gain: 1.2
  upper_offset_rad: 0.8
simulation:
  timestep_s: 0.001
  control_rate_hz: 1000.0
  integrator: implicitfast
  solver: newton
  iterations: 100
  tolerance: 1.0e-08
  joint_limit_margin_rad: 0.0
  stacked_arms: true
  record_every: 10
  log_every: 10
grasp:
  anchor: grasp_site
  weld_timeconst_s: 0.002
  weld_dampratio: 1.0
  weld_solimp:
  - 0.95
  - 0.99
  - 0.001
box:
  mass_kg: 10.0
  settle_s: 0.5
  load_ramp_start_s: 1.0
  load_ramp_s: 2.0
  estimate:
    lift_start_s: 0.1
    lift_s: 0.4
    lift_height_m: 0.006
    integral_rate_rad_s: 6.0
    measure_start_s: 2.4
    measure_s: 0.5
    feed_s: 0.7
    force_rate_n_s: 30.0
    lift_detect_m: 0.0002
    offset_fade_start_s: 4.0
    offset_fade_s: 1.0
    load_feedforward: dynamics
runs:
- name: blf_fair
  controller: blf
  settings: {}
  gravity_compensation: true
  gains: fair
  blf_terms: both
  required: true
  label: proposed at the tuned PD's linear gains, half box
  box_model: half_at_grasp
- name: pd
  controller: pd
  settings: {}
  gravity_compensation: true
  gains: configured
  blf_terms: both
  required: false
  label: PD (pole placement), half box
  box_model: half_at_grasp
- name: computed_torque
  controller: computed_torque
  settings: {}
  gravity_compensation: true
  gains: configured
  blf_terms: both
  required: false
  label: computed torque, half box
  box_model: half_at_grasp
- name: blf
  controller: blf
  settings: {}
  gravity_compensation: true
  gains: configured
  blf_terms: both
  required: false
  label: proposed (paper's gains), half box
  box_model: half_at_grasp
extra_runs: []
proposed_run: blf_fair
baseline_run: pd
render:
  enabled: false
  run: null
  strip_frames: 6
  strip_width: 480
  strip_height: 360
  animation: true
  gif_width: 320
  gif_height: 240
  gif_fps: 10.0
  gif_speedup: 2.0
  camera:
    lookat_m:
    - 0.25
    - 0.45
    - 0.6
    distance_m: 1.9
    azimuth_deg: -120.0
    elevation_deg: -20.0
mismatch:
  enabled: false
  runs:
  - blf
  - blf_fair_pid
  - pd
  - computed_torque
  - blf_fair_box_estimated
  cases:
  - name: links_plus_10pct
    link_mass_scale: 1.1
    coulomb_friction_nm:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    viscous_damping_nms_rad:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    delay_steps: 0
    torque_bias_nm:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    torque_noise_std_nm: 0.0
  - name: links_minus_10pct
    link_mass_scale: 0.9
    coulomb_friction_nm:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    viscous_damping_nms_rad:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    delay_steps: 0
    torque_bias_nm:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    torque_noise_std_nm: 0.0
  - name: joint_friction
    link_mass_scale: 1.0
    coulomb_friction_nm:
    - 2.0
    - 2.0
    - 1.0
    - 1.0
    - 0.5
    - 0.2
    - 0.2
    viscous_damping_nms_rad:
    - 2.0
    - 2.0
    - 1.0
    - 1.0
    - 0.5
    - 0.2
    - 0.2
    delay_steps: 0
    torque_bias_nm:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    torque_noise_std_nm: 0.0
  - name: delay_1_step
    link_mass_scale: 1.0
    coulomb_friction_nm:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    viscous_damping_nms_rad:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    delay_steps: 1
    torque_bias_nm:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    torque_noise_std_nm: 0.0
  - name: torque_sensor
    link_mass_scale: 1.0
    coulomb_friction_nm:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    viscous_damping_nms_rad:
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    - 0.0
    delay_steps: 0
    torque_bias_nm:
    - 0.5
    - 0.5
    - 0.3
    - 0.3
    - 0.2
    - 0.1
    - 0.1
    torque_noise_std_nm: 0.5
seed: 0
