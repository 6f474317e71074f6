"""How every command ends: a summary, or one line on stderr and an exit code.

A :class:`~dualarm_cli.errors.DualarmError` is one line and exit 2 (with ``--debug``, a
plugin's own traceback follows it); an interruption — Ctrl-C, or a plugin raising
``KeyboardInterrupt`` — is one line saying what was kept, and exit 130.
"""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable
from pathlib import Path

import typer
from rich.console import Console

from dualarm_cli.errors import DualarmError, PluginInterrupt

err_console = Console(stderr=True)
out_console = Console()


class State:
    debug = False


class _StderrHandler(logging.StreamHandler):
    """Writes to the ``sys.stderr`` of the moment, not the one it was made with: a live
    progress display swaps it for a proxy that prints above the bar, so a log line never
    lands on the bar's line."""

    @property
    def stream(self):
        return sys.stderr

    @stream.setter
    def stream(self, value) -> None:  # the base class sets it; the property decides
        pass


def _setup_logging(quiet: bool) -> None:
    logging.basicConfig(
        level=logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
        handlers=[_StderrHandler()],
        force=True,
    )
    logging.getLogger("dualarm_cli").setLevel(logging.WARNING if quiet else logging.INFO)


def run_guarded(
    fn: Callable[[], dict | None],
    quiet: bool,
    cache: bool = True,
    results: Path | None = None,
) -> None:
    """Runs a stage; one-line error and exit 2 on a :class:`DualarmError`.

    Args:
        fn: The stage. quiet: No summary. cache: Whether the run uses the result cache
            (``--no-cache`` turns it off), for what an interruption says was kept.
        results: The results folder of ``reproduce``, whose cache is beside it
            (:func:`~dualarm_cli.runtime.cache.cache_beside`), for the same line.
    """
    _setup_logging(quiet)
    try:
        summary = fn()
    except DualarmError as exc:
        log_path = getattr(exc, "log_path", None)
        kept = f"; log kept in {log_path}, the previous results untouched" if log_path else ""
        err_console.print(f"error: {exc}{kept}", markup=False, highlight=False, soft_wrap=True)
        detail = getattr(exc, "plugin_traceback", "")
        if State.debug and detail:
            err_console.print(detail, markup=False, highlight=False, end="", soft_wrap=True)
        raise typer.Exit(code=2) from None
    except KeyboardInterrupt as exc:
        line = _interrupted_line(cache, results)
        if isinstance(exc, PluginInterrupt):
            line = f"{exc}; {line}"
        err_console.print(line, markup=False, highlight=False, soft_wrap=True)
        raise typer.Exit(code=130) from None
    if summary and not quiet:
        from dualarm_cli.report.console import print_summary

        summary = dict(summary)
        print_summary(out_console, summary, summary.pop("_written", []))


def _interrupted_line(use_cache: bool = True, results: Path | None = None) -> str:
    """What an interrupted run kept and how to resume it (one line)."""
    from dualarm_cli.runtime.cache import ResultCache, cache_beside

    if results is None:
        cache = ResultCache.from_env()
    else:
        with cache_beside(results):
            cache = ResultCache.from_env()
    kept = (
        f"finished trials and simulations are kept in the result cache {cache.root}; run the "
        "same command again to resume"
        if cache.enabled and use_cache
        else "the result cache is off, so a re-run starts over"
    )
    return f"interrupted: nothing was published and earlier results are untouched; {kept}"
