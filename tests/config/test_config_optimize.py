"""The optimize configs: shipped experiments load; every validator rejects bad input in one line."""

from __future__ import annotations

from pathlib import Path

import pytest

from dualarm_cli.config.base import load_config
from dualarm_cli.config.optimize import OptimizerConfig, OptimizeStageConfig
from dualarm_cli.errors import ConfigError

ROOT = Path(__file__).resolve().parents[2]
EXP = ROOT / "experiments" / "optimize.yaml"


@pytest.mark.parametrize("name", ["optimize", "table1", "table2"])
def test_shipped_experiments_load(name):
    cfg = load_config(OptimizeStageConfig, ROOT / "experiments" / f"{name}.yaml")
    assert cfg.optimizer.population_size == 30 and cfg.optimizer.generations == 100
    assert cfg.trajectory.max_velocity_rad_s == 0.4
    assert cfg.optimizer.interval_bounds_s == (0.05, 1.0)


def test_schemes_and_mutation_schedule():
    assert OptimizerConfig(scheme=2).probabilities == (0.45, 0.9)
    assert OptimizerConfig(scheme=3).probabilities == (0.0, 0.0)
    params = OptimizerConfig().to_params()
    assert params.mutation_probability(0) == 0.2
    assert params.mutation_probability(100) == pytest.approx(0.001)
    assert OptimizerConfig(scheme=2).to_params().probabilities == (0.45, 0.9)


BAD = [
    ("optimizer.interval_bounds_s=[1.0, 0.05]", "lower interval bound must be < upper"),
    ("optimizer.interval_bounds_s=[0, 1]", "must be > 0"),
    ("trajectory.max_velocity_rad_s=0", "greater than 0"),
    ("trajectory.max_acceleration_rad_s2=-1", "greater than 0"),
    ("optimizer.population_size=1", "greater than or equal to 2"),
    ("optimizer.scheme=4", "less than or equal to 3"),
    ("optimizer.scheme=0", "greater than or equal to 1"),
    ("optimizer.generations=0", "greater than or equal to 1"),
    ("optimizer.crossover_probability=1.5", "less than or equal to 1"),
    ("optimizer.mutation_probability_start=-0.1", "greater than or equal to 0"),
    ("optimizer.elite_retention=0", "greater than 0"),
    ("optimizer.tournament_max_copies=0", "greater than or equal to 1"),
    ("optimizer.newton_iterations=-1", "greater than or equal to 0"),
    ("optimizer.newton_mode=secant", "printed"),
    ("optimizer.mutation_form=gauss", "printed"),
    ("optimizer.algorithm=pso", "sga"),
    ("optimizer.newton_step_s=0", "greater than 0"),
    ("optimizer.feature_probabilities=[0.9, 0.5]", "p1 ≤ p2"),
    ("optimizer.gradient.starts=0", "greater than or equal to 1"),
    ("trajectory.samples_per_interval=1", "greater than or equal to 2"),
    ("trajectory.check_samples_per_interval=5", "must be ≥ samples_per_interval"),
    ("trajectory.weight_jerk=-1", "greater than or equal to 0"),
    ("trajectory.feasibility_margin=1", "less than or equal to 0.1"),
    ("experiment.trials=0", "greater than or equal to 1"),
    ("experiment.jobs=0", "greater than or equal to 1"),
    ("experiment.name=a/b", "pattern"),
    ("experiment.table=table3", "table1"),
    ("experiment.runs=[{label: a}, {label: a}]", "unique"),
    ("experiment.runs=[{label: a, scheme: 5}]", "less than or equal to 3"),
    ("references.toppra_grid_points=1", "greater than or equal to 10"),
    ("references.front_weights=1", "greater than or equal to 2"),
    ("references.front_weights=201", "less than or equal to 200"),
    ("references.front_max_iterations=5", "greater than or equal to 10"),
    ("references.front_decades=[0, 3]", "in (0, 12]"),
    ("references.front_decades=[3, 13]", "in (0, 12]"),
    ("references.front_decades=[3]", "references"),
    ("seed=-1", "greater than or equal to 0"),
    ("optimizer.popsize=30", "unknown key"),
]


def test_front_needs_a_jerk_weight():
    with pytest.raises(ConfigError, match="weight_jerk > 0"):
        load_config(OptimizeStageConfig, EXP, ["references.front=true", "trajectory.weight_jerk=0"])
    cfg = load_config(OptimizeStageConfig, ROOT / "experiments" / "table1.yaml")
    assert cfg.references.front and cfg.references.front_weights >= 20


@pytest.mark.parametrize("override, message", BAD)
def test_bad_values_give_one_line_errors(override, message):
    with pytest.raises(ConfigError) as exc:
        load_config(OptimizeStageConfig, EXP, [override])
    text = str(exc.value)
    assert message in text and "\n" not in text
    assert override.split("=")[0].split(".")[0] in text
