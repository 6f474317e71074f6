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


#: Curves closer than this fraction of the panel's range are one line on the page.
COINCIDENT_FRACTION = 2e-3
#: Line styles of joints whose curves coincide, in turn: each later one thinner and
#: broken, so the earlier ones show through its gaps.
COINCIDENT_STYLES = (
    {"lw": 3.0},
    {"lw": 1.8, "ls": (0, (5, 4))},
    {"lw": 1.2, "ls": (0, (1, 2.5))},
    {"lw": 1.0, "ls": (0, (7, 2, 1, 2))},
)


def joint_styles(x: np.ndarray) -> list[tuple[str, dict]]:
    """A legend label and line style per joint of ``x`` (T, 7): a joint whose curve is
    another's to within :data:`COINCIDENT_FRACTION` of the plotted range (the same line at
    the figure's resolution) is named with it (``q7 = q1``) and drawn thinner and broken
    over it, so every joint stays visible."""
    tol = COINCIDENT_FRACTION * max(float(np.ptp(x)), 1e-12)
    first: list[int] = []  # per joint, the first joint of its group of coinciding curves
    for j in range(x.shape[1]):
        same = next((i for i in range(j) if np.max(np.abs(x[:, j] - x[:, i])) <= tol), None)
        first.append(j if same is None else first[same])
    out = []
    for j, head in enumerate(first):
        if first.count(head) == 1:
            out.append((f"q{j + 1}", {"lw": 1.2}))
            continue
        rank = first[:j].count(head)
        label = f"q{j + 1}" if rank == 0 else f"q{j + 1} = q{head + 1}"
        out.append((label, dict(COINCIDENT_STYLES[min(rank, len(COINCIDENT_STYLES) - 1)])))
    return out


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
            for j, (label, style) in enumerate(joint_styles(data[k])):
                ax.plot(t, data[k][:, j], label=label, **style)
            if limit is not None:
                for sign in (1, -1):
                    ax.axhline(sign * limit, color="k", ls="--", lw=0.8)
            ax.set(title=f"{arm}", xlabel="t [s]", ylabel=ylabel)
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7, ncol=2)  # per arm: which of its joints coincide
        fig.suptitle(
            f"Figure 7({letter}): {ylabel.split(' [')[0]} along the best trajectory"
            + (" (dashed: master limit)" if limit is not None else "")
        )
        fig.tight_layout()
        figs.append(fig)
    return figs
