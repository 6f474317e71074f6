"""The equal-budget peers: bounds, budget, repeatability, per-evaluation history; the
bootstrap interval of the median; the peers' config."""

from __future__ import annotations

import numpy as np
import pytest

from dualarm_cli.config.base import load_config
from dualarm_cli.config.optimize import OptimizeStageConfig
from dualarm_cli.errors import ConfigError
from dualarm_cli.optimize.peers import PEERS, BudgetedFitness, BudgetSpentError
from dualarm_cli.optimize.result import Bounds
from dualarm_cli.plugins import registry
from dualarm_cli.plugins.optimizer_call import call_optimizer
from dualarm_cli.stages.optimize.peers import bootstrap_median

N = 12
BOUNDS = Bounds.uniform(N, 0.05, 1.0)
TARGET = np.geomspace(0.1, 0.8, N)


def bowl(x: np.ndarray) -> np.ndarray:
    """A batch fitness (B, n) → (B,), least at TARGET, like eq (9) positive everywhere."""
    x = np.atleast_2d(x)
    return 1.0 + np.sum(np.log(x / TARGET) ** 2, axis=1)


def _run(name: str, budget: int, seed: int = 0):
    solve = registry.get_optimizer(name)
    return call_optimizer(name, solve, bowl, BOUNDS, np.random.default_rng(seed), budget, {})


@pytest.mark.parametrize("name", PEERS)
@pytest.mark.parametrize("budget", [1, 257, 3000])
def test_peer_stays_in_bounds_and_budget(name, budget):
    r = _run(name, budget)
    assert 1 <= r.evaluations <= budget
    assert np.all(r.best >= BOUNDS.lower) and np.all(r.best <= BOUNDS.upper)
    assert r.best_fitness == pytest.approx(float(bowl(r.best)[0]))
    h = r.history_evaluations
    assert len(h) == len(r.history_best) and h[-1] == r.evaluations
    assert np.all(np.diff(h) >= 0) and np.all(np.diff(r.history_best) <= 0)
    assert r.history_best[-1] == r.best_fitness


@pytest.mark.parametrize("name", PEERS)
def test_peer_repeats_from_its_seed(name):
    a, b, c = _run(name, 2000, 4), _run(name, 2000, 4), _run(name, 2000, 5)
    assert np.array_equal(a.best, b.best) and a.best_fitness == b.best_fitness
    assert np.array_equal(a.history_evaluations, b.history_evaluations)
    assert not np.array_equal(a.best, c.best)


@pytest.mark.parametrize("name", ["es_log", "de", "dual_annealing"])
def test_peer_beats_random_search_on_a_bowl(name):
    """Not a floor in disguise: each search method gets well below uniform sampling."""
    assert _run(name, 3000).best_fitness < 0.5 * _run("random_search", 3000).best_fitness


def test_budgeted_fitness_cuts_the_batch_that_passes_the_budget():
    F = BudgetedFitness(bowl, 5)
    F(BOUNDS.sample(np.random.default_rng(0), 3))
    with pytest.raises(BudgetSpentError):
        F(BOUNDS.sample(np.random.default_rng(1), 4))
    assert F.evaluations == 5
    with pytest.raises(BudgetSpentError):
        F(BOUNDS.sample(np.random.default_rng(2), 1))
    assert F.evaluations == 5


def test_bootstrap_interval_holds_the_median_and_repeats():
    v = np.array([222.9, 198.4, 231.1, 210.0, 250.3])
    lo, hi = bootstrap_median(v, 2000, 0.95, np.random.default_rng(7))
    assert lo <= np.median(v) <= hi and lo >= v.min() and hi <= v.max()
    assert (lo, hi) == bootstrap_median(v, 2000, 0.95, np.random.default_rng(7))
    wide = bootstrap_median(v, 2000, 0.99, np.random.default_rng(7))
    assert wide[0] <= lo and wide[1] >= hi
    assert bootstrap_median(np.array([3.0]), 100, 0.95, np.random.default_rng(0)) == (3.0, 3.0)


def test_bootstrap_draws_come_from_the_given_generator():
    """Same seed, same interval; the seed matters (the draws are the generator's)."""
    v = np.random.default_rng(0).lognormal(5.0, 0.3, 40)
    runs = [bootstrap_median(v, 200, 0.95, np.random.default_rng(s)) for s in (1, 1, 2, 3)]
    assert runs[0] == runs[1]
    assert len(set(runs[1:])) > 1


@pytest.mark.parametrize(
    "override",
    [
        "references.peers.budget=0",
        "references.peers.budget=half",
        "references.peers.methods=[es_log, es_log]",
        "references.peers.methods=[no_such_method]",
        "references.peers.confidence=1.0",
        "references.peers.bootstrap_resamples=10",
        "references.peers.es_offspring=0",
        "references.peers.es_sigma0=-0.1",
        "references.peers.de_popsize=0",
        "references.peers.random_batch=0",
        "references.peers.budget_run=''",
        "references.peers.unknown=1",
    ],
)
def test_bad_peers_config_is_refused(tmp_path, override):
    path = tmp_path / "c.yaml"
    path.write_text("seed: 0\n")
    with pytest.raises(ConfigError):
        load_config(OptimizeStageConfig, path, [override])


def test_tables_run_the_peers_by_default():
    for table in ("table1", "table2"):
        cfg = load_config(OptimizeStageConfig, f"experiments/{table}.yaml", [])
        assert set(cfg.references.peers.methods) == set(PEERS)
        assert cfg.references.peers.budget == "matched"


def _plugin_returning(**fields):
    def solve(fitness, bounds, rng, budget, settings):
        x = bounds.sample(rng, 4)
        f = fitness(x)
        return {"best": x[0], "best_fitness": float(f[0]), "evaluations": 4, **fields}

    return solve


@pytest.mark.parametrize(
    "counts",
    [[4, 2, 4], [1, 2], [1, 2, np.nan], [-1, 2, 4], ["a", "b", "c"]],
)
def test_plugin_history_evaluations_are_checked(counts):
    from dualarm_cli.errors import PluginError

    solve = _plugin_returning(history_best=[3.0, 2.0, 1.0], history_evaluations=counts)
    with pytest.raises(PluginError):
        call_optimizer("mine:solve", solve, bowl, BOUNDS, np.random.default_rng(0), 10, {})


def test_plugin_without_history_evaluations_gets_an_even_spread():
    solve = _plugin_returning(history_best=[3.0, 2.0, 1.0, 1.0])
    r = call_optimizer("mine:solve", solve, bowl, BOUNDS, np.random.default_rng(0), 10, {})
    assert list(r.history_evaluations) == [1, 2, 3, 4]


def test_thinned_history_is_short_and_never_below_the_true_curve():
    seen: list[float] = []

    def logged(x):
        f = bowl(x)
        seen.extend(f)
        return f

    solve = registry.get_optimizer("es_log")
    one = {"es_offspring": 1}  # a count per evaluation: many improvements share an entry
    r = call_optimizer("es_log", solve, logged, BOUNDS, np.random.default_rng(0), 20000, one)
    assert len(r.history_best) < np.log(20000) / np.log(1.01) + 3
    true = np.minimum.accumulate(seen)
    assert len(r.history_best) < len(np.unique(true))  # thinned
    recorded_at = r.history_evaluations
    assert np.allclose(r.history_best, true[recorded_at - 1])  # exact at its entries
    i = np.searchsorted(recorded_at, np.arange(1, 20001), side="right") - 1
    ok = i >= 0
    assert np.all(r.history_best[i[ok]] >= true[ok] - 1e-12)
