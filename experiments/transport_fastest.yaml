# dualarm transport on the fastest motion: the gradient optimizer's intervals (t_f about 3.7 s,
# against the paper's 10 s) lifted under computed torque, the tuned PD and the law at fair
# gains, against the paper's bounds: can the lift be faster than the paper's within them?
# See docs/transport.md.
robot: ../configs/robot.yaml
planner: ../configs/planner.yaml        # slave_method: exact (the paper's differential selectable)
trajectory: ../configs/trajectory.yaml  # fitness; only used when optimizing on the spot
optimizer:                              # only used when motion.intervals_csv is null: the
  algorithm: gradient                   # on the spot (intervals_csv null): the gradient
                                        # reference of optimize, deterministic
motion:
  intervals_csv: results/optimize/table2/gradient_intervals.csv  # null: on the spot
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
    lift_start_s: 0.1                   # raise both flanges 6 mm off the support, with a
    lift_s: 0.4                         # vertical integral force that takes up the load ...
    lift_height_m: 0.006
    integral_rate_rad_s: 6.0
    measure_start_s: 2.4                # ... weigh it from the mean torques (least squares) ...
    measure_s: 0.5
    feed_s: 0.7                         # ... and hand it to the gravity model by 3.6 s
runs:
  - {name: blf_fair, controller: blf, gains: fair, box_model: half_at_grasp,
     label: "proposed at the tuned PD's linear gains, half box"}
  - {name: pd, controller: pd, box_model: half_at_grasp, required: false,
     label: "PD (pole placement), half box"}
  - {name: computed_torque, controller: computed_torque, box_model: half_at_grasp,
     required: false, label: "computed torque, half box"}
  - {name: blf, controller: blf, box_model: half_at_grasp, required: false,
     label: "proposed (paper's gains), half box"}
proposed_run: blf_fair
baseline_run: pd                        # figure_10_pd
render:                                 # Figure 9 and transport.gif (MUJOCO_GL=egl)
  enabled: false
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
