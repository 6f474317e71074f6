"""One figure to draw from its arrays, and the call that draws and saves it (in a worker).

A stage lists its figures as :class:`FigureTask` items and hands them to a pool of worker
processes (:func:`dualarm_cli.runtime.pool.map_shared`) with :func:`draw_figure`: each
figure is a pure function of its arguments, so where it is drawn changes no byte of it.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, NamedTuple

from dualarm_cli.runtime import files


class FigureTask(NamedTuple):
    """One figure to draw: its file name, the function that builds it and its arguments."""

    name: str
    build: Callable[..., Any]
    args: tuple


def draw_figure(_shared: Any, item: tuple[FigureTask, tuple]) -> None:
    """Builds one figure and saves it to its ``(png, pdf)`` paths (runs in a worker;
    :func:`dualarm_cli.runtime.files.save_figure_files` is looked up at the call, so that a test
    can replace it)."""
    task, paths = item
    files.save_figure_files(task.build(*task.args), *paths)
