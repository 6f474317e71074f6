"""Config loading: composition, overrides, and one-line errors for every kind of bad input."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from dualarm_cli.config import IKConfig, PlannerConfig, PlanStageConfig, RobotConfig, load_config
from dualarm_cli.config.base import parse_override
from dualarm_cli.errors import ConfigError
from dualarm_cli.runtime.files import dump_resolved

ROOT = Path(__file__).resolve().parents[2]


def write(tmp_path: Path, name: str, doc) -> Path:
    p = tmp_path / name
    p.write_text(doc if isinstance(doc, str) else yaml.safe_dump(doc))
    return p


def test_shipped_experiment_composes_section_files():
    cfg = load_config(PlanStageConfig, ROOT / "experiments" / "plan.yaml")
    assert cfg.planner.n_steps == 50
    assert cfg.robot.right_base_xyz_m == (0.5, 0.0, 0.0)
    assert cfg.robot.q_right_start == tuple(-q for q in cfg.robot.q_left_start_rad)


def test_overrides_apply_last_and_parse_yaml_values(tmp_path):
    p = write(tmp_path, "e.yaml", {"planner": {"n_steps": 10}})
    cfg = load_config(
        PlanStageConfig, p, ["planner.n_steps=20", "planner.displacement_m=[0, 0, 0.1]"]
    )
    assert cfg.planner.n_steps == 20 and cfg.planner.displacement_m == (0.0, 0.0, 0.1)


def test_resolved_config_round_trips(tmp_path):
    cfg = load_config(PlanStageConfig, ROOT / "experiments" / "plan.yaml", ["planner.n_steps=12"])
    again = load_config(PlanStageConfig, write(tmp_path, "r.yaml", dump_resolved(cfg)))
    assert again == cfg


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match=r"nope\.yaml: config file not found"):
        load_config(PlanStageConfig, tmp_path / "nope.yaml")


def test_missing_section_file(tmp_path):
    p = write(tmp_path, "e.yaml", {"robot": "robot_missing.yaml"})
    with pytest.raises(ConfigError, match=r"robot: section file .robot_missing\.yaml. not found"):
        load_config(PlanStageConfig, p)


def test_yaml_syntax_error_names_line(tmp_path):
    p = write(tmp_path, "bad.yaml", "planner:\n  n_steps: [1, 2\n")
    with pytest.raises(ConfigError, match=r"bad\.yaml: YAML syntax error at line \d+"):
        load_config(PlanStageConfig, p)


def test_not_a_mapping(tmp_path):
    with pytest.raises(ConfigError, match="must be a mapping"):
        load_config(PlanStageConfig, write(tmp_path, "list.yaml", "- 1\n- 2\n"))


def test_unknown_key_lists_allowed_keys(tmp_path):
    p = write(tmp_path, "e.yaml", {"planner": {"n_step": 50}})
    with pytest.raises(ConfigError) as exc:
        load_config(PlanStageConfig, p)
    msg = str(exc.value)
    assert "e.yaml: planner.n_step: unknown key" in msg and "n_steps" in msg and "\n" not in msg


def test_unknown_top_level_section(tmp_path):
    with pytest.raises(
        ConfigError, match="plannr: unknown key; allowed keys are: planner, robot, seed"
    ):
        load_config(PlanStageConfig, write(tmp_path, "e.yaml", {"plannr": {}}))


def test_error_names_the_section_file_it_came_from(tmp_path):
    write(tmp_path, "planner.yaml", {"n_steps": 2})
    p = write(tmp_path, "e.yaml", {"planner": "planner.yaml"})
    with pytest.raises(
        ConfigError, match=r"planner\.yaml: planner\.n_steps: .*greater than or equal to 6"
    ):
        load_config(PlanStageConfig, p)


def test_wrong_type(tmp_path):
    p = write(tmp_path, "e.yaml", {"planner": {"n_steps": "many"}})
    with pytest.raises(ConfigError, match=r"planner\.n_steps: Input should be a valid integer"):
        load_config(PlanStageConfig, p)


def test_override_error_is_attributed_to_set(tmp_path):
    p = write(tmp_path, "e.yaml", {})
    with pytest.raises(ConfigError, match=r"^--set planner\.n_steps=3: planner\.n_steps"):
        load_config(PlanStageConfig, p, ["planner.n_steps=3"])


@pytest.mark.parametrize("item", ["novalue", "=3", ""])
def test_malformed_override(item):
    with pytest.raises(ConfigError, match="--set"):
        parse_override(item)


@pytest.mark.parametrize(
    ("model", "kwargs", "match"),
    [
        (RobotConfig, {"q_left_start_rad": [0.0] * 6}, "exactly 7 numbers"),
        (RobotConfig, {"left_base_xyz_m": [0, 0]}, "exactly 3 numbers"),
        (RobotConfig, {"right_base_xyz_m": [0, 0, 0]}, "must differ"),
        (RobotConfig, {"q_right_start_rad": [0.0] * 8}, "exactly 7 numbers"),
        (PlannerConfig, {"n_steps": 5}, "greater than or equal to 6"),
        (PlannerConfig, {"displacement_m": [0, 0, 0]}, "must not be all zero"),
        (PlannerConfig, {"nominal_duration_s": 0}, "greater than 0"),
        (PlannerConfig, {"dt_velocity_s": -1e-3}, "greater than 0"),
        (
            PlannerConfig,
            {"dt_velocity_s": 0.02, "dt_acceleration_s": 0.01},
            "larger than dt_velocity_s",
        ),
        (PlannerConfig, {"slave_method": "jacobian"}, "'exact' or 'differential'"),
        (IKConfig, {"tolerance": 0}, "greater than 0"),
        (IKConfig, {"max_iterations": 0}, "greater than or equal to 1"),
        (IKConfig, {"damping": -1}, "greater than or equal to 0"),
        (IKConfig, {"max_step_rad": 5}, "less than or equal to 3.2"),
    ],
)
def test_validators_reject_bad_values(tmp_path, model, kwargs, match):
    section = {RobotConfig: "robot", PlannerConfig: "planner", IKConfig: "planner"}[model]
    body = {"ik": kwargs} if model is IKConfig else kwargs
    p = write(tmp_path, "e.yaml", {section: body})
    with pytest.raises(ConfigError, match=match):
        load_config(PlanStageConfig, p)


def test_configs_are_frozen():
    cfg = PlannerConfig()
    with pytest.raises(Exception, match="frozen"):
        cfg.n_steps = 7  # type: ignore[misc]
