"""Results as data files that cannot run code when read: JSON for structure, ``.npz`` arrays.

A value — nested NamedTuples and frozen dataclasses of the package's result types, lists,
tuples, string-keyed dicts, numbers, strings, ``None`` and NumPy arrays of numeric or
boolean dtype — is written as one uncompressed ``.npz`` file: each array under its own
name, and the structure as UTF-8 JSON in the array ``__meta__``. Reading uses
``numpy.load(allow_pickle=False)`` and rebuilds only

* plain JSON values and arrays, and
* NamedTuples and dataclasses *defined in this package* (``dualarm_cli.…``), named by
  module and class; a name outside the package, or one that is not such a type, is a
  :class:`DataFileError`.

So a crafted file can at most describe wrong data (the caller checks the type it expects
and the key stored inside), never execute anything. Fields annotated ``float``, ``int``,
``str`` or ``bool`` must hold a value of that kind (a number, not a string).

Every file carries a SHA-256 checksum of its structure and arrays (dtype, shape, bytes),
verified before anything is rebuilt: a file edited by hand or damaged on disk is refused.
What a file may make the reader allocate is bounded by :data:`MAX_BYTES`: members must be
stored uncompressed, and each array's header may not declare more bytes than it holds.
"""

from __future__ import annotations

import dataclasses
import hashlib
import importlib
import io
import json
import zipfile
from typing import Any

import numpy as np

FORMAT = "dualarm-data/2"
#: Largest file [bytes] read, and so the most its arrays may allocate (a cache entry of a
#: long simulation's logs is a few MB).
MAX_BYTES = 256 << 20
PACKAGE = "dualarm_cli."
ARRAY_KINDS = "biufc"  # bool, signed and unsigned integers, floats, complex


class DataFileError(ValueError):
    """The file is not a valid data file of this format (corrupt, foreign or crafted)."""


def dumps(value: Any) -> bytes:
    """The ``.npz`` bytes of ``value`` (see the module docstring for what it may hold)."""
    arrays: dict[str, np.ndarray] = {}
    tree = _encode(value, arrays)
    doc = {"format": FORMAT, "value": tree, "checksum": checksum(tree, arrays)}
    meta = json.dumps(doc, allow_nan=True).encode()
    buf = io.BytesIO()
    np.savez(buf, __meta__=np.frombuffer(meta, dtype=np.uint8), **arrays)
    return buf.getvalue()


def checksum(tree: Any, arrays: dict[str, np.ndarray]) -> str:
    """SHA-256 of the JSON structure and of every array's name, dtype, shape and bytes."""
    digest = hashlib.sha256(json.dumps(tree, sort_keys=True, allow_nan=True).encode())
    for name in sorted(arrays):
        data = np.ascontiguousarray(arrays[name])
        digest.update(f"\0{name}\0{data.dtype.str}\0{list(data.shape)}\0".encode())
        digest.update(data.tobytes())
    return digest.hexdigest()


_HEADER_READERS = {
    (1, 0): np.lib.format.read_array_header_1_0,
    (2, 0): np.lib.format.read_array_header_2_0,
}


def _check_members(blob: bytes, limit: int) -> None:
    """Refuses what could allocate more than ``limit`` bytes before numpy reads it."""
    if len(blob) > limit:
        raise DataFileError(f"is {len(blob)} bytes; at most {limit} are read")
    try:
        with zipfile.ZipFile(io.BytesIO(blob)) as zf:
            members = zf.infolist()
            if sum(m.file_size for m in members) > limit:
                raise DataFileError(f"its arrays hold more than {limit} bytes")
            for m in members:
                if m.compress_type != zipfile.ZIP_STORED:
                    raise DataFileError(f"member {m.filename!r} is compressed; expected stored")
                with zf.open(m) as fh:
                    version = np.lib.format.read_magic(fh)
                    read_header = _HEADER_READERS.get(version)
                    if read_header is None:
                        raise DataFileError(f"array {m.filename!r} has .npy version {version}")
                    shape, _, dtype = read_header(fh)
                    declared = int(np.prod(shape, dtype=object)) * dtype.itemsize
                    if declared > m.file_size:
                        raise DataFileError(
                            f"array {m.filename!r} declares {declared} bytes but holds "
                            f"{m.file_size}"
                        )
    except DataFileError:
        raise
    except Exception as exc:  # zip or header errors: all mean "not our file"
        raise DataFileError(f"not a readable .npz file ({type(exc).__name__})") from None


def loads(blob: bytes, limit: int = MAX_BYTES) -> Any:
    """Rebuilds a value written by :func:`dumps`; raises :class:`DataFileError` otherwise.

    Args:
        blob: The file's bytes.
        limit: Most bytes the file and its arrays may hold (default :data:`MAX_BYTES`).
    """
    _check_members(blob, limit)
    try:
        with np.load(io.BytesIO(blob), allow_pickle=False) as npz:
            arrays = {name: npz[name] for name in npz.files}
    except Exception as exc:  # zip, header or dtype errors: all mean "not our file"
        raise DataFileError(f"not a readable .npz file ({type(exc).__name__})") from None
    meta = arrays.pop("__meta__", None)
    if meta is None or meta.dtype != np.uint8:
        raise DataFileError("no __meta__ record")
    try:
        doc = json.loads(meta.tobytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError):
        raise DataFileError("__meta__ is not JSON") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise DataFileError(
            f"unknown format {doc.get('format') if isinstance(doc, dict) else doc!r}"
        )
    try:
        if doc.get("checksum") != checksum(doc.get("value"), arrays):
            raise DataFileError("checksum mismatch: the file was edited or damaged")
        return _decode(doc.get("value"), arrays)
    except RecursionError:
        raise DataFileError("nested too deeply") from None


def _encode(obj: Any, arrays: dict[str, np.ndarray]) -> Any:
    if obj is None or isinstance(obj, bool | int | float | str):
        return obj
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        if obj.dtype.kind not in ARRAY_KINDS:
            raise TypeError(f"cannot store an array of dtype {obj.dtype}")
        name = f"a{len(arrays)}"
        arrays[name] = obj
        return {"__array__": name}
    if isinstance(obj, tuple) and hasattr(obj, "_fields"):
        fields = {f: _encode(getattr(obj, f), arrays) for f in obj._fields}
        return {"__type__": _qualname(type(obj)), "fields": fields}
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        fields = {
            f.name: _encode(getattr(obj, f.name), arrays) for f in dataclasses.fields(obj) if f.init
        }
        return {"__type__": _qualname(type(obj)), "fields": fields}
    if isinstance(obj, tuple):
        return {"__tuple__": [_encode(v, arrays) for v in obj]}
    if isinstance(obj, list):
        return [_encode(v, arrays) for v in obj]
    if isinstance(obj, dict):
        if not all(isinstance(k, str) for k in obj):
            raise TypeError("only string-keyed dicts can be stored")
        return {"__dict__": {k: _encode(v, arrays) for k, v in obj.items()}}
    raise TypeError(f"cannot store a value of type {type(obj).__name__}")


def _qualname(cls: type) -> str:
    if not cls.__module__.startswith(PACKAGE):
        raise TypeError(f"only the package's own result types can be stored, not {cls!r}")
    return f"{cls.__module__}:{cls.__qualname__}"


def _decode(node: Any, arrays: dict[str, np.ndarray]) -> Any:
    if node is None or isinstance(node, bool | int | float | str):
        return node
    if isinstance(node, list):
        return [_decode(v, arrays) for v in node]
    if not isinstance(node, dict) or len(node) not in (1, 2):
        raise DataFileError("malformed record")
    if "__array__" in node:
        name = node["__array__"]
        if not isinstance(name, str) or name not in arrays:
            raise DataFileError(f"missing array {name!r}")
        return arrays[name]
    if "__tuple__" in node:
        return tuple(_decode(v, arrays) for v in _list(node["__tuple__"]))
    if "__dict__" in node:
        body = node["__dict__"]
        if not isinstance(body, dict):
            raise DataFileError("malformed dict")
        return {k: _decode(v, arrays) for k, v in body.items()}
    if "__type__" in node:
        cls = _result_type(node["__type__"])
        body = node.get("fields")
        if not isinstance(body, dict):
            raise DataFileError("malformed fields")
        values = {k: _decode(v, arrays) for k, v in body.items()}
        _check_kinds(cls, values)
        try:
            return cls(**values)
        except (TypeError, ValueError) as exc:
            raise DataFileError(f"fields do not fit {cls.__name__}: {exc}") from None
    raise DataFileError("malformed record")


#: Annotation (as written under ``from __future__ import annotations``) → allowed kinds.
#: An array is let through where a number is annotated: some results keep a 0-d or
#: one-element array there.
_KINDS: dict[str, tuple[type, ...]] = {
    "float": (int, float, np.ndarray),
    "int": (int, np.ndarray),
    "str": (str,),
    "bool": (bool, np.ndarray),
}


def _check_kinds(cls: type, values: dict[str, Any]) -> None:
    """Each field annotated with a plain kind holds a value of that kind (no str for float)."""
    hints = getattr(cls, "__annotations__", {})
    for name, value in values.items():
        hint = getattr(hints.get(name), "__forward_arg__", hints.get(name))  # NamedTuple refs
        kinds = _KINDS.get(hint) if isinstance(hint, str) else None
        if kinds is None:
            continue
        # bool is an int to Python, but a flag stored where a number belongs is not a number
        number_as_bool = isinstance(value, bool) and bool not in kinds
        if not isinstance(value, kinds) or number_as_bool:
            raise DataFileError(
                f"field {cls.__name__}.{name} holds a {type(value).__name__}; expected {hint}"
            )


def _list(value: Any) -> list:
    if not isinstance(value, list):
        raise DataFileError("malformed tuple")
    return value


def _result_type(name: Any) -> type:
    """A NamedTuple or dataclass of this package, named ``module:QualName``; nothing else."""
    if not isinstance(name, str) or ":" not in name:
        raise DataFileError("malformed type name")
    module_name, _, qual = name.partition(":")
    if not module_name.startswith(PACKAGE) or not all(
        part.isidentifier() for part in (*module_name.split("."), *qual.split("."))
    ):
        raise DataFileError(f"type {name!r} is not one of the package's result types")
    try:
        obj: Any = importlib.import_module(module_name)
        for part in qual.split("."):
            obj = getattr(obj, part)
    except (ImportError, AttributeError):
        raise DataFileError(f"unknown type {name!r}") from None
    is_namedtuple = isinstance(obj, type) and issubclass(obj, tuple) and hasattr(obj, "_fields")
    is_dataclass = isinstance(obj, type) and dataclasses.is_dataclass(obj)
    if not (is_namedtuple or is_dataclass):
        raise DataFileError(f"{name!r} is not a result type")
    return obj
