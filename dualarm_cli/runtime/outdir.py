"""Output folders: which folder a run may replace, checked before any work, and the swap.

A run publishes by replacing its folder wholesale
(:meth:`dualarm_cli.runtime.io.RunWriter.publish`), so the folder must be one this tool made:
absent, empty, or a previous run (its
``manifest.json`` parses as a JSON object with ``"stage"`` and ``"status"``). Anything
else is refused with one line (:class:`OutputError`) before any work, and again, under the
publishing lock, just before the swap. The same holds for ``<out>.failed``, where a
failed simulation is published.

Refused outright, whatever they hold: the file system's root, the home folder and the
working folder and every folder above them, a folder that holds the experiment file being
run, the result cache's folder (``$DUALARM_CACHE`` and ``results/.cache``) and every folder
inside or above it, and a reference: a folder named ``reference`` that holds
``tolerances.yaml``, any folder inside one, and a run folder holding one; a reference is
written only when asked for (``--allow-reference``, :func:`allowing_reference`).

Symbolic links are resolved before any check, and a run behind a link publishes into the
link's target (a link itself is never moved or removed); a link loop is one line. Every
name that the run will create must fit the file system's ``NAME_MAX`` with room for the
hidden publishing names (``.NAME.tmp-PID``, ``.NAME.failed.old-PID``).

Two processes publishing the same folder take turns: the swap (move the previous run
aside, rename the new one in) holds an exclusive ``flock`` on ``.NAME.lock`` beside it.
"""

from __future__ import annotations

import contextvars
import errno
import fcntl
import json
import logging
import os
import shutil
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from dualarm_cli.errors import DualarmError

log = logging.getLogger(__name__)

FAILED_SUFFIX = ".failed"
MANIFEST = "manifest.json"
#: A run's manifest holds these keys (:meth:`dualarm_cli.runtime.io.RunWriter.manifest`).
RUN_KEYS = ("stage", "status")
REFERENCE_NAME, REFERENCE_MARK = "reference", "tolerances.yaml"
#: Characters the hidden names add to a folder's name: ``.`` + ``.failed`` + ``.old-`` + PID.
HIDDEN_EXTRA = 1 + len(FAILED_SUFFIX) + len(".old-") + 10
_MANIFEST_MAX_BYTES = 16 << 20
CHOOSE = "choose an empty folder or a previous run's folder"

_ALLOW_REFERENCE: contextvars.ContextVar[bool] = contextvars.ContextVar(
    "dualarm_allow_reference", default=False
)


class OutputError(DualarmError):
    """The output folder cannot be used: a file, not writable, or not the tool's to replace."""


@contextmanager
def allowing_reference(allow: bool = True) -> Iterator[None]:
    """Lets the runs inside write into a reference folder (``--allow-reference``)."""
    token = _ALLOW_REFERENCE.set(allow)
    try:
        yield
    finally:
        _ALLOW_REFERENCE.reset(token)


def usable_path(path: Path, option: str = "--out") -> Path:
    """``path`` with symbolic links resolved; as given (normalized) when it has none.

    Raises:
        OutputError: The path runs into a symbolic link loop.
    """
    loop = f"{option} {path}: is a symbolic link loop; choose a real folder"
    try:
        resolved = Path(path).resolve(strict=False)
    except RuntimeError:  # how Python < 3.13 reports a loop
        raise OutputError(loop) from None
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise OutputError(loop) from None
        raise OutputError(f"{option} {path}: cannot be resolved ({exc.strerror})") from None
    # no link on the way: keep the user's (relative) spelling for messages and summaries
    return Path(os.path.normpath(path)) if str(resolved) == os.path.abspath(path) else resolved


def _shown(given: Path, used: Path) -> str:
    return str(given) if Path(given) == used else f"{given} (= {used})"


def check_output_dir(
    out_dir: Path,
    option: str = "--out",
    *,
    experiment: Path | None = None,
    container: bool = False,
) -> Path:
    """Refuses an output folder that cannot receive a run, before any work is done.

    Args:
        out_dir: The folder a run will publish into (it may not exist yet).
        option: How the user named it, for the message.
        experiment: The experiment file being run (default: the one recorded by
            :func:`dualarm_cli.runtime.io.invocation`, if any); a folder holding it is refused.
        container: ``out_dir`` holds run folders but is not replaced itself (reproduce's
            ``--results``): what it holds is not checked, and it may hold the cache or a
            reference.

    Returns:
        The folder to publish into: ``out_dir`` (normalized), or its target if it goes
        through a symbolic link.

    Raises:
        OutputError: The folder is unusable or not the tool's to replace (see the module).
    """
    experiment = _experiment(experiment)
    used = _check(out_dir, option, experiment, container)
    failed = used.with_name(used.name + FAILED_SUFFIX)
    if not container and os.path.lexists(failed):  # where a failed simulation would go
        _check(failed, f"{option} {_shown(out_dir, used)}: its failed-run folder", experiment)
    return used


def _check(out_dir: Path, option: str, experiment: Path | None, container: bool = False) -> Path:
    used = usable_path(out_dir, option)
    try:
        problem = _unusable(used) or _protected(used, experiment, container)
        if not problem and not container:
            problem = why_not_replaceable(used)
            if problem:  # confirmed under the lock: not another run's swap caught halfway
                with publishing_lock(used):
                    problem = why_not_replaceable(used)
    except OSError as exc:  # e.g. a folder on the way that cannot be read
        problem = f"cannot be checked ({exc.strerror}: {exc.filename}); choose another folder"
    if problem:
        raise OutputError(f"{option} {_shown(out_dir, used)}: {problem}")
    return used


def _unusable(path: Path) -> str | None:
    """A file where the folder would be, no writable ancestor, or a name too long."""
    resolved = path.resolve()
    probe = resolved
    while not _exists(probe) and probe.parent != probe:
        probe = probe.parent
    # another run may swap the folder away meanwhile: only what still exists is refused
    if not probe.is_dir() and _exists(probe):
        if probe == resolved:
            return "is a file, not a folder; choose a folder"
        return f"{probe} is a file, so no folder can be made"
    try:
        name_max = os.pathconf(probe, "PC_NAME_MAX")
    except (OSError, ValueError):
        name_max = 255
    parts = resolved.relative_to(probe).parts or (resolved.name,)
    for i, part in enumerate(parts):
        last = i == len(parts) - 1  # the hidden publishing names add to the last one
        room = name_max - (HIDDEN_EXTRA if last else 0)
        if len(part.encode()) > room:
            why = f"NAME_MAX {name_max}" + (" less room for the hidden names" if last else "")
            return (
                f"a name of {len(part.encode())} bytes, more than the {room} this file system "
                f"allows there ({why}); choose a shorter name"
            )
    if not os.access(probe, os.W_OK | os.X_OK) and _exists(probe):
        return f"{probe} is not writable"
    if probe == resolved and not os.access(probe.parent, os.W_OK | os.X_OK):
        return f"{probe.parent} is not writable, so the folder cannot be replaced"
    return None


def _exists(path: Path) -> bool:
    """Whether ``path`` exists; a name too long for the file system does not."""
    try:
        os.stat(path)
    except OSError as exc:
        if exc.errno in (errno.ENOENT, errno.ENOTDIR, errno.ENAMETOOLONG):
            return False
        raise
    return True


def _experiment(experiment: Path | None) -> Path | None:
    if experiment is not None:
        return Path(experiment)
    from dualarm_cli.runtime.io import _INVOCATION  # imported here: io imports this module

    recorded = (_INVOCATION.get() or {}).get("experiment")
    return Path(recorded) if recorded else None


def _cache_dirs() -> list[Path]:
    """The result cache's folders: ``$DUALARM_CACHE`` (unless off) and the default one."""
    from dualarm_cli.runtime.cache import CACHE_ENV, DEFAULT_DIR, OFF_VALUES

    value = os.environ.get(CACHE_ENV, "").strip()
    dirs = [DEFAULT_DIR]  # kept even while the cache is off: it may hold earlier results
    if value and value.lower() not in OFF_VALUES:
        dirs.append(Path(value))
    return [d.resolve() for d in dirs]


def _within(path: Path, folder: Path) -> bool:
    return path == folder or folder in path.parents


def _protected(path: Path, experiment: Path | None, container: bool) -> str | None:
    """Why ``path`` may never be replaced (or, as a container, written into), or None."""
    path = path.resolve()
    if path == Path(path.anchor):
        return "is the file system's root; choose a folder of its own for the run"
    with suppress(RuntimeError, KeyError):  # no home folder known
        home = Path.home().resolve()
        if _within(home, path):
            return "is or holds your home folder; choose a folder of its own for the run"
    if _within(Path.cwd().resolve(), path):
        return "is or holds the working folder; choose a folder of its own for the run"
    if experiment is not None and not container and path in experiment.resolve().parents:
        return f"holds the experiment file being run ({experiment}); choose another folder"
    for cache in _cache_dirs():
        if path == cache:
            return "is the result cache's folder; choose another folder"
        if cache in path.parents:
            return f"lies in the result cache {cache}; choose another folder"
        if not container and path in cache.parents:
            return f"holds the result cache {cache}; choose another folder"
    if not _ALLOW_REFERENCE.get():
        reference = _reference_of(path)
        if reference is not None:
            return (
                f"is or lies in the reference {reference} (it holds {REFERENCE_MARK}); choose "
                "another folder, or pass --allow-reference to write there"
            )
    return None


def _reference_of(path: Path) -> Path | None:
    """The reference folder that is ``path`` or holds it, if any."""
    for folder in (path, *path.parents):
        if folder.name == REFERENCE_NAME and (folder / REFERENCE_MARK).is_file():
            return folder
    return None


def why_not_replaceable(path: Path) -> str | None:
    """Why the folder at ``path`` must not be replaced by a run, or None if it may be.

    It may be absent, empty, or a previous run. A folder being swapped by another process
    while it is read is read again.
    """
    for _ in range(5):
        try:
            return _why_not_replaceable(path)
        except (FileNotFoundError, NotADirectoryError):
            continue  # replaced between two reads (another run's swap): look again
    return None if not os.path.lexists(path) else f"keeps changing while read; {CHOOSE}"


def _why_not_replaceable(path: Path) -> str | None:
    if path.is_symlink():
        return f"is a symbolic link; {CHOOSE}"
    if not path.exists():
        return None
    if not path.is_dir():
        return "is a file, not a folder; choose a folder"
    with os.scandir(path) as entries:
        if next(entries, None) is None:
            return None
    manifest = path / MANIFEST
    if manifest.is_symlink() or not manifest.is_file():
        return f"is not empty and not a previous run's folder (no {MANIFEST}); {CHOOSE}"
    if manifest.stat().st_size > _MANIFEST_MAX_BYTES:
        return f"its {MANIFEST} is not a run's manifest (too large); {CHOOSE}"
    try:
        doc = json.loads(manifest.read_bytes())
    except (ValueError, UnicodeDecodeError):
        doc = None
    if not isinstance(doc, dict) or not all(k in doc for k in RUN_KEYS):
        return f"its {MANIFEST} is not a run's manifest (no {' and '.join(RUN_KEYS)}); {CHOOSE}"
    if not _ALLOW_REFERENCE.get():
        mark = next(path.glob(f"**/{REFERENCE_NAME}/{REFERENCE_MARK}"), None)
        if mark is not None:
            return f"holds the reference {mark.parent}; pass --allow-reference to replace it"
    return None


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True  # it exists, under another user
    return True


def remove_stale(out_dir: Path) -> list[Path]:
    """Removes hidden ``.NAME.tmp-PID``/``.NAME.old-PID`` folders of dead processes."""
    removed = []
    parent = out_dir.parent
    if not parent.is_dir():
        return removed
    for kind in ("tmp", "old"):
        for path in parent.glob(f".{out_dir.name}.{kind}-*"):
            pid = path.name.rpartition("-")[2]
            if pid.isdigit() and int(pid) != os.getpid() and not _pid_alive(int(pid)):
                if path.is_dir() and not path.is_symlink():
                    shutil.rmtree(path, ignore_errors=True)
                else:
                    path.unlink(missing_ok=True)
                removed.append(path)
    if removed:
        log.info("removed %d publishing folder(s) of killed runs beside %s", len(removed), out_dir)
    return removed


@contextmanager
def publishing_lock(dest: Path) -> Iterator[None]:
    """Holds an exclusive ``flock`` on ``.NAME.lock`` beside ``dest``; removes it after.

    The holder removes the file before it lets go, so a process that was waiting on it
    may have locked a removed file: it checks that the path is still the file it locked
    and otherwise starts over on the new one.
    """
    path = dest.parent / f".{dest.name}.lock"
    while True:
        try:
            fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o644)
        except OSError as exc:
            raise OutputError(
                f"{dest}: cannot make the lock file {path} ({exc.strerror})"
            ) from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX)
            mine = os.fstat(fd)
            try:
                now = os.stat(path, follow_symlinks=False)
            except FileNotFoundError:
                now = None
        except BaseException:
            os.close(fd)
            raise
        if now is not None and (now.st_dev, now.st_ino) == (mine.st_dev, mine.st_ino):
            break
        os.close(fd)
    try:
        yield
    finally:
        with suppress(OSError):
            os.unlink(path)
        os.close(fd)


def swap_into_place(tmp_dir: Path, dest: Path) -> None:
    """Renames the finished ``tmp_dir`` to ``dest``, removing the previous run there.

    Under :func:`publishing_lock`: ``dest`` is checked again (:func:`why_not_replaceable`),
    moved aside to ``.NAME.old-PID``, the new folder renamed in, and the old one removed
    once the lock is released. A folder that vanishes or appears between the two renames
    (a writer that takes no lock) is looked at again rather than failing.

    Raises:
        OutputError: ``dest`` is no longer the tool's to replace; the run stays in ``tmp_dir``.
    """
    old = dest.parent / f".{dest.name}.old-{os.getpid()}"
    shutil.rmtree(old, ignore_errors=True)  # ours (by its PID), if an earlier removal failed
    with publishing_lock(dest):
        for attempt in range(5):
            problem = why_not_replaceable(dest)
            if problem:
                raise OutputError(f"{dest}: {problem}; the run is kept in {tmp_dir}")
            with suppress(FileNotFoundError):
                os.replace(dest, old)
            try:
                os.replace(tmp_dir, dest)
                break
            except OSError as exc:
                if exc.errno not in (errno.ENOTEMPTY, errno.EEXIST) or attempt == 4:
                    with suppress(OSError):  # the previous run back in its place
                        os.rename(old, dest)
                    raise
                shutil.rmtree(old, ignore_errors=True)  # a run published meanwhile replaced it
    shutil.rmtree(old, ignore_errors=True)
