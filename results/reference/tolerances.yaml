# Tolerances of `dualarm compare results/ci results/reference` (the CI profile: make
# reproduce PROFILE=ci), by the kind of value each table holds (docs/runs.md). Measured on
# 2026-12-20 with `dualarm calibrate`: the machine-dependent classes from the CI profile on
# the four emulated machines of `make emulate` (blas, simd, sse, nofma), factor 3; the GA
# classes from seeds 1-3 of the GA steps (table1, table2, readings) and the nofma run,
# factor 2 (a spread over seeds is already a sample of the search's own scatter). Where a
# number differs from calibrate's fit the line says why. `measured:` is the spread each was
# set from. A glob's `*` also matches `/`; first match wins.
classes:
  # the plan and the single-arm control runs: the same arithmetic up to libm's last bits.
  # Every deviation is below abs (calibrate's fit, 3.2e-14 + 7.3e-6·|ref|, spends rel on
  # values of 1e-5 whose 1e-10 moves are round-off of the IK's convergence)
  deterministic:
    mode: value
    abs: 1.0e-9
    rel: 1.0e-9
    measured: "max |Δ| 3e-10 (plan/motion.csv ddq4, nofma); control tables unchanged"
  # MuJoCo lifts with contact on frozen intervals: a last-bit difference grows over a run.
  # Only the nofma machine moves them: rel set ~8× its spread rather than 3×
  simulation:
    mode: value
    abs: 1.0e-12
    rel: 1.0e-6
    measured: "max |Δ|/|ref| 1.3e-7 (transport/transport.csv peak_tau_j7_nm), max |Δ| 1e-8 (max_torque_rate_nm_s), nofma"
  # gradient descent and CMA-ES: the same optimum up to their own tolerance
  converging:
    mode: value
    abs: 1.0e-9
    rel: 5.0e-4
    measured: "max |Δ|/|ref| 1.6e-4 (optimize/table1/gradient_intervals.csv), max |Δ| 5.7e-5 s (cma_intervals.csv); calibrate 4.7e-4"
  # a GA's first generations (0 and 1), before a fork has grown: by value
  early:
    mode: value
    abs: 1.0e-9
    rel: 5.0e-5
    measured: "max |Δ|/|ref| 1.4e-5 (optimize/table2/history.csv best_fitness, generation 1, nofma); calibrate 4.2e-5"
  # GA outcomes: a last-bit difference forks a trial; compared by group median and range
  statistic:
    mode: statistic
    abs: 1.0e-9
    rel: 0.5
    range_rel: 1.4
    measured: "medians max |Δ|/|ref| 0.25 (optimize/table1/history.csv best_fitness), min/max 0.66 (trial_intervals.csv), seeds 1-3; factor 2"
  # what a GA's best individual trades within its fitness (t_f, ∫jerk², penalties) and
  # the trials' population means: they spread over seeds far more than the best fitness
  statistic_wide:
    mode: statistic
    abs: 1.0e-9
    rel: 2.0
    range_rel: 3.0
    measured: "medians max |Δ|/|ref| 0.99 (optimize/table1/trials.csv jerk_integral), min/max 1.5, seeds 1-3; factor 2"
  # evaluation counts: a GA's fork with its trial, L-BFGS-B's with its line searches
  evaluations:
    mode: statistic
    abs: 0
    rel: 0.6
    range_rel: 0.6
    measured: "max |Δ|/|ref| 0.2 (the gradient optimizer's, simd); GA trials over seeds 0.074"
  # claims checked against the paper: a verdict is right or wrong
  verdict: {mode: exact}
default: {abs: 1.0e-8, rel: 1.0e-5}
timing: {mode: ratio, max_ratio: 10, floor: 0.1}
tables:
  "plan/*.csv": {class: deterministic}
  "control/*.csv": {class: deterministic}
  "transport/*.csv": {class: simulation}
  "transport_fastest/*.csv": {class: simulation}
  "optimize/*/gradient_intervals.csv": {class: converging, key: [index]}
  "optimize/*/cma_intervals.csv": {class: converging, key: [index]}
  # the GA runs' rows by median and range per run; the references' rows (one trial each)
  # are a group of one, their values within the statistic's tolerance, their intervals
  # at the optimizer's above
  "optimize/*/trials.csv":
    class: statistic
    key: [run, test]
    group: [run]
    columns: &ga_columns
      evaluations: {class: evaluations}
      avg_fitness: {class: statistic_wide}
      t_f_s: {class: statistic_wide}
      jerk_integral: {class: statistic_wide}
      "*_penalty": {class: statistic_wide}
      time_scale: {class: statistic_wide}
  "optimize/*/table*.csv":
    class: statistic
    key: [run, test]
    group: [run]
    columns: {avg_fitness: {class: statistic_wide}}
  "optimize/*/history.csv":
    class: statistic
    key: [run, test, generation]
    group: [run, generation]
    # the evaluation count: a minimizing Newton step forks it by a few from generation 1
    # (measured under nofma: 1121 -> 1123), so it is held by its spread only
    first: {column: generation, until: 1, class: early, exclude: [evaluations]}
    # a population's mean is its outliers' (penalized individuals): over seeds its median
    # per generation moved up to 6.4×, so only its first generations are compared (early)
    columns: {avg_fitness: {class: skip}, evaluations: {class: evaluations}}
  # the references' and peers' histories: one entry per improvement, so their number moves
  # with the machine's last bits; their end points are in trials.csv and peers.csv
  "optimize/*/history_references.csv": {class: skip}
  "optimize/*/peers.csv":
    class: statistic
    key: [run]
    group: [run]
    columns: {evaluations: {class: evaluations}, budget: {class: evaluations}}
  # L-BFGS-B from the gradient optimum along the weights, at the CI's 500 iterations per
  # weight: the large-weight end does not converge (measured under nofma: fitness there
  # 73.6 -> 101.5, t_f 8.57 -> 10.07 s; the iteration count at w2 = 1 83 -> 3), so the
  # front is compared by its spread
  "optimize/*/front.csv":
    class: statistic_wide
    key: [weight_jerk]
    group: []
    columns: {evaluations: {class: skip}}
  "optimize/*/peer_trajectories.csv":
    class: statistic
    key: [method, test]
    group: [method]
    columns: {evaluations: {class: evaluations}}
  "optimize/*/trial_intervals.csv":
    class: statistic
    key: [run, test, index]
    group: [run]
  # the best individual's 50 intervals: one distribution per table, not 50 values
  "optimize/*/best_intervals.csv": {class: statistic, key: [index], group: []}
  "readings/readings.csv":
    class: statistic
    key: [reading, scheme]
    columns: {median_evaluations: {class: evaluations}}
  "readings/sweep.csv":
    class: statistic
    key: [point, test]
    group: [point]
    columns: *ga_columns
  "readings/*.csv": {class: statistic}
  # every claim's verdict exactly; the figures in `ours` are compared in their own tables
  # (and one of them, the simulation's speed, is a timing)
  "verdicts.csv": {class: verdict, key: [claim], columns: {ours: {class: skip}}}
  "*/verdicts.csv": {class: verdict, key: [claim], columns: {ours: {class: skip}}}
