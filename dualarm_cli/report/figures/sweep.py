"""Summary figure of ``dualarm sweep``: best fitness against each axis of the grid."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd


def figure_sweep(table: pd.DataFrame, axes: list[str], title: str = "Sweep"):
    """One panel per axis: every trial's best fitness (eq 9) at its axis value, and the mean.

    Args:
        table: The tidy sweep table (one row per grid point × trial), with a column per
            axis and ``best_fitness``.
        axes: Axis column names, in grid order.
        title: Figure title.
    """
    n = max(len(axes), 1)
    fig, panels = plt.subplots(1, n, figsize=(3.6 * n, 3.4), squeeze=False, sharey=True)
    for ax, axis in zip(panels[0], axes, strict=False):
        values = list(dict.fromkeys(table[axis].astype(str)))
        pos = {v: i for i, v in enumerate(values)}
        x = table[axis].astype(str).map(pos).to_numpy(float)
        spread = 0.25 * ((np.arange(len(table)) % 7) / 6.0 - 0.5)
        ax.scatter(x + spread, table["best_fitness"], s=14, alpha=0.6, color="tab:blue")
        means = table.groupby(table[axis].astype(str), sort=False)["best_fitness"].mean()
        ax.plot(
            [pos[v] for v in means.index], means.to_numpy(), "o-", color="tab:red", label="mean"
        )
        ax.set_xticks(range(len(values)), values)
        ax.set(xlabel=axis, title=axis)
        ax.grid(alpha=0.3)
    panels[0][0].set_ylabel("best fitness (eq 9)")
    panels[0][0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return fig
