"""`dualarm compare` on hostile tables: one line each, in seconds, never a hang.

A table of the run that cannot be compared is one failing finding; one of the reference
is a one-line error (exit 2). Every test runs under an alarm, so a read that blocks (a
FIFO opened for reading waits for a writer) fails the test instead of hanging the suite.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest
from compare_support import compare, make_dirs

from dualarm_cli.compare import compare_dirs
from dualarm_cli.compare import read as compare_read

TABLE = Path("optimize") / "trials.csv"


@pytest.fixture
def dirs(tmp_path) -> tuple[Path, Path]:
    return make_dirs(tmp_path)


@pytest.fixture(autouse=True)
def no_hang():
    def fail(signum, frame):
        raise TimeoutError("compare blocked for 20 s")

    previous = signal.signal(signal.SIGALRM, fail)
    signal.alarm(20)
    start = time.monotonic()
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)
    assert time.monotonic() - start < 10, "compare took longer than 10 s"


def sparse(path: Path) -> None:
    with open(path, "wb") as f:
        f.truncate(10**9)  # a gigabyte that takes no disk


def fifo(path: Path) -> None:
    os.mkfifo(path)


def dev_zero(path: Path) -> None:
    path.symlink_to("/dev/zero")


def wide(path: Path) -> None:
    path.write_text(",".join(f"c{i}" for i in range(10**6)) + "\n1\n")


def long_line(path: Path) -> None:
    path.write_text("a" * (2 << 20) + "\n")


def binary(path: Path) -> None:
    path.write_bytes(b"run,x\n\xff\xfe\x00\x81,\x90\n")


HOSTILE = {
    "sparse": (sparse, "is 1000000000 bytes; at most 64 MiB are compared"),
    "fifo": (fifo, "is a FIFO, not a regular file"),
    "dev-zero": (dev_zero, "is a character device, not a regular file"),
    "wide": (wide, "has more than 10000 columns"),
    "long-line": (long_line, "its first line is longer than 1 MiB"),
    "binary": (binary, "is not a CSV table"),
}


def plant(folder: Path, make) -> None:
    (folder / TABLE).unlink()
    make(folder / TABLE)


@pytest.mark.parametrize("name", HOSTILE)
def test_a_hostile_run_table_is_one_failing_line(dirs, name):
    run, ref = dirs
    make, message = HOSTILE[name]
    plant(run, make)
    res = compare(run, ref)
    assert res.exit_code == 1, res.output
    lines = [ln for ln in res.output.splitlines() if "optimize/trials.csv" in ln]
    assert len(lines) == 1 and "FAIL (unreadable)" in lines[0], res.output
    assert message in lines[0]


@pytest.mark.parametrize("name", HOSTILE)
def test_a_hostile_reference_table_is_a_one_line_error(dirs, name):
    run, ref = dirs
    make, message = HOSTILE[name]
    plant(ref, make)
    res = compare(run, ref)
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1, res.output
    assert lines[0].startswith("error: reference table") and message in lines[0]


def test_too_many_rows_is_one_line(dirs, monkeypatch):
    run, ref = dirs
    with open(run / TABLE, "a") as f:
        f.write("ESGA,1,500.0,1.0,20.0\n")  # 4 rows; the reference's 3
    monkeypatch.setattr(compare_read, "MAX_ROWS", 3)
    [f] = [f for f in compare_dirs(run, ref).findings if f.failed]
    assert (f.table, f.kind, f.difference) == (
        "optimize/trials.csv",
        "unreadable",
        "has more than 3 rows",
    )
    monkeypatch.setattr(compare_read, "MAX_ROWS", 2)
    res = compare(run, ref)
    assert res.exit_code == 2 and "trials.csv has more than 2 rows" in res.output


def test_a_symlink_loop_and_a_link_to_the_root_are_not_walked(dirs):
    run, ref = dirs
    (run / "loop").symlink_to(run, target_is_directory=True)
    (run / "root").symlink_to("/", target_is_directory=True)
    (run / "dangling.csv").symlink_to(run / "nowhere.csv")
    res = compare(run, ref)
    assert res.exit_code == 0, res.output
    assert "1 extra file(s) in the run: dangling.csv" in res.output


def test_a_dangling_link_as_a_reference_table_is_one_line(dirs):
    run, ref = dirs
    plant(ref, lambda p: p.symlink_to(p.parent / "nowhere.csv"))
    res = compare(run, ref)
    assert res.exit_code == 2 and "cannot be read: No such file or directory" in res.output
