"""How a run that stopped early is named in tables and figures.

A run the runner stopped (:class:`~dualarm_cli.sim.runner.BlowUpError`: the error left the
barrier of eq (16), a joint passed its limit, the state went non-finite) has a maximum
error measured only up to the stop; printed bare, a barrier exit reads as "1 rad" and a
joint-limit stop as "1.399 rad". :func:`outcome` names the stop — reason, time, joint — and
:func:`label_stopped` writes it into a display table in place of the bare numbers.
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np
import pandas as pd

#: Runner failure kinds in words.
REASONS = {
    "barrier": "barrier exit",
    "joint_limit": "joint limit",
    "nan": "non-finite state",
    "unstable": "unstable simulation",
}


def outcome(kind: str, time_s: float, joint: int | str | None = None) -> str:
    """``"ok"`` for a run that finished, else e.g. ``"barrier exit at t = 1.523 s (joint 2)"``.

    Args:
        kind: The runner's failure kind (``""`` when the run completed).
        time_s: When it stopped [s]. joint: Which joint (1-based number or a name), if known.
    """
    if not kind:
        return "ok"
    where = f" ({joint})" if isinstance(joint, str) else f" (joint {joint})" if joint else ""
    return f"{REASONS.get(kind, kind)} at t = {time_s:.3f} s{where}"


def label_stopped(df: pd.DataFrame, columns: Iterable[str], fmt: str = ".4g") -> pd.DataFrame:
    """A copy of ``df`` for reading: in rows whose ``outcome`` is not ``ok``, each of
    ``columns`` reads ``"<value> (until stop)"`` instead of the number; the row's own
    ``outcome`` cell says where and why it stopped (once, so the value columns stay as
    narrow as their numbers)."""
    out = df.copy().astype(object)
    stopped = (df["outcome"] != "ok").to_numpy()
    for col in columns:
        if col not in df:
            continue
        out[col] = [
            f"{v:{fmt}} (until stop)"
            if s and isinstance(v, float | np.floating)
            else (f"{v:{fmt}}" if isinstance(v, float | np.floating) else v)
            for v, s in zip(df[col], stopped, strict=True)
        ]
    return out
