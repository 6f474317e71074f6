"""Convergence per evaluation: best fitness of eq (9) against evaluations, every method.

Beyond the paper's Figures 5–6 (§5.2, per generation): one axis of evaluations puts the
GAs, the references and the equal-budget peers on the same scale whatever their
history's entries are (generations, batches, improvements). Each history entry is a
(cumulative evaluations, fitness) pair; a trial's curve is its best so far, a step
function, read on a common log grid of evaluations.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd


def best_so_far_on(counts: np.ndarray, best: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """A trial's best so far at each grid count (NaN before its first entry).

    Args:
        counts: Cumulative evaluations of the history entries (H,), non-decreasing.
        best: Fitness at the entries (H,) (need not be monotone: SGA keeps no elite).
        grid: Evaluation counts to read at (G,).

    Returns:
        (G,) values; after the trial's last entry its final best.
    """
    running = np.minimum.accumulate(np.asarray(best, float))
    i = np.searchsorted(np.asarray(counts), grid, side="right") - 1
    out = np.where(i >= 0, running[np.clip(i, 0, None)], np.nan)
    return out


def convergence_curves(history: pd.DataFrame, points: int = 200) -> dict[str, tuple]:
    """Run → (grid, median, min, max) over its tests, on the run's own log grid up to its
    largest count (a grid count before a test's first entry leaves that test out)."""
    out = {}
    for run, h in history.groupby("run", sort=False):
        top = max(float(h["evaluations"].max()), 1.0)
        grid = np.unique(np.geomspace(1.0, top, points).round())
        curves = np.array(
            [
                best_so_far_on(t["evaluations"].to_numpy(), t["best_fitness"].to_numpy(), grid)
                for _, t in h.groupby("test")
            ]
        )
        seen = ~np.isnan(curves).all(axis=0)
        c = curves[:, seen]
        out[run] = (grid[seen], np.nanmedian(c, 0), np.nanmin(c, 0), np.nanmax(c, 0))
    return out


def figure_convergence(history: pd.DataFrame, title: str = "Convergence per evaluation"):
    """Best fitness against evaluations, log–log, every run: median line, min–max band.

    Args:
        history: Rows ``run, test, evaluations, best_fitness`` (``history.csv``).
        title: Figure title.
    """
    fig, ax = plt.subplots(figsize=(8, 5))
    colors = plt.cm.tab20(np.arange(20))
    curves = convergence_curves(history) if len(history) else {}
    for k, (run, (grid, med, lo, hi)) in enumerate(curves.items()):
        n = history.loc[history["run"] == run, "test"].nunique()
        color = colors[k % 20]
        ax.fill_between(grid, lo, hi, color=color, alpha=0.15, lw=0, step="post")
        ax.step(grid, med, where="post", color=color, lw=1.3, label=f"{run} ({n})")
    ax.set(xscale="log", yscale="log", xlabel="fitness evaluations", ylabel="best eq (9)")
    ax.grid(alpha=0.3, which="both")
    if curves:
        ax.legend(fontsize=7, loc="upper right", ncol=2)
    else:
        ax.text(0.5, 0.5, "no history", ha="center", transform=ax.transAxes)
    ax.set_title(title + " (line: median over tests; band: range)")
    fig.tight_layout()
    return fig
