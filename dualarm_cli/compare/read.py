"""The tables ``dualarm compare`` reads: found under a folder, read within limits, keyed.

A results folder may hold anything (a FIFO or a symlink to ``/dev/zero`` named ``*.csv``,
a sparse file of a gigabyte, a header of a million columns): a file is opened without
blocking, checked to be a regular file of at most :data:`MAX_TABLE_BYTES` with at most
:data:`MAX_COLUMNS` columns (counted from its first line, read with a bound) before it is
parsed, and parsed up to :data:`MAX_ROWS` rows. Whatever is wrong is one line
(:class:`TableReadError`), so a compare of any two folders ends in seconds.

Rows are identified by key columns: a table rule's ``key``, or one inferred from the
reference table (:func:`infer_key`).
"""

from __future__ import annotations

import csv
import io
import os
import stat
from pathlib import Path

import numpy as np
import pandas as pd

from dualarm_cli.errors import DualarmError

MAX_TABLE_BYTES = 64 << 20
MAX_COLUMNS = 10_000
MAX_ROWS = 2_000_000
#: The first line (the header) is looked for in this many bytes.
MAX_HEADER_BYTES = 1 << 20
#: Directory entries walked under one folder: a deeper tree is not a results folder.
MAX_ENTRIES = 200_000
#: Folders of a results folder that hold no stage's tables.
NOT_STAGES = frozenset({"reference", "bench", "ci", "ci-emulated"})
#: Column names that identify a row (a key) rather than measure something.
KEY_NAMES = frozenset(
    {
        "run",
        "test",
        "trial",
        "arm",
        "case",
        "quantity",
        "generation",
        "scheme",
        "reading",
        "point",
        "joint",
        "claim",
        "interval",
        "method",
        "loop",
    }
)


class TableReadError(Exception):
    """A table that cannot be compared: not a regular file, too large, or unparsable."""


def find_tables(root: Path) -> dict[str, Path]:
    """The stage tables under ``root`` by relative path (POSIX), sorted.

    Hidden folders and files, ``timings.csv`` and the top-level folders
    :data:`NOT_STAGES` are skipped; symlinked folders are not followed (a link loop or a
    link to ``/`` is not walked).

    Raises:
        DualarmError: More than :data:`MAX_ENTRIES` entries under ``root``.
    """
    out: dict[str, Path] = {}
    seen = 0
    for here, dirs, files in os.walk(root, followlinks=False):
        seen += len(dirs) + len(files)
        if seen > MAX_ENTRIES:
            raise DualarmError(f"{root}: more than {MAX_ENTRIES} entries; not a results folder")
        rel_dir = Path(here).relative_to(root)
        dirs[:] = sorted(
            d
            for d in dirs
            if not d.startswith(".") and not (rel_dir == Path(".") and d in NOT_STAGES)
        )
        for name in files:
            if name.endswith(".csv") and not name.startswith(".") and name != "timings.csv":
                out[(rel_dir / name).as_posix()] = Path(here) / name
    return dict(sorted(out.items()))


def _kind(mode: int) -> str:
    for test, name in (
        (stat.S_ISDIR, "a folder"),
        (stat.S_ISFIFO, "a FIFO"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def _check(st: os.stat_result) -> None:
    if not stat.S_ISREG(st.st_mode):
        raise TableReadError(f"is {_kind(st.st_mode)}, not a regular file")
    if st.st_size > MAX_TABLE_BYTES:
        raise TableReadError(
            f"is {st.st_size} bytes; at most {MAX_TABLE_BYTES >> 20} MiB are compared"
        )


def _count_columns(data: bytes) -> int:
    """Fields of the first line, which must end within :data:`MAX_HEADER_BYTES`."""
    head = data[:MAX_HEADER_BYTES]
    end = head.find(b"\n")
    line = head if end < 0 else head[:end]
    if line.count(b",") + 1 > MAX_COLUMNS:  # an upper bound: quoted commas count too
        fields = next(csv.reader([line.decode("utf-8", "replace")]), [])
        if len(fields) > MAX_COLUMNS:
            raise TableReadError(f"has more than {MAX_COLUMNS} columns")
    if end < 0 and len(data) > MAX_HEADER_BYTES:
        raise TableReadError(f"its first line is longer than {MAX_HEADER_BYTES >> 20} MiB")
    return line.count(b",") + 1


def read_table(path: Path) -> pd.DataFrame:
    """One CSV table, read within the module's limits (an empty file: no columns).

    Raises:
        TableReadError: The file is not a regular file, too large or not a CSV table.
    """
    try:
        _check(os.stat(path))  # before opening: opening some devices has effects
        # O_NONBLOCK: a FIFO swapped in after the stat opens at once instead of waiting
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0))
        with os.fdopen(fd, "rb") as f:
            _check(os.fstat(f.fileno()))
            data = f.read(MAX_TABLE_BYTES + 1)
    except OSError as exc:
        raise TableReadError(f"cannot be read: {exc.strerror or exc}") from None
    if len(data) > MAX_TABLE_BYTES:
        raise TableReadError(f"grew past {MAX_TABLE_BYTES >> 20} MiB while read")
    if not data.strip():
        return pd.DataFrame()
    _count_columns(data)
    try:
        df = pd.read_csv(io.BytesIO(data), nrows=MAX_ROWS + 1, low_memory=False)
    except pd.errors.EmptyDataError:  # a ValueError too: caught first
        return pd.DataFrame()
    except (pd.errors.ParserError, ValueError) as exc:  # UnicodeDecodeError among them
        raise TableReadError(f"is not a CSV table: {str(exc).splitlines()[0][:120]}") from None
    if len(df) > MAX_ROWS:
        raise TableReadError(f"has more than {MAX_ROWS} rows")
    return df


def _is_float(s: pd.Series) -> bool:
    return pd.api.types.is_float_dtype(s)


def _unique_key(df: pd.DataFrame, key: list[str]) -> bool:
    return bool(key) and not df.duplicated(subset=key).any()


def is_key_name(column: str) -> bool:
    """``run``, ``test``, …, also as the last part of a dotted name (``optimizer.scheme``)."""
    return str(column).lower().rsplit(".", 1)[-1] in KEY_NAMES


def infer_key(df: pd.DataFrame) -> tuple[str, ...]:
    """Columns that identify a row of ``df`` (a reference table), or ``()``: by position.

    The leading columns that are not floats (text, integers, booleans) are the candidates;
    of them, those named like keys (:data:`KEY_NAMES`) when they identify every row, else
    all of them when they do, else the key-named columns anywhere in the table when they
    do. A time series (only floats and an index) has none: its rows match by position.
    """
    lead: list[str] = []
    for c in df.columns:
        if _is_float(df[c]):
            break
        lead.append(c)
    named = [c for c in lead if is_key_name(c)]
    anywhere = [c for c in df.columns if is_key_name(c)]
    for key in (named, lead, anywhere):
        if _unique_key(df, key):
            return tuple(key)
    return ()


def fmt(v: object) -> str:
    """A cell as the compare table prints it (floats to 10 significant digits)."""
    if isinstance(v, float | np.floating):
        return f"{float(v):.10g}"
    return "" if v is None else str(v)


def _key_text(v: object) -> str:
    """A key cell in full: floats that differ in the 11th digit are other keys, and 1.0
    (an integer column that holds a NaN elsewhere is read as floats) is the key 1."""
    if isinstance(v, float | np.floating):
        return str(int(v)) if float(v).is_integer() else repr(float(v))
    return fmt(v)


def row_labels(df: pd.DataFrame, key: tuple[str, ...]) -> list[str]:
    """``run=pd, arm=left`` per row (by key), or ``row 3 (run=pd)`` (by position)."""
    if key:
        cols = [df[k].map(_key_text) for k in key]
        return [
            ", ".join(f"{k}={v}" for k, v in zip(key, vals, strict=True))
            for vals in zip(*cols, strict=True)
        ]
    labels = [f"row {i + 1}" for i in range(len(df))]
    text = next((c for c in df.columns if not pd.api.types.is_numeric_dtype(df[c])), None)
    if text is None:
        return labels
    return [f"{lab} ({text}={v})" for lab, v in zip(labels, df[text].astype(str), strict=True)]
