"""`--scheduler` fails fast: whatever answers at the address, one line.

Each server is started here on 127.0.0.1 on a free port and shut down by the test: a
closed port, a plain TCP service that speaks first (a banner), an HTTP server, and one
that accepts and never answers. Each must end ``dualarm optimize`` with exit 2, one
``error:`` line naming the address, no output folder, well within the deadline (the 15 s
below only guards against a hang). The deadline is cut from ``SCHEDULER_DEADLINE_S`` (10 s)
to :data:`DEADLINE_S` here: the silent and the HTTP servers use all of it, and it is
``connect_scheduler``'s argument, so the same path runs out sooner.
"""

from __future__ import annotations

import functools
import http.server
import socket
import threading
import time
from collections.abc import Iterator
from contextlib import contextmanager, suppress

import pytest
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.runtime import parallel

runner = CliRunner()
HANG_GUARD_S = 15.0
#: The handshake deadline of these tests [s] (the package's default is 10 s).
DEADLINE_S = 2.0
TINY = [
    "--set",
    "references.gradient=false",
    "--set",
    "references.cma=false",
    "--set",
    "references.toppra=false",
    "--set",
    "optimizer.generations=2",
    "--set",
    "optimizer.population_size=4",
    "--trials",
    "1",
    "--quiet",
]


@contextmanager
def closed_port() -> Iterator[int]:
    """A port that was free a moment ago and has no listener."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    yield port


@contextmanager
def tcp_server(banner: bytes | None) -> Iterator[int]:
    """Accepts connections; sends ``banner`` to each if given, otherwise never answers."""
    srv = socket.socket()
    srv.bind(("127.0.0.1", 0))
    srv.listen(16)
    srv.settimeout(0.1)  # the accept loop checks for the stop signal this often
    stop, conns = threading.Event(), []

    def serve() -> None:
        while not stop.is_set():
            try:
                conn, _ = srv.accept()
            except OSError:
                continue
            conns.append(conn)
            if banner is not None:
                with suppress(OSError):
                    conn.sendall(banner)

    thread = threading.Thread(target=serve, daemon=True)
    thread.start()
    try:
        yield srv.getsockname()[1]
    finally:
        stop.set()
        thread.join(5)
        for conn in conns:
            conn.close()
        srv.close()


@contextmanager
def http_server() -> Iterator[int]:
    """Python's HTTP server, answering every request (a Dask handshake too) in its way."""
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), http.server.SimpleHTTPRequestHandler)
    thread = threading.Thread(target=httpd.serve_forever, kwargs={"poll_interval": 0.1})
    thread.daemon = True
    thread.start()
    try:
        yield httpd.server_address[1]
    finally:
        httpd.shutdown()
        httpd.server_close()
        thread.join(5)


SERVERS = {
    "closed port": closed_port,
    "banner first": lambda: tcp_server(b"SSH-2.0-OpenSSH_9.2p1 not-dask\r\n"),
    "http": http_server,
    "silent": lambda: tcp_server(None),
}


@pytest.mark.parametrize("kind", list(SERVERS))
def test_an_address_that_is_not_a_dask_scheduler_is_one_line_and_exit_2(
    kind, tmp_path, monkeypatch
):
    real = parallel.connect_scheduler
    monkeypatch.setattr(
        parallel, "connect_scheduler", functools.partial(real, deadline_s=DEADLINE_S)
    )
    out = tmp_path / "out"
    with SERVERS[kind]() as port:
        address = f"tcp://127.0.0.1:{port}"
        start = time.monotonic()
        res = runner.invoke(app, ["optimize", "--scheduler", address, *TINY, "--out", str(out)])
        elapsed = time.monotonic() - start
    assert elapsed < HANG_GUARD_S, f"{kind}: took {elapsed:.1f} s"
    assert res.exit_code == 2, (kind, res.output, res.exception)
    lines = [line for line in res.output.splitlines() if line.strip()]
    assert len(lines) == 1, res.output
    assert lines[0].startswith("error: --scheduler ") and address in lines[0], lines[0]
    assert "Traceback" not in res.output
    assert not out.exists()
