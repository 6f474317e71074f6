"""Config of ``dualarm sweep``: an optimize experiment plus a grid of overrides.

A sweep file is an optimize experiment (the base, composed from ``configs/`` as usual)
with one more section::

    sweep:
      axes:                        # dotted config key -> values; the grid is their product
        seed: [0, 1]
        optimizer.scheme: [1, 2, 3]
        trajectory.weight_jerk: [0.5, 1.0]

``cases`` (optional) names bundles of settings that go together — the readings of §3.2
of ``experiments/readings.yaml`` — and the grid becomes cases × the axes' product; the
sweep table gets a ``case`` column. ``only`` runs a subset of the cases (the CI profile),
and ``report: readings`` also writes the readings table and figure
(:mod:`dualarm_cli.report.readings`)::

    sweep:
      cases:
        printed: {}
        minimize_log: {optimizer.newton_mode: minimize_log}
      axes:
        optimizer.scheme: [1, 2, 3]

Every grid point is the base with the axis values set, validated as an
:class:`~dualarm_cli.config.optimize.OptimizeStageConfig`; a value outside what a field
allows is a one-line :class:`~dualarm_cli.errors.ConfigError` naming the axis.
``experiment`` (what to run and where) and ``references`` cannot be swept.
"""

from __future__ import annotations

import copy
import itertools
import math
from pathlib import Path
from typing import Any, Literal, NamedTuple

from pydantic import BaseModel, Field, field_validator, model_validator

from dualarm_cli.config.base import CrossFieldError, StrictModel, compose, source_of, validate
from dualarm_cli.config.optimize import OptimizeStageConfig
from dualarm_cli.errors import ConfigError

NOT_SWEEPABLE = ("experiment", "references")
MAX_POINTS = 10_000


def _flat(v: Any) -> Any:
    """Nested mappings become dotted keys (``{a: {b: 1}}`` → ``{"a.b": 1}``)."""
    if not isinstance(v, dict):
        return v
    flat: dict[str, Any] = {}

    def walk(prefix: str, node: dict) -> None:
        for k, value in node.items():
            key = f"{prefix}{k}"
            if isinstance(value, dict):
                walk(key + ".", value)
            else:
                flat[key] = value

    walk("", v)
    return flat


def key_error(key: str) -> str | None:
    """Why the dotted ``key`` cannot be set by a sweep (``None`` when it can)."""
    keys = key.split(".")
    if keys[0] in NOT_SWEEPABLE:
        return f"{keys[0]}.* cannot be swept; sweepable sections are: " + ", ".join(
            k for k in OptimizeStageConfig.model_fields if k not in NOT_SWEEPABLE
        )
    return field_path_error(OptimizeStageConfig, keys)


def field_path_error(model: type[BaseModel], keys: list[str]) -> str | None:
    """Why ``keys`` is not a field path of ``model`` (``None`` when it is one)."""
    current: Any = model
    for depth, key in enumerate(keys):
        fields = getattr(current, "model_fields", None)
        if fields is None:
            return f"{'.'.join(keys[:depth])} has no sub-fields"
        if key not in fields:
            where = ".".join(keys[:depth]) or "the config"
            return f"no field {key!r} in {where}; fields are: {', '.join(sorted(fields))}"
        current = fields[key].annotation
    return None


class SweepConfig(StrictModel):
    """The grid: each axis a dotted key of the optimize config and the values it takes."""

    axes: dict[str, list[Any]] = Field(
        min_length=1, description="Dotted key -> values (non-empty); the grid is their product."
    )

    cases: dict[str, dict[str, Any]] = Field(
        default_factory=dict,
        description="Named bundles of dotted key -> value (a reading); the grid is "
        "cases × the product of the axes. Empty: the axes alone.",
    )
    only: list[str] | None = Field(
        None, min_length=1, description="Run only these cases (default: all)."
    )
    report: Literal["sweep", "readings"] = Field(
        "sweep",
        description="readings: also write readings.csv/md and figure_readings (medians and "
        "ranges per case and scheme beside the paper's Tables 1-2).",
    )

    @field_validator("axes", mode="before")
    @classmethod
    def _flatten(cls, v: Any) -> Any:
        """Nested mappings (``--set sweep.axes.optimizer.scheme=[1,2]``) become dotted keys."""
        return _flat(v)

    @field_validator("cases", mode="before")
    @classmethod
    def _flatten_cases(cls, v: Any) -> Any:
        if not isinstance(v, dict):
            return v
        return {name: {} if body is None else _flat(body) for name, body in v.items()}

    @field_validator("axes")
    @classmethod
    def _axes(cls, v: dict[str, list[Any]]) -> dict[str, list[Any]]:
        points = 1
        for key, values in v.items():
            problem = key_error(key)
            if problem:
                unknown = "" if key.split(".")[0] in NOT_SWEEPABLE else "unknown "
                raise ValueError(f"{unknown}axis {key!r}: {problem}")
            if not values:
                raise ValueError(f"axis {key!r} has no values")
            points *= len(values)
        if points > MAX_POINTS:
            raise ValueError(f"the grid has {points} points; at most {MAX_POINTS} are allowed")
        return v

    @field_validator("cases")
    @classmethod
    def _cases(cls, v: dict[str, dict[str, Any]]) -> dict[str, dict[str, Any]]:
        for name, body in v.items():
            if not name or len(name) > 60:
                raise ValueError(f"case name {name!r} must have 1-60 characters")
            for key in body:
                problem = key_error(key)
                if problem:
                    raise ValueError(f"case {name!r}, key {key!r}: {problem}")
        return v

    @model_validator(mode="after")
    def _cross(self) -> SweepConfig:
        shared = sorted({k for body in self.cases.values() for k in body} & set(self.axes))
        if shared:
            raise CrossFieldError(
                f"keys {shared} are set by both a case and an axis; set each in one place",
                "cases",
                "axes",
            )
        unknown = sorted(set(self.only or ()) - set(self.cases))
        if unknown:
            raise CrossFieldError(
                f"only names unknown cases {unknown}; cases are: {', '.join(self.cases)}",
                "only",
                "cases",
            )
        points = max(len(self.selected_cases), 1) * math.prod(len(x) for x in self.axes.values())
        if points > MAX_POINTS:
            raise CrossFieldError(
                f"the grid has {points} points; at most {MAX_POINTS} are allowed", "cases", "axes"
            )
        return self

    @property
    def selected_cases(self) -> dict[str, dict[str, Any]]:
        """The cases to run, in the order written (``only`` filters, keeps that order)."""
        if self.only is None:
            return dict(self.cases)
        return {k: v for k, v in self.cases.items() if k in self.only}


class SweepStageConfig(OptimizeStageConfig):
    """Everything ``dualarm sweep`` reads: the base optimize experiment and the grid."""

    sweep: SweepConfig


class GridPoint(NamedTuple):
    """One point of the grid: its index, the axis values set, the validated config."""

    index: int
    values: dict[str, Any]
    config: OptimizeStageConfig


def _set(data: dict[str, Any], dotted: str, value: Any) -> None:
    keys = dotted.split(".")
    node = data
    for k in keys[:-1]:
        if not isinstance(node.get(k), dict):
            node[k] = {}
        node = node[k]
    node[keys[-1]] = copy.deepcopy(value)


def load_sweep(path: Path, overrides: list[str]) -> tuple[SweepStageConfig, list[GridPoint]]:
    """Reads and validates the sweep file and every point of its grid.

    Raises:
        ConfigError: A bad base config, axis, or axis value (naming ``sweep.axes.<key>``).
    """
    data, sources = compose(Path(path), overrides)
    cfg = validate(SweepStageConfig, data, sources, overrides)
    base = {k: v for k, v in data.items() if k != "sweep"}
    axes = cfg.sweep.axes
    cases = cfg.sweep.selected_cases
    points = []
    grid = itertools.product(cases.items() or [None], itertools.product(*axes.values()))
    for index, (case, combo) in enumerate(grid):
        values = dict(zip(axes, combo, strict=True))
        point = copy.deepcopy(base)
        for key, value in (case[1] if case else {}).items():
            _set(point, key, value)
        for key, value in values.items():
            _set(point, key, value)
        try:
            point_cfg = validate(OptimizeStageConfig, point, sources, overrides)
        except ConfigError as exc:
            raise _point_error(exc, sources, overrides, values, case) from None
        if case:
            values = {"case": case[0], **values}
        points.append(GridPoint(index, values, point_cfg))
    return cfg, points


def _point_error(
    exc: ConfigError, sources: dict[str, str], overrides: list[str], values: dict, case
) -> ConfigError:
    """The point's error, naming the axis (or the case key) whose value it is about and
    where that axis was set (the sweep file, or the ``--set`` that set it)."""

    def about(key: str) -> bool:
        return exc.field == key or exc.field.startswith(key + ".")

    axis = next((k for k in values if about(k)), None)
    if axis is not None:
        field = f"sweep.axes.{axis}"
        source = source_of(field, sources, overrides)
        return ConfigError(source, field, f"value {values[axis]!r}: {exc.message}")
    if case:
        key = next((k for k in case[1] if about(k)), None)
        if key is not None:
            field = f"sweep.cases.{case[0]}.{key}"
            return ConfigError(
                source_of(field, sources, overrides),
                field,
                f"value {case[1][key]!r}: {exc.message}",
            )
    return exc
