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
reference:
  amplitude_rad: 1.0
  frequency_rad_s: 1.0
  offset_rad: 0.0
  phase_rad: 0.0
bounds:
  lower_gain: 0.2
  lower_offset_rad: -3.0
  upper_gain: 1.2
  upper_offset_rad: 0.8
simulation:
  duration_s: 20.0
  timestep_s: 0.001
  control_rate_hz: 1000.0
  initial_state: on_reference
  joint_limit_margin_rad: 0.0
  log_every: 10
  armature_kgm2: null
runs:
- name: pd
  controller: pd
  settings: {}
  gravity_compensation: true
  gains: configured
  blf_terms: both
  required: true
  label: PD (pole placement) + g(q)
  pd_gains: tuned
- name: blf
  controller: blf
  settings: {}
  gravity_compensation: true
  gains: configured
  blf_terms: both
  required: true
  label: proposed (BLF-PD) + g(q)
  pd_gains: tuned
- name: computed_torque
  controller: computed_torque
  settings: {}
  gravity_compensation: true
  gains: configured
  blf_terms: both
  required: true
  label: computed torque
  pd_gains: tuned
- name: pd_matched
  controller: pd
  settings: {}
  gravity_compensation: true
  gains: configured
  blf_terms: both
  required: true
  label: PD with the proposed law's linear gains + g(q)
  pd_gains: blf_linear
- name: blf_as_printed
  controller: blf
  settings: {}
  gravity_compensation: false
  gains: configured
  blf_terms: both
  required: false
  label: proposed, as printed (no gravity model)
  pd_gains: tuned
- name: pd_no_gravity
  controller: pd
  settings: {}
  gravity_compensation: false
  gains: configured
  blf_terms: both
  required: false
  label: PD without gravity model
  pd_gains: tuned
- name: blf_fair
  controller: blf
  settings: {}
  gravity_compensation: true
  gains: fair
  blf_terms: both
  required: true
  label: proposed at the tuned PD's linear gains + g(q)
  pd_gains: tuned
- name: blf_fair_pid
  controller: blf
  settings: {}
  gravity_compensation: true
  gains: fair
  blf_terms: adaptive_only
  required: true
  label: 'PID: the PD''s gains + the law''s leaky integral + g(q)'
  pd_gains: tuned
- name: blf_fair_barrier_only
  controller: blf
  settings: {}
  gravity_compensation: true
  gains: fair
  blf_terms: barrier_only
  required: true
  label: the law at the PD's gains, barrier only + g(q)
  pd_gains: tuned
- name: blf_fair_neither
  controller: blf
  settings: {}
  gravity_compensation: true
  gains: fair
  blf_terms: neither
  required: true
  label: the law at the PD's gains, neither term + g(q)
  pd_gains: tuned
- name: blf_fair_no_gravity
  controller: blf
  settings: {}
  gravity_compensation: false
  gains: fair
  blf_terms: both
  required: false
  label: proposed at the PD's linear gains, no gravity model
  pd_gains: tuned
extra_runs: []
baseline_run: pd
proposed_run: blf
model_based_run: computed_torque
robustness:
  enabled: true
  runs:
  - pd
  - pd_matched
  - blf
  - blf_fair
  - blf_fair_pid
  - blf_fair_barrier_only
  - blf_fair_neither
  - computed_torque
  disturbance:
    sine_amplitude_nm:
    - 16.0
    - 16.0
    - 8.8
    - 8.8
    - 5.5
    - 2.0
    - 2.0
    sine_frequency_rad_s: 2.0
    step_nm:
    - 16.0
    - 16.0
    - 8.8
    - 8.8
    - 5.5
    - 2.0
    - 2.0
    step_time_s: 10.0
  payload:
    masses_kg:
    - 0.0
    - 5.0
    - 10.0
    body: link7
    com_in_body_m:
    - 0.0
    - 0.0
    - 0.05
    radius_m: 0.05
  noise:
    q_std_rad: 0.0005
    dq_std_rad_s: 0.02
  mismatch:
    enabled: true
    runs:
    - blf
    - blf_fair_pid
    - pd
    - computed_torque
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
  include_extra_runs: true
seed: 0
