"""Real regressions still fail ``dualarm compare`` against the committed CI reference.

Each test reruns one step of the CI profile with one planted mistake (a weight, a gain, a
link length, a GA parameter), puts its folder into a copy of the reference's tables in
place of that step's, and compares the whole with ``results/reference`` under its own
tolerances: the compare must find a regression in that step's tables, and only there. The
tolerances of docs/runs.md are wide enough for another machine; these tests show they are
not so wide that a mistake of this size goes through.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

import pytest
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.profiles import STEPS, load_profile
from dualarm_cli.robot.model import MODEL_DIR

ROOT = Path(__file__).resolve().parents[2]
REFERENCE = ROOT / "results" / "reference"
runner = CliRunner()
pytestmark = pytest.mark.heavy


def _run_step(tmp_path: Path, step_name: str, plant: list[str]) -> tuple[int, str]:
    """The step with the CI profile's settings plus ``plant``, compared with the reference.

    Returns:
        The compare's exit code and its output.
    """
    step = next(s for s in STEPS if s.name == step_name)
    run = tmp_path / "run"
    shutil.copytree(
        REFERENCE, run, ignore=shutil.ignore_patterns("tolerances.yaml", "same-bits.yaml")
    )
    shutil.rmtree(run / step.out)
    sets = [
        *load_profile(ROOT / "experiments" / "profiles.yaml", "ci", run).get(step.name, []),
        *plant,
    ]
    args = [step.stage, "--config", str(ROOT / "experiments" / step.experiment)]
    args += ["--out", str(run / step.out), "--quiet"]
    # a cold run: the cache would hand back the reference's own trials
    res = runner.invoke(
        app, [*args, *(a for s in sets for a in ("--set", s))], env={"DUALARM_CACHE": "off"}
    )
    assert res.exit_code == 0, res.output
    res = runner.invoke(app, ["compare", str(run), str(REFERENCE)])
    return res.exit_code, res.output


def _failing_tables(output: str) -> set[str]:
    """The tables with a failing row in the compare's printed table."""
    return {m.group(1) for m in re.finditer(r"([\w/]+\.csv)\S*\s.*FAIL", output)}


def test_the_jerk_weight_one_percent_off_fails_table1(tmp_path):
    from dualarm_cli import paper

    w2 = paper.FITNESS_WEIGHTS[1] * 1.01
    code, out = _run_step(tmp_path, "table1", [f"trajectory.weight_jerk={w2!r}"])
    assert code == 1, out
    failing = _failing_tables(out)
    assert failing and all(t.startswith("optimize/table1/") for t in failing), out
    # the deterministic references see it, whatever the GA's trials do
    assert "optimize/table1/gradient_intervals.csv" in failing, out


def test_a_barrier_gain_five_percent_off_fails_control(tmp_path):
    from dualarm_cli import paper

    k1 = paper.GAINS.k1 * 1.05
    code, out = _run_step(tmp_path, "control", [f"controllers.blf.k1={k1!r}"])
    assert code == 1, out
    failing = _failing_tables(out)
    assert failing and all(t.startswith("control/") for t in failing), out
    assert "control/tracking.csv" in failing, out


def test_one_link_length_a_millimetre_off_fails_the_plan(tmp_path):
    text = (MODEL_DIR / "iiwa14.xml").read_text(encoding="utf-8")
    planted = text.replace(
        '<body name="link3" pos="0 0 0.42"', '<body name="link3" pos="0 0 0.421"'
    )
    assert planted != text  # the plant took (d3 of the DH table: 0.42 m)
    model = tmp_path / "iiwa14_d3_plus_1mm.xml"
    model.write_text(planted, encoding="utf-8")
    code, out = _run_step(tmp_path, "plan", [f"robot.model_file={model}"])
    assert code == 1, out
    failing = _failing_tables(out)
    assert failing and all(t.startswith("plan/") for t in failing), out


def test_the_mutation_probability_changed_fails_table1(tmp_path):
    from dualarm_cli import paper

    p = min(1.0, paper.GA.mutation_probability_start * 2)
    code, out = _run_step(tmp_path, "table1", [f"optimizer.mutation_probability_start={p!r}"])
    assert code == 1, out
    failing = _failing_tables(out)
    assert failing and all(t.startswith("optimize/table1/") for t in failing), out


def test_the_same_step_without_a_plant_passes(tmp_path):
    """The harness itself finds nothing: what fails above is the plant."""
    code, out = _run_step(tmp_path, "plan", [])
    assert code == 0, out
