# dualarm control: barrier-Lyapunov PD vs PD vs computed torque on one iiwa 14 (paper §4, §6).
robot: ../configs/robot.yaml
controllers: ../configs/controller.yaml
simulation: ../configs/simulation.yaml
reference:                 # theta_d = sin t on every joint
  amplitude_rad: 1.0
  frequency_rad_s: 1.0
  offset_rad: 0.0
  phase_rad: 0.0
bounds:                    # (k_low, k_high) = (0.2 theta_d - 3, 1.2 theta_d + 0.8)
  lower_gain: 0.2
  lower_offset_rad: -3.0
  upper_gain: 1.2
  upper_offset_rad: 0.8
runs:
  - {name: pd, controller: pd, label: "PD (pole placement) + g(q)"}
  - {name: blf, controller: blf, label: "proposed (BLF-PD) + g(q)"}
  - {name: computed_torque, controller: computed_torque, label: "computed torque"}
  - {name: pd_matched, controller: pd, pd_gains: blf_linear,
     label: "PD with the proposed law's linear gains + g(q)"}
  - {name: blf_as_printed, controller: blf, gravity_compensation: false, required: false,
     label: "proposed, as printed (no gravity model)"}
  - {name: pd_no_gravity, controller: pd, gravity_compensation: false, required: false,
     label: "PD without gravity model"}
  - {name: blf_fair, controller: blf, gains: fair,   # K_f = PD's inertia, k2 = 20, k1 + s = 5
     label: "proposed at the tuned PD's linear gains + g(q)"}
  # the ablation at the PD's gains: which of the law's two terms beyond its linear part
  # (the barrier term A, the adaptive term v) makes the difference; adaptive_only is the
  # fair comparator, a PID whose integral is the law's own leaky one (docs/control.md §7)
  - {name: blf_fair_pid, controller: blf, gains: fair, blf_terms: adaptive_only,
     label: "PID: the PD's gains + the law's leaky integral + g(q)"}
  - {name: blf_fair_barrier_only, controller: blf, gains: fair, blf_terms: barrier_only,
     label: "the law at the PD's gains, barrier only + g(q)"}
  - {name: blf_fair_neither, controller: blf, gains: fair, blf_terms: neither,
     label: "the law at the PD's gains, neither term + g(q)"}
  - {name: blf_fair_no_gravity, controller: blf, gains: fair, gravity_compensation: false,
     required: false, label: "proposed at the PD's linear gains, no gravity model"}
baseline_run: pd
proposed_run: blf
model_based_run: computed_torque
robustness:
  enabled: true
  runs: [pd, pd_matched, blf, blf_fair, blf_fair_pid, blf_fair_barrier_only, blf_fair_neither,
         computed_torque]
  disturbance:             # tau_d = a sin(w t) + b [t >= t_step]; 5 % of each torque limit
    sine_amplitude_nm: [16.0, 16.0, 8.8, 8.8, 5.5, 2.0, 2.0]
    sine_frequency_rad_s: 2.0
    step_nm: [16.0, 16.0, 8.8, 8.8, 5.5, 2.0, 2.0]
    step_time_s: 10.0
  payload:                 # unknown to every controller's model
    masses_kg: [0.0, 5.0, 10.0]
    body: link7
    com_in_body_m: [0.0, 0.0, 0.05]
    radius_m: 0.05
  noise:
    q_std_rad: 0.0005
    dq_std_rad_s: 0.02
  mismatch:                # the plant differs from the controllers' model (docs/control.md)
    enabled: false         # switched on by the reproduce profiles (experiments/profiles.yaml)
    runs: [blf, blf_fair_pid, pd, computed_torque]
    cases:
      - {name: links_plus_10pct, link_mass_scale: 1.1}   # link masses and inertias x 1.1
      - {name: links_minus_10pct, link_mass_scale: 0.9}
      - {name: joint_friction,                            # Coulomb and viscous, plant only
         coulomb_friction_nm: [2.0, 2.0, 1.0, 1.0, 0.5, 0.2, 0.2],
         viscous_damping_nms_rad: [2.0, 2.0, 1.0, 1.0, 0.5, 0.2, 0.2]}
      - {name: delay_1_step, delay_steps: 1}              # 1 kHz, torque one step late
      - {name: torque_sensor,     # skipped here (no controller reads torques): transport's
         torque_bias_nm: [0.5, 0.5, 0.3, 0.3, 0.2, 0.1, 0.1], torque_noise_std_nm: 0.5}
seed: 0
