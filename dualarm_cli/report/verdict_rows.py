"""One verdict row and the readers of a results folder every verdict module shares.

A :class:`Verdict` is one claim of the paper (or beyond it) checked against a results
folder; :mod:`dualarm_cli.report.verdicts` and :mod:`dualarm_cli.report.peer_verdicts`
build them from the stages' tables and summaries read here.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, NamedTuple

import pandas as pd

MISSING = "—"


class Verdict(NamedTuple):
    """One claim: what the paper says, what we got, whether it holds, where it is explained."""

    claim: str
    paper: str
    ours: str
    holds: str
    docs: str


def _fmt(x: Any, digits: int = 4) -> str:
    if x is None or (isinstance(x, float) and x != x):
        return MISSING
    return f"{x:.{digits}g}" if isinstance(x, float | int) else str(x)


def _json(path: Path) -> dict[str, Any] | None:
    """A result's JSON object, ``None`` when absent; one error naming a file that is not
    UTF-8 JSON (a damaged file must not read as a stage that was not run)."""
    from dualarm_cli.errors import DualarmError

    if not path.is_file():
        return None
    try:
        doc = json.loads(path.read_bytes().decode("utf-8"))
    except (OSError, ValueError, RecursionError) as exc:
        raise DualarmError(
            f"{path}: not a valid UTF-8 JSON result ({type(exc).__name__}); re-run its stage"
        ) from None
    return doc if isinstance(doc, dict) else None


def _csv(path: Path) -> pd.DataFrame | None:
    try:
        return pd.read_csv(path)
    except (OSError, ValueError, pd.errors.ParserError):
        return None
