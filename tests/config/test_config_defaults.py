"""A config's defaults are the library's: each pydantic model converted into a library
dataclass gives, unset, exactly the dataclass's own defaults (or the paper's values where
the library has a constructor for them), so the two cannot drift apart."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from dualarm_cli.config.base import default_of
from dualarm_cli.config.control import BLFConfig, ComputedTorqueConfig
from dualarm_cli.config.optimize import CMAConfig, GradientConfig, OptimizerConfig
from dualarm_cli.config.robot import IKConfig, RobotConfig
from dualarm_cli.config.trajectory import TrajectoryConfig
from dualarm_cli.config.transport import EstimatorConfig
from dualarm_cli.control.blf_pd import paper_gains
from dualarm_cli.control.computed_torque import ComputedTorqueGains
from dualarm_cli.control.load_estimate import EstimatorTiming
from dualarm_cli.optimize.params import CMAParams, GAParams, GradientParams
from dualarm_cli.robot.spec import DualArmSpec, IKSettings
from dualarm_cli.trajectory.fitness import FitnessSettings


def _same(a, b) -> bool:
    if dataclasses.is_dataclass(a):
        return type(a) is type(b) and all(
            _same(getattr(a, f.name), getattr(b, f.name)) for f in dataclasses.fields(a)
        )
    if isinstance(a, np.ndarray | tuple | list) or isinstance(b, np.ndarray | tuple | list):
        return np.array_equal(np.asarray(a, float), np.asarray(b, float))
    return a == b


@pytest.mark.parametrize(
    "converted, library",
    [
        (lambda: TrajectoryConfig().to_settings(), FitnessSettings),
        (lambda: GradientConfig().to_params(), GradientParams),
        (lambda: CMAConfig().to_params(), CMAParams),
        (lambda: OptimizerConfig().to_params(), GAParams),
        (lambda: RobotConfig().to_spec(), DualArmSpec),
        (lambda: IKConfig().to_settings(), IKSettings),
        (lambda: EstimatorConfig().to_timing(), EstimatorTiming),
        (lambda: ComputedTorqueConfig().to_gains(), ComputedTorqueGains),
        (lambda: BLFConfig().to_gains(), paper_gains),
    ],
    ids=lambda x: getattr(x, "__name__", ""),
)
def test_an_unset_config_converts_into_the_library_defaults(converted, library):
    got, expected = converted(), library()
    differ = [
        f.name
        for f in dataclasses.fields(expected)
        if not _same(getattr(got, f.name), getattr(expected, f.name))
    ]
    assert not differ, differ


def test_default_of_reads_a_default_and_a_factory_and_refuses_a_required_field():
    @dataclasses.dataclass
    class D:
        required: int
        plain: int = 3
        made: list = dataclasses.field(default_factory=lambda: [1, 2])

    assert default_of(D, "plain") == 3 and default_of(D, "made") == [1, 2]
    with pytest.raises(KeyError, match=r"D\.required has no default"):
        default_of(D, "required")
