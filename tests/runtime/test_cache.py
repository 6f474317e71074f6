"""The result cache: finished trials and simulations are kept; interrupted runs resume.

The interrupted runs replace the trial function by one that counts its calls and raises
``KeyboardInterrupt`` (Ctrl-C) or kills its worker process on a chosen call. The stage runs
here are checked by their trial counts and CSV tables, so they draft their figures
(tests/support/figure_support.py).
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from optimize_support import make_task
from table_support import differences
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.base import load_config
from dualarm_cli.config.control import ControlStageConfig
from dualarm_cli.config.optimize import OptimizeStageConfig
from dualarm_cli.runtime.cache import ResultCache, make_key
from dualarm_cli.stages import trials as executor
from dualarm_cli.stages.control import run as control_stage
from dualarm_cli.stages.optimize.run import build_tasks
from dualarm_cli.stages.trials import TrialTask, trial_key, trial_seeds
from dualarm_cli.trajectory.fitness import FitnessSettings

pytest_plugins = ["optimize_support"]
ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
TRIALS = 4
OPTIMIZE = [
    "optimize",
    "--config",
    str(ROOT / "experiments" / "optimize.yaml"),
    "--algorithm",
    "esga",
    "--trials",
    str(TRIALS),
    "--set",
    "optimizer.population_size=8",
    "--set",
    "optimizer.generations=3",
    "--set",
    "references.gradient=false",
    "--set",
    "references.toppra=false",
    "--set",
    "references.cma=false",
    "--quiet",
]


def task(waypoints, seed=None, **optimizer) -> TrialTask:
    return make_task(waypoints, seed=seed, **optimizer)


FIXED_TASK = """
import numpy as np
from dualarm_cli.optimize.params import GAParams
from dualarm_cli.stages.trials import TrialTask, trial_key, trial_seeds
from dualarm_cli.trajectory.fitness import FitnessSettings
t = TrialTask("x", 0, "improved", GAParams(generations=3).as_dict(), FitnessSettings(),
              np.linspace(0.0, 1.0, 357).reshape(51, 7), trial_seeds(0, 1)[0])
"""


def test_key_is_stable_across_processes_and_ignores_label_and_trial_index():
    ns: dict = {}
    exec(FIXED_TASK, ns)
    key = trial_key(ns["t"])
    assert trial_key(dataclasses.replace(ns["t"], label="other", trial=3)) == key
    assert len(key.digest) == 64 and key.stage == "optimize.trial"
    other = subprocess.run(
        [sys.executable, "-c", FIXED_TASK + "print(trial_key(t).digest)"],
        capture_output=True,
        text=True,
        env={**os.environ, "PYTHONHASHSEED": "123"},
        check=False,
    )
    assert other.stdout.strip() == key.digest, other.stderr


def test_key_changes_with_any_config_value_the_seed_or_the_waypoints(waypoints):
    base = trial_key(task(waypoints))
    wp = waypoints.copy()
    wp[7, 1] = np.nextafter(wp[7, 1], 1.0)
    changed = [
        trial_key(task(waypoints, generations=4)),
        trial_key(task(waypoints, feature_probabilities=(0.45, 0.9))),
        trial_key(task(waypoints, seed=trial_seeds(0, 2)[1])),
        trial_key(task(waypoints, seed=trial_seeds(1, 1)[0])),
        trial_key(task(wp)),
        trial_key(dataclasses.replace(task(waypoints), fitness=FitnessSettings(weight_jerk=2))),
    ]
    assert len({base, *changed}) == 1 + len(changed)


def test_key_follows_the_code_the_work_imports(tmp_path, monkeypatch):
    """A module the work imports (even one added later) is in the key; others are not."""
    from dualarm_cli.runtime import cache as cache_module

    pkg = tmp_path / "dualarm_cli"
    (pkg / "optimize").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "optimize" / "__init__.py").write_text("")
    (pkg / "optimize" / "ga.py").write_text("from dualarm_cli.optimize import ops\n")
    (pkg / "optimize" / "ops.py").write_text("x = 1\n")
    (pkg / "transport.py").write_text("y = 1\n")
    monkeypatch.setattr(cache_module, "PACKAGE_DIR", pkg)
    monkeypatch.syspath_prepend(str(tmp_path))
    for name in [n for n in sys.modules if n.split(".")[0] == "dualarm_cli"]:
        monkeypatch.delitem(sys.modules, name)

    def key():
        cache_module.code_fingerprint.cache_clear()
        return make_key("s", {}, 0, ("dualarm_cli.optimize.ga",))

    before = key()
    (pkg / "transport.py").write_text("y = 2\n")
    assert key() == before
    (pkg / "optimize" / "ops.py").write_text("x = 2\n")
    changed = key()
    assert changed != before
    (pkg / "optimize" / "new.py").write_text("z = 1\n")
    assert key() == changed  # not imported yet
    (pkg / "optimize" / "ops.py").write_text("from dualarm_cli.optimize.new import z\n")
    with_new = key()
    (pkg / "optimize" / "new.py").write_text("z = 2\n")
    assert key() != with_new
    cache_module.code_fingerprint.cache_clear()


def test_keys_do_not_depend_on_jobs(waypoints):
    def keys(jobs):
        cfg = load_config(
            OptimizeStageConfig, ROOT / "experiments/table1.yaml", [f"experiment.jobs={jobs}"]
        )
        return [trial_key(t) for t in build_tasks(cfg, waypoints)]

    assert keys(1) == keys(2)


def test_control_key_follows_the_simulation_not_the_selection():
    cfg = load_config(ControlStageConfig, ROOT / "experiments/control.yaml")
    run, case = cfg.runs[1], control_stage.Case("nominal")
    key = control_stage.run_key(cfg, run, case)
    fewer = cfg.model_copy(update={"baseline_run": "blf"})
    assert control_stage.run_key(fewer, run.model_copy(update={"label": "x"}), case) == key
    gains = load_config(
        ControlStageConfig, ROOT / "experiments/control.yaml", ["controllers.blf.k2=31"]
    )
    assert control_stage.run_key(gains, gains.runs[1], case) != key
    assert control_stage.run_key(cfg, run, control_stage.Case("x", noise=True)) != key
    assert control_stage.run_key(cfg.model_copy(update={"seed": 1}), run, case) != key


@pytest.fixture
def counted(monkeypatch):
    """Counts calls of the trial function; ``fail_on[n]`` raises on the n-th call (1-based)."""
    real = executor.run_trial
    state = {"calls": 0, "fail_on": None, "error": KeyboardInterrupt}

    def run_trial(t):
        state["calls"] += 1
        if state["calls"] == state["fail_on"]:
            raise state["error"]()
        return real(t)

    monkeypatch.setattr(executor, "run_trial", run_trial)
    return state


def test_an_interrupted_run_leaves_no_table_and_resumes_where_it_stopped(
    tmp_path, monkeypatch, counted, draft_figures
):
    cache_dir = tmp_path / "cache"
    monkeypatch.setenv("DUALARM_CACHE", str(cache_dir))
    k = 2
    counted["fail_on"] = k + 1
    res = runner.invoke(app, [*OPTIMIZE, "--jobs", "1", "--out", str(tmp_path / "run")])
    assert res.exit_code == 130 and counted["calls"] == k + 1  # Ctrl-C: 128 + SIGINT
    lines = res.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("interrupted: ")
    assert str(cache_dir) in lines[0] and "run the same command again to resume" in lines[0]
    assert not (tmp_path / "run").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["cache"]  # no temporary run folder left
    assert len(ResultCache(cache_dir).entries("optimize.trial")) == k
    counted.update(calls=0, fail_on=None)
    res = runner.invoke(app, [*OPTIMIZE, "--jobs", "1", "--out", str(tmp_path / "run")])
    assert res.exit_code == 0, res.output
    assert counted["calls"] == TRIALS - k
    assert len(ResultCache(cache_dir).entries("optimize.trial")) == TRIALS
    monkeypatch.setenv("DUALARM_CACHE", "off")
    res = runner.invoke(app, [*OPTIMIZE, "--jobs", "2", "--out", str(tmp_path / "fresh")])
    assert res.exit_code == 0, res.output
    assert differences(tmp_path / "run", tmp_path / "fresh") == []


def test_a_killed_worker_is_one_line_and_the_rerun_resumes(
    tmp_path, monkeypatch, counted, draft_figures
):
    monkeypatch.setenv("DUALARM_CACHE", str(tmp_path / "cache"))
    counting = executor.run_trial

    def dies_on_trial_3(t):  # runs in the (forked) worker processes
        if t.trial == 2:
            os._exit(9)
        return counting(t)

    monkeypatch.setattr(executor, "run_trial", dies_on_trial_3)
    res = runner.invoke(app, [*OPTIMIZE, "--jobs", "2", "--out", str(tmp_path / "run")])
    assert res.exit_code == 2, res.output
    assert "error: a worker died while running" in res.output and "to resume" in res.output
    assert not (tmp_path / "run").exists()
    done = len(ResultCache(tmp_path / "cache").entries("optimize.trial"))
    assert done < TRIALS
    monkeypatch.setattr(executor, "run_trial", counting)
    counted["calls"] = 0
    res = runner.invoke(app, [*OPTIMIZE, "--jobs", "1", "--out", str(tmp_path / "run")])
    assert res.exit_code == 0, res.output
    assert counted["calls"] == TRIALS - done
    assert len(ResultCache(tmp_path / "cache").entries("optimize.trial")) == TRIALS


def test_corrupt_entries_are_ignored_and_recomputed(tmp_path, monkeypatch, counted, draft_figures):
    cache_dir = tmp_path / "cache"
    monkeypatch.setenv("DUALARM_CACHE", str(cache_dir))
    args = [*OPTIMIZE, "--jobs", "1", "--out"]
    assert runner.invoke(app, [*args, str(tmp_path / "a")]).exit_code == 0
    entries = ResultCache(cache_dir).entries("optimize.trial")
    entries[0].write_bytes(b"not a data file")
    entries[1].write_bytes(entries[1].read_bytes()[:100])  # truncated
    entries[2].write_bytes(entries[3].read_bytes())  # a valid entry under the wrong key
    counted["calls"] = 0
    assert runner.invoke(app, [*args, str(tmp_path / "b")]).exit_code == 0
    assert counted["calls"] == 3
    assert differences(tmp_path / "a", tmp_path / "b") == []
    counted["calls"] = 0
    assert runner.invoke(app, [*args, str(tmp_path / "c"), "--no-cache"]).exit_code == 0
    assert counted["calls"] == TRIALS


def test_a_failed_write_leaves_no_entry(tmp_path, monkeypatch):
    cache = ResultCache(tmp_path)
    key = make_key("unit", {"a": 1}, 0)

    real_open = open

    class Broken:
        def __init__(self, fh):
            self.fh = fh

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            self.fh.close()

        def write(self, data):
            self.fh.write(b"partial")
            raise OSError(28, "No space left on device")

    def broken_open(path, mode="r", *args, **kwargs):
        fh = real_open(path, mode, *args, **kwargs)
        return Broken(fh) if "w" in mode and ".tmp-" in str(path) else fh

    monkeypatch.setattr("builtins.open", broken_open)
    cache.store(key, {"x": 1})
    monkeypatch.undo()
    assert list(tmp_path.rglob("*")) == [tmp_path / "unit"]
    assert cache.load(key) is None


def test_a_crafted_entry_cannot_run_code(tmp_path):
    """The old format was a pickle: a file placed in the cache ran its code when loaded."""
    import pickle

    marker = tmp_path / "ran"
    cache = ResultCache(tmp_path / "cache")
    key = make_key("unit", {"a": 1}, 0)
    path = cache.path(key)
    path.parent.mkdir(parents=True)

    class Exploit:
        def __reduce__(self):
            return (os.system, (f"touch {marker}",))

    path.write_bytes(pickle.dumps({"key": key.digest, "value": Exploit()}))
    assert cache.load(key) is None and not marker.exists()
    # a data file naming a type outside the package (or a function) is refused too
    from dualarm_cli.runtime import datafile

    blob = datafile.dumps({"key": key.digest, "value": 1})
    for name in ("os:system", "subprocess:Popen", "dualarm_cli.cli:app"):
        crafted = blob.replace(
            b'"value": 1', ('"value": {"__type__": "' + name + '", "fields": {}}').encode()
        )
        path.write_bytes(crafted)
        assert cache.load(key) is None
    assert not marker.exists()


def test_entries_round_trip_the_result_types(waypoints):
    from dualarm_cli.runtime import datafile
    from dualarm_cli.stages.trials import run_trial

    outcome = run_trial(make_task(waypoints, "esga", generations=2))
    back = datafile.loads(datafile.dumps(outcome))
    assert type(back) is type(outcome) and back.label == outcome.label
    assert np.array_equal(back.result.history_best, outcome.result.history_best)
    assert back.parts == outcome.parts and back.feasible.scale == outcome.feasible.scale


def test_an_undeletable_corrupt_entry_is_one_warning_and_a_miss(tmp_path, monkeypatch, caplog):
    cache = ResultCache(tmp_path)
    key = make_key("unit", {"a": 1}, 0)
    cache.store(key, {"x": 1})
    cache.path(key).write_bytes(b"garbage")

    def refuse(self, missing_ok=False):
        raise PermissionError(13, "Read-only file system")

    monkeypatch.setattr(Path, "unlink", refuse)
    with caplog.at_level("WARNING"):
        assert cache.load(key) is None
        assert cache.load(key) is None  # still there, still a miss, still no traceback
    assert sum("corrupt cache entry" in r.message for r in caplog.records) == 2


@pytest.mark.parametrize("kind", ["file", "under_file", "read_only"])
def test_an_unusable_cache_path_is_one_warning_and_no_cache(tmp_path, monkeypatch, caplog, kind):
    target = tmp_path / "c"
    if kind == "file":
        target.write_text("x")
    elif kind == "under_file":
        (tmp_path / "f").write_text("x")
        target = tmp_path / "f" / "cache"
    else:
        target.mkdir()
        monkeypatch.setattr(os, "access", lambda p, mode: False)
    monkeypatch.setenv("DUALARM_CACHE", str(target))
    with caplog.at_level("WARNING"):
        cache = ResultCache.from_env()
    assert not cache.enabled
    assert any("running without a cache" in r.message for r in caplog.records)


def test_control_simulations_come_from_the_cache_on_a_rerun(tmp_path, monkeypatch):
    cfg = load_config(
        ControlStageConfig,
        ROOT / "experiments/control.yaml",
        ["simulation.duration_s=0.1", "robustness.runs=[blf]", "robustness.payload.masses_kg=[5]"],
    )
    cache = ResultCache(tmp_path)
    first = control_stage.compute_control(cfg, cache=cache)
    n = len(first.nominal) + len(first.robustness)
    assert n == len(cfg.runs) + 3 and cache.stores == n  # every run + blf's 3 cases
    calls = []
    monkeypatch.setattr(control_stage, "run_case", lambda *a: calls.append(a) or None)
    again = control_stage.compute_control(cfg, cache=ResultCache(tmp_path))
    assert calls == []
    pairs = [*zip(first.nominal.values(), again.nominal.values(), strict=True)]
    pairs += [*zip(first.robustness, again.robustness, strict=True)]
    for a, b in pairs:
        assert (a.case, a.run, a.failure) == (b.case, b.run, b.failure)
        assert np.array_equal(a.log.q, b.log.q) and np.array_equal(a.log.tau_cmd, b.log.tau_cmd)
        assert np.array_equal(a.metrics.max_abs_e1, b.metrics.max_abs_e1)
