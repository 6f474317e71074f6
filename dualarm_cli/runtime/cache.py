"""Results of finished trials and simulations, stored under a key of what produced them.

A unit of work (one optimizer
trial, one closed-loop simulation) is keyed by the SHA-256 of the canonical JSON of

* the stage it belongs to (``optimize.trial``, ``control.run``),
* the resolved config the work reads (pydantic models dumped in JSON mode; arrays by
  dtype, shape and the digest of their bytes),
* its seed (an ``int`` or a ``numpy.random.SeedSequence``: entropy and spawn key),
* the package version and a digest of the source files of the modules that compute it,
  found by following their imports (:func:`code_fingerprint`), and of the model files,
  so an edited algorithm never reuses results of the old one, while an edit elsewhere
  keeps them.

What decides *where* or *how* the work runs (jobs, scheduler, output folder, labels)
is not part of the key. Entries are data files (:mod:`dualarm_cli.runtime.datafile`: JSON
structure and ``.npz`` arrays, read with ``allow_pickle=False``), so an entry placed in
the folder by someone else can at worst be wrong data, never run code. They are written
through a temporary file and ``os.replace`` (a reader sees the old entry, the new one, or
none, never half of one) and hold their own key, checked on reading, under the data
file's checksum of content and key. Only a regular file of at most
:data:`datafile.MAX_BYTES` is read (a link, FIFO or device is refused before it is
read), and the caller may check the value against the task (shapes). An unreadable,
corrupt, tampered or mismatched entry is one warning and is recomputed (and deleted when
it can be).

The folder is ``$DUALARM_CACHE`` when set, else ``results/.cache`` under the working
folder; ``DUALARM_CACHE=off`` (or ``--no-cache``) disables it. A cache path that is a
file or cannot be written is one warning, and the run goes on without a cache.
"""

from __future__ import annotations

import ast
import contextlib
import dataclasses
import errno
import hashlib
import importlib.util
import json
import logging
import os
import stat
import threading
from collections.abc import Callable
from functools import lru_cache
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from dualarm_cli._version import __version__
from dualarm_cli.runtime import datafile

log = logging.getLogger(__name__)

CACHE_ENV = "DUALARM_CACHE"
DEFAULT_DIR = Path("results/.cache")
OFF_VALUES = frozenset({"off", "none", "no", "false", "0", "disable", "disabled"})
PACKAGE = "dualarm_cli"
#: The package folder (``dualarm_cli/``), whose sources and model files enter the key.
PACKAGE_DIR = Path(__file__).resolve().parents[1]
SUFFIX = ".npz"


def unusable(root: Path) -> str | None:
    """Why ``root`` cannot hold the cache (a file, under a file, not writable), or None."""
    probe = Path(root)
    while not probe.exists() and probe.parent != probe:
        probe = probe.parent
    if not probe.is_dir():
        return f"is not a folder ({probe} is a file)"
    if not os.access(probe, os.W_OK | os.X_OK):
        return f"is not writable ({probe})"
    return None


class CacheKey(NamedTuple):
    """Address of one entry: the stage's name (a sub-folder) and the hex digest."""

    stage: str
    digest: str


def _encode(obj: Any) -> Any:
    """JSON form of the values configs and tasks hold (used by :func:`canonical_json`)."""
    if hasattr(obj, "model_dump"):  # a pydantic model, without importing pydantic here
        return obj.model_dump(mode="json")
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return dataclasses.asdict(obj)
    if isinstance(obj, np.random.SeedSequence):
        return {"entropy": obj.entropy, "spawn_key": list(obj.spawn_key)}
    if isinstance(obj, np.ndarray):
        data = np.ascontiguousarray(obj)
        return {
            "ndarray": data.dtype.str,
            "shape": list(data.shape),
            "sha256": hashlib.sha256(data.tobytes()).hexdigest(),
        }
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    if isinstance(obj, set | frozenset):
        return sorted(obj)
    raise TypeError(f"cannot key a value of type {type(obj).__name__}")


def canonical_json(obj: Any) -> str:
    """One fixed text for equal values: sorted keys, no spaces, floats as ``repr``."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=_encode)


def module_files(modules: tuple[str, ...]) -> list[Path]:
    """Source files of ``modules`` and of every package module they import, transitively.

    The import graph is read from the sources (``ast``), not from ``sys.modules``, so it is
    the same in every process; a new module that the code imports enters the key without
    anyone listing it. Modules outside the package (a plugin's) contribute their own file
    only. The package's model files (``*.xml``) are always included: every stage loads one.

    Args:
        modules: Dotted module names, e.g. ``("dualarm_cli.stages.trials",)``.
    """
    root = PACKAGE_DIR
    files: set[Path] = set(root.rglob("*.xml"))
    seen: set[str] = set()
    todo = list(modules)
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        parent = name.rpartition(".")[0]
        if parent:
            todo.append(parent)  # importing a.b.c runs a/__init__ and a/b/__init__ first
        path = _module_file(name)
        if path is None:
            continue
        files.add(path)
        if name.split(".")[0] != PACKAGE:
            continue  # a plugin's own file, not its dependencies
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        todo.extend(_package_imports(path, package))
    return sorted(files)


def _module_file(name: str) -> Path | None:
    try:
        spec = importlib.util.find_spec(name)
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.origin or not spec.origin.endswith(".py"):
        return None
    return Path(spec.origin).resolve()


def _package_imports(path: Path, package: str) -> list[str]:
    """Names of the package modules imported by one source file (absolute and relative)."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    out: list[str] = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names if a.name.split(".")[0] == PACKAGE]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[: len(base) - node.level + 1]
                mod = ".".join([*base, node.module] if node.module else base)
            else:
                mod = node.module or ""
            if mod.split(".")[0] != PACKAGE:
                continue
            out.append(mod)
            out += [f"{mod}.{a.name}" for a in node.names]  # submodules imported by name
    return out


@lru_cache(maxsize=64)
def code_fingerprint(modules: tuple[str, ...]) -> str:
    """SHA-256 over the files of :func:`module_files` (paths relative to their roots)."""
    digest = hashlib.sha256()
    for path in module_files(modules):
        digest.update(path.name.encode())
        digest.update(b"\0")
        digest.update(path.read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes (e.g. a model file the work reads)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def make_key(stage: str, task: Any, seed: Any, code: tuple[str, ...] = (PACKAGE,)) -> CacheKey:
    """Key of one unit of work.

    Args:
        stage: Kind of work, e.g. ``optimize.trial``; also the entry's sub-folder.
        task: Everything the work reads (models, arrays, numbers, mappings of them).
        seed: Its random seed (``int``, ``SeedSequence`` or ``None``).
        code: The modules that compute it (:func:`code_fingerprint` follows their
            imports); default the package's ``__init__`` alone.

    Returns:
        The stage and the hex SHA-256 of the canonical JSON of all of it.
    """
    payload = {
        "stage": stage,
        "task": task,
        "seed": seed,
        "version": __version__,
        "source": code_fingerprint(tuple(code)),
    }
    return CacheKey(stage, hashlib.sha256(canonical_json(payload).encode()).hexdigest())


def read_entry(path: Path, limit: int = datafile.MAX_BYTES) -> bytes:
    """The bytes of a regular file of at most ``limit`` bytes, never following a link.

    Raises:
        FileNotFoundError: No entry.
        OSError: Unreadable, or a symbolic link (``ELOOP``).
        datafile.DataFileError: A FIFO, device or folder, or larger than ``limit``.
    """
    # O_NONBLOCK: opening a FIFO must not wait for a writer; O_NOFOLLOW: a link placed in
    # the cache (to /dev/zero, to a huge file) is not ours and is not followed
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
    except OSError as exc:
        if exc.errno == errno.ELOOP:
            raise datafile.DataFileError("a symbolic link, not an entry the tool wrote") from None
        raise
    with os.fdopen(fd, "rb") as fh:
        info = os.fstat(fh.fileno())
        if not stat.S_ISREG(info.st_mode):
            raise datafile.DataFileError("not a regular file")
        if info.st_size > limit:
            raise datafile.DataFileError(f"{info.st_size} bytes; at most {limit} are read")
        blob = fh.read(limit + 1)
    if len(blob) > limit:  # grew while read
        raise datafile.DataFileError(f"more than {limit} bytes; at most {limit} are read")
    return blob


@contextlib.contextmanager
def cache_beside(results: Path):
    """Inside the block the default cache is ``<results>/.cache`` (``reproduce --results``
    keeps its cache with its results); a set ``$DUALARM_CACHE`` still decides."""
    if os.environ.get(CACHE_ENV, "").strip():
        yield
        return
    os.environ[CACHE_ENV] = str(Path(results) / ".cache")
    try:
        yield
    finally:
        os.environ.pop(CACHE_ENV, None)


class ResultCache:
    """A folder of finished results; ``root=None`` is a disabled cache that stores nothing.

    Attributes:
        root: The folder, or ``None``.
        hits, misses, stores: Counts since creation (for logs and tests).
    """

    def __init__(self, root: Path | None) -> None:
        self.root = Path(root) if root is not None else None
        self.hits = self.misses = self.stores = 0
        self._lock = threading.Lock()

    @classmethod
    def from_env(cls, enabled: bool = True) -> ResultCache:
        """The cache the CLI uses: ``$DUALARM_CACHE``, else ``results/.cache``; or disabled."""
        value = os.environ.get(CACHE_ENV, "").strip()
        if not enabled or value.lower() in OFF_VALUES:
            return cls(None)
        root = Path(value) if value else DEFAULT_DIR
        problem = unusable(root)
        if problem:
            log.warning("result cache %s %s; running without a cache", root, problem)
            return cls(None)
        return cls(root)

    @property
    def enabled(self) -> bool:
        return self.root is not None

    def path(self, key: CacheKey) -> Path:
        """File of an entry: ``<root>/<stage>/<digest>.npz``."""
        if self.root is None:
            raise ValueError("a disabled cache has no paths")
        return self.root / key.stage / f"{key.digest}{SUFFIX}"

    def load(
        self,
        key: CacheKey,
        kind: type | tuple[type, ...] = object,
        check: Callable[[Any], str | None] | None = None,
    ) -> Any | None:
        """The stored value, or ``None`` on a miss (absent, unreadable, wrong key or type).

        Args:
            key: The entry's key.
            kind: The type the value must have.
            check: Why a value of that type does not fit the task (e.g. a wrong shape), or
                ``None`` when it does; a value it objects to is a miss.
        """
        if self.root is None:
            return None
        path = self.path(key)
        try:
            blob = read_entry(path)
        except FileNotFoundError:
            self._count(miss=True)
            return None
        except OSError as exc:
            log.warning("cannot read cache entry %s (%s); recomputing", path, exc)
            self._count(miss=True)
            return None
        except datafile.DataFileError as exc:
            blob, why = None, str(exc)
        else:
            why = ""
        value = None
        if blob is not None:
            try:
                entry = datafile.loads(blob)
                if not isinstance(entry, dict) or entry.get("key") != key.digest:
                    why = "it belongs to another key"
                else:
                    value = entry["value"]
                    if not isinstance(value, kind):
                        why = f"it holds a {type(value).__name__}"
                    elif check is not None:
                        why = check(value) or ""
            except datafile.DataFileError as exc:
                why = str(exc)
        if why:
            log.warning("ignoring corrupt cache entry %s (%s); recomputing", path, why)
            with contextlib.suppress(OSError):  # a read-only cache keeps it: recomputed each time
                path.unlink(missing_ok=True)
            self._count(miss=True)
            return None
        self._count(hit=True)
        return value

    def store(self, key: CacheKey, value: Any) -> None:
        """Writes an entry atomically (temporary file, fsync, ``os.replace``).

        A failure to write (full disk, read-only folder) is logged, not raised: the result
        itself is still returned to the run, only its reuse is lost.
        """
        if self.root is None:
            return
        path = self.path(key)
        tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}-{threading.get_ident()}")
        try:
            blob = datafile.dumps({"key": key.digest, "value": value})
        except TypeError as exc:
            log.warning("cannot cache a %s (%s)", type(value).__name__, exc)
            return
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(tmp, "wb") as fh:
                fh.write(blob)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except OSError as exc:
            log.warning("cannot write cache entry %s (%s)", path, exc)
            with contextlib.suppress(OSError):
                tmp.unlink(missing_ok=True)
            return
        with self._lock:
            self.stores += 1

    def entries(self, stage: str) -> list[Path]:
        """Finished entries of one stage (temporary files excluded), sorted."""
        if self.root is None or not (self.root / stage).is_dir():
            return []
        return sorted((self.root / stage).glob(f"[!.]*{SUFFIX}"))

    def _count(self, hit: bool = False, miss: bool = False) -> None:
        with self._lock:
            self.hits += hit
            self.misses += miss
