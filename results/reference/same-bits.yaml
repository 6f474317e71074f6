# Tolerances of `make emulate`'s second comparison: a CI-profile run on this machine with
# other CPU code paths (OpenBLAS's kernel, NumPy's SIMD dispatch) against the CI run of the
# default paths (results/ci). Everything our own arithmetic computes is the same to the bit
# on every such path (docs/runs.md, "What reproduces means"), so every table is compared
# exactly, except where others' code keeps its own BLAS calls: scipy's L-BFGS-B behind the
# gradient optimizer and pycma's eigendecomposition land on the same optimum within their
# own tolerance (their intervals, and their rows in trials/table1/table2). The GA rows of
# those tables are held to the same 1e-3: a forked trial moves by percent. On these paths the GA rows and
# histories are in fact byte-identical (checked apart); L-BFGS-B's evaluation count is not.
# measured: `make emulate` (blas, simd, sse) against results/ci on this machine, 2026-12-20.
classes:
  same_bits: {mode: exact}
  converging:
    mode: value
    abs: 1.0e-9
    rel: 1.0e-3
    measured: "largest |d|/|ref| 3.5e-4 (gradient jerk_integral); intervals 1.25e-4 (CMA-ES index 1), best f 2.1e-6 (CMA-ES), 4e-9 (gradient)"
  iterations:
    mode: value
    abs: 0
    rel: 0.5
    measured: "the gradient optimizer's evaluations: 875 (blas), 730 (simd), against 911 (20 %)"
default: {abs: 0, rel: 0}
timing: {mode: skip}
tables:
  "optimize/*/gradient_intervals.csv": {class: converging, key: [index]}
  "optimize/*/cma_intervals.csv": {class: converging, key: [index]}
  "optimize/*/trials.csv":
    class: converging
    key: [run, test]
    columns:
      evaluations: {class: iterations}
  "optimize/*/table*.csv": {class: converging, key: [run, test]}
  # the speed claim's figure is a timing (the machine's load); its verdict is compared
  # one entry per improvement: the gradient optimizer's count moves with the code path
  "optimize/*/history_references.csv": {class: skip}
  # the front's large-weight end does not converge in the CI's iterations, so its bits follow
  # the code path (measured under sse: t_f at w2 = 1e5 8.57 -> 9.31 s); it is compared with the
  # reference by its spread (tolerances.yaml), not bit for bit
  "optimize/*/front.csv": {class: skip}
  # the references' rows (gradient, CMA-ES) converge like their trials: 730 -> 856 evaluations
  # under sse, f within 1.3e-6; the GA and peer rows stay identical
  "optimize/*/peers.csv":
    class: converging
    key: [run]
    columns: {evaluations: {class: iterations}}
  "optimize/*/peer_trajectories.csv":
    class: converging
    key: [method, test]
    columns: {evaluations: {class: iterations}}
  "verdicts.csv": {class: same_bits, key: [claim], columns: {ours: {class: skip}}}
  "*": {class: same_bits}
