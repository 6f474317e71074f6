"""``extra_runs`` in the control and transport stages: runs appended after the experiment's
own, validated with them, and (control) given the robustness cases too."""

from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.base import load_config
from dualarm_cli.config.control import ControlStageConfig
from dualarm_cli.config.transport import TransportStageConfig
from dualarm_cli.errors import ConfigError

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]
PLUGIN = {"name": "hold", "controller": "plugin_support:zero_torque", "required": False}


def test_control_extra_runs_follow_the_default_runs_and_take_the_robustness_cases():
    base = ControlStageConfig()
    cfg = ControlStageConfig.model_validate({"extra_runs": [PLUGIN]})
    assert [r.name for r in cfg.all_runs] == [*(r.name for r in base.runs), "hold"]
    assert cfg.robustness_runs == [*base.robustness.runs, "hold"]
    alone = ControlStageConfig.model_validate(
        {"extra_runs": [PLUGIN], "robustness": {"include_extra_runs": False}}
    )
    assert alone.robustness_runs == list(base.robustness.runs)


def test_transport_extra_runs_follow_the_default_runs():
    base = TransportStageConfig()
    cfg = TransportStageConfig.model_validate({"extra_runs": [PLUGIN]})
    assert [r.name for r in cfg.all_runs] == [*(r.name for r in base.runs), "hold"]


@pytest.mark.parametrize("model", [ControlStageConfig, TransportStageConfig])
def test_an_extra_run_named_like_a_run_is_refused_naming_both(model):
    with pytest.raises(ValueError, match=r"run names must be unique, got \[.*'blf'.*'blf'"):
        model.model_validate({"extra_runs": [{"name": "blf", "controller": "pd"}]})


def test_a_bad_extra_run_names_its_field_in_the_one_line_error(tmp_path):
    path = tmp_path / "c.yaml"
    path.write_text("extra_runs:\n  - {name: x, controller: pd, gains: sideways}\n")
    with pytest.raises(ConfigError, match=r"extra_runs\.0\.gains"):
        load_config(ControlStageConfig, path)


def test_a_plugged_in_controller_added_by_set_runs_beside_the_defaults(tmp_path, draft_figures):
    """``--set extra_runs=[…]`` adds the plug-in without restating the experiment's runs:
    its nominal row and its robustness rows are in the tables beside the paper's runs."""
    out = tmp_path / "control"
    args = ["control", "--out", str(out), "--quiet", "--no-cache"]
    sets = [
        "simulation.duration_s=0.05",
        "robustness.runs=[blf]",
        'extra_runs=[{name: hold, controller: "plugin_support:zero_torque", required: false}]',
    ]
    for item in sets:
        args += ["--set", item]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    import pandas as pd

    tracking = pd.read_csv(out / "tracking.csv")
    assert set(ControlStageConfig().robustness.runs) | {"hold"} <= set(tracking["run"])
    robustness = pd.read_csv(out / "robustness.csv")
    assert set(robustness["run"]) == {"blf", "hold"}


def test_adding_an_extra_control_run_keeps_every_other_runs_cache_key():
    from dualarm_cli.stages.control.run import Case, run_key

    base = ControlStageConfig()
    more = ControlStageConfig.model_validate({"extra_runs": [PLUGIN]})
    for run in base.runs:
        assert run_key(base, run, Case("nominal")) == run_key(more, run, Case("nominal"))


@pytest.mark.slow
def test_a_transport_rerun_reads_every_lift_and_an_extra_run_simulates_one(tmp_path, monkeypatch):
    """The lifts (and the lifts over the GA trials) come from the cache on a re-run; adding
    one run simulates that run alone, and what was read equals what was simulated."""
    import numpy as np
    import pandas as pd
    from transport_support import INTERVALS, SHORT, TWO_RUNS

    from dualarm_cli.runtime.cache import ResultCache
    from dualarm_cli.stages.transport import run as transport_stage
    from dualarm_cli.stages.transport import simulate

    x = pd.read_csv(INTERVALS)["interval_s"].to_numpy()
    trials = tmp_path / "trials.csv"
    pd.DataFrame(
        [
            {"run": "improved", "test": t, "index": i, "interval_s": h * s}
            for t, s in ((1, 1.0), (2, 1.05))
            for i, h in enumerate(x)
        ]
    ).to_csv(trials, index=False)
    short = [*SHORT, *TWO_RUNS, f"motion.trial_intervals_csv={trials}", "motion.time_scale=0.3"]
    cfg = load_config(TransportStageConfig, ROOT / "experiments/transport.yaml", short)
    lifts = []
    real = simulate.run_transport

    def counting(setup, run):
        lifts.append(run.name)
        return real(setup, run)

    monkeypatch.setattr(simulate, "run_transport", counting)
    monkeypatch.setattr(transport_stage, "run_transport", counting)
    first = transport_stage.compute_transport(cfg, cache=ResultCache(tmp_path / "c"))
    assert sorted(lifts) == ["blf", "blf", "blf", "pd"]  # two runs, two trials of blf
    lifts.clear()
    extra = "extra_runs=[{name: ct, controller: computed_torque, required: false}]"
    more = load_config(TransportStageConfig, ROOT / "experiments/transport.yaml", [*short, extra])
    again = transport_stage.compute_transport(more, cache=ResultCache(tmp_path / "c"))
    assert lifts == ["ct"]
    for name in ("blf", "pd"):
        a, b = first.outcomes[name], again.outcomes[name]
        assert b.run == a.run and b.failure == a.failure
        for side in a.arms:
            assert np.array_equal(a.arms[side].q, b.arms[side].q)
            assert np.array_equal(a.arms[side].tau_cmd, b.arms[side].tau_cmd)
        assert np.array_equal(a.trace.centre_m, b.trace.centre_m)
    pd.testing.assert_frame_equal(first.over_trials, again.over_trials)
