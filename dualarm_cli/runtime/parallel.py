"""Where independent work runs: in this process, in local processes, or on a Dask cluster.

One executor interface for all of them: every backend is a ``concurrent.futures.Executor``:

* ``jobs == 1`` and no scheduler: :class:`InlineExecutor`, this process, one item at a time;
* ``jobs > 1``: ``ProcessPoolExecutor(max_workers=jobs)``, each worker limited to one
  BLAS/OpenMP thread (:func:`limit_worker_threads`), so ``jobs`` workers use ``jobs`` cores
  instead of ``jobs`` × cores threads fighting over them;
* ``scheduler="tcp://HOST:PORT"``: ``dask.distributed.Client(address).get_executor()``,
  the workers of an existing Dask cluster (``jobs`` is then ignored). The address is
  checked first, within :data:`SCHEDULER_DEADLINE_S`: a raw TCP connect, then the Dask
  handshake in a daemon thread with a hard deadline, so a closed port, another service or
  one that never answers is one :class:`~dualarm_cli.errors.DualarmError`.

:func:`completed` submits the items and yields results as they finish, so a caller can
store each one at once (the result cache of :mod:`dualarm_cli.runtime.cache`). Inline work runs
lazily, item by item, so an interruption (``KeyboardInterrupt``) stops at once with every
finished result already handed out. Results never depend on the backend: the work items
carry their own seeds.
"""

from __future__ import annotations

import logging
import multiprocessing
import re
import signal
import socket
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from typing import Any, TypeVar
from urllib.parse import urlsplit

from dualarm_cli.errors import DualarmError

log = logging.getLogger(__name__)

T = TypeVar("T")
R = TypeVar("R")
SCHEDULER_PATTERN = re.compile(r"^(tcp|tls|ws|wss|inproc)://\S+$")
#: The whole scheduler check (TCP connect and Dask handshake) ends within this [s].
SCHEDULER_DEADLINE_S = 10.0
#: The raw TCP connect's share of it [s]: a live host answers a connect in milliseconds.
TCP_CONNECT_TIMEOUT_S = 3.0
#: How long a plain TCP address is listened to for a banner before Dask's handshake [s].
BANNER_WAIT_S = 0.5
#: Largest first Dask message [bytes] believed: its 8-byte little-endian length prefix is
#: a few hundred bytes for a handshake; a text banner read as one is exabytes, which Dask
#: would try to allocate (a MemoryError, then a client stuck closing for 20 s).
MAX_FIRST_MESSAGE_BYTES = 1 << 20
SCHEDULER_HINT = "check that a Dask scheduler (`dask scheduler`) runs there and the port is right"


class WorkerLostError(DualarmError):
    """A worker process died (killed, out of memory) before its work item finished."""

    def __init__(self, detail: str) -> None:
        super().__init__(
            f"a worker died while running ({detail}); finished work is kept in the result "
            "cache: run the same command again to resume"
        )


class InlineExecutor(Executor):
    """Runs each submitted call at once in this process (jobs = 1)."""

    def submit(self, fn, /, *args, **kwargs) -> Future:
        future: Future = Future()
        try:
            future.set_result(fn(*args, **kwargs))
        except BaseException as exc:  # handed to the caller through the future
            future.set_exception(exc)
        return future


def check_scheduler(address: str) -> str:
    """Checks the form of a Dask scheduler address (``tcp://HOST:PORT`` and kin)."""
    if not SCHEDULER_PATTERN.match(address):
        raise DualarmError(
            f"--scheduler: expected an address like tcp://HOST:PORT, got {address!r}"
        )
    return address


@contextmanager
def open_executor(jobs: int = 1, scheduler: str | None = None) -> Iterator[Executor]:
    """The executor of ``jobs`` local workers or of the Dask cluster at ``scheduler``.

    Args:
        jobs: Local worker processes (1 = this process).
        scheduler: Address of a running Dask scheduler, or ``None`` for local work.

    Raises:
        DualarmError: ``jobs < 1``, a malformed address, Dask missing, or no Dask
            scheduler answering at ``scheduler`` within :data:`SCHEDULER_DEADLINE_S`.
    """
    if jobs < 1:
        raise DualarmError(f"jobs must be ≥ 1, got {jobs}")
    if scheduler:
        with _dask_executor(scheduler) as ex:
            yield ex
        return
    if jobs == 1:
        yield InlineExecutor()
        return
    pool = ProcessPoolExecutor(
        max_workers=jobs, mp_context=fork_context(), initializer=start_worker
    )
    clean = False
    try:
        yield pool
        clean = True
    finally:  # on an interruption, drop queued work and do not wait for running work
        stop_workers(pool, clean)


def fork_context() -> multiprocessing.context.BaseContext:
    """``fork`` where the platform offers it (workers inherit this process's imports and
    loaded compiled kernels), else ``spawn``."""
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


def start_worker() -> None:
    """Initializer of each local worker: :func:`ignore_interrupts`, :func:`limit_worker_threads`."""
    ignore_interrupts()
    limit_worker_threads()


def ignore_interrupts() -> None:
    """In a worker process: Ctrl-C is left to the parent.

    A terminal sends SIGINT to the whole process group; a worker waiting for work would
    print its own ``KeyboardInterrupt`` traceback. The parent stops its workers instead
    (:func:`stop_workers`).
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def stop_workers(pool: ProcessPoolExecutor, clean: bool) -> None:
    """Shuts a pool down: after its work (``clean``), or at once, dropping queued work and
    terminating running workers: an interrupted or failed stage does not wait for results
    nobody will read."""
    # ProcessPoolExecutor has no public way to stop running work before Python 3.14, and
    # shutdown() forgets its processes: take them first
    processes = list((getattr(pool, "_processes", None) or {}).values())
    pool.shutdown(wait=clean, cancel_futures=not clean)
    if not clean:
        for process in processes:
            if process.is_alive():
                process.terminate()


def limit_worker_threads() -> None:
    """Initializer of each worker process: one BLAS/OpenMP thread in every loaded library.

    OpenBLAS otherwise starts one thread per core in every process (two copies here:
    numpy's and scipy's), so ``jobs`` workers would run ``jobs`` × cores threads. Both are
    imported first because ``threadpoolctl`` limits only libraries already loaded; the
    limit then stays for the worker's life.
    """
    import numpy  # noqa: F401  (loads numpy's OpenBLAS)
    import scipy.linalg  # noqa: F401  (loads scipy's own OpenBLAS)
    from threadpoolctl import threadpool_limits

    threadpool_limits(limits=1)


@contextmanager
def one_blas_thread() -> Iterator[None]:
    """Limits BLAS/OpenMP to one thread in this process while the block runs.

    Used around trials run in this process (``jobs = 1``), so an inline run uses one core
    like each worker of a pool; the previous limits come back afterwards.
    """
    from threadpoolctl import threadpool_limits

    with threadpool_limits(limits=1):
        yield


def _scheduler_error(address: str, reason: str) -> DualarmError:
    reason = " ".join(reason.split())[:200]  # one line, whatever the service sent
    return DualarmError(f"--scheduler {address}: {reason}; {SCHEDULER_HINT}")


def _tcp_endpoint(address: str) -> tuple[str, int] | None:
    """(host, port) of a TCP-based address, or ``None`` where there is no port to try."""
    parts = urlsplit(address)
    if parts.scheme == "inproc":
        return None
    try:
        port = parts.port
    except ValueError:
        raise _scheduler_error(address, "the port is not a number in 0–65535") from None
    if not parts.hostname or port is None:
        return None  # Dask's own defaults apply; the handshake deadline still holds
    return parts.hostname, port


def _tcp_connect(address: str, timeout_s: float) -> None:
    """Fails at once on a refused connect, an unknown host or no answer within ``timeout_s``."""
    endpoint = _tcp_endpoint(address)
    if endpoint is None:
        return
    try:
        with socket.create_connection(endpoint, timeout=timeout_s) as sock:
            if urlsplit(address).scheme == "tcp":
                _refuse_banner(address, sock)
    except DualarmError:
        raise
    except TimeoutError:
        raise _scheduler_error(
            address, f"no answer to a TCP connect within {timeout_s:g} s"
        ) from None
    except socket.gaierror as exc:
        raise _scheduler_error(address, f"unknown host ({exc.strerror})") from None
    except OSError as exc:
        raise _scheduler_error(address, f"cannot connect ({exc.strerror or exc})") from None


def _refuse_banner(address: str, sock: socket.socket) -> None:
    """Refuses a service that speaks first with something no Dask message starts with."""
    sock.settimeout(BANNER_WAIT_S)
    first = b""
    deadline = time.monotonic() + BANNER_WAIT_S
    try:
        while len(first) < 8 and time.monotonic() < deadline:
            chunk = sock.recv(8 - len(first))
            if not chunk:
                break
            first += chunk
    except (TimeoutError, OSError):
        pass  # silent (as a scheduler may be until spoken to): Dask's handshake decides
    if len(first) == 8 and int.from_bytes(first, "little") <= MAX_FIRST_MESSAGE_BYTES:
        return
    if first:
        shown = first.decode("ascii", "replace").strip() or repr(first)
        raise _scheduler_error(
            address, f"not a Dask scheduler (it sent something else first: {shown!r}...)"
        )


class _Handshake:
    """A Dask ``Client`` built in a daemon thread, which the caller may abandon.

    A service that is not Dask can make the handshake hang (an HTTP server) or read its
    banner as a message length and fail allocating exabytes (MemoryError), so every
    exception is caught here, and a client that arrives after the caller gave up is closed.
    """

    def __init__(self, address: str, timeout_s: float) -> None:
        self.address, self.timeout_s = address, timeout_s
        self.lock = threading.Lock()
        self.client: Any = None
        self.error: BaseException | None = None
        self.abandoned = False

    def run(self) -> None:
        try:
            from dask.distributed import Client

            client = Client(self.address, timeout=self.timeout_s, set_as_default=False)
        except BaseException as exc:  # MemoryError included: reported by the caller
            with self.lock:
                self.error = exc
            return
        with self.lock:
            late, self.client = self.abandoned, client
        if late:
            client.close(timeout=self.timeout_s)


def connect_scheduler(address: str, deadline_s: float = SCHEDULER_DEADLINE_S) -> Any:
    """A ``dask.distributed.Client`` of the scheduler at ``address``, within ``deadline_s``.

    Args:
        address: ``tcp://HOST:PORT`` (or another Dask comm scheme).
        deadline_s: Time allowed for the TCP connect and the Dask handshake together [s].

    Raises:
        DualarmError: Malformed address, Dask missing, or no Dask scheduler answering there
            in time (closed port, another service, one that never answers); one line naming
            the address.
    """
    check_scheduler(address)
    try:
        import dask.distributed  # noqa: F401
    except ImportError:
        raise DualarmError("--scheduler needs Dask: pip install 'dask[distributed]'") from None
    start = time.monotonic()
    _tcp_connect(address, min(TCP_CONNECT_TIMEOUT_S, deadline_s))
    remaining = max(deadline_s - (time.monotonic() - start), 0.5)
    hand = _Handshake(address, remaining)
    thread = threading.Thread(target=hand.run, name=f"dask-handshake {address}", daemon=True)
    thread.start()
    try:
        thread.join(remaining)
    finally:  # also on Ctrl-C: a thread still running is left to close any late client
        with hand.lock:
            client, exc = hand.client, hand.error
            hand.abandoned = client is None and exc is None
    if client is not None:
        return client
    if exc is None:
        raise _scheduler_error(
            address, f"no Dask handshake within {deadline_s:g} s (another service?)"
        )
    if isinstance(exc, MemoryError):  # a banner read as a Dask frame length
        raise _scheduler_error(address, "not a Dask scheduler (it sent something else first)")
    detail = str(exc).strip().splitlines()[0] if str(exc).strip() else ""
    raise _scheduler_error(
        address, f"not a Dask scheduler ({type(exc).__name__}{': ' + detail if detail else ''})"
    )


@contextmanager
def _dask_executor(address: str) -> Iterator[Executor]:
    client = connect_scheduler(address)
    log.info("running on the Dask cluster at %s", address)
    try:
        yield client.get_executor(pure=False)
    finally:
        client.close()


def completed(
    executor: Executor,
    fn: Callable[[T], R],
    items: Sequence[T],
    meanwhile: Callable[[], object] | None = None,
) -> Iterator[tuple[int, R]]:
    """Yields ``(index, fn(item))`` as each item finishes (in item order when inline).

    A failure of one item is raised when it is reached; the items not yet started are
    then cancelled. Closing the generator early cancels them too. ``meanwhile`` is called
    once in this process, after every item has been submitted (a pool's workers are then
    started: nothing forks while it runs), before the first result (inline: first).
    """
    if isinstance(executor, InlineExecutor):
        if meanwhile is not None:
            meanwhile()
        for i, item in enumerate(items):
            yield i, fn(item)
        return
    futures: dict[Future, int] = {executor.submit(fn, item): i for i, item in enumerate(items)}
    try:
        if meanwhile is not None:
            meanwhile()
        for fut in as_completed(futures):
            try:
                result = fut.result()
            except BrokenProcessPool as exc:
                raise WorkerLostError(str(exc) or "a worker process died") from None
            except Exception as exc:
                if type(exc).__name__ == "KilledWorker":  # dask.distributed, not imported here
                    raise WorkerLostError(str(exc).splitlines()[0]) from None
                raise
            yield futures[fut], result
    finally:
        for fut in futures:
            fut.cancel()
