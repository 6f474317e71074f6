"""Optimizer plugins: resolution, checks before any work, and one-line errors (exit 2)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from output_support import check_output
from typer.testing import CliRunner

import dualarm_cli as da
from dualarm_cli.cli import app
from dualarm_cli.errors import PluginError
from dualarm_cli.plugins import registry

ROOT = Path(__file__).resolve().parents[2]
DATA = ROOT / "tests" / "data"
runner = CliRunner()
TINY = [
    "optimize",
    "--config",
    str(ROOT / "experiments" / "optimize.yaml"),
    "--trials",
    "1",
    "--set",
    "optimizer.evaluation_budget=200",
    "--set",
    "references.gradient=false",
    "--set",
    "references.cma=false",
    "--set",
    "references.toppra=false",
    "--no-cache",
    "--quiet",
]


@pytest.fixture(autouse=True)
def _plugins_importable(monkeypatch):
    monkeypatch.syspath_prepend(str(DATA))
    registry._RESOLVED.clear()
    yield
    registry._RESOLVED.clear()


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("nosuchmodule_xyz:solve", "module 'nosuchmodule_xyz' not found"),
        ("plugins_bad:missing", "has no attribute 'missing'"),
        ("plugins_bad:NOT_CALLABLE", "is a int, not callable"),
        ("plugins_bad:two_args", "wrong signature"),
        ("plugins_broken_import:solve", "importing 'plugins_broken_import' failed"),
        ("bogus", "unknown optimizer; expected one of"),
        ("a b:c", "unknown optimizer"),
    ],
)
def test_bad_plugin_strings_are_one_line_exit_2(tmp_path, spec, message):
    res = runner.invoke(app, [*TINY, "--algorithm", spec, "--out", str(tmp_path / "o")])
    assert res.exit_code == 2, res.output
    assert message in res.output and spec in res.output
    assert "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("plugins_bad:wrong_shape", "best of shape (3,); expected (50,)"),
        ("plugins_bad:not_finite", "not finite"),
        ("plugins_bad:wrong_type", "returned list; expected a SearchResult"),
    ],
)
def test_plugins_returning_the_wrong_thing(tmp_path, spec, message):
    res = runner.invoke(app, [*TINY, "--algorithm", spec, "--out", str(tmp_path / "o")])
    assert res.exit_code == 2, res.output
    assert message in res.output and spec in res.output
    assert "Traceback" not in res.output


def test_a_good_plugin_gets_a_table_row_and_a_curve(tmp_path, draft_figures):
    """Its rows in trials.csv and history.csv, the curve's data, and figure_fitness saved
    (drafted: built from that history, not drawn; test_table1_outputs draws it)."""
    res = runner.invoke(
        app,
        [*TINY, "--algorithm", "plugins_bad:good", "--trials", "2", "--out", str(tmp_path)],
    )
    assert res.exit_code == 0, res.output
    import pandas as pd

    trials = pd.read_csv(tmp_path / "trials.csv")
    assert list(trials["run"]) == ["plugins_bad:good"] * 2
    assert trials["evaluations"].tolist() == [200, 200]  # counted by the runner
    history = pd.read_csv(tmp_path / "history.csv")
    assert set(history["run"]) == {"plugins_bad:good"} and len(history) == 2 * 4
    check_output(tmp_path / "figure_fitness.png", drafted=True)


def test_register_by_name_and_entry_point_style_resolution():
    calls = []

    def mine(fitness, bounds, rng, budget, settings):
        calls.append(dict(settings))
        return da.SearchResult(bounds.lower.copy(), None, 0)

    da.register_optimizer("mine_test", mine)
    assert registry.get_optimizer("mine_test") is mine
    q = da.compute_plan().waypoints.q_left
    fitness = da.make_fitness(q)
    b = da.Bounds.uniform(50, 0.05, 1.0)
    out = da.call_optimizer("mine_test", mine, fitness, b, np.random.default_rng(0), 5, {"a": 1})
    assert calls == [{"a": 1}]
    assert out.best_fitness == pytest.approx(fitness(b.lower))  # None: evaluated by the runner
    with pytest.raises(PluginError, match="non-empty string without ':'"):
        da.register_optimizer("a:b", mine)


def test_cma_es_is_seeded_and_within_budget():
    q = da.compute_plan().waypoints.q_left
    fitness = da.make_fitness(q)
    b = da.Bounds.uniform(50, 0.05, 1.0)
    r1 = da.cma_es(fitness, b, da.CMAParams(), np.random.default_rng(1), 600)
    r2 = da.cma_es(fitness, b, da.CMAParams(), np.random.default_rng(1), 600)
    assert r1.best_fitness == r2.best_fitness and r1.evaluations <= 630
    assert np.all(r1.best >= 0.05) and np.all(r1.best <= 1.0)
    assert r1.best_fitness == pytest.approx(fitness(r1.best))
    assert r1.history_best[-1] == r1.best_fitness


def test_an_installed_entry_point_is_found_by_its_name(monkeypatch):
    """Entry points of group dualarm.optimizers are resolved by name (and listed)."""

    class EP:
        name, value = "from_entry_point", "plugins_bad:good"

    def fake(group):
        return [EP()] if group == registry.OPTIMIZER_GROUP else []

    monkeypatch.setattr(registry, "entry_points", fake)
    assert "from_entry_point" in registry.optimizer_names()
    import plugins_bad

    assert registry.get_optimizer("from_entry_point") is plugins_bad.good
    assert registry.check_spec("optimizer", "from_entry_point") == "from_entry_point"


def test_the_shipped_examples_are_taken_as_plugins_but_no_other_internal():
    """``dualarm_cli.examples`` holds plugins as a user writes them (docs/api.md (b), (c));
    the rest of the package stays refused."""
    from dualarm_cli.examples import de_plugin, my_controller

    assert registry.get_optimizer("dualarm_cli.examples.de_plugin:solve") is de_plugin.solve
    assert registry.get_controller("dualarm_cli.examples.my_controller:make") is my_controller.make
    with pytest.raises(PluginError, match="internal of dualarm"):
        registry.get_optimizer("dualarm_cli.optimize.sga:sga")
