"""Log lines go to the ``sys.stderr`` of the moment, so a live progress display (which
swaps it for a proxy printing above the bar) never gets a log line on its bar's line."""

from __future__ import annotations

import io
import logging
import sys

from dualarm_cli.cli.guard import _setup_logging


def test_a_log_line_goes_to_the_current_stderr(monkeypatch):
    _setup_logging(quiet=False)
    swapped = io.StringIO()
    monkeypatch.setattr(sys, "stderr", swapped)  # as rich's Live does while a bar is shown
    logging.getLogger("dualarm_cli.test").info("between two bar updates")
    assert swapped.getvalue() == "INFO dualarm_cli.test: between two bar updates\n"


def test_a_rich_progress_bar_prints_a_log_line_above_itself():
    from rich.console import Console
    from rich.progress import Progress

    _setup_logging(quiet=False)
    screen = io.StringIO()
    console = Console(file=screen, force_terminal=True, width=80, color_system=None)
    with Progress(console=console, transient=True) as progress:
        task = progress.add_task("work", total=2)
        progress.advance(task)
        logging.getLogger("dualarm_cli.test").info("half way")
        progress.advance(task)
    lines = screen.getvalue().replace("\r", "\n").split("\n")
    hit = [ln for ln in lines if "half way" in ln]
    assert hit and all("work" not in ln for ln in hit), lines
