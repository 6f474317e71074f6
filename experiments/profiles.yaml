# Profiles of `dualarm reproduce` (make reproduce [PROFILE=ci]): per step, --set overrides
# applied on top of that step's experiment file. "{results}" is the results folder.
# Steps: plan (experiments/plan.yaml), table1, table2 (optimize), readings (sweep of
# readings.yaml), control, transport,
# fastest (transport_fastest.yaml: the gradient optimizer's motion lifted).
full:
  transport: ["motion.intervals_csv={results}/optimize/table2/best_intervals.csv"]
  fastest: ["motion.intervals_csv={results}/optimize/table2/gradient_intervals.csv"]
ci:                       # the same pipeline, smaller: a few minutes; CI compares its tables
  table1: ["experiment.trials=2", "optimizer.generations=30"]
  table2: ["experiment.trials=2", "optimizer.generations=30"]
  readings:               # 2 readings x scheme 1 x 2 trials at 20 generations (a few seconds)
    - "sweep.only=[printed, minimize_log]"
    - "sweep.axes.optimizer.scheme=[1]"
    - "experiment.trials=2"
    - "optimizer.generations=20"
  control: ["simulation.duration_s=7", "robustness.disturbance.step_time_s=3"]
  transport:
    - "motion.hold_after_s=1"
    - "render.animation=false"
    - "render.strip_frames=3"
    - "motion.intervals_csv={results}/optimize/table2/best_intervals.csv"
  fastest:                # the gradient reference optimized on the spot (2 s), short hold after
    - "motion.intervals_csv=null"
    - "motion.optimize_trials=1"
    - "motion.hold_after_s=1"
