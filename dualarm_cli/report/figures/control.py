"""Figure 8 of the paper (joint errors of PD and of the proposed controller) and companions.

Every function takes arrays — ``(t, e1, e2)`` with ``t`` (n,) [s], ``e1`` (n, 7) [rad],
``e2`` (n, 7) [rad/s] — and returns a matplotlib figure; nothing here runs a simulation.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import pandas as pd

from dualarm_cli.report.figures.legends import pin_best

COLORS = plt.cm.tab10(np.arange(7))


def _joints(ax, t, y, ylabel: str, title: str) -> None:
    for j in range(y.shape[1]):
        ax.plot(t, y[:, j], lw=0.8, color=COLORS[j], label=f"joint {j + 1}")
    ax.set(xlabel="t [s]", ylabel=ylabel, title=title)
    ax.grid(alpha=0.3)


def figure_8(baseline, proposed, baseline_label: str, proposed_label: str):
    """Figure 8 (a)–(d): position and velocity errors of PD (a, b) and the proposed law (c, d)."""
    # one y scale per column: PD's and the proposed law's errors compare at a glance
    fig, axes = plt.subplots(2, 2, figsize=(12, 7), sharex=True, sharey="col")
    for row, ((t, e1, e2), label, (pa, pb)) in enumerate(
        ((baseline, baseline_label, ("(a)", "(b)")), (proposed, proposed_label, ("(c)", "(d)")))
    ):
        _joints(axes[row, 0], t, e1, "e1 = θ − θd [rad]", f"{pa} {label}: joint angle error")
        _joints(axes[row, 1], t, e2, "θ̇ − θ̇d [rad/s]", f"{pb} {label}: joint velocity error")
    axes[0, 0].legend(ncol=4, fontsize=7, loc="upper right")
    fig.suptitle("Figure 8: comparison of control methods (same scale in each column)")
    fig.tight_layout()
    return fig


def error_pair(run, label: str, pa: str, pb: str):
    """Position and velocity errors of one run, side by side."""
    t, e1, e2 = run
    fig, axes = plt.subplots(1, 2, figsize=(12, 3.6), sharex=True)
    _joints(axes[0], t, e1, "e1 [rad]", f"{pa} {label}: joint angle error".strip())
    _joints(axes[1], t, e2, "θ̇ − θ̇d [rad/s]", f"{pb} {label}: joint velocity error".strip())
    legend = axes[0].legend(ncol=4, fontsize=7)
    fig.tight_layout()
    pin_best(legend)
    return fig


def barrier_usage(e1: np.ndarray, ka: np.ndarray, kb: np.ndarray) -> np.ndarray:
    """How much of its barrier each joint's error uses: ``e1/k_b`` where ``e1 ≥ 0``, else
    ``e1/k_a`` (eq 14's ``(−k_a, k_b)``; ±1 is the barrier), (n, 7) from (n, 7) each."""
    return np.where(e1 >= 0, e1 / kb, e1 / ka)


def barrier_figure(t, e1, bounds, label: str):
    """Every joint's error inside its time-varying barrier (−k_a, k_b), eq (14).

    (a) the barrier and all seven errors on one scale (one band when the bounds are the
    same for every joint, as for the §6 test's common θd); (b) what differs between the
    joints: the share of its barrier each error uses, ``e1/k_b`` or ``e1/k_a``, its largest
    value and the smallest margin per joint in the legend (outside the axes).
    """
    n = len(t)
    ka, kb = bounds.ka[:n], bounds.kb[:n]
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(10, 7.5), sharex=True)
    if np.allclose(ka, ka[:, :1]) and np.allclose(kb, kb[:, :1]):
        top.fill_between(t, -ka[:, 0], kb[:, 0], color="0.9", label="(−k_a, k_b), every joint")
    else:
        for j in range(e1.shape[1]):
            top.plot(t, kb[:, j], "--", color=COLORS[j], lw=0.7)
            top.plot(t, -ka[:, j], ":", color=COLORS[j], lw=0.7)
    usage = barrier_usage(e1, ka, kb)
    margin = np.minimum(kb - e1, e1 + ka).min(axis=0)
    for j in range(e1.shape[1]):
        top.plot(t, e1[:, j], color=COLORS[j], lw=0.9)
        bottom.plot(
            t,
            usage[:, j],
            color=COLORS[j],
            lw=0.9,
            label=f"joint {j + 1}: max {np.abs(usage[:, j]).max():.3g}, "
            f"margin ≥ {margin[j]:.3g} rad",
        )
    top.set(ylabel="e1 [rad]", title=f"(a) {label}: e1 of every joint inside the barrier")
    top.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    bottom.axhline(0.0, color="0.5", lw=0.6)
    bottom.set(
        xlabel="t [s]",
        ylabel="e1 / k_b  (e1 < 0: e1 / k_a)",
        title="(b) the share of its barrier each joint's error uses (±1: the barrier)",
    )
    bottom.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    for ax in (top, bottom):
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def gravity_figure(runs: dict, t_full, bounds):
    """Joint-2 and joint-4 errors of the barrier PD with and without the gravity model."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6))
    for ax, j in zip(axes, (1, 3), strict=True):
        for label, (t, e1, _) in runs.items():
            ax.plot(t, e1[:, j], lw=1, label=label)
        ax.plot(t_full, bounds.kb[:, j], "k--", lw=0.8, label="k_b")
        ax.plot(t_full, -bounds.ka[:, j], "k:", lw=0.8, label="−k_a")
        ax.set(xlabel="t [s]", ylabel="e1 [rad]", title=f"joint {j + 1}: gravity model or not")
        ax.grid(alpha=0.3)
    # below both panels: inside, it covers the "as printed" run's excursion
    handles, _ = axes[0].get_legend_handles_labels()
    fig.legend(handles=handles, fontsize=7, ncol=2, loc="lower center")
    fig.tight_layout(rect=(0, 0.15, 1, 1))
    return fig


def robustness_figure(
    table: pd.DataFrame,
    labels: dict[str, str] | None = None,
    title: str = "Robustness",
):
    """Worst max |e1| per case and run (log scale); hatched bars are runs that blew up.

    ``labels``: legend text per run name (default the names).
    """
    cases = list(dict.fromkeys(table["case"]))
    runs = list(dict.fromkeys(table["run"]))
    labels = labels or {}
    # wide enough that two neighbouring stopped bars' 8 pt labels do not overlap
    fig, ax = plt.subplots(figsize=(max(12.0, 1.6 * len(cases)), 5.2))
    width = 0.8 / len(runs)
    for i, run in enumerate(runs):
        sub = table[table["run"] == run].set_index("case").reindex(cases)
        x = np.arange(len(cases)) + i * width
        bars = ax.bar(x, sub["max_abs_e1_rad"], width, label=labels.get(run, run))
        stops = sub["outcome"] if "outcome" in sub else sub["status"]
        for bar, status, margin, stop in zip(
            bars, sub["status"], sub["min_barrier_margin_rad"], stops, strict=True
        ):
            if isinstance(status, str) and status != "ok":
                bar.set_hatch("//")
                # the bar is the error up to the stop: name the stop inside it
                text = str(stop).replace("barrier exit", "barrier").replace("joint limit", "limit")
                ax.annotate(
                    text.replace(" at t = ", " ").replace(" (joint ", ", j").rstrip(")"),
                    (bar.get_x() + bar.get_width() / 2, bar.get_height()),
                    xytext=(0, -3),
                    textcoords="offset points",
                    rotation=90,
                    fontsize=8,
                    ha="center",
                    va="top",
                    bbox={"boxstyle": "round,pad=0.15", "fc": "white", "ec": "none", "alpha": 0.8},
                )
            if margin < 0:
                bar.set_edgecolor("red")
                bar.set_linewidth(1.5)
    names = [c.replace("plant_", "plant: ") for c in cases]  # a plant that is not the model
    ax.set_xticks(
        np.arange(len(cases)) + 0.4 - width / 2,
        names,
        rotation=20,
        ha="right",
        rotation_mode="anchor",
    )
    ax.set(
        yscale="log",
        ylabel="max |e1| over joints [rad]",
        title=f"{title} (hatched: stopped — barrier left or joint limit)",
    )
    from matplotlib.patches import Patch

    handles, _ = ax.get_legend_handles_labels()
    handles += [
        Patch(facecolor="white", edgecolor="0.3", hatch="//", label="stopped early"),
        Patch(facecolor="white", edgecolor="red", linewidth=1.5, label="left the bounds"),
    ]
    ax.legend(handles=handles, fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    return fig
