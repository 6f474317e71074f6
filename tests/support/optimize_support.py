"""Fixtures of the optimize tests, imported by them: master waypoints and the eq (9) fitness."""

from __future__ import annotations

import numpy as np
import pytest

from dualarm_cli.config.plan import PlanStageConfig
from dualarm_cli.optimize.params import GAParams
from dualarm_cli.stages.plan import compute_plan
from dualarm_cli.stages.trials import TrialTask, trial_seeds
from dualarm_cli.trajectory.fitness import FitnessSettings, make_fitness


def make_task(
    waypoints, algorithm="improved", label="x", trial=0, seed=None, fitness=None, **ga
) -> TrialTask:
    """A trial of a built-in GA with small settings (``ga`` overrides GAParams fields)."""
    params = GAParams(**{"population_size": 8, "generations": 3, **ga})
    settings = {k: list(v) if isinstance(v, tuple) else v for k, v in params.as_dict().items()}
    return TrialTask(
        label,
        trial,
        algorithm,
        settings,
        fitness or FitnessSettings(),
        waypoints,
        seed or trial_seeds(0, 1)[0],
        (0.05, 1.0),
        1000,
    )


@pytest.fixture(scope="session")
def waypoints() -> np.ndarray:
    """Master joint waypoints (51, 7) of the default plan."""
    return compute_plan(PlanStageConfig()).waypoints.q_left


@pytest.fixture(scope="session")
def fitness(waypoints):
    return make_fitness(waypoints, FitnessSettings())
