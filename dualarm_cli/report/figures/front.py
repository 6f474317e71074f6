"""The time–jerk front of eq (9) with every method's trials and toppra's bound (beyond §5.2)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd


def figure_front(
    front: pd.DataFrame,
    trials: pd.DataFrame,
    weights: tuple[float, float],
    toppra_t_f: float | None,
    levels: dict[str, float],
):
    """∫jerk² against t_f: the front, every trial, toppra's t_f and fitness level sets.

    Args:
        front: Rows ``weight_jerk, paper_weight, t_f_s, jerk_integral`` (one per weight).
        trials: Rows ``run, t_f_s, jerk_integral`` (every trial of every method).
        weights: (w1, w2) of eq (9) at the paper's weights, for the level sets.
        toppra_t_f: Toppra's time-optimal t_f [s] (a vertical line), or ``None``.
        levels: Label → fitness value drawn as the level set ``w1 t² + w2 S2 = value``.
    """
    fig, ax = plt.subplots(figsize=(11, 5.5))
    n = len(front)
    line = {"color": "k", "ms": 3.5, "lw": 1.2, "label": f"front of eq (9) over {n} jerk weights"}
    ax.plot(front["t_f_s"], front["jerk_integral"], "-o", **line)
    at = front[front["paper_weight"]]
    star = {"color": "crimson", "ms": 14, "zorder": 3, "label": "front at the paper's weights"}
    ax.plot(at["t_f_s"], at["jerk_integral"], "*", **star)
    colors = plt.cm.tab10(np.arange(10))
    for k, run in enumerate(dict.fromkeys(trials["run"])):
        g = trials[trials["run"] == run]
        ax.plot(
            g["t_f_s"],
            g["jerk_integral"],
            "s^vD<>ph"[k % 8],
            color=colors[k % 10],
            ms=6,
            alpha=0.8,
            ls="none",
            zorder=4,
            label=f"{run} ({len(g)} trials)",
        )
    w1, w2 = weights
    t_hi = float(max(front["t_f_s"].max(), trials["t_f_s"].max() if len(trials) else 0.0))
    for k, (label, level) in enumerate(levels.items()):
        t = np.linspace(0.05, np.sqrt(level / w1), 400)[:-1]
        ax.plot(
            t,
            (level - w1 * t**2) / w2,
            ls=(0, (4, 2 + 2 * k)),
            color="0.45",
            lw=1,
            label=f"{label}: f = {level:g}",
        )
    if toppra_t_f is not None:
        ax.axvline(
            toppra_t_f,
            color="tab:green",
            ls="--",
            lw=1.2,
            label="toppra's time-optimal t_f (fixed path)",
        )
    lo = float(front["jerk_integral"].min())
    ax.set(
        xlabel="t_f [s]",
        ylabel="∫ jerk² dt summed over joints [rad²/s⁵]",
        yscale="log",
        xlim=(0.0, 1.05 * t_hi),
        ylim=(0.5 * lo, None),
        title="Time against jerk: the front of eq (9) and every method's trials",
    )
    ax.grid(alpha=0.3, which="both")
    # outside the axes: the trials lie anywhere in the plane
    ax.legend(fontsize=7.5, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    fig.tight_layout()
    return fig
