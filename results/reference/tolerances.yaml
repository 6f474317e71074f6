# Tolerances of `dualarm compare results/ci results/reference` (the CI profile: make reproduce
# PROFILE=ci). Every stage is deterministic for a given seed, so the defaults are tight; they
# leave room only for floating-point reordering across BLAS builds. Format: docs/runs.md.
default: {abs: 1.0e-8, rel: 1.0e-5}
timing: {mode: ratio, max_ratio: 10, floor: 0.1}
tables:
  "optimize/*/trials.csv":
    key: [run, test]
  "optimize/*/table*.csv":
    key: [run, test]
  "optimize/*/history.csv":
    key: [run, test, generation]
  "control/tracking.csv":
    key: [run]
  "control/robustness.csv":
    key: [case, run]
  "transport/transport.csv":
    key: [run, arm]
  "transport/claims.csv":
    key: [run, arm, quantity]
  "transport_fastest/transport.csv":
    key: [run, arm]
  "transport_fastest/claims.csv":
    key: [run, arm, quantity]
  "readings/readings.csv":
    key: [reading, scheme]
  "readings/sweep.csv":
    key: [point, test]
