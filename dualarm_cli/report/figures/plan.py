"""Figure 7(d) of the paper: both flange paths in 3-D, and how straight they are."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

#: Half-width [m] of the 3-D view's x and y axes around the paths: the paths are straight to
#: about 1e-12 m, so autoscaling would zoom into round-off and print an offset.
VIEW_HALF_WIDTH_M = 0.1
#: A deviation below this many machine epsilons of the coordinates' size is round-off:
#: the straightness panel then says so instead of plotting the round-off's jitter.
ROUND_OFF_ULPS = 1000.0
#: Smallest unit of the straightness panel: below a micrometre nothing is to be seen.
FLOOR_UNIT = ("µm", 1e6)


def _deviation(p: np.ndarray) -> np.ndarray:
    """Distance [m] of each point of ``p`` (n, 3) from the straight line through its ends."""
    d = p[-1] - p[0]
    u = d / np.linalg.norm(d)
    rel = p - p[0]
    return np.linalg.norm(rel - np.outer(rel @ u, u), axis=1)


_UNITS = (("m", 1.0), ("mm", 1e3), ("µm", 1e6), ("nm", 1e9), ("pm", 1e12), ("fm", 1e15))


def _unit(largest_m: float) -> tuple[str, float]:
    """The largest length unit in which ``largest_m`` is at least 1 (down to femtometres)."""
    for name, scale in _UNITS:
        if largest_m * scale >= 1.0:
            return name, scale
    return _UNITS[-1]


def figure_7d(dual, res):
    """(left) desired master path and both flanges' paths from the solved joints (world
    frame); (right) each flange's distance from a straight line, in a unit that fits."""
    p_left = np.array([dual.left.fk(q)[:3, 3] for q in res.waypoints.q_left])
    p_right = np.array([dual.right.fk(q)[:3, 3] for q in res.waypoints.q_right])
    fig = plt.figure(figsize=(11, 5))
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    ax.computed_zorder = False  # the desired path is drawn over the flange it coincides with
    ax.plot(*p_left.T, "o-", ms=3, lw=2.5, alpha=0.45, label="left (master) flange", zorder=1)
    ax.plot(*p_right.T, "s-", ms=3, lw=2.5, alpha=0.45, label="right (slave) flange", zorder=1)
    for k, i in enumerate((0, len(p_left) - 1)):
        ax.plot(
            *np.stack([p_left[i], p_right[i]]).T,
            color="0.5",
            lw=3,
            alpha=0.6,
            label="flange to flange through the box, at start and end" if k == 0 else None,
            zorder=1,
        )
    ax.plot(
        *res.poses_left[:, :3, 3].T,
        color="k",
        ls=(0, (4, 3)),
        lw=1.3,
        label="master, desired (eq 30), over its flange",
        zorder=3,
    )
    both = np.vstack([p_left, p_right])
    centre = 0.5 * (both.min(axis=0) + both.max(axis=0))
    half = max(VIEW_HALF_WIDTH_M, 0.5 * float(np.ptp(both[:, :2], axis=0).max()) + 0.02)
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", title="(d) end-effector paths")
    ax.legend(loc="upper left", fontsize=8)
    ax2 = fig.add_subplot(1, 2, 2)
    devs = [_deviation(p) for p in (p_left, p_right)]
    largest = max(float(d.max()) for d in devs)
    ulps = largest / (np.finfo(float).eps * float(np.abs(both).max()))
    round_off = ulps < ROUND_OFF_ULPS
    # round-off is shown at a micrometre scale (flat at zero) and named, not magnified
    unit, scale = _unit(largest)
    if scale > FLOOR_UNIT[1]:
        unit, scale = FLOOR_UNIT
    for p, dev, label, marker in (
        (p_left, devs[0], "left (master)", "o-"),
        (p_right, devs[1], "right (slave)", "s-"),
    ):
        ax2.plot(p[:, 2] - p[0, 2], dev * scale, marker, ms=2, label=label)
    if round_off:
        ax2.set_ylim(-0.05, 1.0)
        shown, k = _unit(largest)[0], _unit(largest)[1]
        ax2.text(
            0.5,
            0.55,
            f"both paths straight to {largest * k:.2g} {shown}: floating-point round-off\n"
            f"({ulps:.0f} machine epsilons of the coordinates), not a deviation",
            transform=ax2.transAxes,
            ha="center",
            va="center",
            fontsize=9,
            bbox={"facecolor": "white", "edgecolor": "0.7"},
        )
    ax2.set(
        xlabel="rise of the flange [m]",
        ylabel=f"distance from the straight line [{unit}]",
        title="straightness of both paths",
    )
    ax2.ticklabel_format(useOffset=False)
    ax2.grid(alpha=0.3)
    ax2.legend(fontsize=8)
    fig.suptitle("Figure 7(d): end-effector paths of the dual arm")
    fig.tight_layout()
    return fig
