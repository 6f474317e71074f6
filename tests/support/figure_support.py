"""Figures drafted instead of drawn, for tests that check a stage's outputs other than figures.

matplotlib's text layout and rasterizing (each figure's ``tight_layout``, then the PNG and PDF
``savefig`` of :meth:`dualarm_cli.runtime.io.RunWriter.save_figure`) are most of a short stage's
time: 11 of 16 s of a 0.2 s ``dualarm control`` run. While drafting, a stage still calls
every figure function with its real arrays, so a plotting call that raises still fails the
test, and each ``<name>.png`` / ``<name>.pdf`` is written as a placeholder, so the run folder
and its manifest list the same files. The stages' own figure tests draw for real.
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

#: What a drafted figure's PNG and PDF hold instead of the drawing.
DRAFT_FIGURE = (
    b"figure drafted by tests/support/figure_support.py: built on the run's data, not drawn\n"
)


@contextmanager
def drafting_figures() -> Iterator[None]:
    """Inside the block, figures are built but neither laid out nor drawn (any scope)."""
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    from dualarm_cli.runtime import files
    from dualarm_cli.runtime.io import RunWriter

    def save_figure(self: RunWriter, name: str, fig: Figure) -> None:
        assert isinstance(fig, Figure) and fig.axes, f"{name}: not a figure with axes"
        for suffix in ("png", "pdf"):
            self.path(f"{name}.{suffix}").write_bytes(DRAFT_FIGURE)
        plt.close(fig)

    def save_figure_files(fig: Figure, png, pdf) -> None:  # what worker processes call
        assert isinstance(fig, Figure) and fig.axes, f"{png}: not a figure with axes"
        for path in (png, pdf):
            Path(path).write_bytes(DRAFT_FIGURE)
        plt.close(fig)

    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(RunWriter, "save_figure", save_figure)
        mp.setattr(files, "save_figure_files", save_figure_files)
        mp.setattr(Figure, "tight_layout", lambda self, *args, **kwargs: None)
        yield
