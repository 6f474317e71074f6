# Tolerances of `dualarm compare results/ci results/reference` (the CI profile: make reproduce
# PROFILE=ci), by the kind of value each table holds. DRAFT: the numbers are placeholders
# until `dualarm calibrate` sets them from perturbed re-runs (other BLAS kernels, NumPy CPU
# features, seeds). Format: docs/runs.md. A glob's `*` also matches `/`; first match wins.
classes:
  # the same arithmetic on every machine up to summation order and the IK's convergence:
  # plan, single-arm control (abs: the plan's accelerations move ~1e-10 on other BLAS kernels)
  deterministic: {mode: value, abs: 1.0e-9, rel: 1.0e-9, measured: placeholder}
  # MuJoCo lifts with contact: a last-bit difference grows over a simulated run
  simulation: {mode: value, abs: 1.0e-12, rel: 1.0e-6, measured: placeholder}
  # gradient descent and CMA-ES: they converge to the same optimum up to their tolerance
  converging: {mode: value, abs: 1.0e-9, rel: 1.0e-4, measured: placeholder}
  # GA outcomes: a last-bit difference forks a trial; compared by group median and range
  statistic: {mode: statistic, abs: 1.0e-9, rel: 0.15, range_rel: 0.3, measured: placeholder}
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
  "optimize/*/trials.csv":
    class: statistic
    key: [run, test]
    group: [run]
    columns:
      evaluations: {class: converging}
  "optimize/*/table*.csv": {class: statistic, key: [run, test], group: [run]}
  "optimize/*/history.csv":
    class: statistic
    key: [run, test, generation]
    group: [run, generation]
  # the best individual's 50 intervals: one distribution per table, not 50 values
  "optimize/*/best_intervals.csv": {class: statistic, key: [index], group: []}
  "readings/readings.csv":
    class: statistic
    key: [reading, scheme]
    columns:
      median_evaluations: {class: converging}
  "readings/sweep.csv":
    class: statistic
    key: [point, test]
    group: [point]
    columns:
      evaluations: {class: converging}
  "readings/*.csv": {class: statistic}
  "verdicts.csv": {class: verdict, key: [claim]}
  "*/verdicts.csv": {class: verdict, key: [claim]}
