# The improved algorithm's readings of paper §3.2-3.3: each case is one reading
# of the text (docs/optimize.md, "Readings"), run for the three schemes of eq (13) with
# 5 seeded trials each (trial t uses SeedSequence(0).spawn(5)[t], so "printed" scheme 1
# is Table 1's improved row and "minimize" its (minimize) row). 14 readings x 3 schemes x
# 5 trials = 210 trials at the paper's GA settings: about 4 min with 2 local jobs.
#   dualarm sweep --config experiments/readings.yaml      # -> results/readings/
# Writes sweep.csv/md (every trial), readings.csv/md (median, range, evaluations per trial
# per reading and scheme, beside the paper's), figure_readings and summary.json (the best
# reading for Table 1 and for Table 2, the budget the paper's timings imply).
robot: ../configs/robot.yaml
planner: ../configs/planner.yaml
trajectory: ../configs/trajectory.yaml
optimizer: ../configs/optimizer.yaml
experiment:
  name: readings
  trials: 5
  jobs: 2
references:
  gradient: false
  cma: false
  toppra: false
seed: 0
sweep:
  report: readings
  cases:
    # eq (12) as printed, x - f/f', on all individuals at steps 2, 4, 6, 8 (the default)
    printed: {}
    # "for the equation with a positive objective function, the root obtained is minimum"
    minimize: {optimizer.newton_mode: minimize}
    minimize_log: {optimizer.newton_mode: minimize_log}
    # Step 9: "The offspring and parents were combined, and the best population was selected"
    minimize_log+mu_plus_lambda: {optimizer.newton_mode: minimize_log, optimizer.elite_rule: mu_plus_lambda}
    printed+mu_plus_lambda: {optimizer.elite_rule: mu_plus_lambda}
    # eq (13): "max{x1..xn} is the maximum value of time interval variable", written into a
    # random position; "limit the number of iterations": stop once they stop improving
    value+early_stop: {optimizer.feature_reading: value, optimizer.newton_early_stop: true}
    value_no_newton: {optimizer.feature_reading: value, optimizer.newton_iterations: 0}
    printed+early_stop: {optimizer.newton_early_stop: true}
    # who gets Step 2 and when
    offspring_only: {optimizer.individual_targets: offspring}
    best_half: {optimizer.individual_targets: best_half}
    steps_6_8: {optimizer.individual_steps: [6, 8]}
    # the evaluation budget the paper's timings imply (docs/optimize.md): about 9k
    printed@9k: {optimizer.max_evaluations: 9000}
    value+early_stop@9k: {optimizer.feature_reading: value, optimizer.newton_early_stop: true, optimizer.max_evaluations: 9000}
    minimize_log+mu_plus_lambda@9k: {optimizer.newton_mode: minimize_log, optimizer.elite_rule: mu_plus_lambda, optimizer.max_evaluations: 9000}
    # ESGA, no individual optimization: the reference that turns the paper's timings into evaluations
    esga: {optimizer.algorithm: esga}
  axes:
    optimizer.scheme: [1, 2, 3]
