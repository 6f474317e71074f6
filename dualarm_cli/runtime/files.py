"""How outputs are written: Markdown and CSV tables, PNG and PDF figures, whole files.

:class:`~dualarm_cli.runtime.io.RunWriter` writes a run folder's files with these; a worker
process that draws a figure calls :func:`save_figure_files` through this module (a test may
replace ``dualarm_cli.runtime.files.save_figure_files``).
"""

from __future__ import annotations

import contextlib
import os
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml
from pydantic import BaseModel


def markdown_table(df: pd.DataFrame, floatfmt: str = ".6g") -> str:
    """``df`` as a Markdown table; a missing value (NaN, None) is an empty cell."""
    cells = df.astype(object).where(df.notna(), None)
    return cells.to_markdown(index=False, floatfmt=floatfmt, missingval="") + "\n"


#: How every table's floats are written (10 significant digits).
CSV_FLOAT_FORMAT = "%.10g"


def write_csv(path: Path, df: pd.DataFrame, float_format: str = CSV_FLOAT_FORMAT) -> None:
    """``df.to_csv(path, index=False, float_format=float_format)``, faster for all-float tables.

    The time series of the simulation stages are float columns only, thousands of rows;
    for them the rows are formatted directly, as pandas formats them: each value with
    ``float_format``, NaN as an empty field, names as the header (pandas' own writer for
    any other table, and for names that need quoting). The bytes are the same.
    """
    plain = all(isinstance(c, str) and not set(c) & set(',"\r\n') for c in df.columns)
    # one column: csv quotes a lone empty field (a NaN) as "", left to pandas
    if not plain or df.shape[1] < 2 or len(df) == 0 or any(t != np.float64 for t in df.dtypes):
        df.to_csv(path, index=False, float_format=float_format)
        return
    row = ",".join([float_format] * df.shape[1])
    lines = [",".join(df.columns)]
    values = df.to_numpy()
    if np.isnan(values).any():
        lines += [",".join("" if v != v else float_format % v for v in r) for r in values.tolist()]
    else:
        lines += [row % tuple(r) for r in values.tolist()]
    Path(path).write_text("\n".join(lines) + "\n", encoding="utf-8")


def save_figure_files(fig: Any, png: Path, pdf: Path) -> None:
    """Saves a matplotlib figure as PNG (130 dpi) and PDF, cropped to its content, and
    closes it; the PDF has no creation date, so the same data gives byte-identical files."""
    import matplotlib.pyplot as plt

    fig.savefig(png, dpi=130, bbox_inches="tight")
    fig.savefig(pdf, bbox_inches="tight", metadata={"CreationDate": None})
    plt.close(fig)


def replace_between_markers(path: Path, begin: str, end: str, body: str) -> bool:
    """Rewrites the text between two marker lines of a file (e.g. a README's generated
    table), atomically; False when the file or either marker is missing."""
    path = Path(path)
    if not path.is_file():
        return False
    text = path.read_text(encoding="utf-8")
    if begin not in text or end not in text:
        return False
    head, _, rest = text.partition(begin)
    _, _, tail = rest.partition(end)
    new = f"{head}{begin}\n{body}{end}{tail}"
    if new != text:
        atomic_write_text(path, new)
    return True


def atomic_write_text(path: Path, text: str) -> None:
    """Writes ``text`` (UTF-8) to ``path`` through a temporary file in the same folder.

    Only a file is replaced: a folder or a symbolic link at ``path`` (which the rename
    would fail on, or replace a link the user made) is a :class:`DualarmError` naming it,
    and so is a failure to write; the temporary file never stays behind.
    """
    from dualarm_cli.errors import DualarmError

    if path.is_symlink() or (path.exists() and not path.is_file()):
        kind = "a symbolic link" if path.is_symlink() else "not a regular file"
        raise DualarmError(f"{path}: is {kind}; remove it or write elsewhere")
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)
    except OSError as exc:
        with contextlib.suppress(OSError):
            tmp.unlink(missing_ok=True)
        raise DualarmError(f"{path}: cannot write ({exc.strerror or exc})") from None


def dump_resolved(cfg: BaseModel) -> str:
    """The fully resolved config as YAML (tuples written as lists)."""
    return yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False)
