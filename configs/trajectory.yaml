# Fitness of eq (9) (paper §3.1, §5.2): f = w1 t_f^2 + w2 ∫jerk^2 + n Pv + m Pa, Pv and Pa
# the squared excesses over Vmax and Amax on a dense fixed sampling (docs/decisions.md).
max_velocity_rad_s: 0.4          # Vmax
max_acceleration_rad_s2: 1.0     # Amax
weight_time: 1.0                 # w1
weight_jerk: 1.0                 # w2
weight_velocity: 1.0             # n
weight_acceleration: 1.0         # m
samples_per_interval: 10         # dense fixed sampling of Pv, Pa: fractions k/10 of every interval
check_samples_per_interval: 200  # denser sampling on which results are checked and reported
feasibility_margin: 1.0e-4       # extra time scaling when a result is scaled onto the limits
static_joint_tolerance_rad: 1.0e-9
