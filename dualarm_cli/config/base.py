"""Config plumbing shared by every stage: strict pydantic models, YAML composition, overrides.

An experiment YAML is a mapping of sections. A section is either written inline or given
as the path of a reusable YAML under ``configs/`` (relative to the file that names it).
``--set dotted.key=value`` overrides are applied last; values are parsed as YAML scalars
or lists (``--set planner.lift_height_m=0.5``). Every failure becomes a
:class:`~dualarm_cli.errors.ConfigError` naming the file, the field and what is allowed.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any, TypeVar

import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, ValidationError

from dualarm_cli.errors import ConfigError
from dualarm_cli.robot.iiwa14_data import N_JOINTS

M = TypeVar("M", bound=BaseModel)
OVERRIDE_SOURCE = "--set"


class StrictModel(BaseModel):
    """Base of every config section: unknown keys are errors and values are frozen."""

    model_config = ConfigDict(extra="forbid", frozen=True)


def _length(n: int):
    def check(v: tuple[float, ...]) -> tuple[float, ...]:
        if len(v) != n:
            raise ValueError(f"needs exactly {n} numbers, got {len(v)}")
        return v

    return check


def _all_positive(v: tuple[float, ...]) -> tuple[float, ...]:
    if any(x <= 0 for x in v):
        raise ValueError("every entry must be > 0")
    return v


Vec3 = Annotated[tuple[float, ...], AfterValidator(_length(3))]
Vec7 = Annotated[tuple[float, ...], AfterValidator(_length(N_JOINTS))]
PositiveVec7 = Annotated[
    tuple[float, ...], AfterValidator(_length(N_JOINTS)), AfterValidator(_all_positive)
]


def read_yaml(path: Path) -> dict[str, Any]:
    """Reads one YAML mapping, turning every failure into a one-line :class:`ConfigError`."""
    if not path.is_file():
        raise ConfigError(path, "", "file not found")
    try:
        doc = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ConfigError(path, "", f"YAML syntax error{where}: {problem}") from None
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise ConfigError(path, "", f"must be a mapping of sections, got {type(doc).__name__}")
    return doc


def parse_override(item: str) -> tuple[list[str], Any]:
    """Splits ``a.b.c=value`` into its key path and YAML-parsed value."""
    key, sep, raw = item.partition("=")
    if not sep or not key.strip():
        raise ConfigError(OVERRIDE_SOURCE, item, "expected dotted.key=value")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except yaml.YAMLError:
        raise ConfigError(OVERRIDE_SOURCE, key, f"cannot parse value {raw!r}") from None
    return key.strip().split("."), value


def compose(path: Path, overrides: Sequence[str] = ()) -> tuple[dict[str, Any], dict[str, str]]:
    """Loads an experiment file, inlines section files, applies overrides.

    Returns:
        The merged mapping and, per top-level section, the file it came from (or ``--set``
        for keys that only overrides created).
    """
    doc = read_yaml(path)
    sources: dict[str, str] = {}
    merged: dict[str, Any] = {}
    for section, value in doc.items():
        if isinstance(value, str) and value.endswith((".yaml", ".yml")):
            sub = (path.parent / value).resolve()
            merged[section] = read_yaml(sub)
            sources[section] = _display(sub)
        else:
            merged[section] = value
            sources[section] = _display(path)
    for item in overrides:
        keys, value = parse_override(item)
        node = merged
        for k in keys[:-1]:
            if not isinstance(node.get(k), dict):
                node[k] = {}
            node = node[k]
        node[keys[-1]] = value
        sources.setdefault(keys[0], OVERRIDE_SOURCE)
    return merged, sources


def _display(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _allowed_keys(model: type[BaseModel], loc: tuple[Any, ...]) -> list[str]:
    """Field names allowed at the parent of ``loc`` (for 'unknown key' messages)."""
    current: Any = model
    for part in loc[:-1]:
        fields = getattr(current, "model_fields", None)
        if fields is None or part not in fields:
            return []
        annotation = fields[part].annotation
        current = annotation if isinstance(annotation, type) else None
        if current is None:
            return []
    fields = getattr(current, "model_fields", None) or {}
    return sorted(fields)


def validate(model: type[M], data: dict[str, Any], sources: dict[str, str], overrides=()) -> M:
    """Validates ``data`` against ``model``, reporting the first problem as one line."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(err["loc"])
        field = ".".join(str(p) for p in loc)
        overridden = {".".join(parse_override(o)[0]) for o in overrides}
        source = (
            OVERRIDE_SOURCE
            if field in overridden
            else sources.get(str(loc[0]) if loc else "", next(iter(sources.values()), "<config>"))
        )
        if err["type"] == "extra_forbidden":
            allowed = _allowed_keys(model, loc)
            msg = "unknown key" + (f"; allowed keys are: {', '.join(allowed)}" if allowed else "")
        elif err["type"] == "missing":
            msg = "required field is missing"
        else:
            msg = err["msg"].removeprefix("Value error, ")
            if "input" in err and not isinstance(err["input"], dict | list):
                msg += f" (got {err['input']!r})"
        raise ConfigError(source, field, msg) from None


def load_config(model: type[M], path: str | Path, overrides: Sequence[str] = ()) -> M:
    """Reads, composes, overrides and validates one stage's config."""
    path = Path(path)
    data, sources = compose(path, overrides)
    return validate(model, data, sources, overrides)


def dump_resolved(cfg: BaseModel) -> str:
    """The fully resolved config as YAML (tuples written as lists)."""
    return yaml.safe_dump(cfg.model_dump(mode="json"), sort_keys=False)
