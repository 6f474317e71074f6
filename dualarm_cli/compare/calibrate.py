"""``dualarm calibrate``: tolerance classes set from how far perturbed re-runs moved.

Given run folders made from perturbed re-runs of the reference's pipeline (other BLAS
kernels through ``OPENBLAS_CORETYPE``, other NumPy CPU features through
``NPY_DISABLE_CPU_FEATURES``, other seeds), each is compared with the reference
(:func:`dualarm_cli.compare.compare_dirs`), which measures for every (table, column) the
largest deviation in the sense of its class (:class:`~dualarm_cli.compare.report.Spread`).
Each ``value`` or ``statistic`` class then gets ``factor ×`` the least tolerance that
covers every deviation of its columns in every run (:func:`~dualarm_cli.compare.spread.fit`),
never less than a floor, with the largest ``|Δ|`` and ``|Δ|/|ref|`` and where they were
measured written beside it in ``measured:``. Table rules, the timing rule and the classes of other
modes are kept as they are (YAML comments, apart from the file's leading ones, are not).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from dualarm_cli.compare import compare_dirs
from dualarm_cli.compare.report import CompareReport
from dualarm_cli.compare.spread import Deviations, Spread, fit, fit_range
from dualarm_cli.config.base import read_yaml
from dualarm_cli.config.tolerances import load_tolerances, tolerance_path
from dualarm_cli.errors import DualarmError

#: Findings no tolerance can cover: the runs are not comparable where these are.
STRUCTURAL = frozenset({"missing", "missing_file", "duplicate", "unreadable", "group"})
CALIBRATED_MARK = "# calibrated:"


@dataclass
class Measured:
    """Everything the runs measured for one class, over its columns."""

    values: Deviations = field(default_factory=Deviations)
    ranges: Deviations = field(default_factory=Deviations)
    changed: int = 0
    changed_where: str = ""

    def add(self, s: Spread, where: str) -> None:
        self.values.merge(s.values)
        self.ranges.merge(s.ranges)
        if s.changed:
            self.changed += s.changed
            self.changed_where = self.changed_where or where


def _at(what: str, figure: tuple[float, str]) -> str:
    value, where = figure
    return f"{what} {value:.2g}" + (f" ({where})" if where else "")


@dataclass
class ClassResult:
    """One class before and after calibration."""

    name: str
    mode: str
    before: str
    after: str
    measured: str


@dataclass
class Calibration:
    """What ``dualarm calibrate`` measured and wrote."""

    out: Path
    runs: int
    classes: list[ClassResult] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def round_up(x: float) -> float:
    """``x`` to two significant digits, never below ``x``."""
    if x <= 0:
        return 0.0
    exponent = math.floor(math.log10(x)) - 1
    return float(f"{math.ceil(x / 10.0**exponent - 1e-9) * 10.0**exponent:.2g}")


def _notes(run: Path, report: CompareReport) -> list[str]:
    bad = [f for f in report.findings if f.kind in STRUCTURAL]
    if not bad:
        return []
    f = bad[0]
    where = " ".join(x for x in (f.table, f.column, f.row) if x)
    return [
        f"{run}: {len(bad)} finding(s) no tolerance covers, not measured (first: {where}, {f.kind})"
    ]


def _leading_comments(path: Path) -> list[str]:
    if not path.is_file():
        return []
    lines = []
    for line in path.read_text(encoding="utf-8").splitlines():
        if not line.startswith("#"):
            break
        if not line.startswith(CALIBRATED_MARK):
            lines.append(line)
    return lines


def calibrate(
    run_dirs: list[Path],
    reference_dir: Path,
    *,
    factor: float = 3.0,
    out: Path | None = None,
    tolerance_file: Path | None = None,
    floor_rel: float = 1e-12,
    floor_abs: float = 1e-15,
) -> Calibration:
    """Measures the runs' spread against the reference and writes the calibrated file.

    Args:
        run_dirs: Folders of perturbed re-runs (at least one).
        reference_dir: The reference folder.
        factor: Each tolerance is ``factor ×`` the measured spread (at least 1).
        out: File written (default: the tolerance file read).
        tolerance_file: File read (default: ``REFERENCE_DIR/tolerances.yaml``).
        floor_rel: Least ``rel``/``range_rel`` written (a spread of zero is no licence for
            a tolerance of zero: the next machine's last bit differs).
        floor_abs: Least ``abs`` written.

    Raises:
        DualarmError: No run folder, a factor below 1, a floor outside [0, 1], or what
            compare raises.
    """
    if not run_dirs:
        raise DualarmError("calibrate needs at least one run folder")
    if not (math.isfinite(factor) and factor >= 1):
        raise DualarmError(f"--factor must be at least 1 (got {factor:g})")
    for name, floor in (("--floor-rel", floor_rel), ("--floor-abs", floor_abs)):
        if not (math.isfinite(floor) and 0 <= floor <= 1):
            raise DualarmError(f"{name} must lie in [0, 1] (got {floor:g})")
    tol = load_tolerances(reference_dir, tolerance_file)
    source = tolerance_path(reference_dir, tolerance_file)
    raw: dict[str, Any] = read_yaml(source) if source.exists() else {}
    cal = Calibration(Path(out) if out is not None else source, len(run_dirs))
    measured: dict[str, Measured] = {}
    for run in run_dirs:
        report = compare_dirs(run, reference_dir, tolerance_file)
        cal.notes += _notes(Path(run), report)
        for (table, col), spread in report.spreads.items():
            measured.setdefault(spread.class_name, Measured()).add(spread, f"{table} {col}")
    classes = dict(raw.get("classes") or {})
    runs = f"{len(run_dirs)} run(s)"
    for name in sorted(measured):
        cls, m = tol.resolve(name), measured[name]
        new, text = _calibrated(cls.mode, m, factor, floor_rel, floor_abs)
        text = f"{text}; {runs}, factor {factor:g}"
        after = cls.model_copy(update={**new, "measured": text})
        cal.classes.append(ClassResult(name, cls.mode, cls.text(), after.text(), text))
        if name == "default":
            raw["default"] = {**(raw.get("default") or {}), **new, "measured": text}
        elif name in classes:
            classes[name] = {**classes[name], **new, "measured": text}
    if classes:
        raw["classes"] = classes
    _write(cal.out, raw, _leading_comments(source), f"{CALIBRATED_MARK} {runs}, factor {factor:g}")
    load_tolerances(reference_dir, cal.out)  # what was written reads back
    return cal


def _calibrated(mode, m: Measured, factor, floor_rel, floor_abs) -> tuple[dict, str]:
    """The class's new parameters and the text of what they were set from."""
    if mode not in ("value", "statistic"):
        if not m.changed:
            return {}, "unchanged"
        return {}, f"{m.changed} value(s) changed (first: {m.changed_where})"
    abs_, rel = fit(m.values)
    spread = [_at("max |Δ|", m.values.max_abs), _at("max |Δ|/|ref|", m.values.max_rel)]
    if mode == "value":
        new = {"abs": abs_, "rel": rel}
        text = f"{'; '.join(spread)}; least covering {abs_:.2g} + {rel:.2g}·|ref|"
    else:
        abs_, range_rel = fit_range(m.ranges, abs_)
        new = {"abs": abs_, "rel": rel, "range_rel": range_rel}
        text = (
            f"medians: {'; '.join(spread)}; min/max: {_at('max |Δ|/|ref|', m.ranges.max_rel)}; "
            f"least covering {abs_:.2g} + {rel:.2g}·|median|, {range_rel:.2g}·|min/max|"
        )
    if m.changed:
        text += f"; {m.changed} NaN against a number (first: {m.changed_where})"
    floors = {"abs": floor_abs, "rel": floor_rel, "range_rel": floor_rel}
    return {k: max(floors[k], round_up(factor * v)) for k, v in new.items()}, text


def _write(path: Path, raw: dict[str, Any], comments: list[str], mark: str) -> None:
    order = ["classes", "default", "timing", "tables"]
    doc = {k: raw[k] for k in order if k in raw} | {k: v for k, v in raw.items() if k not in order}
    body = yaml.safe_dump(
        doc, sort_keys=False, default_flow_style=None, width=4096, allow_unicode=True
    )
    text = "\n".join([*comments, mark, body])
    tmp = path.with_name(f".{path.name}.tmp")
    try:
        tmp.write_text(text, encoding="utf-8")
        os.replace(tmp, path)  # a reader never sees half a file
    except OSError as exc:
        raise DualarmError(f"cannot write {path}: {exc.strerror or exc}") from None
