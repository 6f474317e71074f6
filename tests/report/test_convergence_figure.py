"""A plugged-in method with its own history length: drawn per evaluation, and Figures 5/6
(the GAs per generation) unchanged by it."""

from __future__ import annotations

from types import SimpleNamespace

import matplotlib.pyplot as plt
import numpy as np
import pytest

from dualarm_cli.optimize.result import OptimizerResult
from dualarm_cli.plugins import registry
from dualarm_cli.report.figures.convergence import best_so_far_on, figure_convergence
from dualarm_cli.report.figures.optimize import figure_fitness
from dualarm_cli.stages.optimize.tables import generation_history, history_table

GENERATIONS, PS = 20, 30


def _outcome(label, algorithm, trial, best, mean, counts):
    r = OptimizerResult(
        algorithm, np.ones(3), best[-1], mean[-1], best, mean, counts[-1], 0.1, counts
    )
    return SimpleNamespace(label=label, trial=trial, result=r)


def _ga(trial: int):
    gen = np.arange(GENERATIONS + 1)
    best = 600.0 / (1 + gen) + trial
    counts = PS + gen * 250
    return _outcome("improved", "improved", trial, best, 8000.0 - 100 * gen, counts)


def _plugin(trial: int):
    """2 500 batches of 30: far more entries than the GA's 21, no population mean."""
    counts = np.arange(1, 2501) * 30
    best = 500.0 / np.sqrt(np.arange(1, 2501)) + trial
    return _outcome("many batches", "tests_many_batches", trial, best, best, counts)


@pytest.fixture()
def registered():
    registry.register_optimizer("tests_many_batches", lambda f, b, r, n, s: None)
    yield
    registry._REGISTERED["optimizer"].pop("tests_many_batches")
    registry._RESOLVED.pop(("optimizer", "tests_many_batches"), None)


def _lines(fig):
    return [[(tuple(ln.get_xdata()), tuple(ln.get_ydata())) for ln in ax.lines] for ax in fig.axes]


def test_plugin_is_drawn_per_evaluation_without_moving_the_gas(registered):
    ga = [_ga(t) for t in range(2)]
    both = history_table([*ga, *(_plugin(t) for t in range(2))])
    alone = figure_fitness(generation_history(history_table(ga)), "Figure 5")
    beside = figure_fitness(generation_history(both), "Figure 5")
    try:
        assert _lines(beside) == _lines(alone)  # same curves, markers, nothing added
        assert beside.axes[0].get_xlim() == alone.axes[0].get_xlim()
        assert max(x for x, _ in _lines(beside)[0] for x in x) == GENERATIONS
        # the best panel has its own axis: the average's ≈ 8000 does not set it
        assert beside.axes[0].get_ylim()[1] < 1000 < beside.axes[1].get_ylim()[1]
    finally:
        plt.close(alone)
        plt.close(beside)
    fig = figure_convergence(both)
    try:
        labels = [ln.get_label() for ln in fig.axes[0].lines]
        assert labels == ["improved (2)", "many batches (2)"]
        (gx, _), (px, py) = [(ln.get_xdata(), ln.get_ydata()) for ln in fig.axes[0].lines]
        assert gx.max() == PS + GENERATIONS * 250 and px.max() == 2500 * 30
        assert fig.axes[0].get_xscale() == fig.axes[0].get_yscale() == "log"
        assert py[-1] == pytest.approx(np.median(500.0 / np.sqrt(2500) + np.arange(2)))
    finally:
        plt.close(fig)


def test_average_panel_holds_only_runs_with_a_mean(registered):
    """A per-generation method without a population mean gets no average curve."""
    registry._REGISTERED["optimizer"]["tests_many_batches"].per_generation = True
    h = history_table([_ga(0), _plugin(0)])
    fig = figure_fitness(generation_history(h), "Figure 5")
    try:
        assert len(fig.axes[0].lines) == 2 and len(fig.axes[1].lines) == 1
        assert "runs that report one" in fig.axes[1].get_title()
    finally:
        plt.close(fig)


def test_best_so_far_is_a_step_function_of_evaluations():
    counts, best = np.array([30, 60, 90]), np.array([5.0, 7.0, 2.0])  # no elite: 7 > 5
    got = best_so_far_on(counts, best, np.array([1, 30, 59, 60, 89, 90, 1000]))
    assert np.isnan(got[0])
    assert list(got[1:]) == [5.0, 5.0, 5.0, 5.0, 2.0, 2.0]
