"""The paper's numbers live in dualarm_cli.paper and nowhere else in the package."""

from __future__ import annotations

import ast
import dataclasses
from pathlib import Path

import pytest

from dualarm_cli import paper

PACKAGE = Path(paper.__file__).resolve().parent
#: Values too common to flag as literals (factors, counts, unit steps): a test below checks
#: instead that the configs default to the paper's value where the paper gives one.
GENERIC = {
    0.0,
    1.0,
    2.0,
    3.0,
    4.0,
    5.0,
    10.0,
    30.0,
    50.0,
    100.0,
    0.1,
    0.2,
    0.3,
    0.4,
    0.5,
    0.6,
    0.8,
    0.9,
    1.2,
    0.01,
    0.001,
    14.0,
    -3.0,
    0.03,
    0.05,
    0.45,
}
#: Coincidences with other public data, per file: KUKA's data sheet gives joint 1–2 speed
#: limits of 85 °/s, which equals one of Table 2's fitness values.
ALLOWED = {"robot/iiwa14_data.py": {85.0}}


def _numbers(value) -> list[float]:
    if isinstance(value, bool):
        return []
    if isinstance(value, int | float):
        return [float(value)]
    if isinstance(value, tuple | list):
        return [x for v in value for x in _numbers(v)]
    if isinstance(value, dict):
        return [x for v in value.values() for x in _numbers(v)]
    if dataclasses.is_dataclass(value):
        return _numbers(dataclasses.astuple(value))
    if isinstance(value, paper.PaperRow):
        return _numbers((value.best, value.avg, value.time_s))
    return []


def distinctive() -> set[float]:
    found = [x for name in dir(paper) if name.isupper() for x in _numbers(getattr(paper, name))]
    return {x for x in found if x not in GENERIC and -x not in GENERIC}


def literals(tree: ast.AST) -> list[tuple[int, float]]:
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            inner = node.operand
            if isinstance(inner, ast.Constant) and isinstance(inner.value, int | float):
                out.append((node.lineno, -float(inner.value)))
        elif isinstance(node, ast.Constant) and type(node.value) in (int, float):
            out.append((node.lineno, float(node.value)))
    return out


def offending(root: Path = PACKAGE) -> list[str]:
    values = distinctive()
    hits = []
    for path in sorted(root.rglob("*.py")):
        if path.name == "paper.py":
            continue
        allowed = ALLOWED.get(str(path.relative_to(root)), set())
        for line, value in literals(ast.parse(path.read_text(encoding="utf-8"))):
            if value in values and value not in allowed:
                hits.append(f"{path.relative_to(root)}:{line}: {value:g}")
    return hits


def test_no_paper_number_is_typed_outside_paper_py():
    assert offending() == []


def test_the_scan_finds_a_planted_paper_number(tmp_path):
    (tmp_path / "stage.py").write_text("TARGET = 129.2\nSTART = -1.768\nFINE = 0.5\n")
    assert offending(tmp_path) == ["stage.py:1: 129.2", "stage.py:2: -1.768"]


def test_distinctive_numbers_include_the_tables_and_the_start_pose():
    values = distinctive()
    assert {107.7, 129.2, 85.0, 92.6, 346.1, 538.2, -1.768, 0.004} <= values


@pytest.mark.parametrize(
    ("model", "field", "expected"),
    [
        ("optimize:OptimizerConfig", "population_size", paper.GA.population_size),
        ("optimize:OptimizerConfig", "generations", paper.GA.generations),
        ("optimize:OptimizerConfig", "crossover_probability", paper.GA.crossover_probability),
        ("optimize:OptimizerConfig", "mutation_probability_end", paper.GA.mutation_probability_end),
        ("optimize:OptimizerConfig", "interval_bounds_s", paper.INTERVAL_BOUNDS_S),
        ("optimize:TrajectoryConfig", "max_velocity_rad_s", paper.MAX_VELOCITY_RAD_S),
        ("optimize:TrajectoryConfig", "max_acceleration_rad_s2", paper.MAX_ACCELERATION_RAD_S2),
        ("plan:PlannerConfig", "displacement_m", paper.LIFT_DISPLACEMENT_M),
        ("plan:PlannerConfig", "n_steps", paper.PATH_STEPS),
        ("robot:RobotConfig", "q_left_start_rad", paper.Q_LEFT_START_RAD),
        ("robot:RobotConfig", "right_base_xyz_m", paper.RIGHT_BASE_XYZ_M),
    ],
)
def test_config_defaults_are_the_papers(model, field, expected):
    import importlib

    module, _, name = model.partition(":")
    cls = getattr(importlib.import_module(f"dualarm_cli.config.{module}"), name)
    assert getattr(cls(), field) == expected


def test_scheme_table_and_medians():
    assert paper.SCHEMES[2] == (0.45, 0.9)
    assert paper.TABLES["improved"].median_best == 129.2
    assert paper.TABLES["scheme 2"].median_best == 85.0
