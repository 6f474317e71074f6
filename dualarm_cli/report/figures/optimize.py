"""Figures of paper §5.2: Figure 5/6 (fitness per generation) and Figure 7(a)–(c)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def figure_fitness(history, title: str, paper_rows: dict | None = None):
    """Best (left) and average (right) fitness per generation of every run and test.

    Each run is one colour: the median over its tests as a line, the range (min–max) as a
    band, each panel on its own log scale (the average runs far above the best). The
    average panel holds only the runs that report a population mean (a mean history
    different from the best's). The paper's final best values (Tables 1–2) are drawn at
    the last generation as a median marker with their range.

    Args:
        history: Rows ``run, test, generation, best_fitness, avg_fitness`` of methods
            whose history is one entry per generation.
        title: Figure title, e.g. "Figure 5".
        paper_rows: Run label → the paper's row (``best``: values per test).
    """
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.8))
    colors = plt.cm.tab10(np.arange(10))
    runs = list(dict.fromkeys(history["run"])) if len(history) else []
    last = int(history["generation"].max()) if len(history) else 0
    for k, run in enumerate(runs):
        h = history[history["run"] == run]
        color = colors[k % 10]
        has_mean = not np.allclose(h["avg_fitness"], h["best_fitness"])
        for ax, col in zip(axes, ("best_fitness", "avg_fitness"), strict=True):
            if col == "avg_fitness" and not has_mean:
                continue
            g = h.groupby("generation")[col]
            gen = np.asarray(g.median().index)
            ax.fill_between(gen, g.min(), g.max(), color=color, alpha=0.18, lw=0)
            n = h["test"].nunique()
            ax.plot(gen, g.median(), color=color, lw=1.4, label=f"{run} ({n} tests)")
        row = (paper_rows or {}).get(run)
        if row is not None:
            vals = np.asarray(row.best, float)
            med = float(np.median(vals))
            axes[0].errorbar(
                [last + 1.5 + 0.8 * k],
                [med],
                yerr=[[med - vals.min()], [vals.max() - med]],
                fmt="D",
                color=color,
                ms=5,
                capsize=3,
            )
    if paper_rows:
        axes[0].plot([], [], "D", color="0.3", label="paper, final best (median, range)")
    names = ("best fitness", "average fitness of the population (runs that report one)")
    for ax, name in zip(axes, names, strict=True):
        ax.set(xlabel="generation", ylabel="fitness (eq 9)", yscale="log", title=name)
        ax.grid(alpha=0.3, which="both")
    if axes[0].get_legend_handles_labels()[0]:
        axes[0].legend(fontsize=8, loc="upper right")
    else:  # no run reported a history (a plugin need not): say so instead of an empty legend
        for ax in axes:
            ax.text(0.5, 0.5, "no run reported a history", ha="center", transform=ax.transAxes)
    fig.suptitle(title + " (line: median over tests; band: range; the GAs per generation)")
    fig.tight_layout()
    return fig


def figure_7(
    t: np.ndarray,
    left: tuple[np.ndarray, ...],
    right: tuple[np.ndarray, ...],
    vmax: float,
    amax: float,
    letters: str = "abc",
) -> list:
    """Figure 7(a)–(c): joint angles, velocities and accelerations of both arms.

    Args:
        t: Time [s], (T,).
        left, right: (q, dq, ddq) of each arm, (T, 7) each [rad, rad/s, rad/s²].
        vmax, amax: The master's limits, drawn as dashed lines on (b) and (c).
        letters: Which of the figures to build.

    Returns:
        The figures named by ``letters``, in that order.
    """
    names = [
        ("a", "joint angle [rad]", None),
        ("b", "joint velocity [rad/s]", vmax),
        ("c", "joint acceleration [rad/s²]", amax),
    ]
    figs = []
    for k, (letter, ylabel, limit) in enumerate(names):
        if letter not in letters:
            continue
        fig, axes = plt.subplots(1, 2, figsize=(10, 3.6), sharey=limit is not None)
        for ax, arm, data in ((axes[0], "left (master)", left), (axes[1], "right (slave)", right)):
            for j in range(data[k].shape[1]):
                ax.plot(t, data[k][:, j], label=f"q{j + 1}", lw=1.2)
            if limit is not None:
                for sign in (1, -1):
                    ax.axhline(sign * limit, color="k", ls="--", lw=0.8)
            ax.set(title=f"{arm}", xlabel="t [s]", ylabel=ylabel)
            ax.grid(alpha=0.3)
        axes[1].legend(fontsize=7, ncol=2)
        fig.suptitle(
            f"Figure 7({letter}): {ylabel.split(' [')[0]} along the best trajectory"
            + (" (dashed: master limit)" if limit is not None else "")
        )
        fig.tight_layout()
        figs.append(fig)
    return figs
