"""``extra_runs`` in the control and transport stages: runs appended after the experiment's
own, validated with them, and (control) given the robustness cases too."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.base import load_config
from dualarm_cli.config.control import ControlStageConfig
from dualarm_cli.config.transport import TransportStageConfig
from dualarm_cli.errors import ConfigError

runner = CliRunner()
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
