"""A plugin's failure is one line: exit 2, the plugin and the call named, no traceback.

Every optimizer and controller of ``plugin_failures_support`` fails one way: it raises, exits,
returns the wrong type, shape or dtype (controllers from step 5 on, after the probe), calls
the fitness badly, or is a callable of the standard library or of the tool itself. Each
case must end the command with one line naming the plugin and the call, leave no output
folder and cache nothing for the failed run.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from output_support import check_output
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.plugins import registry
from dualarm_cli.runtime.cache import ResultCache

ROOT = Path(__file__).resolve().parents[2]
SUPPORT_DIR = ROOT / "tests" / "support"
SUPPORT = "plugin_failures_support"
runner = CliRunner()
OPTIMIZE = [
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
    "--quiet",
]
CONTROL = [
    "control",
    "--quiet",
    *("--set", "simulation.duration_s=0.05"),
    *("--set", "robustness.enabled=false"),
    *("--set", "robustness.runs=[blf]"),
    *("--set", "model_based_run=null"),
]


@pytest.fixture(autouse=True)
def _fresh_registry():
    registry._RESOLVED.clear()
    yield
    registry._RESOLVED.clear()


@pytest.fixture
def cache_dir(tmp_path, monkeypatch) -> Path:
    """A result cache of the test's own, on (the suite turns it off elsewhere)."""
    root = tmp_path / "cache"
    monkeypatch.setenv("DUALARM_CACHE", str(root))
    return root


def _one_line(res, *parts: str) -> str:
    """The output's only line, holding every part; no traceback."""
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert len(lines) == 1, res.output
    assert "Traceback" not in res.output
    for part in parts:
        assert part in lines[0], res.output
    return lines[0]


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("solve_raises", "solve raised ValueError: solver failed on purpose"),
        ("solve_returns_str", "returned str; expected a SearchResult"),
        ("solve_best_of_str", "returned a best of list, not numbers"),
        ("solve_fitness_str", "best_fitness = 'one'; expected one number"),
        ("solve_history_str", "history_best of list, not numbers"),
        ("solve_exit_0", "solve raised SystemExit(0)"),
        ("solve_calls_fitness_wrong_shape", "solve called the fitness with shape (3,)"),
        ("solve_calls_fitness_nan", "solve called the fitness with non-finite intervals"),
    ],
)
def test_a_failing_optimizer_is_one_line_exit_2(tmp_path, cache_dir, name, expected):
    spec = f"{SUPPORT}:{name}"
    res = runner.invoke(app, [*OPTIMIZE, "--algorithm", spec, "--out", str(tmp_path / "o")])
    assert res.exit_code == 2, res.output
    _one_line(res, spec, expected)
    assert not (tmp_path / "o").exists()
    assert ResultCache(cache_dir).entries("optimize.trial") == []


@pytest.mark.parametrize(
    ("spec", "origin"),
    [
        ("os:path.join", "standard library"),
        ("subprocess:call", "standard library"),
        ("builtins:print", "standard library"),
        ("dualarm_cli.sim.runner:simulate", "internal of dualarm"),
        (f"{SUPPORT}:stdlib_reexport", "standard library"),
    ],
)
def test_the_standard_library_and_the_tools_internals_are_refused(tmp_path, spec, origin):
    res = runner.invoke(
        app, [*OPTIMIZE, "--no-cache", "--algorithm", spec, "--out", str(tmp_path / "o")]
    )
    assert res.exit_code == 2, res.output
    _one_line(res, spec, origin, "not taken as a plugin")
    assert not (tmp_path / "o").exists()


def test_registered_builtins_stay_usable_by_their_module_path():
    assert registry.get_optimizer("dualarm_cli.optimize.builtins:sga") is registry.get_optimizer(
        "sga"
    )
    assert registry.get_controller("dualarm_cli.control.plugin:pd") is registry.get_controller("pd")


def test_a_plugins_traceback_is_shown_with_debug_only(tmp_path):
    spec = f"{SUPPORT}:solve_raises"
    args = [*OPTIMIZE, "--no-cache", "--algorithm", spec, "--out", str(tmp_path / "o")]
    res = runner.invoke(app, ["--debug", *args])
    assert res.exit_code == 2, res.output
    assert "Traceback" in res.output and "plugin_failures_support.py" in res.output
    assert res.output.splitlines()[0].startswith(f"error: {spec}: solve raised ValueError")
    _one_line(runner.invoke(app, args), spec)


def test_a_keyboard_interrupt_from_a_plugin_interrupts_the_run(tmp_path):
    spec = f"{SUPPORT}:solve_interrupt"
    args = [*OPTIMIZE, "--no-cache", "--algorithm", spec, "--out", str(tmp_path / "o")]
    res = runner.invoke(app, args)
    assert res.exit_code == 130, res.output
    line = _one_line(res, spec, "solve raised KeyboardInterrupt", "interrupted")
    assert "the result cache is off" in line and "kept in the result cache" not in line
    assert not (tmp_path / "o").exists()


def test_a_plugin_without_a_history_draws_no_empty_legend(tmp_path):
    """In a fresh process: the figures may be drawn in worker processes."""
    spec = f"{SUPPORT}:solve_no_history"
    args = [*OPTIMIZE, "--no-cache", "--algorithm", spec, "--out", str(tmp_path / "o")]
    proc = subprocess.run(
        [*_dualarm(), *args],
        cwd=SUPPORT_DIR,
        env=_env(),
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert proc.returncode == 0, proc.stderr
    assert "No artists with labels" not in proc.stderr + proc.stdout
    check_output(tmp_path / "o" / "figure_fitness.png")


def _dualarm() -> list[str]:
    return [sys.executable, "-c", "from dualarm_cli.cli import main; main()"]


def _env() -> dict[str, str]:
    """This checkout and the plugins first on the path, whatever is installed."""
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(ROOT), str(SUPPORT_DIR)]))


@pytest.mark.slow
@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("raises_in_torque", "torque() at step 5 (t = 0.005 s) raised ValueError: torque failed"),
        ("six_torques_late", "torque() at step 5 (t = 0.005 s) returned shape (6,)"),
        ("eight_torques_late", "torque() at step 5 (t = 0.005 s) returned shape (8,)"),
        ("huge_late", "torque() at step 5 (t = 0.005 s) returned shape (100000,)"),
        ("strings_late", "torque() at step 5 (t = 0.005 s) returned list"),
        ("objects_late", "torque() at step 5 (t = 0.005 s) returned ndarray of object"),
        ("exit_late", "torque() at step 5 (t = 0.005 s) raised SystemExit(3)"),
        ("raises_in_start", "start() raised RuntimeError: start failed on purpose"),
    ],
)
def test_a_failing_controller_is_one_line_exit_2(tmp_path, cache_dir, name, expected):
    spec = f"{SUPPORT}:{name}"
    runs = (
        "runs=[{name: blf, controller: blf}, {name: pd, controller: pd}, "
        f'{{name: x, controller: "{spec}"}}]'
    )
    res = runner.invoke(app, [*CONTROL, "--set", runs, "--out", str(tmp_path / "c")])
    assert res.exit_code == 2, res.output
    _one_line(res, spec, expected)
    assert not (tmp_path / "c").exists() and not (tmp_path / "c.failed").exists()
    assert len(ResultCache(cache_dir).entries("control.run")) <= 2  # blf and pd at most


@pytest.mark.slow
def test_a_controller_returning_a_list_of_seven_floats_runs(tmp_path):
    spec = f"{SUPPORT}:list_late"
    runs = (
        "runs=[{name: blf, controller: blf}, {name: pd, controller: pd}, "
        f'{{name: x, controller: "{spec}", required: false}}]'
    )
    args = [*CONTROL, "--no-cache", "--set", runs, "--out", str(tmp_path / "c")]
    res = runner.invoke(app, args)
    assert res.exit_code == 0, res.output
    assert "\nx," in (tmp_path / "c" / "tracking.csv").read_text()


@pytest.mark.slow
def test_ctrl_c_with_two_jobs_is_one_line_and_leaves_nothing(tmp_path):
    """Ctrl-C reaches every process of the group: the workers print nothing, the parent
    stops them at once, says the cache is off and leaves no temporary folder."""
    cmd = [*_dualarm(), *OPTIMIZE]
    cmd += ["--trials", "2", "--jobs", "2", "--no-cache", "--out", str(tmp_path / "o")]
    cmd += ["--algorithm", f"{SUPPORT}:solve_sleeps"]
    proc = subprocess.Popen(
        cmd,
        cwd=SUPPORT_DIR,
        env=_env(),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    time.sleep(15)  # both trials started; trial 1 is done, its worker idle
    os.killpg(proc.pid, signal.SIGINT)
    started = time.monotonic()
    out, err = proc.communicate(timeout=60)
    assert time.monotonic() - started < 20, "the workers' trials were waited for"
    assert proc.returncode == 130, out + err
    assert "Traceback" not in err and "KeyboardInterrupt" not in err, err
    assert "the result cache is off" in err and "kept in the result cache" not in err
    assert len([line for line in err.splitlines() if line.strip()]) == 1, err
    assert os.listdir(tmp_path) == []
