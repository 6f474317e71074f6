# dualarm transport: the 10 kg coordinated lift, both arms under the proposed controller and
# under PD (paper §4.3, §6; Figures 9-10). See docs/transport.md.
robot: ../configs/robot.yaml
planner: ../configs/planner.yaml        # slave_method: exact (the paper's differential selectable)
trajectory: ../configs/trajectory.yaml  # fitness; only used when optimizing on the spot
optimizer:                              # only used when motion.intervals_csv is null: the
  algorithm: improved                   # improved GA, scheme 3, minimizing Newton step; seed 0,
  scheme: 3                             # best of 3 trials = the best of Table 2 ("scheme 3
  newton_mode: minimize                 # (minimize)"), optimize's best overall
motion:
  intervals_csv: results/optimize/table2/best_intervals.csv  # optimize's best; null: on the spot
  optimize_trials: 3
  time_scale: 1.0
  hold_before_s: 4.0                    # paper: the motion starts at about 4 s ...
  hold_after_s: 4.0                     # ... and is followed by a hold
controllers: ../configs/controller.yaml # the paper's gains: "other control parameters unchanged"
bounds:                                 # (k_low, k_high) = (0.2 theta_d - 3, 1.2 theta_d + 0.8)
  lower_gain: 0.2
  lower_offset_rad: -3.0
  upper_gain: 1.2
  upper_offset_rad: 0.8
simulation: ../configs/transport_simulation.yaml
grasp:                                  # two welds, flange link <-> box
  anchor: grasp_site                    # grasp_site (under each flange) | box_origin
  weld_timeconst_s: 0.002               # solref: 2 physics steps, the stiffest MuJoCo allows
  weld_dampratio: 1.0
  weld_solimp: [0.95, 0.99, 0.001]
box:
  mass_kg: 10.0                         # paper §6
  settle_s: 0.5                         # box settles on the support, arms held, before t = 0
  load_ramp_start_s: 1.0                # the controllers take up their share of the box
  load_ramp_s: 2.0                      # smoothly from 1 s to 3 s; the lift starts at 4 s
  estimate:                             # box_model: estimated (mass unknown to the controllers)
    lift_start_s: 0.1                   # a vertical force at each flange ramps up at
    force_rate_n_s: 30.0                # 30 N/s, the reference held, until a flange rises
    lift_detect_m: 0.0002               # 0.2 mm (the box is off its support); then the
    lift_s: 0.6                         # reference rises 1.5 mm over 0.6 s and a vertical
    lift_height_m: 0.0015               # integral force holds it ...
    integral_rate_rad_s: 6.0
    measure_start_s: 2.8                # ... weigh it from the mean torques (least squares) ...
    measure_s: 0.4
    feed_s: 0.6                         # ... and hand it to the model by 3.8 s: its gravity
    load_feedforward: dynamics          # and inertial torques along the reference
    offset_fade_start_s: 4.0            # the 1.5 mm offset is lowered during the lift's
    offset_fade_s: 1.0                  # first second (part of the reference, not an error)
runs:                                   # box_model: none | half_at_grasp | half_at_centre | estimated
  - {name: blf, controller: blf, box_model: half_at_grasp,
     label: "proposed (BLF-PD), half box"}
  - {name: pd, controller: pd, box_model: half_at_grasp,
     label: "PD (pole placement), half box"}
  - {name: blf_fair, controller: blf, gains: fair, box_model: half_at_grasp,
     label: "proposed at the tuned PD's linear gains, half box"}
  - {name: blf_box_unknown, controller: blf, box_model: none, required: false,
     label: "proposed, box unknown"}
  - {name: blf_fair_box_unknown, controller: blf, gains: fair, box_model: none,
     required: false, label: "proposed at PD's linear gains, box unknown"}
  - {name: blf_fair_box_estimated, controller: blf, gains: fair, box_model: estimated,
     required: false, label: "proposed at PD's linear gains, box weighed"}
  - {name: blf_fair_pid, controller: blf, gains: fair, blf_terms: adaptive_only,
     box_model: half_at_grasp, required: false,
     label: "PID: the PD's gains + the law's leaky integral, half box"}
  - {name: pd_box_unknown, controller: pd, box_model: none, required: false,
     label: "PD, box unknown"}
  - {name: computed_torque, controller: computed_torque, box_model: half_at_grasp,
     required: false, label: "computed torque, half box"}
proposed_run: blf                       # Figure 10 (a)-(f)
baseline_run: pd                        # figure_10_pd
mismatch:                               # the plant differs from every controller's model
  enabled: false                        # (docs/transport.md §12); the full profile switches
                                        # it on; the weighed box's estimate under each
  runs: [blf, blf_fair_pid, pd, computed_torque, blf_fair_box_estimated]
  cases:
    - {name: links_plus_10pct, link_mass_scale: 1.1}     # link masses and inertias x 1.1
    - {name: links_minus_10pct, link_mass_scale: 0.9}
    - {name: joint_friction,                              # Coulomb and viscous, plant only
       coulomb_friction_nm: [2.0, 2.0, 1.0, 1.0, 0.5, 0.2, 0.2],
       viscous_damping_nms_rad: [2.0, 2.0, 1.0, 1.0, 0.5, 0.2, 0.2]}
    - {name: delay_1_step, delay_steps: 1}                # 1 kHz, torque one step late
    - {name: torque_sensor,                               # what the weighing reads
       torque_bias_nm: [0.5, 0.5, 0.3, 0.3, 0.2, 0.1, 0.1], torque_noise_std_nm: 0.5}
render:                                 # Figure 9 and transport.gif (MUJOCO_GL=egl)
  enabled: true
  strip_frames: 6
  strip_width: 480
  strip_height: 360
  animation: true
  gif_width: 320
  gif_height: 240
  gif_fps: 10.0
  gif_speedup: 2.0                      # 2 simulated seconds per GIF second
  camera:
    lookat_m: [0.25, 0.45, 0.6]
    distance_m: 1.9
    azimuth_deg: -120.0
    elevation_deg: -20.0
seed: 0
