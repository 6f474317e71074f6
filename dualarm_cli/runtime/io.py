"""Run folders: atomic writes, tables as CSV and Markdown, figures as PNG and PDF, manifests.

A run writes into a hidden temporary folder beside its destination and renames it into
place only when it finishes, so a destination is either the previous complete run or the
new complete run, never a mixture. A run that fails with a
:class:`~dualarm_cli.errors.SimulationError` is published beside it, as ``<out>.failed``
(replacing an older failed run), marked ``"status": "failed"`` in its manifest: the log
recorded up to the failure survives and the previous good results stay untouched.

The output folder is checked before any work (:func:`~dualarm_cli.runtime.outdir.check_output_dir`,
in :mod:`dualarm_cli.runtime.outdir`): a run replaces only a folder that is absent, empty or a
previous run (its ``manifest.json`` has ``stage`` and ``status``), and never the root, the
home or working folder or a folder above them, a folder holding the experiment file being
run, the result cache, or a reference (unless ``--allow-reference``); a path that is a
file, lies under a file, cannot be written or has too long a name is refused at once.
Symbolic links are resolved first (a run publishes into a link's target), and a user's
file is never renamed or moved. The swap holds a lock beside the folder, so two processes
publishing the same folder take turns. Hidden publishing folders left by runs that were
killed (their process no longer exists) are removed by the next run into the same folder.

Re-running with the same config and seed changes nothing but the timing files: wall
times and real-time factors (:data:`TIMING_KEYS`) are taken out of every table and JSON
file as they are written and collected in ``timings.csv`` / ``timings.json``; figures are
written without creation dates; the manifest's git revision ignores changes under
``results/``.
"""

from __future__ import annotations

import contextvars
import datetime
import json
import logging
import os
import platform
import shutil
import subprocess
import sys
import time
from collections.abc import Iterator
from contextlib import contextmanager
from importlib import metadata
from pathlib import Path
from typing import Any

import pandas as pd
from pydantic import BaseModel

from dualarm_cli.errors import SimulationError
from dualarm_cli.runtime.environment import machine_facts
from dualarm_cli.runtime.files import (
    CSV_FLOAT_FORMAT,
    dump_resolved,
    markdown_table,
    save_figure_files,
    write_csv,
)
from dualarm_cli.runtime.outdir import (
    FAILED_SUFFIX,
    check_output_dir,
    remove_stale,
    swap_into_place,
    usable_path,
)

log = logging.getLogger(__name__)

PACKAGES = ("numpy", "scipy", "pin", "mujoco", "pydantic", "pandas", "matplotlib", "typer")

#: What the current command was asked to run (set by the CLI around a stage; see
#: :func:`invocation`): the experiment file, the ``--set`` overrides, the profile.
_INVOCATION: contextvars.ContextVar[dict[str, Any] | None] = contextvars.ContextVar(
    "dualarm_invocation", default=None
)


_PUBLISHED: contextvars.ContextVar[list[str] | None] = contextvars.ContextVar(
    "dualarm_published", default=None
)


@contextmanager
def invocation(experiment: Path | str, overrides: list[str], profile: str | None = None):
    """Records, for the runs published inside, which experiment and overrides made them.

    Yields:
        The list of folders published inside (filled as runs publish).
    """
    published: list[str] = []
    token = _INVOCATION.set(
        {"experiment": _display(Path(experiment)), "overrides": list(overrides), "profile": profile}
    )
    token_p = _PUBLISHED.set(published)
    try:
        yield published
    finally:
        _INVOCATION.reset(token)
        _PUBLISHED.reset(token_p)


def _display(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


#: Columns and JSON keys that are measurements of this machine, not results of the run.
TIMING_KEYS = frozenset({"time_s", "wall_time_s", "real_time_factor", "median_time_s"})
TIMINGS_TABLE, TIMINGS_JSON = "timings.csv", "timings.json"


def csv_frame(df: pd.DataFrame) -> pd.DataFrame:
    """A table as its CSV holds it: without the timing columns (:data:`TIMING_KEYS`), which
    :meth:`RunWriter.write_table` moves to ``timings.csv`` so that the tables are
    byte-identical from run to run (a result's ``tables()`` returns these frames)."""
    timed = [c for c in df.columns if c in TIMING_KEYS]
    return df.drop(columns=timed) if timed else df


def csv_frames(frames: dict[str, pd.DataFrame]) -> dict[str, pd.DataFrame]:
    """:func:`csv_frame` of every table of a stage, by file name."""
    return {name: csv_frame(df) for name, df in frames.items()}


def split_timings(obj: Any) -> tuple[Any, Any]:
    """(``obj`` without its :data:`TIMING_KEYS`, the removed part with the same nesting)."""
    if not isinstance(obj, dict):
        return obj, None
    clean, timed = {}, {}
    for k, v in obj.items():
        if k in TIMING_KEYS:
            timed[k] = v
            continue
        c, t = split_timings(v)
        clean[k] = c
        if t:
            timed[k] = t
    return clean, timed or None


def package_versions() -> dict[str, str]:
    out = {"python": platform.python_version()}
    for name in PACKAGES:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def git_revision() -> str:
    """``<sha>`` of the checkout, ``+dirty`` when it has uncommitted changes, or ``unknown``."""
    here = Path(__file__).resolve().parent
    try:
        sha = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
            check=True,
        ).stdout.strip()
        dirty = subprocess.run(  # results/ is what a run writes: not a change of the code
            [
                "git",
                "status",
                "--porcelain",
                "--untracked-files=no",
                "--",
                ":/",
                ":(exclude,top)results",
            ],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
        ).stdout
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return sha + ("+dirty" if dirty.strip() else "")


class RunWriter:
    """Collects one run's outputs in a temporary folder and publishes them at the end.

    Args:
        out_dir: Destination folder, e.g. ``results/plan``.
        stage: Name of the stage (``plan``, ``optimize``, ...), recorded in the manifest.
        config: The resolved config, written as ``config.yaml`` and into the manifest.
        seed: The run's random seed, or ``None`` for deterministic stages.
    """

    def __init__(self, out_dir: Path, stage: str, config: BaseModel, seed: int | None) -> None:
        self.out_dir = check_output_dir(Path(out_dir))
        self.stage, self.config, self.seed = stage, config, seed
        remove_stale(self.out_dir)
        self.tmp_dir = self.out_dir.parent / f".{self.out_dir.name}.tmp-{os.getpid()}"
        if self.tmp_dir.is_symlink() or self.tmp_dir.is_file():
            self.tmp_dir.unlink()
        elif self.tmp_dir.exists():
            shutil.rmtree(self.tmp_dir)
        self.tmp_dir.mkdir(parents=True)
        self.started = time.perf_counter()
        self.files: list[str] = []
        self.timing_rows: list[dict[str, Any]] = []
        self.timing_json: dict[str, Any] = {}

    def path(self, name: str) -> Path:
        """Path of an output inside the run (for writers this class does not wrap)."""
        p = self.tmp_dir / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if name not in self.files:
            self.files.append(name)
        return p

    def write_text(self, name: str, text: str) -> Path:
        p = self.path(name)
        p.write_text(text)
        return p

    def write_json(self, name: str, obj: Any) -> Path:
        """Writes JSON; timing keys go to ``timings.json`` under the file's name."""
        clean, timed = split_timings(obj)
        if timed:
            self.timing_json[name] = timed
        return self.write_text(name, json.dumps(clean, indent=2, default=_json_default) + "\n")

    def write_table(
        self, name: str, df: pd.DataFrame, markdown: bool = True, floatfmt: str = ".6g"
    ) -> Path:
        """Writes ``<name>.csv`` and, unless told otherwise, ``<name>.md``.

        Timing columns go to ``timings.csv`` (one row per value: table, row key, column,
        value), keyed by the table's non-float columns.
        """
        timed = [c for c in df.columns if c in TIMING_KEYS]
        if timed:  # what csv_frame drops, kept apart
            keys = [c for c in df.columns if c not in timed and df[c].dtype.kind not in "fc"]
            for _, row in df.iterrows():
                key = ";".join(f"{k}={row[k]}" for k in keys)
                for c in timed:
                    self.timing_rows.append(
                        {"table": name, "key": key, "column": c, "value": row[c]}
                    )
            df = csv_frame(df)
        p = self.path(f"{name}.csv")
        write_csv(p, df, CSV_FLOAT_FORMAT)
        if markdown:
            self.write_text(f"{name}.md", markdown_table(df, floatfmt))
        return p

    def save_figure(self, name: str, fig: Any) -> None:
        """Saves a matplotlib figure as ``<name>.png`` and ``<name>.pdf`` and closes it."""
        save_figure_files(fig, *self.figure_paths(name))

    def figure_paths(self, name: str) -> tuple[Path, Path]:
        """The ``<name>.png`` and ``<name>.pdf`` a figure is saved to (e.g. by a worker
        process, with :func:`save_figure_files`)."""
        return self.path(f"{name}.png"), self.path(f"{name}.pdf")

    def manifest(self, status: str, error: str | None = None) -> dict[str, Any]:
        return {
            "stage": self.stage,
            "status": status,
            "error": error,
            "seed": self.seed,
            "invocation": _INVOCATION.get()
            or {"experiment": None, "overrides": [], "profile": None},
            "date": datetime.date.today().isoformat(),
            "config": self.config.model_dump(mode="json"),
            "versions": package_versions(),
            "git_revision": git_revision(),
            "command": sys.argv,
            "platform": platform.platform(),
            "environment": machine_facts(),
            "files": sorted(self.files),
        }

    @property
    def failed_dir(self) -> Path:
        """Where a failed run is published: ``<out>.failed`` beside the good results."""
        return self.out_dir.with_name(self.out_dir.name + FAILED_SUFFIX)

    def publish(self, status: str = "ok", error: str | None = None) -> Path:
        """Writes config and manifest, then swaps the temporary folder into place.

        A failed run goes to :attr:`failed_dir` instead, leaving the destination as it was.
        """
        self.write_text("config.yaml", dump_resolved(self.config))
        self.timing_json["manifest.json"] = {
            "wall_time_s": round(time.perf_counter() - self.started, 3)
        }
        self.write_text(TIMINGS_JSON, json.dumps(self.timing_json, indent=2, default=_json_default))
        if self.timing_rows:
            pd.DataFrame(self.timing_rows).to_csv(
                self.path(TIMINGS_TABLE), index=False, float_format="%.6g"
            )
        self.path("manifest.json")
        (self.tmp_dir / "manifest.json").write_text(
            json.dumps(self.manifest(status, error), indent=2, default=_json_default) + "\n"
        )
        # a link made since the check is followed, never replaced: its target must be a
        # previous run too (checked again by swap_into_place, under the lock)
        dest = usable_path(self.out_dir if status == "ok" else self.failed_dir)
        swap_into_place(self.tmp_dir, dest)
        log.info("wrote %s", dest)
        published = _PUBLISHED.get()
        if published is not None:
            published.append(str(dest))
        return dest

    def discard(self) -> None:
        shutil.rmtree(self.tmp_dir, ignore_errors=True)


@contextmanager
def open_run(out_dir: Path, stage: str, config: BaseModel, seed: int | None) -> Iterator[RunWriter]:
    """Context for one run: publish on success, keep a failed simulation's log, else discard.

    A :class:`SimulationError` raised inside publishes what was written so far (status
    ``failed``) into ``<out>.failed`` and re-raises with ``log_path`` set; the destination
    keeps its previous results; any other exception leaves nothing behind.
    """
    run = RunWriter(out_dir, stage, config, seed)
    try:
        yield run
    except SimulationError as exc:
        exc.log_path = str(run.publish(status="failed", error=str(exc)))
        raise
    except BaseException:
        run.discard()
        raise
    else:
        run.publish()


def _json_default(obj: Any) -> Any:
    import numpy as np

    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, Path):
        return str(obj)
    raise TypeError(f"not JSON serializable: {type(obj).__name__}")
