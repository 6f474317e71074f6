"""Ctrl-C during `make reproduce` prints the resume line, naming the cache kept beside
``--results``.

A terminal's Ctrl-C sends SIGINT to the whole foreground process group: ``make``, the
``dualarm`` it started and its worker processes. Here ``make`` runs in a session of its
own and the group gets SIGINT once the first trial is in the cache.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
DEADLINE_S = 300.0
RESUME = "run the same command again to resume"


@pytest.mark.slow
def test_ctrl_c_in_make_reproduce_prints_the_resume_line(tmp_path):
    make = shutil.which("make")
    if make is None:
        pytest.skip("no make")
    results = tmp_path / "results"
    command = (
        f"{sys.executable} -m dualarm_cli.cli reproduce --profile ci --only table1 "
        f"--results {results}"
    )
    (tmp_path / "Makefile").write_text(f"reproduce:\n\t{command}\n")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("DUALARM_CACHE", None)
    proc = subprocess.Popen(
        [make, "-C", str(tmp_path), "reproduce"],
        env=env,
        start_new_session=True,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        trials = results / ".cache" / "optimize.trial"
        deadline = time.monotonic() + DEADLINE_S
        while not (trials.is_dir() and any(trials.iterdir())):
            assert proc.poll() is None, proc.communicate()
            assert time.monotonic() < deadline, "no trial finished"
            time.sleep(0.2)
        os.killpg(proc.pid, signal.SIGINT)
        _, err = proc.communicate(timeout=120)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    assert proc.returncode != 0
    lines = [ln for ln in err.splitlines() if ln.startswith("interrupted:")]
    assert len(lines) == 1, err
    assert RESUME in lines[0] and str(results / ".cache") in lines[0], lines[0]
    assert "Traceback" not in err, err
    assert not (results / "optimize").exists()  # nothing half-published
