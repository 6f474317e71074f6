"""Publishing: folders of killed runs are removed, a kill never leaves a half-written run,
a run replaces only a previous run (or an empty folder), and concurrent runs take turns."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.config.plan import PlanStageConfig
from dualarm_cli.errors import SimulationError
from dualarm_cli.runtime.io import open_run
from dualarm_cli.runtime.outdir import OutputError, remove_stale

runner = CliRunner()

KILLED_WHILE_PUBLISHING = """
import os, signal, sys
from pathlib import Path
from dualarm_cli.config.plan import PlanStageConfig
from dualarm_cli.runtime.io import open_run
with open_run(Path(sys.argv[1]), "plan", PlanStageConfig(), 0) as run:
    run.write_json("summary.json", {"half": True})
    os.kill(os.getpid(), signal.SIGKILL)  # as a kill arrives between writing and renaming
"""


def _kill_during_publishing(out: Path) -> None:
    res = subprocess.run(
        [sys.executable, "-c", KILLED_WHILE_PUBLISHING, str(out)], check=False, timeout=120
    )
    assert res.returncode == -signal.SIGKILL


def test_a_run_killed_while_publishing_leaves_a_folder_the_next_run_removes(
    tmp_path, draft_figures
):
    out = tmp_path / "plan"
    for _ in range(3):
        _kill_during_publishing(out)
    left = sorted(p.name for p in tmp_path.iterdir())
    # each run removed the folder of the one killed before it; the last one's is left
    assert len(left) == 1 and left[0].startswith(".plan.tmp-")
    assert not out.exists()  # nothing half-written was published
    res = runner.invoke(app, ["plan", "--quiet", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert sorted(p.name for p in tmp_path.iterdir()) == ["plan"]


def test_folders_of_live_processes_are_kept(tmp_path):
    out = tmp_path / "plan"
    live = tmp_path / f".plan.tmp-{os.getppid()}"  # the test runner's parent is alive
    dead_pid = subprocess.run(
        [sys.executable, "-c", "import os; print(os.getpid())"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout.strip()
    dead = tmp_path / f".plan.old-{dead_pid}"
    other = tmp_path / ".other.tmp-1"
    for p in (live, dead, other):
        p.mkdir()
    assert remove_stale(out) == [dead]
    assert live.exists() and other.exists() and not dead.exists()


# --- which folders a run may replace -------------------------------------------------------

RUN_MANIFEST = '{"stage": "plan", "status": "ok"}\n'


@pytest.fixture
def sandbox(tmp_path, monkeypatch):
    """A home, a working folder, a cache, a reference, a user's folders and links, all in
    ``tmp_path`` (``{tmp}`` in the cases); the working folder is ``{tmp}/work/deep``."""
    t = tmp_path
    files = {
        "home/notes.txt": "a user's notes\n",
        "work/deep/draft.txt": "a user's draft\n",
        "work/deep/results/.cache/plan.run/entry.npz": "a cached result\n",
        "cache/optimize.trial/entry.npz": "a cached result\n",
        "thesis/thesis.txt": "a user's thesis\n",
        "mine/my.yaml": "seed: 1\n",
        "prev/manifest.json": RUN_MANIFEST,
        "prev/config.yaml": "seed: 0\n",
        "results/reference/tolerances.yaml": "{}\n",
        "results/reference/plan/motion.csv": "t\n0\n",
        "notjson/manifest.json": "{not json\n",
        "notjson/notes.txt": "a user's notes\n",
        "nokeys/manifest.json": '{"name": "my project"}\n',
        "nokeys/notes.txt": "a user's notes\n",
        "user.failed/mine.txt": "a user's file\n",
        "prevref/manifest.json": RUN_MANIFEST,
        "prevref/reference/tolerances.yaml": "{}\n",
    }
    for name, text in files.items():
        (t / name).parent.mkdir(parents=True, exist_ok=True)
        (t / name).write_text(text)
    links = {"tl": "thesis", "hl": "home", "loop1": "loop2", "loop2": "loop1"}
    for name, target in links.items():
        (t / name).symlink_to(t / target)
    monkeypatch.setenv("HOME", str(t / "home"))
    monkeypatch.setenv("DUALARM_CACHE", str(t / "cache"))
    monkeypatch.chdir(t / "work" / "deep")
    return t


def _tree(root: Path) -> dict[str, bytes | str | None]:
    """Every entry under ``root`` (links not followed): file bytes, link targets, folders."""
    out: dict[str, bytes | str | None] = {}
    for folder, dirs, names in os.walk(root):
        for name in dirs + names:
            p = Path(folder) / name
            key = str(p.relative_to(root))
            out[key] = os.readlink(p) if p.is_symlink() else p.read_bytes() if p.is_file() else None
    return out


P = ["plan", "--quiet"]
LONG = "n" * 300

#: name, arguments, what the one line must say besides the folder as given.
REFUSED = [
    ("user-folder", [*P, "--out", "{tmp}/thesis"], "previous run"),
    ("user-config", [*P, "-c", "{tmp}/mine/my.yaml", "--out", "{tmp}/mine"], "experiment file"),
    ("previous-run-config", [*P, "-c", "{tmp}/prev/config.yaml", "--out", "{tmp}/prev"], "holds"),
    ("reference", [*P, "--out", "{tmp}/results/reference/plan"], "--allow-reference"),
    ("reference-new", [*P, "--out", "{tmp}/results/reference/new"], "--allow-reference"),
    ("reference-root", [*P, "--out", "{tmp}/results/reference"], "--allow-reference"),
    (
        "reference-allowed-not-a-run",
        [*P, "--allow-reference", "--out", "{tmp}/results/reference/plan"],
        "previous run",
    ),
    ("holds-reference", [*P, "--out", "{tmp}/prevref"], "holds the reference"),
    ("cache", [*P, "--out", "{tmp}/cache"], "result cache"),
    ("in-cache", [*P, "--out", "{tmp}/cache/optimize.trial"], "result cache"),
    ("above-cache", [*P, "--out", "{tmp}/work/deep/results"], "result cache"),
    ("default-cache", [*P, "--out", "results/.cache"], "result cache"),
    ("cwd", [*P, "--out", "."], "working folder"),
    ("cwd-parent", [*P, "--out", ".."], "working folder"),
    ("cwd-ancestor", [*P, "--out", "{tmp}/work"], "working folder"),
    ("home", [*P, "--out", "{tmp}/home"], "home folder"),
    ("root", [*P, "--out", "/"], "root"),
    ("link-to-user-folder", [*P, "--out", "{tmp}/tl"], "previous run"),
    ("link-to-home", [*P, "--out", "{tmp}/hl"], "home folder"),
    ("link-loop", [*P, "--out", "{tmp}/loop1"], "symbolic link loop"),
    ("link-loop-below", [*P, "--out", "{tmp}/loop1/plan"], "symbolic link loop"),
    ("manifest-not-json", [*P, "--out", "{tmp}/notjson"], "not a run's manifest"),
    ("manifest-not-a-run", [*P, "--out", "{tmp}/nokeys"], "not a run's manifest"),
    ("failed-folder-is-a-users", [*P, "--out", "{tmp}/user"], "user.failed"),
    ("long-name", [*P, "--out", "{tmp}/" + LONG], "shorter name"),
    ("long-name-below", [*P, "--out", "{tmp}/" + LONG + "/plan"], "shorter name"),
    ("optimize", ["optimize", "-q", "--out", "{tmp}/thesis"], "previous run"),
    ("control", ["control", "-q", "--out", "{tmp}/thesis"], "previous run"),
    ("transport", ["transport", "-q", "--out", "{tmp}/thesis"], "previous run"),
    ("sweep", ["sweep", "-q", "--out", "{tmp}/home"], "home folder"),
    ("reproduce-cwd", ["reproduce", "--only", "plan", "--results", "."], "working folder"),
    ("reproduce-home", ["reproduce", "--only", "plan", "--results", "{tmp}/home"], "home"),
    ("reproduce-cache", ["reproduce", "--only", "plan", "--results", "{tmp}/cache"], "cache"),
    (
        "reproduce-reference",
        ["reproduce", "--only", "plan", "--results", "{tmp}/results/reference"],
        "--allow-reference",
    ),
    (
        "reproduce-step-folder",  # the plan step's folder, reference/plan, is no run
        [
            "reproduce",
            "--only",
            "plan",
            "--allow-reference",
            "--results",
            "{tmp}/results/reference",
        ],
        "plan's folder",
    ),
]


@pytest.mark.parametrize(("name", "args", "says"), REFUSED, ids=[c[0] for c in REFUSED])
def test_a_folder_that_is_not_a_previous_run_is_refused_before_any_work(sandbox, name, args, says):
    argv = [a.replace("{tmp}", str(sandbox)) for a in args]
    before = _tree(sandbox)
    res = runner.invoke(app, argv)
    text = res.output
    assert res.exit_code == 2, f"{name}: exit {res.exit_code}\n{text}"
    assert "Traceback" not in text, text
    assert res.exception is None or isinstance(res.exception, SystemExit), text
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), text
    option = "--results" if argv[0] == "reproduce" else "--out"
    folder = argv[argv.index(option) + 1]
    assert f"{option} {folder}" in lines[0] and says in lines[0], text
    assert _tree(sandbox) == before  # every user's file, link and folder as it was
    assert not list(Path("/").glob("..*-*"))  # nothing made at the root


def test_a_previous_run_or_an_empty_folder_is_replaced(sandbox, draft_figures):
    (sandbox / "empty").mkdir()
    for out in (sandbox / "prev", sandbox / "empty", sandbox / "new" / "plan"):
        res = runner.invoke(app, [*P, "--out", str(out)])
        assert res.exit_code == 0, res.output
        assert json.loads((out / "manifest.json").read_text())["stage"] == "plan"
    assert not (sandbox / "prev" / "config.yaml").read_text().startswith("seed: 0")


def test_a_link_is_followed_never_replaced(sandbox, draft_figures):
    """A link to a previous run and a dangling link: the run goes to the target."""
    (sandbox / "runs").mkdir()
    (sandbox / "to_prev").symlink_to(sandbox / "prev")
    (sandbox / "dangling").symlink_to(sandbox / "runs" / "plan")
    for link, target in ((sandbox / "to_prev", "prev"), (sandbox / "dangling", "runs/plan")):
        res = runner.invoke(app, [*P, "--out", str(link)])
        assert res.exit_code == 0, res.output
        assert link.is_symlink() and link.resolve() == sandbox / target
        assert (sandbox / target / "waypoints.csv").is_file()
    assert not [p for p in sandbox.rglob(".*") if p.name != ".cache"]  # nothing hidden left


def test_a_reference_is_written_only_when_asked(sandbox, draft_figures):
    out = sandbox / "results" / "reference" / "new"
    res = runner.invoke(app, [*P, "--out", str(out)])
    assert res.exit_code == 2 and not out.exists(), res.output
    res = runner.invoke(app, [*P, "--allow-reference", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert (out / "manifest.json").is_file()
    assert (sandbox / "results" / "reference" / "plan" / "motion.csv").read_text() == "t\n0\n"


def test_reproduce_checks_every_steps_folder_before_the_first_step(sandbox):
    results = sandbox / "r"
    (results / "transport").mkdir(parents=True)
    (results / "transport" / "notes.txt").write_text("mine\n")
    res = runner.invoke(app, ["reproduce", "--results", str(results)])
    assert res.exit_code == 2, res.output
    assert "transport's folder" in res.output and "previous run" in res.output
    assert sorted(p.name for p in results.iterdir()) == ["transport"]  # no step ran


# --- checked again at the swap, and two processes at once ----------------------------------


def test_a_folder_taken_by_the_user_during_the_run_is_not_replaced(tmp_path):
    out = tmp_path / "plan"
    with (
        pytest.raises(OutputError, match="not a previous run's folder") as exc,
        open_run(out, "plan", PlanStageConfig(), 0) as run,
    ):
        run.write_json("summary.json", {"new": True})
        out.mkdir()
        (out / "thesis.txt").write_text("mine\n")
    assert os.listdir(out) == ["thesis.txt"] and (out / "thesis.txt").read_text() == "mine\n"
    assert str(run.tmp_dir) in str(exc.value) and (run.tmp_dir / "summary.json").is_file()
    assert not list(tmp_path.glob(".*.lock"))


def test_a_failed_run_replaces_only_a_previous_failed_run(tmp_path):
    out = tmp_path / "control"
    failed = tmp_path / "control.failed"
    failed.mkdir()
    (failed / "mine.txt").write_text("mine\n")
    with pytest.raises(OutputError, match=r"control\.failed"):
        open_run(out, "control", PlanStageConfig(), 0).__enter__()  # refused before any work
    assert not list(tmp_path.glob(".*"))
    (failed / "mine.txt").unlink()
    with (
        pytest.raises(OutputError, match=r"control\.failed"),
        open_run(out, "control", PlanStageConfig(), 0),
    ):
        (failed / "mine.txt").write_text("mine\n")  # the user's again, during the run
        raise SimulationError("NaN state at t = 0.002 s, joint 7", time_s=0.002)
    assert sorted(os.listdir(failed)) == ["mine.txt"] and not out.exists()


CONCURRENT_WRITER = """
import os, sys, time
from pathlib import Path
from dualarm_cli.runtime import io
from dualarm_cli.config.plan import PlanStageConfig
# the manifest's git and package look-ups take most of a publish; without them the swaps of
# the two processes come often, and each rename is slowed down (as on a slow file system) so
# that the other process gets in between the renames of a swap
io.git_revision = lambda: "test"
io.package_versions = lambda: {}
_replace = os.replace
def slow_replace(src, dst):
    _replace(src, dst)
    time.sleep(0.002)
os.replace = slow_replace
out, go, n, me = Path(sys.argv[1]), Path(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
cfg = PlanStageConfig()
(go.parent / f"ready-{me}").touch()
while not go.exists():
    time.sleep(0.001)
for i in range(n):
    with io.open_run(out, "plan", cfg, 0) as run:
        run.write_json("summary.json", {"writer": me, "i": i})
        for k in range(20):
            run.write_text(f"part{k}.txt", f"{me} {i}\\n")
"""


def test_two_processes_publishing_the_same_folder_take_turns(tmp_path):
    runs, go, n = tmp_path / "runs", tmp_path / "go", 50
    runs.mkdir()
    procs = [
        subprocess.Popen(
            [sys.executable, "-c", CONCURRENT_WRITER, str(runs / "plan"), str(go), str(n), me],
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        for me in ("a", "b")
    ]
    deadline = time.monotonic() + 120
    while not all((tmp_path / f"ready-{me}").exists() for me in "ab"):
        assert time.monotonic() < deadline and all(p.poll() is None for p in procs)
        time.sleep(0.01)
    go.touch()  # both imported: they start publishing together
    for proc in procs:
        _, err = proc.communicate(timeout=300)
        assert proc.returncode == 0, err
        assert "Traceback" not in err, err
    out = runs / "plan"
    assert os.listdir(runs) == ["plan"]  # no publishing folder or lock file left
    manifest = json.loads((out / "manifest.json").read_text())
    assert sorted(os.listdir(out)) == sorted(manifest["files"])  # one complete run
    summary = json.loads((out / "summary.json").read_text())
    stamp = f"{summary['writer']} {summary['i']}\n"
    assert all((out / f"part{k}.txt").read_text() == stamp for k in range(20))  # not a mix
