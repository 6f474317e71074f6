"""A legend pinned to matplotlib's ``best`` place draws exactly as one that searches."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pytest

from dualarm_cli.report.figures.legends import pin_best
from dualarm_cli.runtime.files import save_figure_files


def _figure(corner_data: str, n: int = 3000):
    """Two axes whose lines leave one place free (the best place differs per figure)."""
    t = np.linspace(0.0, 1.0, n)
    fig, axes = plt.subplots(1, 2, figsize=(8, 3))
    legends = []
    for ax, shift in zip(axes, (0.0, 0.5), strict=True):
        for j in range(4):
            y = {"low": 0.2 * t + 0.05 * j, "high": 1.0 - 0.2 * t - 0.05 * j}[corner_data]
            ax.plot(t, y + shift * np.sin(20 * t), label=f"joint {j + 1}")
        legends.append(ax.legend(fontsize=7))
    fig.tight_layout()
    return fig, legends


@pytest.mark.parametrize("corner_data", ["low", "high"])
def test_pinned_legend_draws_where_the_search_puts_it(tmp_path, corner_data):
    searching, _ = _figure(corner_data)
    save_figure_files(searching, tmp_path / "best.png", tmp_path / "best.pdf")
    pinned, legends = _figure(corner_data)
    codes = [pin_best(legend) for legend in legends]
    assert all(code != 0 for code in codes)
    save_figure_files(pinned, tmp_path / "pinned.png", tmp_path / "pinned.pdf")
    for ext in ("png", "pdf"):
        assert (tmp_path / f"pinned.{ext}").read_bytes() == (tmp_path / f"best.{ext}").read_bytes()


def test_pinned_places_follow_the_data():
    low = [pin_best(legend) for legend in _figure("low")[1]]
    high = [pin_best(legend) for legend in _figure("high")[1]]
    plt.close("all")
    assert low != high  # the data decides the place, not a fixed default
