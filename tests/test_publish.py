"""Publishing folders of killed runs are removed; a kill never leaves a half-written run."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.io import remove_stale

runner = CliRunner()

KILLED_WHILE_PUBLISHING = """
import os, signal, sys
from pathlib import Path
from dualarm_cli.config.plan import PlanStageConfig
from dualarm_cli.io import open_run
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
