"""More hostile inputs: config init, result cache entries, report files, q(t) CSVs, config
sources, sweep axes and a scheduler that speaks first. Each is one line and exit 2 (or, for
a cache entry, one warning and a recompute), no traceback, nothing half-written.
"""

from __future__ import annotations

import logging
import os
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from dualarm_cli import cli as app_module
from dualarm_cli.cli import app
from dualarm_cli.runtime import datafile
from dualarm_cli.runtime.cache import ResultCache, make_key

ROOT = Path(__file__).resolve().parents[2]
runner = CliRunner()
Q0 = "-1.768,-0.321,0.0,1.588,0.0,-1.233,-1.768"


def one_error_line(res, *fragments: str) -> str:
    assert res.exit_code == 2, res.output
    assert "Traceback" not in res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), res.output
    for fragment in fragments:
        assert fragment in lines[0], (fragment, lines[0])
    return lines[0]


# --- config init -------------------------------------------------------------------------


def test_config_init_under_a_file_is_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("mine\n")
    one_error_line(runner.invoke(app, ["config", "init", "afile/sub"]), "afile", "is a file")
    assert (tmp_path / "afile").read_text() == "mine\n"


def test_config_init_into_a_read_only_folder_is_one_line(tmp_path, monkeypatch):
    target = tmp_path / "ro"
    target.mkdir()
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, m: False if Path(p) == target else real(p, m))
    one_error_line(runner.invoke(app, ["config", "init", str(target / "x")]), "not writable")
    assert list(target.iterdir()) == []


def test_config_init_never_writes_through_a_dangling_link(tmp_path):
    outside = tmp_path / "outside.yaml"
    dest = tmp_path / "dest"
    (dest / "configs").mkdir(parents=True)
    (dest / "configs" / "robot.yaml").symlink_to(outside)
    one_error_line(runner.invoke(app, ["config", "init", str(dest)]), "symbolic link")
    assert not outside.exists()
    assert sorted(p.name for p in dest.rglob("*")) == ["configs", "robot.yaml"]


def test_config_init_failing_part_way_keeps_nothing(tmp_path, monkeypatch):
    dest = tmp_path / "dest"
    real_open, calls = os.open, {"n": 0}

    def full_disk(path, flags, mode=0o777):
        calls["n"] += 1
        if calls["n"] == 5:
            raise OSError(28, "No space left on device", str(path))
        return real_open(path, flags, mode)

    monkeypatch.setattr(os, "open", full_disk)
    res = runner.invoke(app, ["config", "init", str(dest)])
    monkeypatch.undo()
    one_error_line(res, "No space left", "nothing was kept")
    assert not dest.exists()


# --- result cache entries ----------------------------------------------------------------


@pytest.fixture
def cache(tmp_path):
    return ResultCache(tmp_path / "cache")


def _stored(cache, value=None):
    key = make_key("unit", {"a": 1}, 0)
    cache.store(key, value if value is not None else {"x": np.arange(3.0), "n": 1.5})
    return key, cache.path(key)


def _warned(caplog) -> bool:
    return any("corrupt cache entry" in r.message for r in caplog.records)


def test_a_cache_entry_linked_to_dev_zero_is_a_warning_and_a_miss(cache, caplog):
    key, path = _stored(cache)
    path.unlink()
    path.symlink_to("/dev/zero")
    with caplog.at_level(logging.WARNING):
        assert cache.load(key) is None
    assert _warned(caplog) and not path.is_symlink()


def test_a_cache_entry_that_is_a_fifo_does_not_hang(cache, caplog):
    key, path = _stored(cache)
    path.unlink()
    os.mkfifo(path)
    start = time.monotonic()
    with caplog.at_level(logging.WARNING):
        assert cache.load(key) is None
    assert time.monotonic() - start < 5 and _warned(caplog)


def test_a_cache_entry_larger_than_the_limit_is_not_read(cache, caplog, monkeypatch):
    key, _ = _stored(cache)
    monkeypatch.setattr(datafile, "MAX_BYTES", 100)
    from dualarm_cli.runtime import cache as cache_module

    monkeypatch.setattr(cache_module.read_entry, "__defaults__", (100,))
    with caplog.at_level(logging.WARNING):
        assert cache.load(key) is None
    assert _warned(caplog)


def test_an_array_header_declaring_more_than_it_holds_is_refused():
    import io
    import zipfile

    src = zipfile.ZipFile(io.BytesIO(datafile.dumps({"x": np.zeros(4)})))
    npy = io.BytesIO()  # 10⁹ float64 declared (8 GB to allocate), 32 bytes held
    header = {"descr": "<f8", "fortran_order": False, "shape": (10**9,)}
    np.lib.format.write_array_header_1_0(npy, header)
    npy.write(bytes(32))
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as out:
        out.writestr("__meta__.npy", src.read("__meta__.npy"))
        out.writestr("a0.npy", npy.getvalue())
    with pytest.raises(datafile.DataFileError, match="declares"):
        datafile.loads(buf.getvalue())


def test_a_compressed_member_is_refused():
    import io
    import zipfile

    src = zipfile.ZipFile(io.BytesIO(datafile.dumps({"x": np.zeros(4)})))
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as out:
        for m in src.infolist():
            out.writestr(m.filename, src.read(m))
    with pytest.raises(datafile.DataFileError, match="compressed"):
        datafile.loads(buf.getvalue())


def _resave(path: Path, edit) -> None:
    """Re-writes an entry's arrays with ``edit(name, array)`` applied (a hand edit)."""
    import io

    with np.load(path, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays = {k: edit(k, v) for k, v in arrays.items()}
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    path.write_bytes(buf.getvalue())


@pytest.mark.parametrize(
    "edit",
    [
        lambda k, v: v if k == "__meta__" else v + 1.0,  # other values
        lambda k, v: v if k == "__meta__" else np.full_like(v, np.nan),  # NaN parts
        lambda k, v: v if k == "__meta__" else v[:2],  # another shape
        lambda k, v: (
            np.frombuffer(v.tobytes().replace(b'"n": 1.5', b'"n": "1"'), np.uint8)
            if k == "__meta__"
            else v
        ),  # a string field
    ],
    ids=["values", "nan", "shape", "string"],
)
def test_a_tampered_entry_fails_its_checksum_and_is_recomputed(cache, caplog, edit):
    key, path = _stored(cache)
    _resave(path, edit)
    with caplog.at_level(logging.WARNING):
        assert cache.load(key) is None
    assert any("checksum" in r.message for r in caplog.records)


def test_a_string_in_a_number_field_is_refused_even_with_a_valid_checksum(cache, caplog):
    from dualarm_cli.optimize.feasible import FeasibleResult

    key = make_key("unit", {"a": 2}, 0)
    cache.store(key, FeasibleResult(np.ones(3), "1.0", 2.0))  # as a crafted file could
    with caplog.at_level(logging.WARNING):
        assert cache.load(key, FeasibleResult) is None
    assert any("expected float" in r.message for r in caplog.records)


def test_a_well_formed_trial_of_the_wrong_shape_is_recomputed(waypoints, caplog):
    import dataclasses

    from optimize_support import make_task

    from dualarm_cli.stages.trials import outcome_problem, run_trial

    task = make_task(waypoints, "esga", generations=1)
    outcome = run_trial(task)
    assert outcome_problem(task, outcome) is None
    short = dataclasses.replace(
        outcome, feasible=outcome.feasible._replace(intervals=outcome.feasible.intervals[:3])
    )
    assert "shape (3,)" in outcome_problem(task, short)
    nan_parts = dataclasses.replace(outcome, parts=outcome.parts._replace(total=float("nan")))
    assert "finite" in outcome_problem(task, nan_parts)


pytest_plugins = ["optimize_support"]


# --- report --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("stage", "content", "fragment"),
    [
        ("plan", b"\xff\xfe{}", "UnicodeDecodeError"),
        ("plan", b"", "JSONDecodeError"),
        ("transport_fastest", b"\xff", "UnicodeDecodeError"),
        ("control", b"", "JSONDecodeError"),
    ],
)
def test_report_names_a_summary_that_is_not_utf8_json(tmp_path, stage, content, fragment):
    (tmp_path / stage).mkdir()
    (tmp_path / stage / "summary.json").write_bytes(content)
    res = runner.invoke(app, ["report", "--results", str(tmp_path)])
    one_error_line(res, str(tmp_path / stage / "summary.json"), fragment)


def test_report_md_being_a_folder_is_one_line(tmp_path):
    (tmp_path / "REPORT.md").mkdir()
    res = runner.invoke(app, ["report", "--results", str(tmp_path)])
    one_error_line(res, "REPORT.md", "not a regular file")
    assert [p.name for p in tmp_path.iterdir()] == ["REPORT.md"]  # no temporary file left


# --- configs -------------------------------------------------------------------------------


def test_a_300_character_experiment_name_is_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    name = "n" * 300
    args = ["optimize", "--quiet", "--no-cache", "--set", f"experiment.name={name}"]
    one_error_line(runner.invoke(app, args), "experiment.name", "at most 100 characters")
    assert not (tmp_path / "results").exists()


@pytest.mark.parametrize(
    ("line", "fragment"),
    [("bogus: configs/robot.yaml", "bogus: unknown key"), ("seed: configs/robot.yaml", "seed")],
)
def test_a_top_level_key_error_names_the_experiment_file(tmp_path, monkeypatch, line, fragment):
    import shutil

    monkeypatch.chdir(tmp_path)
    shutil.copytree(ROOT / "configs", tmp_path / "configs")
    exp = tmp_path / "exp.yaml"
    exp.write_text(f"robot: configs/robot.yaml\nplanner: configs/planner.yaml\n{line}\n")
    res = runner.invoke(app, ["plan", "--quiet", "-c", str(exp), "--out", str(tmp_path / "p")])
    text = one_error_line(res, fragment, "section file configs/robot.yaml")
    assert text.startswith("error: exp.yaml: "), text


@pytest.mark.parametrize(
    "override", ["sweep.axes={optimizer.scheme: [1, 9]}", "sweep.axes.optimizer.scheme=[1, 9]"]
)
def test_a_sweep_axis_error_names_the_set_option(tmp_path, override):
    res = runner.invoke(
        app, ["sweep", "--quiet", "--no-cache", "--set", override, "--out", str(tmp_path / "s")]
    )
    one_error_line(res, f"--set {override}", "sweep.axes.optimizer.scheme", "value 9")


# --- q(t) CSV ------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("rows", "fragment"),
    [
        (f"0,{Q0}\n1,inf,0,0,0,0,0,0\n2,{Q0}", "inf is not finite"),
        (f"0,{Q0}\n1,-inf,0,0,0,0,0,0\n2,{Q0}", "-inf is not finite"),
        (f"0,{Q0}\n1,1e308,-0.321,0,1.588,0,-1.233,-1.768\n2,{Q0}", "within ±10 rad"),
        (f"0,{Q0}\n1e-300,{Q0}\n2,{Q0}", "at least 1e-06 s after"),
    ],
    ids=["inf", "minus-inf", "huge", "tiny-step"],
)
def test_a_q_of_t_csv_that_no_spline_fits_is_one_line(tmp_path, rows, fragment):
    csv = tmp_path / "m.csv"
    csv.write_text("t,q1,q2,q3,q4,q5,q6,q7\n" + rows + "\n")
    args = [
        "transport",
        "--quiet",
        "--set",
        "motion.intervals_csv=null",
        "--set",
        f"motion.master_csv={csv}",
        "--set",
        "motion.allow_limit_violations=true",
        "--out",
        str(tmp_path / "t"),
    ]
    one_error_line(runner.invoke(app, args), "m.csv", "motion.master_csv", fragment)
    assert not (tmp_path / "t").exists()


# --- a scheduler that speaks first ---------------------------------------------------------


def test_a_scheduler_address_sending_a_banner_is_refused_within_the_deadline(tmp_path):
    server = socket.socket()
    server.bind(("127.0.0.1", 0))
    server.listen(8)
    server.settimeout(0.2)
    stop = threading.Event()
    held: list[socket.socket] = []  # kept open, as an SSH server waits for the client

    def serve():
        while not stop.is_set():
            try:
                conn, _ = server.accept()
            except OSError:
                continue
            conn.sendall(b"SSH-2.0-OpenSSH_9.2p1 not-dask\r\n")
            held.append(conn)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    address = f"tcp://127.0.0.1:{server.getsockname()[1]}"
    # a process of its own: a half-built Dask client left behind keeps the process from
    # exiting (its close waits 20 s) and prints "Exception ignored in Client.__del__"
    env = {**os.environ, "PYTHONPATH": str(Path(app_module.__file__).parents[2])}
    argv = [sys.executable, "-m", "dualarm_cli.cli", "optimize", "--quiet", "--no-cache"]
    argv += ["--scheduler", address, "--out", str(tmp_path / "o")]
    start = time.monotonic()
    try:
        res = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=60)
    finally:
        stop.set()
        thread.join(2)
        for conn in held:
            conn.close()
        server.close()
    # under Dask's own 30 s connect timeout (what a client without the check waits), with
    # room for a start-up on a loaded machine; the message below shows which check answered
    assert time.monotonic() - start < 25
    assert res.returncode == 2, res.stderr
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and f"--scheduler {address}" in lines[0], res.stderr
    assert "sent something else first" in lines[0] and not (tmp_path / "o").exists()
