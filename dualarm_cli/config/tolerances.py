"""Tolerances of ``dualarm compare``: named classes of values, and table rules that use them.

``REFERENCE_DIR/tolerances.yaml`` (every key optional; defaults when the file is absent)::

    classes:                                 # each kind of value, with how it is compared
      deterministic: {mode: value, abs: 1.0e-12, rel: 1.0e-9, measured: 2.1e-10}
      simulation:    {mode: value, abs: 1.0e-9, rel: 1.0e-6}
      converging:    {mode: value, abs: 1.0e-9, rel: 1.0e-4}
      statistic:     {mode: statistic, abs: 1.0e-9, rel: 0.15, range_rel: 0.3}
      verdict:       {mode: exact}
    default: {abs: 1.0e-9, rel: 1.0e-6}      # the built-in class `default` (mode value)
    timing: {columns: [time_s, "*_wall_time_s"], mode: ratio, max_ratio: 10, floor: 0.1}
    tables:                                  # glob on the relative path; first match wins
      "plan/*.csv": {class: deterministic}
      "optimize/*/trials.csv":
        class: statistic
        key: [run, test]                     # rows matched by these (default: inferred)
        group: [run]                         # statistic: one summary per run
        columns:                             # glob on the column name; first match wins
          evaluations: {class: converging}   # a class of its own ...
          "*_penalty": {abs: 1.0e-6}         # ... or an explicit value tolerance
          time_scale: {skip: true}
      "optimize/*/history.csv":
        class: statistic
        first: {column: generation, until: 1, class: early}  # these rows also by value

Modes: ``value`` — every value passes when ``|ours − ref| ≤ abs + rel·|ref|`` (NaN equals
NaN, and nothing else); text must be equal. ``statistic`` — outcomes of a stochastic search
(GA trials, their histories): a last-bit difference forks a trial, so rows are not compared
one by one; per group of ``group`` columns (default: the key without its trial columns,
:data:`TRIAL_COLUMNS`) each numeric column's median must lie within
``abs + rel·|ref median|`` and its minimum and maximum within ``abs + range_rel·|ref|``;
text columns must hold the same set of values; a group on one side only is a regression.
``exact`` — equal text, identical numbers. ``skip`` — not compared. ``measured`` records
the spread a tolerance was set from (``dualarm calibrate`` writes it; informational).

Built-in classes: ``default`` (the ``default:`` key; mode value), ``exact`` and ``skip``
(a file may redefine the last two). A table's class applies to every column except those
with a column rule. Timing columns (wall times and real-time factors, by name:
:data:`TIMING_COLUMNS`) depend on the machine and its load, so by default they are compared
as the ratio ours/ref, which must lie in ``[1/max_ratio, max_ratio]`` (10: an order of
magnitude, which catches a stage that became far slower without flaking on a busy
machine), and not at all when both values are below ``floor`` (timer noise);
``mode: skip`` ignores them. A column rule takes precedence over the timing rule.
"""

from __future__ import annotations

import fnmatch
from pathlib import Path
from typing import Annotated, Literal

from pydantic import Field, StringConstraints, field_validator, model_validator

from dualarm_cli.config.base import StrictModel, read_yaml, validate
from dualarm_cli.errors import ConfigError

TOLERANCE_FILE = "tolerances.yaml"
#: Column names (globs) holding wall times or speeds rather than results.
TIMING_COLUMNS = (
    "time_s",
    "wall_time_s",
    "*_wall_time_s",
    "wall_s",
    "*_wall_s",
    "real_time_factor",
    "*_real_time_factor",
)
#: Key columns that number repeats of one setting: a statistic's default group leaves them out.
TRIAL_COLUMNS = ("test", "trial", "trials", "seed", "index")
#: Classes every file has; ``default`` is the ``default:`` key.
BUILTIN_CLASSES = ("default", "exact", "skip")
Mode = Literal["value", "statistic", "exact", "skip"]
#: The parameters each mode takes (besides ``mode`` and ``measured``).
MODE_PARAMETERS: dict[str, tuple[str, ...]] = {
    "value": ("abs", "rel"),
    "statistic": ("abs", "rel", "range_rel"),
    "exact": (),
    "skip": (),
}
# Beyond these a tolerance accepts anything: almost certainly a typo in the exponent.
MAX_ABS = 1e12
MAX_REL = 1e3

ClassName = Annotated[str, StringConstraints(pattern=r"^[A-Za-z_][A-Za-z0-9_-]{0,63}$")]
ColumnName = Annotated[str, StringConstraints(min_length=1, max_length=200)]
Measured = Annotated[str, StringConstraints(max_length=2000)] | float | None
Abs = Annotated[float, Field(ge=0, le=MAX_ABS, description="Absolute part [column units].")]
Rel = Annotated[float, Field(ge=0, le=MAX_REL, description="Relative part (of |ref|).")]


def _unique(names: tuple[str, ...] | None) -> tuple[str, ...] | None:
    if names is not None and len(set(names)) != len(names):
        raise ValueError(f"names a column twice: {list(names)}")
    return names


class ToleranceClass(StrictModel):
    """One kind of value: how it is compared (``mode``) and how far it may move."""

    mode: Mode
    abs: Abs = 0.0
    rel: Rel = 0.0
    range_rel: Rel = Field(0.0, description="statistic: relative part for min and max.")
    measured: Measured = Field(None, description="The spread the tolerance was set from.")

    @model_validator(mode="after")
    def _parameters_of_the_mode(self) -> ToleranceClass:
        allowed = MODE_PARAMETERS[self.mode]
        unused = sorted(set(self.model_fields_set) - {"mode", "measured", *allowed})
        if unused:
            takes = ", ".join(allowed) if allowed else "no parameters"
            raise ValueError(f"mode {self.mode} does not use {', '.join(unused)} (takes {takes})")
        return self

    def text(self) -> str:
        """The tolerance in one short phrase, as the compare table prints it."""
        if self.mode == "value":
            return f"{self.abs:g} + {self.rel:g}·|ref|"
        if self.mode == "statistic":
            return f"{self.abs:g} + {self.rel:g}·|median|, {self.range_rel:g}·|min/max|"
        return self.mode


class Tolerance(StrictModel):
    """The ``default:`` class: ``|ours − ref| ≤ abs + rel·|ref|``."""

    abs: Abs = 1e-9
    rel: Rel = 1e-6
    skip: bool = Field(False, description="Compare no column by default.")
    measured: Measured = None


class ColumnRule(StrictModel):
    """Columns (a glob on their name) compared other than their table: a class, or abs/rel."""

    class_name: ClassName | None = Field(None, alias="class")
    abs: Abs = 1e-9
    rel: Rel = 1e-6
    skip: bool = False

    @model_validator(mode="after")
    def _class_or_numbers(self) -> ColumnRule:
        given = {"abs", "rel", "skip"} & self.model_fields_set
        if self.class_name is not None and given:
            raise ValueError(f"give either class or {'/'.join(sorted(given))}, not both")
        return self


class TimingRule(StrictModel):
    """How wall-time columns are compared."""

    columns: tuple[ColumnName, ...] = TIMING_COLUMNS
    mode: Literal["ratio", "skip"] = "ratio"
    max_ratio: float = Field(10.0, gt=1, le=1e6, description="Allowed ours/ref (and ref/ours).")
    floor: float = Field(0.1, ge=0, le=1e6, description="Below this in both: not compared.")


class FirstRowsRule(StrictModel):
    """The rows up to a value of one column, compared once more under a class of their own.

    A GA trial forks on a last-bit difference, but not at once: its first generations lie
    within ~1e-5 of the reference's on any of the emulated machines, while a changed GA
    parameter moves them by percent. So a history's first generations can be held value by
    value where the table as a whole is compared as a statistic.
    """

    column: ColumnName = Field(description="A numeric column of the table (generation).")
    until: int = Field(ge=0, le=10**9, description="Rows with column <= until.")
    class_name: ClassName = Field(alias="class")
    exclude: tuple[ColumnName, ...] = Field(
        (),
        max_length=64,
        description="Columns not held value by value in these rows (e.g. an evaluation "
        "count, which a Newton step's fork moves by a few from the first generation on).",
    )


class TableRule(StrictModel):
    """Rules of the tables whose relative path matches a glob."""

    class_name: ClassName = Field("default", alias="class")
    key: Annotated[
        tuple[ColumnName, ...] | None,
        Field(max_length=64, description="Row identity columns ([]: by position)."),
    ] = None
    group: Annotated[
        tuple[ColumnName, ...] | None,
        Field(max_length=64, description="statistic: columns whose rows are summarised."),
    ] = None
    columns: dict[ColumnName, ColumnRule] = Field(default_factory=dict)
    skip: bool = Field(False, description="Same as class: skip.")
    first: FirstRowsRule | None = Field(
        None, description="The first rows (by one column) also compared under another class."
    )

    @field_validator("key", "group")
    @classmethod
    def _no_repeated_columns(cls, v: tuple[str, ...] | None) -> tuple[str, ...] | None:
        return _unique(v)


class Tolerances(StrictModel):
    """Contents of ``tolerances.yaml``."""

    classes: Annotated[dict[ClassName, ToleranceClass], Field(max_length=256)] = Field(
        default_factory=dict
    )
    default: Tolerance = Tolerance()
    timing: TimingRule = TimingRule()
    tables: Annotated[dict[str, TableRule], Field(max_length=10_000)] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _classes_exist(self) -> Tolerances:
        if "default" in self.classes:
            raise ValueError("classes.default: `default` is the class of the default: key")
        valid = ", ".join(sorted(self.class_names()))
        for glob, rule in self.tables.items():
            named = [("class", rule.class_name)] + [
                (f"columns.{c}.class", r.class_name)
                for c, r in rule.columns.items()
                if r.class_name is not None
            ]
            if rule.first is not None:
                named.append(("first.class", rule.first.class_name))
            for where, name in named:
                if name not in self.class_names():
                    raise ValueError(
                        f'tables."{glob}".{where}: unknown class {name!r}; valid classes: {valid}'
                    )
            modes = {self.resolve(n).mode for w, n in named if w != "first.class"}
            if rule.group is not None and "statistic" not in modes:
                raise ValueError(f'tables."{glob}".group: only a statistic class uses group')
        return self

    def class_names(self) -> set[str]:
        return set(BUILTIN_CLASSES) | set(self.classes)

    def resolve(self, name: str) -> ToleranceClass:
        """The class called ``name`` (built-ins included)."""
        if name in self.classes:
            return self.classes[name]
        if name == "default":
            d = self.default
            if d.skip:
                return ToleranceClass(mode="skip")
            return ToleranceClass(mode="value", abs=d.abs, rel=d.rel, measured=d.measured)
        if name in ("exact", "skip"):
            return ToleranceClass(mode=name)
        raise KeyError(name)

    def table_rule(self, rel_path: str) -> TableRule:
        """The first rule whose glob matches the table's relative path (or the default)."""
        return next(
            (r for glob, r in self.tables.items() if fnmatch.fnmatchcase(rel_path, glob)),
            TableRule(),
        )


def is_timing_column(name: str, patterns: tuple[str, ...] = TIMING_COLUMNS) -> bool:
    """Whether a column holds a wall time or speed (machine-dependent), by name."""
    return any(fnmatch.fnmatchcase(name, p) for p in patterns)


def tolerance_path(reference_dir: Path, path: Path | None = None) -> Path:
    """The tolerance file in use: ``path``, or the reference's ``tolerances.yaml``."""
    return Path(path) if path is not None else Path(reference_dir) / TOLERANCE_FILE


def load_tolerances(reference_dir: Path, path: Path | None = None) -> Tolerances:
    """``tolerances.yaml`` of the reference (or ``path``); defaults when it does not exist.

    Raises:
        ConfigError: The file is unreadable, or a key, range or class name is not allowed.
    """
    explicit = path is not None
    path = tolerance_path(reference_dir, path)
    if not explicit and not path.exists():
        return Tolerances()
    try:
        data = read_yaml(path)
    except OSError as exc:
        raise ConfigError(path, "", f"cannot read: {exc.strerror or exc}") from None
    return validate(Tolerances, data, {"": str(path)})
