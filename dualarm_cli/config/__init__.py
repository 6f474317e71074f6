"""Pydantic configs of every stage and the YAML loader (see :mod:`.base`)."""

from dualarm_cli.config.base import StrictModel, load_config
from dualarm_cli.config.plan import PlannerConfig, PlanStageConfig
from dualarm_cli.config.robot import IKConfig, RobotConfig
from dualarm_cli.runtime.files import dump_resolved

__all__ = [
    "IKConfig",
    "PlanStageConfig",
    "PlannerConfig",
    "RobotConfig",
    "StrictModel",
    "dump_resolved",
    "load_config",
]
