"""Calls into a plugin (optimizer or controller): its failure becomes one line naming it.

Every call that crosses a plugin protocol (an optimizer's ``solve``, a controller's
factory, ``start`` and ``torque``) runs inside :func:`plugin_call`. Whatever the plugin
raises — an exception, ``SystemExit``, a :class:`~dualarm_cli.errors.DualarmError` from
the library it called — becomes a :class:`~dualarm_cli.errors.PluginError` naming the
plugin, the call and the exception's type and message, with the plugin's traceback kept
for ``dualarm --debug``; ``KeyboardInterrupt`` becomes a
:class:`~dualarm_cli.errors.PluginInterrupt`, an interruption of the run. What a plugin
returns is checked by the protocol's own module; :func:`real_array` converts an array.
"""

from __future__ import annotations

import traceback
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import numpy as np

from dualarm_cli.errors import PluginError, PluginInterrupt

#: Longest exception message quoted in the one line [characters].
MAX_MESSAGE = 300


def describe(exc: BaseException) -> str:
    """``Type: message`` of an exception, on one line and at most :data:`MAX_MESSAGE` long."""
    if isinstance(exc, SystemExit):
        return f"SystemExit({exc.code!r})"
    text = " ".join(str(exc).split())
    if len(text) > MAX_MESSAGE:
        text = text[: MAX_MESSAGE - 1] + "…"
    return f"{type(exc).__name__}: {text}" if text else type(exc).__name__


def failure(spec: str, call: str, exc: BaseException) -> BaseException:
    """The error to raise for ``exc`` escaping ``call`` of the plugin ``spec``.

    A :class:`PluginError` that already names ``spec`` (raised by the tool's side of the
    protocol inside the call, e.g. a fitness called with the wrong shape) is kept as is.
    """
    if isinstance(exc, PluginInterrupt):
        return exc
    if isinstance(exc, KeyboardInterrupt):
        return PluginInterrupt(spec, call)
    if isinstance(exc, PluginError) and exc.spec == spec:
        return exc
    text = "".join(traceback.format_exception(exc))
    return PluginError(spec, f"{call} raised {describe(exc)}", text)


@contextmanager
def plugin_call(spec: str, call: str) -> Iterator[None]:
    """Runs the block as a call into the plugin ``spec``; see :func:`failure`.

    Args:
        spec: The plugin's name or ``module:attribute`` string.
        call: What is called, for the message: ``solve``, ``start()``, ``the factory``.

    Raises:
        PluginError: The plugin raised an exception or ``SystemExit``.
        PluginInterrupt: The plugin raised ``KeyboardInterrupt``.
    """
    try:
        yield
    except (Exception, SystemExit, KeyboardInterrupt) as exc:
        raise failure(spec, call, exc) from None


def real_array(value: Any) -> np.ndarray | None:
    """``value`` as a C-contiguous float64 array, or ``None`` when it holds anything but
    real numbers (strings, objects, complex numbers, ragged lists, an ``__array__`` that
    raises)."""
    try:
        a = np.asarray(value)
    except Exception:
        return None
    if a.dtype.kind not in "iuf":
        return None
    return np.ascontiguousarray(a, dtype=np.float64)
