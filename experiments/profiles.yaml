# Profiles of `dualarm reproduce` (make reproduce [PROFILE=ci]): per step, --set overrides
# applied on top of that step's experiment file. "{results}" is the results folder,
# "{reference}" the committed CI reference (results/reference of the checkout).
# Steps: plan (experiments/plan.yaml), table1, table2 (optimize), readings (sweep of
# readings.yaml), control, transport,
# fastest (transport_fastest.yaml: the gradient optimizer's motion lifted).
full:
  control: ["robustness.mismatch.enabled=true"]   # a plant that is not the model
  transport:
    - "mismatch.enabled=true"   # the lift on a plant that is not the model
    - "motion.intervals_csv={results}/optimize/table2/best_intervals.csv"
    # the proposed run also lifted on every trial of Table 2: claims over the trials
    - "motion.trial_intervals_csv={results}/optimize/table2/trial_intervals.csv"
    # ... and on the gradient optimum; the claims counted over the winning scheme's trials
    # and the gradient optimum (motion.counted_trials: best_scheme)
    - "motion.gradient_intervals_csv={results}/optimize/table2/gradient_intervals.csv"
    # the main lift (every run, Figures 9-10, the tables) on the winning scheme's median
    # trial by fitness, not its best: one trial's figures, not the luckiest one's
    - "motion.lifted_trial=median"
  fastest: ["motion.intervals_csv={results}/optimize/table2/gradient_intervals.csv"]
ci:                       # the same pipeline, smaller: a few minutes; CI compares its tables
  # the peers at a fixed small budget (not the GA's), the front over 6 jerk weights at 500
  # iterations each: a few seconds, the pipeline only
  table1: ["experiment.trials=2", "optimizer.generations=30", "references.peers.budget=1000",
           "references.front_weights=6", "references.front_max_iterations=500"]
  table2: ["experiment.trials=2", "optimizer.generations=30", "references.peers.budget=1000",
           "references.front_weights=6", "references.front_max_iterations=500"]
  readings:               # 2 readings x scheme 1 x 2 trials at 20 generations (a few seconds)
    - "sweep.only=[printed, minimize_log]"
    - "sweep.axes.optimizer.scheme=[1]"
    - "experiment.trials=2"
    - "optimizer.generations=20"
  control:                # the plant-mismatch cases for two runs only (a few seconds)
    - "simulation.duration_s=7"
    - "robustness.disturbance.step_time_s=3"
    - "robustness.mismatch.enabled=true"
    - "robustness.mismatch.runs=[blf, blf_fair_pid]"
  transport:
    - "motion.hold_after_s=1"
    - "render.animation=false"
    - "render.strip_frames=3"
    # frozen input: the reference's best GA intervals, not this run's (a GA trial forks on
    # any last bit of another machine; the simulations then compare tightly)
    - "motion.intervals_csv={reference}/optimize/table2/best_intervals.csv"
    - "motion.trial_intervals_csv={reference}/optimize/table2/trial_intervals.csv"
  fastest:                # the reference's gradient intervals, short hold after
    - "motion.intervals_csv={reference}/optimize/table2/gradient_intervals.csv"
    - "motion.hold_after_s=1"
