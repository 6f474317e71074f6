"""Which lifts a claim over the GA trials counts: the winning scheme's trials and the
gradient optimum (``motion.counted_trials``), and the config checks of those options."""

from __future__ import annotations

import pandas as pd
import pytest
from pydantic import ValidationError

from dualarm_cli.config.transport import MotionConfig, TransportStageConfig
from dualarm_cli.stages.transport.trials import GRADIENT, counted_runs, summarize


def _rows(run, test, e1, met):
    return {
        "run": run,
        "test": test,
        "arm": "left",
        "quantity": "max_abs_e1_rad",
        "ours": e1,
        "met": met,
        "status": "ok",
    }


@pytest.fixture
def folder(tmp_path):
    pd.DataFrame(
        {
            "run": ["gradient (reference)", "scheme 1", "scheme 1", "scheme 2", "scheme 2"],
            "test": [1, 1, 2, 1, 2],
            "best_fitness": [10.0, 90.0, 80.0, 85.0, 70.0],
        }
    ).to_csv(tmp_path / "trials.csv", index=False)
    return tmp_path


def test_the_winning_scheme_and_the_gradient_count(folder):
    table = pd.DataFrame(
        [
            _rows("scheme 1", 1, 0.003, True),
            _rows("scheme 1", 2, 0.0035, True),
            _rows("scheme 2", 1, 0.0045, False),
            _rows("scheme 2", 2, 0.0039, True),
            _rows(GRADIENT, 1, 0.0030, True),
        ]
    )
    cfg = TransportStageConfig(
        motion={
            "trial_intervals_csv": str(folder / "trial_intervals.csv"),
            "gradient_intervals_csv": str(folder / "gradient_intervals.csv"),
        }
    )
    runs = counted_runs(cfg, table)
    # the deterministic reference has the lowest fitness but was not lifted: not a GA trial
    assert runs == ["scheme 2", GRADIENT]
    s = summarize(table, runs)["left/max_abs_e1_rad"]
    assert (s["trials"], s["holds"], s["min"], s["max"]) == (3, 2, 0.003, 0.0045)
    assert s["runs"] == ["scheme 2", GRADIENT]
    every = summarize(table)["left/max_abs_e1_rad"]
    assert (every["trials"], every["holds"]) == (5, 4)
    all_cfg = cfg.model_copy(
        update={"motion": cfg.motion.model_copy(update={"counted_trials": "all"})}
    )
    assert counted_runs(all_cfg, table) is None


def test_without_optimizes_trials_every_trial_counts(tmp_path, caplog):
    cfg = TransportStageConfig(
        motion={"trial_intervals_csv": str(tmp_path / "trial_intervals.csv")}
    )
    assert counted_runs(cfg, pd.DataFrame({"run": ["scheme 1"]})) is None
    assert "every trial" in caplog.text


def test_gradient_intervals_need_the_trials():
    with pytest.raises(ValidationError, match="set trial_intervals_csv too"):
        MotionConfig(gradient_intervals_csv="g.csv")
    with pytest.raises(ValidationError, match=r"must name a \.csv"):
        MotionConfig(trial_intervals_csv="t.csv", gradient_intervals_csv="g.txt")
    with pytest.raises(ValidationError, match="'best_scheme' or 'all'"):
        MotionConfig(counted_trials="median")


def test_the_main_lift_on_the_winning_schemes_median_trial(folder):
    from dualarm_cli.stages.transport.trials import median_trial

    n = TransportStageConfig().planner.n_steps
    rows = [
        {"run": run, "test": test, "index": i + 1, "interval_s": 0.1 * test + 0.01 * k}
        for k, (run, test) in enumerate(
            [("scheme 1", 1), ("scheme 1", 2), ("scheme 2", 1), ("scheme 2", 2), ("scheme 2", 3)]
        )
        for i in range(n)
    ]
    pd.DataFrame(rows).to_csv(folder / "trial_intervals.csv", index=False)
    ranks = pd.read_csv(folder / "trials.csv")
    extra = pd.DataFrame({"run": ["scheme 2"], "test": [3], "best_fitness": [60.0]})
    pd.concat([ranks, extra]).to_csv(folder / "trials.csv", index=False)
    cfg = TransportStageConfig(
        motion={
            "trial_intervals_csv": str(folder / "trial_intervals.csv"),
            "lifted_trial": "median",
        }
    )
    x, source = median_trial(cfg)
    # scheme 2 won (60); its fitnesses 60 (test 3), 70 (test 2), 85 (test 1): the median is test 2
    assert x == pytest.approx([0.2 + 0.03] * n)
    assert "scheme 2" in source and "test 2 of 3" in source


def test_a_median_trial_needs_the_trials():
    with pytest.raises(ValidationError, match="picks one of trial_intervals_csv's trials"):
        MotionConfig(lifted_trial="median")
