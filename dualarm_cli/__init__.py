"""dualarm: reproduce dual-arm coordinated transport in simulation, as a library first.

The names in ``__all__`` are the public API (``docs/api.md``). They are loaded lazily:
``import dualarm_cli`` imports neither MuJoCo, Pinocchio nor pydantic and changes no
environment variable; each name imports its module on first use. The command line
(``dualarm``, :mod:`dualarm_cli.cli`) uses nothing a user could not.
"""

from __future__ import annotations

import importlib

from dualarm_cli._version import __version__ as __version__

#: Public name → "module:attribute" it is loaded from.
_EXPORTS: dict[str, str] = {
    # the paper's numbers, errors, the registry of methods
    "paper": "dualarm_cli.paper:",
    "DualarmError": "dualarm_cli.errors:DualarmError",
    "ConfigError": "dualarm_cli.errors:ConfigError",
    "PluginError": "dualarm_cli.errors:PluginError",
    "SimulationError": "dualarm_cli.errors:SimulationError",
    "register_optimizer": "dualarm_cli.plugins.registry:register_optimizer",
    "register_controller": "dualarm_cli.plugins.registry:register_controller",
    "get_optimizer": "dualarm_cli.plugins.registry:get_optimizer",
    "get_controller": "dualarm_cli.plugins.registry:get_controller",
    "optimizer_names": "dualarm_cli.plugins.registry:optimizer_names",
    "controller_names": "dualarm_cli.plugins.registry:controller_names",
    # configs (the validated front door) and the stages
    "load_config": "dualarm_cli.config.base:load_config",
    "default_config": "dualarm_cli.config.resources:default_config",
    "PlanStageConfig": "dualarm_cli.config.plan:PlanStageConfig",
    "OptimizeStageConfig": "dualarm_cli.config.optimize:OptimizeStageConfig",
    "ControlStageConfig": "dualarm_cli.config.control:ControlStageConfig",
    "TransportStageConfig": "dualarm_cli.config.transport:TransportStageConfig",
    "compute_plan": "dualarm_cli.stages.plan:compute_plan",
    "PlanResult": "dualarm_cli.stages.plan:PlanResult",
    "compute_optimize": "dualarm_cli.stages.optimize.run:compute_optimize",
    "OptimizeResult": "dualarm_cli.stages.optimize.run:OptimizeResult",
    "run_trials": "dualarm_cli.stages.trials:run_trials",
    "TrialTask": "dualarm_cli.stages.trials:TrialTask",
    "TrialOutcome": "dualarm_cli.stages.trials:TrialOutcome",
    "compute_control": "dualarm_cli.stages.control.run:compute_control",
    "ControlResult": "dualarm_cli.stages.control.types:ControlResult",
    "compute_transport": "dualarm_cli.stages.transport.run:compute_transport",
    "TransportResult": "dualarm_cli.stages.transport.types:TransportResult",
    # robot and planning (§2, §5.1)
    "Arm": "dualarm_cli.robot.model:Arm",
    "DualArm": "dualarm_cli.robot.dual:DualArm",
    "DualArmSpec": "dualarm_cli.robot.dual:DualArmSpec",
    "build_dual_arm": "dualarm_cli.robot.dual:build_dual_arm",
    "IKSettings": "dualarm_cli.robot.ik:IKSettings",
    "solve_ik": "dualarm_cli.robot.ik:solve_ik",
    # trajectory and fitness (§3.1, eq 9)
    "fit": "dualarm_cli.trajectory.bspline:fit",
    "QuinticSplines": "dualarm_cli.trajectory.bspline:QuinticSplines",
    "make_fitness": "dualarm_cli.trajectory.fitness:make_fitness",
    "TrajectoryFitness": "dualarm_cli.trajectory.fitness:TrajectoryFitness",
    "FitnessSettings": "dualarm_cli.trajectory.fitness:FitnessSettings",
    "FitnessParts": "dualarm_cli.trajectory.fitness:FitnessParts",
    "value_and_gradient": "dualarm_cli.trajectory.adjoint:value_and_gradient",
    # optimizers (§3.2, §5.2, and beyond)
    "Bounds": "dualarm_cli.optimize.result:Bounds",
    "OptimizerResult": "dualarm_cli.optimize.result:OptimizerResult",
    "Optimizer": "dualarm_cli.optimize.protocol:Optimizer",
    "SearchResult": "dualarm_cli.optimize.protocol:SearchResult",
    "call_optimizer": "dualarm_cli.plugins.optimizer_call:call_optimizer",
    "GAParams": "dualarm_cli.optimize.params:GAParams",
    "GradientParams": "dualarm_cli.optimize.params:GradientParams",
    "CMAParams": "dualarm_cli.optimize.params:CMAParams",
    "scheme_probabilities": "dualarm_cli.optimize.params:scheme_probabilities",
    "sga": "dualarm_cli.optimize.sga:sga",
    "esga": "dualarm_cli.optimize.esga:esga",
    "improved": "dualarm_cli.optimize.esga:improved",
    "gradient": "dualarm_cli.optimize.gradient:gradient",
    "cma_es": "dualarm_cli.optimize.builtins:cma_es",
    "make_feasible": "dualarm_cli.optimize.feasible:make_feasible",
    # controllers (§4) and simulation
    "JointController": "dualarm_cli.control.base:JointController",
    "ControllerContext": "dualarm_cli.control.plugin:ControllerContext",
    "check_master_csv": "dualarm_cli.stages.master_csv:check_master_csv",
    "JointReference": "dualarm_cli.control.reference:JointReference",
    "ErrorBounds": "dualarm_cli.control.reference:ErrorBounds",
    "AffineBounds": "dualarm_cli.control.reference:AffineBounds",
    "sinusoid_reference": "dualarm_cli.control.reference:sinusoid_reference",
    "BLFController": "dualarm_cli.control.blf_pd:BLFController",
    "BLFGains": "dualarm_cli.control.blf_pd:BLFGains",
    "paper_gains": "dualarm_cli.control.blf_pd:paper_gains",
    "blf_pd_law": "dualarm_cli.control.blf_pd:blf_pd_law",
    "PDController": "dualarm_cli.control.pd:PDController",
    "PDGains": "dualarm_cli.control.pd:PDGains",
    "tune_pd": "dualarm_cli.control.pd:tune_pd",
    "ComputedTorqueController": "dualarm_cli.control.computed_torque:ComputedTorqueController",
    "SimSettings": "dualarm_cli.sim.runner:SimSettings",
    "SlotTask": "dualarm_cli.sim.runner:SlotTask",
    "simulate": "dualarm_cli.sim.runner:simulate",
    "build_model": "dualarm_cli.sim.scene:build_model",
    "arm_slot": "dualarm_cli.sim.scene:arm_slot",
    "build_transport_scene": "dualarm_cli.sim.transport_scene:build_transport_scene",
}

__all__ = sorted(_EXPORTS)


def __getattr__(name: str) -> object:
    target = _EXPORTS.get(name)
    if target is None:
        raise AttributeError(f"module 'dualarm_cli' has no attribute {name!r}")
    module_name, _, attr = target.partition(":")
    module = importlib.import_module(module_name)
    value = getattr(module, attr) if attr else module
    globals()[name] = value  # later look-ups skip this function
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(__all__))
