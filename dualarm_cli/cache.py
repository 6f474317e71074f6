"""Results of finished trials and simulations, stored under a key of what produced them.

Implements issue 6 item 5 ("resumable, loss-free runs"). A unit of work (one optimizer
trial, one closed-loop simulation) is keyed by the SHA-256 of the canonical JSON of

* the stage it belongs to (``optimize.trial``, ``control.run``),
* the resolved config the work reads (pydantic models dumped in JSON mode; arrays by
  dtype, shape and the digest of their bytes),
* its seed (an ``int`` or a ``numpy.random.SeedSequence``: entropy and spawn key),
* the package version and a digest of the source and model files of the parts of the
  package that compute it (each stage lists them beside its key), so an edited
  algorithm never reuses results of the old one, while an edit elsewhere keeps them.

What decides *where* or *how* the work runs (jobs, scheduler, output folder, labels)
is not part of the key. Entries are pickles written through a temporary file and
``os.replace`` (a reader sees the old entry, the new one, or none, never half of one)
and hold their own key, checked on reading. An unreadable or mismatched entry is
logged, deleted and recomputed.

The folder is ``$DUALARM_CACHE`` when set, else ``results/.cache`` under the working
folder; ``DUALARM_CACHE=off`` (or ``--no-cache``) disables it. The cache holds pickles
written by this tool: point it only at folders you own.
"""

from __future__ import annotations

import ast
import hashlib
import importlib.util
import json
import logging
import os
import pickle
import threading
from functools import lru_cache
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from pydantic import BaseModel

import dualarm_cli

log = logging.getLogger(__name__)

CACHE_ENV = "DUALARM_CACHE"
DEFAULT_DIR = Path("results/.cache")
OFF_VALUES = frozenset({"off", "none", "no", "false", "0", "disable", "disabled"})
#: Files whose content is part of every key (the algorithms and the robot model).
SOURCE_PATTERNS = ("*.py", "*.xml")


class CacheKey(NamedTuple):
    """Address of one entry: the stage's name (a sub-folder) and the hex digest."""

    stage: str
    digest: str


def _encode(obj: Any) -> Any:
    """JSON form of the values configs and tasks hold (used by :func:`canonical_json`)."""
    if isinstance(obj, BaseModel):
        return obj.model_dump(mode="json")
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


@lru_cache(maxsize=16)
def source_fingerprint(parts: tuple[str, ...] = ("",)) -> str:
    """SHA-256 over the code of some parts of the package (and of plug-in modules).

    Args:
        parts: Each either a sub-folder or file relative to the package (``"optimize"``,
            ``"config/optimize.py"``; ``""`` is the whole package), or a module name
            (``"dualarm_cli.pipeline.control"``, ``"mypkg.controllers"``): the module's
            file and, for a module of the package, every package module it imports,
            transitively (:func:`module_files`), plus the package's ``*.xml`` models.
    """
    root = Path(dualarm_cli.__file__).resolve().parent
    files: dict[str, Path] = {}
    for part in parts:
        base = root / part
        if base.is_file():
            files[str(base.relative_to(root))] = base
        elif base.is_dir():
            for p in (p for pattern in SOURCE_PATTERNS for p in base.rglob(pattern)):
                files[str(p.relative_to(root))] = p
        else:
            files.update(module_files(part))
            files.update({str(p.relative_to(root)): p for p in root.rglob("*.xml")})
    digest = hashlib.sha256()
    for name in sorted(files):
        digest.update(name.encode())
        digest.update(b"\0")
        digest.update(files[name].read_bytes())
        digest.update(b"\0")
    return digest.hexdigest()


def module_files(name: str) -> dict[str, Path]:
    """The file of module ``name`` and of every ``dualarm_cli`` module it imports, followed
    recursively (absolute and relative imports, at any depth of the code: an import inside
    a function is code the module may run), keyed by module name.

    Raises:
        ValueError: ``name`` is not an importable module with a source file.
    """
    found: dict[str, Path] = {}
    todo = [name]
    while todo:
        mod = todo.pop()
        if mod in found:
            continue
        try:
            spec = importlib.util.find_spec(mod)
        except (ImportError, ValueError):  # ``from module import function``: not a module
            spec = None
        if spec is None or not spec.origin or not spec.origin.endswith(".py"):
            if mod == name:
                raise ValueError(f"cache source {name!r}: no such module with a .py file")
            continue  # a name imported from a package that is not a module (a function)
        found[mod] = Path(spec.origin)
        package = mod if spec.submodule_search_locations else mod.rpartition(".")[0]
        for parent in _parents(mod):
            todo.append(parent)
        for target in _imports(Path(spec.origin), package):
            if target.split(".")[0] == "dualarm_cli":
                todo.append(target)
    return found


def _parents(mod: str) -> list[str]:
    parts = mod.split(".")
    return [".".join(parts[:i]) for i in range(1, len(parts))]


def _imports(path: Path, package: str) -> list[str]:
    """Module names a source file imports (``from a import b`` gives ``a`` and ``a.b``)."""
    out = []
    for node in ast.walk(ast.parse(path.read_bytes(), str(path))):
        if isinstance(node, ast.Import):
            out.extend(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            out.append(module)
            out.extend(f"{module}.{alias.name}" for alias in node.names)
    return out


def file_digest(path: Path) -> str:
    """SHA-256 of a file's bytes (e.g. a model file the work reads)."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def make_key(stage: str, task: Any, seed: Any, sources: tuple[str, ...] = ("",)) -> CacheKey:
    """Key of one unit of work.

    Args:
        stage: Kind of work, e.g. ``optimize.trial``; also the entry's sub-folder.
        task: Everything the work reads (models, arrays, numbers, mappings of them).
        seed: Its random seed (``int``, ``SeedSequence`` or ``None``).
        sources: The parts of the package whose code computes it, as folders or module
            names (:func:`source_fingerprint`); default the whole package.

    Returns:
        The stage and the hex SHA-256 of the canonical JSON of all of it.
    """
    payload = {
        "stage": stage,
        "task": task,
        "seed": seed,
        "version": dualarm_cli.__version__,
        "source": source_fingerprint(tuple(sources)),
    }
    return CacheKey(stage, hashlib.sha256(canonical_json(payload).encode()).hexdigest())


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
        return cls(Path(value) if value else DEFAULT_DIR)

    @property
    def enabled(self) -> bool:
        return self.root is not None

    def path(self, key: CacheKey) -> Path:
        """File of an entry: ``<root>/<stage>/<digest>.pkl``."""
        if self.root is None:
            raise ValueError("a disabled cache has no paths")
        return self.root / key.stage / f"{key.digest}.pkl"

    def load(self, key: CacheKey, kind: type | tuple[type, ...] = object) -> Any | None:
        """The stored value, or ``None`` on a miss (absent, unreadable, wrong key or type)."""
        if self.root is None:
            return None
        path = self.path(key)
        try:
            blob = path.read_bytes()
        except FileNotFoundError:
            self._count(miss=True)
            return None
        except OSError as exc:
            log.warning("cannot read cache entry %s (%s); recomputing", path, exc)
            self._count(miss=True)
            return None
        try:
            entry = pickle.loads(blob)
            ok = isinstance(entry, dict) and entry.get("key") == key.digest
            value = entry["value"] if ok else None
        except Exception:  # any corruption of the pickle stream is a miss
            ok, value = False, None
        if not ok or not isinstance(value, kind):
            log.warning("ignoring corrupt cache entry %s; recomputing", path)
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
            path.parent.mkdir(parents=True, exist_ok=True)
            with open(tmp, "wb") as fh:
                pickle.dump({"key": key.digest, "value": value}, fh, protocol=5)
                fh.flush()
                os.fsync(fh.fileno())
            os.replace(tmp, path)
        except OSError as exc:
            log.warning("cannot write cache entry %s (%s)", path, exc)
            tmp.unlink(missing_ok=True)
            return
        with self._lock:
            self.stores += 1

    def entries(self, stage: str) -> list[Path]:
        """Finished entries of one stage (temporary files excluded), sorted."""
        if self.root is None or not (self.root / stage).is_dir():
            return []
        return sorted((self.root / stage).glob("[!.]*.pkl"))

    def _count(self, hit: bool = False, miss: bool = False) -> None:
        with self._lock:
            self.hits += hit
            self.misses += miss
