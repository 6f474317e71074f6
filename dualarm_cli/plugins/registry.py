"""One registry of optimizers and controllers: built-ins, entry points, ``module:attribute``.

A name resolves, in this order, to

1. a method registered in this process (:func:`register_optimizer`,
   :func:`register_controller`; the built-ins are registered here by dotted path, so
   nothing is imported until a method is used),
2. an installed entry point of the group ``dualarm.optimizers`` or ``dualarm.controllers``
   (``[project.entry-points."dualarm.optimizers"] mine = "mypkg.search:solve"``),
3. a ``module:attribute`` string (``mypkg.search:solve``), imported on first use; the
   working folder is searched too, as ``python -m`` would.

Every resolved object is checked before any work starts: it must be callable and accept
the protocol's positional arguments (:data:`OPTIMIZER_ARGS`, :data:`CONTROLLER_ARGS`), and
unless registered by name it must come neither from the standard library nor from the
package's internals (only the registered built-ins are taken from there, and the shipped
examples of :mod:`dualarm_cli.examples`, which are plugins as a user writes them).
A name that fails gives one :class:`~dualarm_cli.errors.PluginError` line naming the
string and what was expected. The protocols themselves are documented in
:mod:`dualarm_cli.optimize.protocol` and :mod:`dualarm_cli.control.plugin`.
"""

from __future__ import annotations

import importlib
import inspect
import os
import re
import sys
from collections.abc import Callable
from importlib.metadata import entry_points
from typing import Any

from dualarm_cli.errors import PluginError

OPTIMIZER_GROUP = "dualarm.optimizers"
CONTROLLER_GROUP = "dualarm.controllers"
#: Prefix of the package's own modules taken as plugins: the shipped examples, user code by
#: design (a prefix, not a module name: the registry imports none of them).
EXAMPLES_PREFIX = "dualarm_cli.examples."
#: Positional arguments an optimizer receives (see :mod:`dualarm_cli.optimize.protocol`).
OPTIMIZER_ARGS = ("fitness", "bounds", "rng", "budget", "settings")
#: Positional arguments a controller factory receives (see :mod:`dualarm_cli.control.plugin`).
CONTROLLER_ARGS = ("context", "settings")
SPEC_PATTERN = re.compile(r"^[A-Za-z_][\w.]*:[A-Za-z_][\w.]*$")

_KINDS = {
    "optimizer": (OPTIMIZER_GROUP, OPTIMIZER_ARGS),
    "controller": (CONTROLLER_GROUP, CONTROLLER_ARGS),
}
_REGISTERED: dict[str, dict[str, Callable | str]] = {
    "optimizer": {
        "sga": "dualarm_cli.optimize.builtins:sga",
        "esga": "dualarm_cli.optimize.builtins:esga",
        "improved": "dualarm_cli.optimize.builtins:improved",
        "gradient": "dualarm_cli.optimize.builtins:gradient",
        "cma": "dualarm_cli.optimize.builtins:cma",
        "es_log": "dualarm_cli.optimize.peers:es_log",
        "de": "dualarm_cli.optimize.peers:de",
        "dual_annealing": "dualarm_cli.optimize.peers:dual_annealing",
        "random_search": "dualarm_cli.optimize.peers:random_search",
    },
    "controller": {
        "blf": "dualarm_cli.control.plugin:blf",
        "pd": "dualarm_cli.control.plugin:pd",
        "computed_torque": "dualarm_cli.control.plugin:computed_torque",
    },
}
_RESOLVED: dict[tuple[str, str], Callable] = {}


def register_optimizer(name: str, fn: Callable | str) -> None:
    """Adds an optimizer under ``name`` (a callable or a ``module:attribute`` string)."""
    _register("optimizer", name, fn)


def register_controller(name: str, factory: Callable | str) -> None:
    """Adds a controller factory under ``name`` (a callable or a ``module:attribute``)."""
    _register("controller", name, factory)


def get_optimizer(spec: str) -> Callable:
    """The optimizer a name, entry point or ``module:attribute`` string names (checked)."""
    return _resolve("optimizer", spec)


def get_controller(spec: str) -> Callable:
    """The controller factory a name, entry point or ``module:attribute`` names (checked)."""
    return _resolve("controller", spec)


def optimizer_names() -> list[str]:
    """Registered and entry-point optimizer names (``module:attribute`` strings also work)."""
    return _names("optimizer")


def controller_names() -> list[str]:
    """Registered and entry-point controller names (``module:attribute`` strings also work)."""
    return _names("controller")


def is_builtin(kind: str, spec: str) -> bool:
    """Whether ``spec`` is one of the package's own methods."""
    target = _REGISTERED[kind].get(spec)
    return isinstance(target, str) and target.startswith("dualarm_cli.")


def check_spec(kind: str, spec: str) -> str:
    """Validates the form of a name (for configs): a registered or entry-point name, or
    ``module:attribute``. Importing happens later, in :func:`get_optimizer`."""
    if spec in _REGISTERED[kind] or SPEC_PATTERN.match(spec) or spec in _entry_points(kind):
        return spec
    raise PluginError(
        spec,
        f"unknown {kind}; expected one of {', '.join(_names(kind))} "
        "or a module:attribute string such as mypkg.search:solve",
    )


def _register(kind: str, name: str, target: Callable | str) -> None:
    if not isinstance(name, str) or not name or ":" in name:
        raise PluginError(str(name), f"a {kind} name must be a non-empty string without ':'")
    if not (callable(target) or isinstance(target, str)):
        raise PluginError(name, f"expected a callable or a module:attribute string for a {kind}")
    _REGISTERED[kind][name] = target
    _RESOLVED.pop((kind, name), None)


def _entry_points(kind: str) -> dict[str, Any]:
    group = _KINDS[kind][0]
    return {ep.name: ep for ep in entry_points(group=group)}


def _names(kind: str) -> list[str]:
    return sorted(set(_REGISTERED[kind]) | set(_entry_points(kind)))


def _resolve(kind: str, spec: str) -> Callable:
    if not isinstance(spec, str) or not spec:
        raise PluginError(repr(spec), f"expected a {kind} name or a module:attribute string")
    cached = _RESOLVED.get((kind, spec))
    if cached is not None:
        return cached
    target = _REGISTERED[kind].get(spec)
    if target is None:
        eps = _entry_points(kind)
        if spec in eps:
            target = eps[spec].value
        elif ":" in spec:
            target = spec
        else:
            raise PluginError(
                spec,
                f"unknown {kind}; expected one of {', '.join(_names(kind))} "
                "or a module:attribute string such as mypkg.search:solve",
            )
    registered = spec in _REGISTERED[kind]
    if isinstance(target, str) and not registered:
        _refuse_foreign(kind, spec, target)
    fn = _load(spec, target) if isinstance(target, str) else target
    if not registered:
        _refuse_foreign(kind, spec, _defined_in(fn))
    _check_callable(kind, spec, fn)
    _RESOLVED[(kind, spec)] = fn
    return fn


def _builtin_targets() -> set[str]:
    """``module:qualname`` of every registered built-in (the package's own methods)."""
    return {
        t
        for table in _REGISTERED.values()
        for t in table.values()
        if isinstance(t, str) and t.startswith("dualarm_cli.")
    }


def _defined_in(fn: Any) -> str | None:
    """``module:qualname`` where a function or class was defined (``None`` for other
    callables, such as instances, whose module says nothing about the code they run)."""
    if not (inspect.isroutine(fn) or inspect.isclass(fn)):
        return None
    module, name = getattr(fn, "__module__", None), getattr(fn, "__qualname__", None)
    return f"{module}:{name}" if isinstance(module, str) and isinstance(name, str) else None


def _refuse_foreign(kind: str, spec: str, where: str | None) -> None:
    """Refuses code of the standard library or the tool's internals as a plugin.

    Such callables often bind the protocol's arguments (``os:path.join`` takes ``*args``)
    and then fail deep inside; only the registered built-ins of the package are taken.

    Args:
        where: A module name or ``module:qualname`` (``None``: nothing to check).
    """
    if where is None or where in _builtin_targets():
        return
    if where.partition(":")[0].startswith(EXAMPLES_PREFIX):
        return
    top = where.partition(":")[0].split(".")[0]
    if top == "dualarm_cli":
        origin = "an internal of dualarm itself"
    elif top in sys.stdlib_module_names or top in sys.builtin_module_names:
        origin = "from Python's standard library"
    else:
        return
    what = "it" if where == spec else where
    raise PluginError(
        spec,
        f"{what} is {origin} and not taken as a plugin; expected one of "
        f"{', '.join(_names(kind))} or your own module:attribute "
        f"(or register it: dualarm_cli.register_{kind}(name, fn))",
    )


def _load(spec: str, target: str) -> Callable:
    if not SPEC_PATTERN.match(target):
        raise PluginError(spec, "expected module:attribute, e.g. mypkg.search:solve")
    module_name, _, attr = target.partition(":")
    cwd = os.getcwd()
    if cwd not in sys.path:  # user modules beside the experiment, as `python -m` finds them
        sys.path.append(cwd)
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        raise PluginError(
            spec, f"module {exc.name!r} not found (is it installed or in the working folder?)"
        ) from None
    except Exception as exc:  # the plugin's own import failed: one line, its message
        raise PluginError(
            spec, f"importing {module_name!r} failed: {type(exc).__name__}: {exc}"
        ) from None
    obj: Any = module
    for part in attr.split("."):
        if not hasattr(obj, part):
            raise PluginError(spec, f"module {module_name!r} has no attribute {attr!r}")
        obj = getattr(obj, part)
    return obj


def _check_callable(kind: str, spec: str, fn: Any) -> None:
    args = _KINDS[kind][1]
    expected = f"a callable ({', '.join(args)})"
    if not callable(fn):
        raise PluginError(spec, f"is a {type(fn).__name__}, not callable; expected {expected}")
    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return  # builtins without a signature: checked when called
    try:
        sig.bind(*args)
    except TypeError as exc:
        raise PluginError(spec, f"wrong signature {sig}: {exc}; expected {expected}") from None
