"""The readings of §3.2–3.3 as GA options: defaults pinned bit for bit, each
option doing what its sentence of the paper says, and the readings sweep and verdict."""

from __future__ import annotations

import importlib
import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from optimize_support import fitness, make_task, waypoints  # noqa: F401

from dualarm_cli import paper
from dualarm_cli.config.optimize import OptimizerConfig
from dualarm_cli.config.profiles import STEPS, load_profile
from dualarm_cli.config.sweep import load_sweep
from dualarm_cli.errors import ConfigError, DualarmError
from dualarm_cli.optimize import operators as op
from dualarm_cli.optimize.esga import esga, improved
from dualarm_cli.optimize.newton import newton_pass
from dualarm_cli.optimize.params import GAParams
from dualarm_cli.optimize.result import Bounds, CountingFitness
from dualarm_cli.report import readings as rd
from dualarm_cli.stages.reproduce import _stage_runner
from dualarm_cli.stages.trials import trial_key

#: the module itself (``dualarm_cli.optimize.esga`` the name is the function)
esga_module = importlib.import_module("dualarm_cli.optimize.esga")
ROOT = Path(__file__).resolve().parents[2]
READINGS = ROOT / "experiments" / "readings.yaml"
BOX = Bounds.uniform(50, 0.05, 1.0)

#: Trials at 15 generations: the defaults, scheme-like probabilities, the minimizing step.
CASES = [
    ("improved", {}, 0),
    ("improved", {"feature_probabilities": (0.0, 0.0)}, 1),
    ("improved", {"newton_mode": "minimize"}, 1),
    ("improved", {"newton_mode": "minimize_log"}, 2),
    ("esga", {}, 0),
]
#: Every reading option at its default value, written out.
EXPLICIT_DEFAULTS = {
    "individual_targets": "all",
    "individual_steps": (2, 4, 6, 8),
    "elite_rule": "share",
    "feature_reading": "index",
    "newton_early_stop": False,
    "max_evaluations": 0,
}


def _trial(fit, algorithm, params, seed):
    rng = np.random.default_rng(seed)
    run = improved if algorithm == "improved" else esga
    r = run(fit, BOX, params, rng)
    return r, float(rng.random())


@pytest.mark.parametrize(("algorithm", "kw", "seed"), CASES)
def test_a_trial_repeats_bit_for_bit_and_the_defaults_written_out_change_nothing(
    fitness,  # noqa: F811
    algorithm,
    kw,
    seed,
):
    """Same seed, same process: the same best point, evaluations and random stream; the
    reading options written out at their defaults give that same trial. (A whole trial's
    float is not pinned: it forks on the last bits of the waypoints, which depend on the
    C library's maths of the machine; docs/runs.md.)"""
    first, draw = _trial(fitness, algorithm, GAParams(generations=15, **kw), seed)
    again, draw_again = _trial(fitness, algorithm, GAParams(generations=15, **kw), seed)
    explicit, draw_explicit = _trial(
        fitness, algorithm, GAParams(generations=15, **{**EXPLICIT_DEFAULTS, **kw}), seed
    )
    for other, other_draw in ((again, draw_again), (explicit, draw_explicit)):
        assert other.best_fitness == first.best_fitness
        assert other.evaluations == first.evaluations
        assert np.array_equal(other.best, first.best)
        assert other_draw == draw
    assert np.all((first.best >= BOX.lower) & (first.best <= BOX.upper))
    assert first.best_fitness == pytest.approx(float(fitness(first.best[None])[0]), rel=1e-12)


def test_default_config_gives_the_default_params():
    cfg = OptimizerConfig()
    assert cfg.to_params() == GAParams()
    assert GAParams.from_mapping(cfg.algorithm_settings()) == GAParams()
    new = {
        "individual_targets": "all",
        "individual_steps": (2, 4, 6, 8),
        "elite_rule": "share",
        "feature_reading": "index",
        "newton_early_stop": False,
        "max_evaluations": 0,
    }
    assert {k: getattr(GAParams(), k) for k in new} == new


READING_OPTIONS = [
    {"newton_mode": "minimize_log"},
    {"elite_rule": "mu_plus_lambda"},
    {"feature_reading": "value"},
    {"newton_early_stop": True},
    {"individual_targets": "best_half"},
    {"individual_steps": (6, 8)},
    {"max_evaluations": 5000},
]


@pytest.mark.parametrize("option", READING_OPTIONS)
def test_every_option_reaches_the_params_and_the_cache_key(waypoints, option):  # noqa: F811
    cfg = OptimizerConfig(**option)
    params = GAParams.from_mapping(cfg.algorithm_settings())
    for k, v in option.items():
        assert getattr(params, k) == v
    assert trial_key(make_task(waypoints, **option)) != trial_key(make_task(waypoints))


@pytest.mark.parametrize(
    "bad",
    [
        {"newton_mode": "newton"},
        {"elite_rule": "best"},
        {"feature_reading": "position"},
        {"individual_targets": "parents"},
        {"individual_steps": (3,)},
        {"individual_steps": (6, 6)},
        {"max_evaluations": -1},
        {"individual_targets": "offspring", "individual_steps": (2, 4)},
    ],
)
def test_bad_options_are_rejected(bad):
    with pytest.raises(ValueError):
        OptimizerConfig(**bad)
    with pytest.raises(DualarmError):
        GAParams(**bad)


def log_bowl(P):
    """Σ (log x − log 0.3)²: a quadratic in u = log x, minimum at 0.3 s on every gene."""
    return np.sum((np.log(P) - np.log(0.3)) ** 2, axis=1) + 1.0


def test_minimize_log_is_newton_in_log_intervals():
    rng = np.random.default_rng(3)
    pop = rng.uniform(0.2, 0.6, (12, 5))
    box = Bounds.uniform(5, 0.05, 1.0)
    f = log_bowl(pop)
    args = (box, 1, (0.0, 0.0), "minimize_log", 1e-5, np.random.default_rng(0))
    out, _ = newton_pass(log_bowl, pop, f, *args)
    moved = out != pop
    assert moved.sum(axis=1).max() == 1
    assert np.allclose(out[moved], 0.3, atol=1e-6)  # one Newton step on a quadratic in u
    lin, _ = newton_pass(
        log_bowl, pop, f, box, 1, (0.0, 0.0), "minimize", 1e-5, np.random.default_rng(0)
    )
    assert not np.allclose(lin[lin != pop], 0.3, atol=1e-4)  # in x it is not exact


def test_minimize_log_leaves_unimproved_individuals_bit_for_bit():
    """exp(log x) is not always x: a gene no step improved must come back as it was."""
    pop = np.random.default_rng(8).uniform(0.05, 1.0, (400, 5))
    flat = lambda P: np.ones(len(P))  # noqa: E731  no step lowers f
    out, _ = newton_pass(
        flat, pop, flat(pop), Bounds.uniform(5, 0.05, 1.0), 3, (0.0, 0.0), "minimize_log",
        1e-6, np.random.default_rng(0),
    )  # fmt: skip
    assert np.array_equal(out, pop)


@pytest.mark.parametrize("mode", ["printed", "minimize", "minimize_log"])
@pytest.mark.parametrize("reading", ["index", "value"])
@pytest.mark.parametrize("early_stop", [False, True])
def test_pass_never_worsens_and_reports_the_fitness_of_what_it_returns(
    fitness,  # noqa: F811
    mode,
    reading,
    early_stop,
):
    rng = np.random.default_rng(1)
    pop = BOX.sample(rng, 10)
    f = fitness(pop)
    out, f_out = newton_pass(
        fitness,
        pop,
        f,
        BOX,
        3,
        (0.45, 0.9),
        mode,
        1e-6,
        rng,
        reading=reading,
        early_stop=early_stop,
    )
    assert np.all(f_out <= f)
    assert np.array_equal(f_out, fitness(out))  # bit for bit: the value is the point's
    assert np.all((out != pop).sum(axis=1) <= 1)


def test_value_reading_writes_the_max_into_a_random_position():
    rng = np.random.default_rng(2)
    pop = rng.uniform(0.1, 0.9, (40, 6))
    falling = lambda P: 10.0 - P.sum(axis=1)  # noqa: E731  larger intervals are better
    out, _ = newton_pass(
        falling, pop, falling(pop), Bounds.uniform(6, 0.05, 1.0), 0, (1.0, 1.0), "printed",
        1e-6, rng, reading="value",
    )  # fmt: skip
    changed = out != pop
    assert changed.sum(axis=1).max() == 1 and changed.any(axis=1).sum() > 20
    assert np.allclose(out[changed], pop.max(axis=1)[changed.any(axis=1)])
    cols = np.flatnonzero(changed.any(axis=0))
    assert len(cols) > 1  # the position is random, not the argmax


def test_early_stop_saves_evaluations(fitness):  # noqa: F811
    pop = BOX.sample(np.random.default_rng(4), 30)
    f = fitness(pop)
    counts = {}
    for stop in (False, True):
        F = CountingFitness(fitness)
        newton_pass(
            F, pop, f, BOX, 3, (0.0, 0.0), "printed", 1e-6, np.random.default_rng(5),
            early_stop=stop,
        )  # fmt: skip
        counts[stop] = F.evaluations
    assert counts[True] < counts[False]


def test_mu_plus_lambda_keeps_the_best_of_parents_and_offspring():
    rng = np.random.default_rng(6)
    parents, offspring = rng.random((6, 3)), rng.random((6, 3))
    fp, fo = np.array([1.0, 2, 3, 4, 5, 6]), np.array([1.5, 2.5, 0.5, 9, 9, 9])
    share = GAParams(elite_rule="mu_plus_lambda").retention_share
    _, f = op.elite_retention(parents, fp, offspring, fo, share)
    assert np.array_equal(np.sort(f), np.sort(np.concatenate([fp, fo]))[:6])
    assert GAParams().retention_share == paper.GA.elite_retention


def calls(monkeypatch, fitness, **kw):  # noqa: F811
    sizes: list[int] = []
    real = esga_module.newton_pass

    def spy(F, pop, f, *a, **k):
        sizes.append(len(pop))
        return real(F, pop, f, *a, **k)

    monkeypatch.setattr(esga_module, "newton_pass", spy)
    improved(
        fitness, BOX, GAParams(population_size=10, generations=2, **kw), np.random.default_rng(0)
    )
    return sizes


def test_who_gets_the_individual_optimization_and_when(monkeypatch, fitness):  # noqa: F811
    assert calls(monkeypatch, fitness) == [10] * 8
    assert calls(monkeypatch, fitness, individual_targets="best_half") == [5] * 8
    assert calls(monkeypatch, fitness, individual_steps=(6, 8)) == [10] * 4
    offspring = calls(monkeypatch, fitness, individual_targets="offspring")
    assert 0 < len(offspring) <= 4 and max(offspring) < 10  # steps 6, 8 only; changed rows
    # no crossover, every row mutated: offspring are optimized at step 8 only, all of them
    mutated = calls(
        monkeypatch,
        fitness,
        individual_targets="offspring",
        crossover_probability=0.0,
        mutation_probability_start=1.0,
        mutation_probability_end=1.0,
    )
    assert mutated == [10, 10]


def test_budget_stops_the_ga(fitness):  # noqa: F811
    full = improved(fitness, BOX, GAParams(generations=6), np.random.default_rng(0))
    per_gen = (full.evaluations - 30) / 6
    r = improved(
        fitness, BOX, GAParams(generations=6, max_evaluations=1000), np.random.default_rng(0)
    )
    assert 1000 <= r.evaluations < 1000 + 2 * per_gen
    assert len(r.history_best) < len(full.history_best)


# --- the sweep, the table, the verdict ------------------------------------------------------


def test_readings_sweep_is_cases_times_schemes():
    cfg, points = load_sweep(READINGS, [])
    cases = list(cfg.sweep.cases)
    assert len(points) == 3 * len(cases) and cfg.experiment.trials >= 5
    assert points[0].values == {"case": "printed", "optimizer.scheme": 1}
    printed = points[0].config.optimizer
    assert printed.to_params() == GAParams()  # the default reading is the project's default
    by_case = {
        p.values["case"]: p.config.optimizer for p in points if p.values["optimizer.scheme"] == 1
    }
    assert by_case["minimize_log+mu_plus_lambda"].elite_rule == "mu_plus_lambda"
    assert by_case["steps_6_8"].individual_steps == (6, 8)


def test_ci_profile_runs_a_small_readings_grid():
    step = next(s for s in STEPS if s.name == "readings")
    assert (step.stage, step.experiment, step.out) == ("sweep", "readings.yaml", "readings")
    assert _stage_runner("sweep").__module__ == "dualarm_cli.stages.sweep"
    sets = load_profile(ROOT / "experiments" / "profiles.yaml", "ci", Path("r"))
    cfg, points = load_sweep(READINGS, sets["readings"])
    assert [p.values for p in points] == [
        {"case": "printed", "optimizer.scheme": 1},
        {"case": "minimize_log", "optimizer.scheme": 1},
    ]
    assert cfg.experiment.trials == 2 and cfg.optimizer.generations == 20


@pytest.mark.parametrize(
    ("override", "where"),
    [
        ("sweep.only=[nope]", "only"),
        (
            "sweep.cases.bad={optimizer.newton_mode: newton}",
            "sweep.cases.bad.optimizer.newton_mode",
        ),
        ("sweep.cases.bad={optimizer.nope: 1}", "cases"),
        ("sweep.cases.bad={optimizer.scheme: 2}", "cases"),  # also an axis
        ("sweep.cases.bad={experiment.trials: 2}", "cases"),
    ],
)
def test_bad_cases_are_config_errors(override, where):
    with pytest.raises(ConfigError) as err:
        load_sweep(READINGS, [override])
    assert where in str(err.value)


def sweep_frame(medians: dict[str, tuple[float, float, float]]) -> pd.DataFrame:
    """A sweep table with 3 trials per reading × scheme around the given medians."""
    rows = []
    for reading, per_scheme in medians.items():
        algorithm = "esga" if reading == "esga" else "improved"
        for scheme, m in zip((1, 2, 3), per_scheme, strict=True):
            for k, d in enumerate((-1.0, 0.0, 1.0)):
                rows.append(
                    {
                        "case": reading,
                        "optimizer.scheme": scheme,
                        "algorithm": algorithm,
                        "test": k + 1,
                        "best_fitness": m + d,
                        "evaluations": 2000 if algorithm == "esga" else 70_000,
                        "time_s": 1.0,
                    }
                )
    return pd.DataFrame(rows)


PAPER = tuple(paper.TABLES[f"scheme {s}"].median_best for s in (1, 2, 3))


def write_results(tmp_path: Path, frame: pd.DataFrame) -> Path:
    (tmp_path / "readings").mkdir()
    rd.readings_table(frame).to_csv(tmp_path / "readings" / "readings.csv", index=False)
    return tmp_path


def test_best_reading_per_table(tmp_path):
    frame = sweep_frame(
        {
            "far": tuple(2 * p for p in PAPER),
            "table1_only": (PAPER[0] * 1.01, 2 * PAPER[1], 2 * PAPER[2]),
            "table2": (PAPER[0] * 1.01, PAPER[1] * 1.02, PAPER[2] * 0.97),
            "esga": (PAPER[0], PAPER[1], PAPER[2]),  # a reference never wins
        }
    )
    table = rd.readings_table(frame)
    verdict = table.drop_duplicates("reading").set_index("reading")["reproduces"]
    assert verdict.to_dict() == {
        "far": "neither",
        "table1_only": "Table 1",
        "table2": "both",
        "esga": "reference",
    }
    best = rd.best_readings(write_results(tmp_path, frame))
    assert best["table1"].reading == "table1_only" and best["table1"].reproduces
    assert best["table2"].reading == "table2" and best["table2"].reproduces
    assert best["table2"].relative_error == pytest.approx(0.03)
    assert best["table1"].paper_medians == {1: paper.TABLES["improved"].median_best}


def test_no_reading_reproduces(tmp_path):
    frame = sweep_frame({"a": tuple(1.5 * p for p in PAPER), "b": tuple(1.2 * p for p in PAPER)})
    best = rd.best_readings(write_results(tmp_path, frame))
    assert best["table1"].reading == "b" and not best["table1"].reproduces
    assert best["table2"].reading == "b" and not best["table2"].reproduces


def test_missing_readings_table_is_a_clear_error(tmp_path):
    with pytest.raises(DualarmError, match=r"readings\.yaml"):
        rd.best_readings(tmp_path)


def test_implied_budget_follows_the_paper_timings():
    table = rd.readings_table(sweep_frame({"esga": PAPER, "x": PAPER}))
    b = rd.implied_budget(table)
    rate = 2000 / float(np.median(paper.TABLES["ESGA"].time_s))
    low, high = paper.TABLES["improved"].time_range_s
    assert b["improved_evaluations_low"] == pytest.approx(rate * low)
    assert b["improved_evaluations_high"] == pytest.approx(rate * high)
    assert rd.implied_budget(rd.readings_table(sweep_frame({"x": PAPER}))) is None
    assert math.isclose(b["esga_evaluations"], 2000)
