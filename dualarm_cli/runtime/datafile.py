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
and the key stored inside), never execute anything.
"""

from __future__ import annotations

import dataclasses
import importlib
import io
import json
from typing import Any

import numpy as np

FORMAT = "dualarm-data/1"
PACKAGE = "dualarm_cli."
ARRAY_KINDS = "biufc"  # bool, signed and unsigned integers, floats, complex


class DataFileError(ValueError):
    """The file is not a valid data file of this format (corrupt, foreign or crafted)."""


def dumps(value: Any) -> bytes:
    """The ``.npz`` bytes of ``value`` (see the module docstring for what it may hold)."""
    arrays: dict[str, np.ndarray] = {}
    tree = _encode(value, arrays)
    meta = json.dumps({"format": FORMAT, "value": tree}, allow_nan=True).encode()
    buf = io.BytesIO()
    np.savez(buf, __meta__=np.frombuffer(meta, dtype=np.uint8), **arrays)
    return buf.getvalue()


def loads(blob: bytes) -> Any:
    """Rebuilds a value written by :func:`dumps`; raises :class:`DataFileError` otherwise."""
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
        try:
            return cls(**values)
        except (TypeError, ValueError) as exc:
            raise DataFileError(f"fields do not fit {cls.__name__}: {exc}") from None
    raise DataFileError("malformed record")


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
