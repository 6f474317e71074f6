"""Config plumbing shared by every stage: strict pydantic models, YAML composition, overrides.

An experiment YAML is a mapping of sections. A section is either written inline or given
as the path of a reusable YAML under ``configs/`` (relative to the file that names it).
``--set dotted.key=value`` overrides are applied last; values are parsed as YAML scalars
or lists (``--set planner.lift_height_m=0.5``). Every failure becomes a
:class:`~dualarm_cli.errors.ConfigError` naming the file (or the ``--set`` option) that set
the value, the field and what is allowed; a check across fields
(:class:`CrossFieldError`) names each field involved and where each came from.

Files are read as UTF-8 text of at most :data:`MAX_FILE_BYTES`, nested at most
:data:`MAX_DEPTH` deep with at most :data:`MAX_NODES` values (YAML aliases counted at
every use); every number must be finite (``allow_inf_nan=False`` on every model).
"""

from __future__ import annotations

import dataclasses
import math
import types
import typing
from collections.abc import Sequence
from pathlib import Path
from typing import Annotated, Any, TypeVar

import yaml
from pydantic import AfterValidator, BaseModel, ConfigDict, ValidationError

from dualarm_cli.errors import ConfigError
from dualarm_cli.robot.iiwa14_data import N_JOINTS, Q_LIMIT_DEG

M = TypeVar("M", bound=BaseModel)
OVERRIDE_SOURCE = "--set"
MAX_FILE_BYTES = 1 << 20
MAX_DEPTH = 32
MAX_NODES = 100_000
#: The data sheet's joint ranges [rad]: start poses and other joint angles must lie inside.
Q_LIMIT_RAD = tuple(math.radians(x) for x in Q_LIMIT_DEG)


class StrictModel(BaseModel):
    """Base of every config section: unknown keys are errors, values frozen and finite."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class CrossFieldError(ValueError):
    """A check across fields failed; ``fields`` are dotted paths relative to the model.

    Raised inside a pydantic ``model_validator``: :func:`validate` reports the message once,
    with each field and the file (or ``--set`` option) it came from.
    """

    def __init__(self, message: str, *fields: str) -> None:
        super().__init__(message)
        self.fields = fields


def default_of(cls: type, name: str) -> Any:
    """The default of field ``name`` of the library dataclass ``cls``.

    A config field that converts into a dataclass field takes its default from there, so
    the value is stated once, where the library defines it.
    """
    field = {f.name: f for f in dataclasses.fields(cls)}[name]
    if field.default is not dataclasses.MISSING:
        return field.default
    if field.default_factory is not dataclasses.MISSING:
        return field.default_factory()
    raise KeyError(f"{cls.__name__}.{name} has no default")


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


def within(limit: float, unit: str):
    def check(v: tuple[float, ...]) -> tuple[float, ...]:
        if any(abs(x) > limit for x in v):
            raise ValueError(f"every entry must be within ±{limit:g} {unit}")
        return v

    return check


def _joint_angles(v: tuple[float, ...]) -> tuple[float, ...]:
    for j, (x, lim) in enumerate(zip(v, Q_LIMIT_RAD, strict=True), start=1):
        if abs(x) > lim:
            raise ValueError(f"joint {j} = {x:g} rad is outside its range ±{lim:.4g} rad")
    return v


Vec3 = Annotated[tuple[float, ...], AfterValidator(_length(3))]
Vec7 = Annotated[tuple[float, ...], AfterValidator(_length(N_JOINTS))]
#: A position of the work cell [m]: within 5 m of the world origin (the bases stand there).
Position3 = Annotated[Vec3, AfterValidator(within(5.0, "m"))]
#: A joint configuration [rad] inside the data sheet's ranges.
JointAngles7 = Annotated[Vec7, AfterValidator(_joint_angles)]
PositiveVec7 = Annotated[
    tuple[float, ...],
    AfterValidator(_length(N_JOINTS)),
    AfterValidator(_all_positive),
    AfterValidator(within(1e6, "(gains and inertias)")),
]


def read_text(path: Path, what: str = "file", limit: int = MAX_FILE_BYTES) -> str:
    """A file's UTF-8 text (at most ``limit`` bytes), or a one-line :class:`ConfigError`."""
    path = Path(path)
    if not path.exists():
        raise ConfigError(path, "", f"{what} not found")
    if not path.is_file():
        raise ConfigError(path, "", f"{what} is not a regular file")
    try:
        size = path.stat().st_size
        if size > limit:
            raise ConfigError(path, "", f"{what} is {size} bytes; at most {limit} are read")
        raw = path.read_bytes()
    except OSError as exc:
        raise ConfigError(path, "", f"cannot read the {what}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError(
            path, "", f"{what} is not UTF-8 text (byte {exc.start}); expected a text file"
        ) from None
    if "\x00" in text:
        raise ConfigError(path, "", f"{what} contains NUL bytes; expected a text file")
    return text


def check_tree(doc: Any, path: Path | str) -> None:
    """Refuses documents nested deeper than MAX_DEPTH or with more than MAX_NODES values."""
    count = 0
    stack = [(doc, 1)]
    while stack:
        node, depth = stack.pop()
        count += 1
        if count > MAX_NODES:
            raise ConfigError(path, "", f"has more than {MAX_NODES} values (aliases counted)")
        if depth > MAX_DEPTH:
            raise ConfigError(path, "", f"is nested deeper than {MAX_DEPTH} levels")
        if isinstance(node, dict):
            for k, v in node.items():
                if not isinstance(k, str):
                    raise ConfigError(path, str(k), "keys must be strings")
                stack.append((v, depth + 1))
        elif isinstance(node, list):
            stack.extend((v, depth + 1) for v in node)


def read_yaml(path: Path) -> dict[str, Any]:
    """Reads one YAML mapping, turning every failure into a one-line :class:`ConfigError`."""
    text = read_text(path, "config file")
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        problem = getattr(exc, "problem", None) or "invalid YAML"
        raise ConfigError(path, "", f"YAML syntax error{where}: {problem}") from None
    except RecursionError:
        raise ConfigError(path, "", f"is nested deeper than {MAX_DEPTH} levels") from None
    if doc is None:
        return {}
    if not isinstance(doc, dict):
        raise ConfigError(path, "", f"must be a mapping of sections, got {type(doc).__name__}")
    check_tree(doc, path)
    return doc


def parse_override(item: str) -> tuple[list[str], Any]:
    """Splits ``a.b.c=value`` into its key path and YAML-parsed value."""
    key, sep, raw = item.partition("=")
    if not sep or not key.strip():
        raise ConfigError(OVERRIDE_SOURCE, item, "expected dotted.key=value")
    try:
        value = yaml.safe_load(raw) if raw.strip() else None
    except (yaml.YAMLError, RecursionError):
        raise ConfigError(OVERRIDE_SOURCE, key, f"cannot parse value {raw!r}") from None
    check_tree(value, f"{OVERRIDE_SOURCE} {key}")
    keys = key.strip().split(".")
    if any(not k for k in keys):
        raise ConfigError(OVERRIDE_SOURCE, item, "expected dotted.key=value (empty key part)")
    return keys, value


def compose(path: Path, overrides: Sequence[str] = ()) -> tuple[dict[str, Any], dict[str, str]]:
    """Loads an experiment file, inlines section files, applies overrides.

    Returns:
        The merged mapping and, per top-level section, the file it came from (or ``--set``
        for keys that only overrides created).
    """
    doc = read_yaml(path)
    sources: dict[str, str] = {"": _display(path)}
    merged: dict[str, Any] = {}
    for section, value in doc.items():
        if isinstance(value, str) and value.endswith((".yaml", ".yml")):
            sub = (path.parent / value).resolve()
            if not sub.is_file():
                raise ConfigError(path, section, f"section file {value!r} not found")
            merged[section] = read_yaml(sub)
            sources[section] = _display(sub)
        else:
            merged[section] = value
            sources[section] = _display(path)
    for item in overrides:
        keys, value = parse_override(item)
        node: Any = merged
        for k in keys[:-1]:
            if isinstance(node, list) and k.isdigit() and int(k) < len(node):
                node = node[int(k)]  # --set runs.0.name=x reaches into a list element
                continue
            if not isinstance(node, dict):
                raise ConfigError(OVERRIDE_SOURCE, ".".join(keys), f"{k!r} is not a section")
            if not isinstance(node.get(k), dict | list):
                node[k] = {}
            node = node[k]
        last = keys[-1]
        if isinstance(node, list) and last.isdigit() and int(last) < len(node):
            node[int(last)] = value
        elif isinstance(node, dict):
            node[last] = value
        else:
            raise ConfigError(OVERRIDE_SOURCE, ".".join(keys), f"{last!r} is not a field")
        sources.setdefault(keys[0], OVERRIDE_SOURCE)
    return merged, sources


def _display(path: Path) -> str:
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _model_of(annotation: Any) -> Any:
    """The model class inside an annotation (``Optional``, ``list``, ``tuple``, ``Annotated``)."""
    if isinstance(annotation, type) and issubclass(annotation, BaseModel):
        return annotation
    origin = typing.get_origin(annotation)
    if origin is None and not isinstance(annotation, types.UnionType):
        return None
    for arg in typing.get_args(annotation):
        found = _model_of(arg)
        if found is not None:
            return found
    return None


def _allowed_keys(model: type[BaseModel], loc: tuple[Any, ...]) -> list[str]:
    """Field names allowed at the parent of ``loc`` (list indices are stepped through)."""
    current: Any = model
    for part in loc[:-1]:
        if isinstance(part, int):
            continue  # an element of a list or tuple of models: same model
        fields = getattr(current, "model_fields", None)
        if fields is None or part not in fields:
            return []
        current = _model_of(fields[part].annotation)
        if current is None:
            return []
    fields = getattr(current, "model_fields", None) or {}
    return sorted(fields)


def source_of(path: str, sources: dict[str, str], overrides: Sequence[str]) -> str:
    """Where the value at dotted ``path`` came from: the ``--set`` item, or a file."""
    best = None
    for item in overrides:
        key = ".".join(parse_override(item)[0])
        if path == key or path.startswith(key + ".") or key.startswith(path + "."):
            best = item  # the last override touching the path wins, as when applied
    if best is not None:
        return f"{OVERRIDE_SOURCE} {best}"
    section = path.split(".")[0]
    return sources.get(section, sources.get("", "<config>"))


def validate(model: type[M], data: dict[str, Any], sources: dict[str, str], overrides=()) -> M:
    """Validates ``data`` against ``model``, reporting the first problem as one line."""
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(err["loc"])
        field = ".".join(str(p) for p in loc)
        cross = (err.get("ctx") or {}).get("error")
        if isinstance(cross, CrossFieldError) and cross.fields:
            paths = [".".join(p for p in (field, f) if p) for f in cross.fields]
            where = "; ".join(f"{p} from {source_of(p, sources, overrides)}" for p in paths)
            msg = f"{cross} [{where}]"
            raise ConfigError(source_of(paths[0], sources, overrides), paths[0], msg) from None
        source = source_of(field, sources, overrides) if field else sources.get("", "<config>")
        if len(loc) == 1 and not source.startswith(OVERRIDE_SOURCE):
            # a top-level key is written in the experiment file, even when its value was
            # read from a section file (``bogus: ../configs/robot.yaml``)
            source = sources.get("", "<config>")
        if err["type"] == "extra_forbidden":
            allowed = _allowed_keys(model, loc)
            msg = "unknown key" + (f"; allowed keys are: {', '.join(allowed)}" if allowed else "")
        elif err["type"] == "missing":
            msg = "required field is missing"
        else:
            msg = err["msg"].removeprefix("Value error, ")
            if "input" in err and not isinstance(err["input"], dict | list):
                msg += f" (got {_short(err['input'])})"
        section_file = sources.get(field) if len(loc) == 1 else None
        if section_file not in (None, source, OVERRIDE_SOURCE):
            msg += f" (its value was read from the section file {section_file})"
        raise ConfigError(source, field, msg) from None


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def load_config(model: type[M], path: str | Path, overrides: Sequence[str] = ()) -> M:
    """Reads, composes, overrides and validates one stage's config."""
    path = Path(path)
    data, sources = compose(path, overrides)
    return validate(model, data, sources, overrides)
