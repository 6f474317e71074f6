"""The package as a user installs it: a wheel in a fresh venv, run from an empty folder.

The wheel is built from a copy of the sources (no stale ``build/`` of the checkout gets
in), installed with ``pip install --no-deps --no-index`` into a new venv whose only other
path is this interpreter's site-packages (the dependencies, as a ``.pth`` line: no network,
and the checkout's own editable install is not seen, since ``.pth`` files of a path added
that way are not read). From an empty folder it runs the headline commands, what the
transport stage's hint says to run, the shipped optimizer and controller plugins as the
docs name them, and a library script reading a transport result's tables; nothing but the
folder's ``results/`` (and its ``.cache``) may appear.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import sysconfig
import textwrap
from pathlib import Path

import pandas as pd
import pytest
from transport_support import TINY_LIFT

ROOT = Path(__file__).resolve().parents[2]
#: What a wheel is built from.
SOURCES = ("pyproject.toml", "setup.py", "README.md", "dualarm_cli", "configs", "experiments")
SOURCES += ("docs",)
#: Small settings of every command: few generations and trials, a short lift of one run.
GA = [
    "optimizer.generations=3",
    "optimizer.population_size=8",
    "references.cma=false",
    "references.gradient=false",
    "references.toppra=false",
]
LIFT = TINY_LIFT
CONTROL = [
    "runs=[{name: pd, controller: pd}, {name: blf, controller: blf}, "
    "{name: computed_torque, controller: computed_torque}]",
    "robustness.runs=[blf]",  # and the extra run's cases (robustness.include_extra_runs)
    "simulation.duration_s=1",
    "robustness.disturbance.step_time_s=0.5",
    "robustness.payload.masses_kg=[5.0]",
    "extra_runs=[{name: ff_pd, controller: 'dualarm_cli.examples.my_controller:make', "
    "settings: {kv: 2.0}}]",
]
DE = (
    "experiment.extra_runs=[{label: DE (scipy), algorithm: "
    "'dualarm_cli.examples.de_plugin:solve', settings: {popsize: 2}}]"
)
SCRIPT = """
import pandas as pd
import dualarm_cli as da

assert "site-packages" in da.__file__ and "{root}" not in da.__file__, da.__file__
x = pd.read_csv("results/optimize/table2/best_intervals.csv")["interval_s"].to_numpy()
cfg = da.default_config("transport", {lift!r})
res = da.compute_transport(cfg, intervals=x)
tables = res.tables()
tables["transport"].to_csv("library_transport.csv", index=False, float_format="%.17g")
print(sorted(tables))
"""


def _sets(items):
    return [arg for item in items for arg in ("--set", item)]


def _plain_env() -> dict[str, str]:
    """This process's environment without what points into the checkout or its cache."""
    return {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "DUALARM_CACHE")}


def _quiet_pip(*args: str, python: str = sys.executable) -> str:
    """Runs pip; fails on an error or any warning in its output."""
    flags = ["--disable-pip-version-check", "--no-input", "-q"]
    res = subprocess.run(
        [python, "-m", "pip", *args, *flags],
        capture_output=True,
        text=True,
        check=False,
        timeout=600,
        env=_plain_env(),
    )
    text = res.stdout + res.stderr
    assert res.returncode == 0, text
    assert "warning" not in text.lower(), text
    return text


@pytest.fixture(scope="module")
def installed(tmp_path_factory) -> tuple[Path, dict]:
    """``(the empty folder, the environment)`` of a venv holding the built wheel."""
    base = tmp_path_factory.mktemp("wheel")
    src = base / "src"
    src.mkdir()
    for name in SOURCES:
        if (ROOT / name).is_dir():
            ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "_data")
            shutil.copytree(ROOT / name, src / name, ignore=ignore)
        else:
            shutil.copy2(ROOT / name, src / name)
    _quiet_pip(
        "wheel", "--no-deps", "--no-build-isolation", "--no-index", "-w", str(base), str(src)
    )
    wheel = next(base.glob("dualarm-*.whl"))
    venv = base / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = str(venv / "bin" / "python")
    site = subprocess.run(
        [py, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    _quiet_pip("--python", py, "install", "--no-deps", "--no-index", str(wheel))
    # after the install: pip would otherwise see the checkout's own install there. The
    # dependencies' own .pth hooks (cmeel's, for Pinocchio) run after the path is added
    # (.pth files are read in name order); the checkout's editable one is left out.
    deps = sorted({sysconfig.get_paths()["purelib"], sysconfig.get_paths()["platlib"]})
    Path(site, "00_outer_dependencies.pth").write_text("\n".join(deps) + "\n")
    for folder in deps:
        for pth in Path(folder).glob("*.pth"):
            if not pth.name.startswith("__editable__"):
                shutil.copy2(pth, Path(site, pth.name))
    env = _plain_env()
    env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env.get('PATH', '')}"
    env["VIRTUAL_ENV"] = str(venv)
    work = base / "empty"
    work.mkdir()
    return work, env


def _run(installed, *args: str, ok: bool = True) -> subprocess.CompletedProcess:
    work, env = installed
    res = subprocess.run(
        list(args), cwd=work, env=env, capture_output=True, text=True, check=False, timeout=600
    )
    if ok:
        assert res.returncode == 0, res.stdout + res.stderr
    return res


@pytest.mark.slow
def test_the_documented_commands_run_from_an_empty_folder(installed):
    work, _ = installed
    dualarm = "dualarm"
    _run(installed, dualarm, "optimize", "--scheme", "2", "--trials", "1", "--quiet", *_sets(GA))
    assert (work / "results/optimize/default/best_intervals.csv").is_file()
    # before Table 2: one line whose hint is the next command, nothing written
    hint = _run(installed, dualarm, "transport", "--quiet", ok=False)
    assert hint.returncode == 2 and "dualarm optimize --config table2" in hint.stderr + hint.stdout
    assert not (work / "results/transport").exists()
    table2 = [*GA, "experiment.trials=1"]
    _run(installed, dualarm, "optimize", "--config", "table2", "--quiet", *_sets(table2))
    _run(installed, dualarm, "transport", "--quiet", *_sets(LIFT))
    assert (work / "results/transport/transport.csv").is_file()
    table1 = [*GA, "experiment.trials=1", DE]
    _run(installed, dualarm, "optimize", "--config", "table1", "--quiet", *_sets(table1))
    table = pd.read_csv(work / "results/optimize/table1/table1.csv")
    assert "DE (scipy)" in set(table["run"])
    _run(installed, dualarm, "control", "--quiet", *_sets(CONTROL))
    tracking = pd.read_csv(work / "results/control/tracking.csv").set_index("run")
    assert tracking.loc["ff_pd", "status"] == "ok"
    robust = pd.read_csv(work / "results/control/robustness.csv")
    assert set(robust.run) == {"blf", "ff_pd"}
    # the library: a transport result's tables, the same as the stage's CSV
    (work / "library.py").write_text(textwrap.dedent(SCRIPT.format(root=ROOT, lift=LIFT)))
    out = _run(installed, "python", "library.py")
    assert "'transport'" in out.stdout and "'claims'" in out.stdout
    pd.testing.assert_frame_equal(
        pd.read_csv(work / "library_transport.csv"),
        pd.read_csv(work / "results/transport/transport.csv"),
        check_dtype=False,
        rtol=1e-9,
    )
    # REPORT.md's links open the installed package's own copy of the docs
    _run(installed, dualarm, "report", "--quiet")
    links = re.findall(r"\]\(([^)#]+\.md)(?:#[^)]*)?\)", (work / "results/REPORT.md").read_text())
    assert links and all(Path(link).is_absolute() and Path(link).is_file() for link in links)
    (work / "library.py").unlink()
    (work / "library_transport.csv").unlink()
    # nothing but what was asked: ./results (with the cache inside), nowhere else
    assert sorted(p.name for p in work.iterdir()) == ["results"]
    stray = [
        p
        for p in work.parent.rglob("*")
        if p.is_dir()
        and p.name in ("results", ".cache")
        and p not in (work / "results",)
        and p != work / "results" / ".cache"
    ]
    assert not stray, stray
