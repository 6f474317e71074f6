"""One optimizer run through the protocol of :mod:`dualarm_cli.optimize.protocol`, checked.

:func:`call_optimizer` counts the evaluations, times the run and, for a plugged-in method
(anything but the package's own built-ins of :mod:`dualarm_cli.plugins.registry`), turns
what it raised into one :class:`~dualarm_cli.errors.PluginError` line and checks what it
returned: the type, the shape and finiteness of the best vector, its bounds, the histories.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from dualarm_cli.errors import PluginError
from dualarm_cli.optimize.protocol import EvaluationCounter, SearchResult
from dualarm_cli.optimize.result import (
    BatchFitness,
    Bounds,
    OptimizerResult,
    spread_evaluations,
)
from dualarm_cli.plugins import registry
from dualarm_cli.runtime.plugin_calls import plugin_call, real_array


def call_optimizer(
    name: str,
    solve: Callable,
    fitness: BatchFitness,
    bounds: Bounds,
    rng: np.random.Generator,
    budget: int,
    settings: Mapping[str, Any],
) -> OptimizerResult:
    """Runs one method through the protocol and checks what it returned.

    Args:
        name: The method's name or ``module:attribute`` string (for messages and tables).
        solve: The resolved callable (:func:`dualarm_cli.plugins.registry.get_optimizer`).
        fitness, bounds, rng, budget, settings: As in the module docstring.

    Returns:
        An :class:`OptimizerResult` with the evaluations counted here and the wall time.

    Raises:
        PluginError: the result is not one of the accepted types, or its best vector has
            the wrong shape, is not finite, or lies outside the bounds.
    """
    n = len(bounds.lower)
    counter = EvaluationCounter(fitness, n, name)
    start = time.perf_counter()
    frozen = MappingProxyType(dict(settings))
    if registry.is_builtin("optimizer", name):  # the package's own: its errors as they are
        res = solve(counter, bounds, rng, int(budget), frozen)
        if res.history_evaluations is None:
            counts = spread_evaluations(len(res.history_best), res.evaluations)
            res = dataclasses.replace(res, history_evaluations=counts)
        return res
    with plugin_call(name, "solve"):
        out = solve(counter, bounds, rng, int(budget), frozen)
    wall = time.perf_counter() - start
    if isinstance(out, OptimizerResult):
        out = SearchResult(
            out.best,
            out.best_fitness,
            out.evaluations,
            out.history_best,
            out.history_mean,
            out.final_mean_fitness,
            out.history_evaluations,
        )
    if isinstance(out, Mapping):
        try:
            out = SearchResult(**out)
        except TypeError as exc:
            raise PluginError(
                name, f"returned a mapping that is not a SearchResult: {exc}"
            ) from None
    if not isinstance(out, SearchResult):
        raise PluginError(
            name,
            f"returned {type(out).__name__}; expected a SearchResult "
            "(best, best_fitness, evaluations, history_best, history_mean)",
        )
    best = real_array(out.best)
    if best is None:
        raise PluginError(name, f"returned a best of {type(out.best).__name__}, not numbers")
    if best.shape != (n,):
        raise PluginError(name, f"returned best of shape {best.shape}; expected ({n},)")
    if not np.all(np.isfinite(best)):
        raise PluginError(name, "returned a best vector that is not finite")
    if np.any(best < bounds.lower - 1e-12) or np.any(best > bounds.upper + 1e-12):
        raise PluginError(name, "returned a best vector outside the interval bounds")
    best = bounds.clip(best)
    if out.best_fitness is None:
        f_best = float(counter(best))
    else:
        f_best = _number(name, out.best_fitness, "best_fitness")
    hist_b = _history(name, out.history_best, "history_best")
    hist_m = _history(name, out.history_mean, "history_mean")
    if hist_m is None and hist_b is not None:
        hist_m = hist_b
    if hist_b is not None and hist_m is not None and len(hist_m) != len(hist_b):
        raise PluginError(
            name,
            f"returned history_mean of {len(hist_m)} entries and history_best of "
            f"{len(hist_b)}; expected one mean per best entry",
        )
    hist_b = hist_b if hist_b is not None else np.array([f_best])
    counts = _counts(name, out.history_evaluations, len(hist_b), counter.evaluations)
    mean = out.final_mean_fitness
    return OptimizerResult(
        name,
        best,
        f_best,
        _number(name, mean, "final_mean_fitness") if mean is not None else f_best,
        hist_b,
        hist_m if hist_m is not None else np.array([f_best]),
        counter.evaluations,
        wall,
        counts,
    )


def _counts(name: str, values, entries: int, evaluations: int) -> np.ndarray:
    """``history_evaluations`` checked (one non-decreasing count ≥ 0 per entry), or the
    even spread of :func:`spread_evaluations` when the method gave none."""
    if values is None:
        return spread_evaluations(entries, evaluations)
    a = real_array(values)
    if a is None:
        raise PluginError(name, "returned history_evaluations that are not numbers")
    a = a.ravel()
    if len(a) != entries or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise PluginError(
            name,
            f"returned {len(a)} history_evaluations for {entries} history entries; "
            "expected one finite count ≥ 0 per entry",
        )
    if np.any(np.diff(a) < 0):
        raise PluginError(name, "returned history_evaluations that decrease")
    return a.astype(np.int64)


def _number(name: str, value: Any, field: str) -> float:
    """``value`` as one float (a 0-d or one-element array too); NaN is allowed (eq (9)
    penalties may make it so) but not text or objects."""
    a = real_array(value)
    if a is None or a.size != 1:
        raise PluginError(name, f"returned {field} = {value!r:.60}; expected one number")
    return float(a.ravel()[0])


def _history(name: str, values, field: str) -> np.ndarray | None:
    if values is None:
        return None
    a = real_array(values)
    if a is None:
        raise PluginError(name, f"returned a {field} of {type(values).__name__}, not numbers")
    h = a.ravel()
    if len(h) == 0 or not np.all(np.isfinite(h)):
        raise PluginError(name, f"returned an empty or non-finite {field}")
    return h
