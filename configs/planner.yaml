# Master path of eq (30) read as p_i = p_0 + i (p_f - p_0)/N (the printed i is missing;
# docs/decisions.md), and the slave derivation (paper §2).
displacement_m: [0.0, 0.0, 0.3]   # p_f - p_0: rise 0.3 m in z, x and y fixed
n_steps: 50                       # N
nominal_duration_s: 10.0          # uniform timing before optimization (paper: motion from ~4 s to ~14 s)
dt_velocity_s: 0.001              # Δt of eq (5)
dt_acceleration_s: 0.01           # Δt_a of eq (7), many times Δt
slave_method: exact               # exact | differential
ik:
  tolerance: 1.0e-10
  max_iterations: 200
  damping: 1.0e-10
  max_step_rad: 0.2
