"""Summary figure of ``dualarm sweep``: best fitness against each axis of the grid."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

#: Characters of tick labels a panel shows upright; more are slanted (long case names).
TICK_CHARS_PER_PANEL = 40


def figure_sweep(table: pd.DataFrame, axes: list[str], title: str = "Sweep"):
    """One panel per axis: every trial's best fitness (eq 9) at its axis value, and the mean.

    Args:
        table: The tidy sweep table (one row per grid point × trial), with a column per
            axis and ``best_fitness``.
        axes: Axis column names, in grid order.
        title: Figure title.
    """
    n = max(len(axes), 1)
    # a panel as wide as its ticks need: one tick per distinct value of its axis
    ticks = [table[a].astype(str).nunique() for a in axes] or [1]
    widths = [max(3.6, 0.35 * k + 1.0) for k in ticks]
    fig, panels = plt.subplots(
        1,
        n,
        figsize=(sum(widths), 4.4 if max(ticks) > 6 else 3.4),
        squeeze=False,
        sharey=True,
        gridspec_kw={"width_ratios": widths},
    )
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
        # many or long values (named cases): slanted and smaller, so they do not overlap
        crowded = len(values) * max(map(len, values)) > TICK_CHARS_PER_PANEL
        ax.set_xticks(
            range(len(values)),
            values,
            rotation=40 if crowded else 0,
            ha="right" if crowded else "center",
            fontsize=7 if crowded else None,
        )
        ax.set(xlabel=axis, title=axis)
        ax.grid(alpha=0.3)
    panels[0][0].set_ylabel("best fitness (eq 9)")
    panels[0][0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return fig
