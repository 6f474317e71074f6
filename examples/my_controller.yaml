# Example (c): the control stage's comparison with a user's own controller beside the
# paper's (run from the checkout's root: dualarm control --config examples/my_controller.yaml;
# from any folder the same run is one --set extra_runs=[...], see docs/api.md).
robot: ../configs/robot.yaml
controllers: ../configs/controller.yaml
simulation: ../configs/simulation.yaml
runs:
  - {name: pd, controller: pd, label: "PD (pole placement) + g(q)"}
  - {name: blf, controller: blf, label: "proposed (BLF-PD) + g(q)"}
  - {name: computed_torque, controller: computed_torque, label: "computed torque"}
  - name: ff_pd                          # the plug-in: module:attribute of its factory
    controller: dualarm_cli.examples.my_controller:make
    settings: {kv: 2.0}                  # passed to make(context, settings)
    label: "my PD + velocity feed-forward"
baseline_run: pd
proposed_run: blf
model_based_run: computed_torque
robustness:
  runs: [pd, blf, ff_pd]
seed: 0
