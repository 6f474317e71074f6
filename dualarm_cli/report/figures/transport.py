"""Figures 9 and 10 of the paper (the dual-arm transport, §6) and the load-transfer figure.

Every function takes arrays and returns a matplotlib figure; nothing here simulates:

* :func:`figure_9`: a strip of rendered frames of the lift (MuJoCo's offscreen renderer);
* :func:`figure_10`: (a)–(f) joint position errors, velocity errors and torques of the
  left arm (a–c) and the right arm (d–f);
* :func:`figure_10g`: (g) desired versus actual flange paths of both arms, and how far apart;
* :func:`load_transfer_figure`: support force, weld forces, squeeze, box height and tilt.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

from dualarm_cli import paper
from dualarm_cli.report.figures.legends import pin_best
from dualarm_cli.sim.dual_scene import SIDES

COLORS = plt.cm.tab10(np.arange(10))


def figure_9(frames, times_s, label: str):
    """Figure 9: rendered frames (h, w, 3) uint8 at ``times_s`` [s], in two rows."""
    n = len(frames)
    cols = int(np.ceil(n / 2)) if n > 3 else n
    rows = int(np.ceil(n / cols))
    h, w = frames[0].shape[:2]
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, rows * (3.2 * h / w + 0.4) + 0.4))
    axes = np.atleast_1d(axes).ravel()
    for ax in axes:
        ax.axis("off")
    for ax, frame, t in zip(axes, frames, times_s, strict=False):
        ax.imshow(frame)
        ax.set_title(f"t = {t:.1f} s", fontsize=9)
    fig.suptitle(f"Figure 9: the 10 kg lift in MuJoCo — {label}", fontsize=10)
    fig.tight_layout()
    return fig


def _motion_span(ax, motion) -> None:
    ax.axvspan(motion[0], motion[1], color="0.93", zorder=0)


def _joints(ax, t, y, ylabel: str, title: str, motion) -> None:
    _motion_span(ax, motion)
    for j in range(y.shape[1]):
        ax.plot(t, y[:, j], lw=0.8, color=COLORS[j], label=f"joint {j + 1}")
    ax.set(xlabel="t [s]", ylabel=ylabel, title=title)
    ax.grid(alpha=0.3)


def shared_limits(*runs: dict) -> list[tuple[float, float]]:
    """y limits of Figure 10's three rows (e1, e2, τ) covering every run given, so that a
    run and its PD twin are drawn on the same scales."""
    limits = []
    for field in ("e1", "e2", "tau"):
        peak = max(
            float(np.nanmax(np.abs(getattr(e, field)))) for run in runs for e in run.values()
        )
        limits.append((-1.05 * peak, 1.05 * peak))
    return limits


def figure_10(t, errors: dict, label: str, motion, ylims=None, load=None, release_s=None):
    """Figure 10 (a)–(f) for one run.

    Args:
        t: Control-step times [s] (n,).
        errors: ``{side: (e1 [rad], e2 [rad/s], tau [N·m])}``, each (n, 7).
        label: The run's legend. motion: ``(start, end)`` of the planned motion [s] (shaded).
        ylims: Limits of the three rows (:func:`shared_limits`), or ``None`` for autoscale.
        load: ``(start, end)`` [s] of the load take-up (the box's weight faded into the
            controllers' gravity model), drawn as a light band.
        release_s: When the support stopped carrying the box [s]: the velocity errors'
            short spike there is the contact letting go, marked with a line.
    """
    fig, axes = plt.subplots(3, 2, figsize=(13, 9.5), sharex=True)
    letters = {"left": "abc", "right": "def"}
    for col, side in enumerate(SIDES):
        e = errors[side]
        a, b, c = letters[side]
        _joints(
            axes[0, col], t, e.e1, "θ − θd [rad]", f"({a}) {side} arm: joint angle error", motion
        )
        _joints(
            axes[1, col],
            t,
            e.e2,
            "θ̇ − θ̇d [rad/s]",
            f"({b}) {side} arm: joint velocity error",
            motion,
        )
        _joints(axes[2, col], t, e.tau, "τ [N·m]", f"({c}) {side} arm: joint torque", motion)
    from matplotlib.patches import Patch

    claims = (
        paper.TRANSPORT.max_position_error_rad,
        paper.TRANSPORT.max_velocity_error_rad_s,
    )
    for i, ax in enumerate(axes.flat):
        row = i // 2
        if row < 2:  # the paper's bound on |e1| and on |e2|, both signs
            for sign in (-1.0, 1.0):
                ax.axhline(sign * claims[row], color="0.25", lw=0.8, ls="--", zorder=1)
        if load is not None:
            ax.axvspan(load[0], load[1], color="tab:orange", alpha=0.12, lw=0, zorder=0)
        if release_s is not None:
            ax.axvline(release_s, color="tab:red", lw=0.8, ls=":")
        if ylims is not None:
            ax.set_ylim(ylims[row])
        if row < 2:  # the bound in view, however far inside it the errors stay
            lo, hi = ax.get_ylim()
            ax.set_ylim(min(lo, -1.15 * claims[row]), max(hi, 1.15 * claims[row]))
    handles, _ = axes[0, 0].get_legend_handles_labels()
    handles.append(
        plt.Line2D([], [], color="0.25", ls="--", lw=0.8, label="paper's bound (|e1|, |e2|)")
    )
    handles.append(Patch(facecolor="0.93", label="planned motion"))
    if load is not None:
        handles.append(Patch(color="tab:orange", alpha=0.12, label="load take-up"))
    if release_s is not None:
        handles.append(
            plt.Line2D(
                [], [], color="tab:red", ls=":", label=f"support lets go ({release_s:.2f} s)"
            )
        )
    # one legend above the panels, off every curve
    # a title of several lines (the run, the master's trial) pushes the legend down
    drop = 0.025 * label.count("\n")
    fig.legend(
        handles=handles, ncol=6, fontsize=7, loc="upper center", bbox_to_anchor=(0.5, 0.955 - drop)
    )
    fig.suptitle(f"Figure 10 (a)–(f): {label}", fontsize=11)
    fig.tight_layout(rect=(0, 0, 1, 0.93 - drop))
    return fig


def support_release_s(trace, fraction: float = 0.01) -> float | None:
    """First time [s] the support's normal force falls below ``fraction`` of its initial
    value after having carried the box (``None`` when it never carried it)."""
    f = np.asarray(trace.support_force_n, float)
    if len(f) == 0 or f[0] <= 0:
        return None
    below = np.flatnonzero(f < fraction * f[0])
    return float(trace.t[below[0]]) if len(below) else None


def figure_10g(paths: dict, motion):
    """Figure 10 (g): desired vs actual flange paths, and their distance.

    Args:
        paths: ``{run label: {side: (t [s] (m,), desired [m] (m, 3), actual [m] (m, 3))}}``.
        motion: ``(start, end)`` of the planned motion [s].
    """
    fig = plt.figure(figsize=(13, 5.2))
    ax3 = fig.add_subplot(1, 2, 1, projection="3d")
    ax = fig.add_subplot(1, 2, 2)
    _motion_span(ax, motion)
    first = True
    for i, (label, sides) in enumerate(paths.items()):
        for k, side in enumerate(SIDES):
            t, want, got = sides[side]
            color = COLORS[2 * i + k]
            if first:
                ax3.plot(*want.T, "k--", lw=1.2, label=f"desired {side}")
            ax3.plot(*got.T, color=color, lw=1.0, label=f"{label}: {side}")
            ax.plot(
                t,
                1e3 * np.linalg.norm(got - want, axis=1),
                color=color,
                lw=0.9,
                label=f"{label}: {side}",
            )
        first = False
    pts = np.concatenate([p for sides in paths.values() for v in sides.values() for p in v[1:]])
    centre, half = (pts.max(axis=0) + pts.min(axis=0)) / 2, np.ptp(pts, axis=0).max() / 2 + 0.02
    ax3.set(xlim=(centre[0] - half, centre[0] + half), ylim=(centre[1] - half, centre[1] + half))
    ax3.set(zlim=(centre[2] - half, centre[2] + half))
    ax3.set_box_aspect((1, 1, 1))
    ax3.set(xlabel="x [m]", ylabel="y [m]", zlabel="z [m]", title="(g) flange paths (world)")
    # below the 3D box, off its tick labels (a 3D axes projects its lines only when drawn,
    # so a legend cannot search it for a free corner)
    handles3, _ = ax3.get_legend_handles_labels()
    fig.legend(handles=handles3, fontsize=7, ncol=2, loc="lower left", bbox_to_anchor=(0.03, 0))
    ax.set(xlabel="t [s]", ylabel="‖p − p_d‖ [mm]", title="distance of actual from desired flange")
    ax.grid(alpha=0.3)
    from matplotlib.patches import Patch

    handles, _ = ax.get_legend_handles_labels()
    handles.append(Patch(facecolor="0.93", label="planned motion"))
    legend = ax.legend(handles=handles, fontsize=7)
    fig.tight_layout(rect=(0, 0.11, 1, 1))
    pin_best(legend)
    return fig


def load_transfer_figure(traces: dict, motion):
    """Support and weld forces (the load transfer), squeeze, box height and tilt vs time.

    Args:
        traces: ``{run label: BoxTrace}`` (see :mod:`dualarm_cli.sim.box_trace`).
        motion: ``(start, end)`` of the planned motion [s].
    """
    fig, axes = plt.subplots(2, 2, figsize=(13, 7), sharex=True)
    for i, (label, tr) in enumerate(traces.items()):
        ls = "-" if i == 0 else "--"
        ax = axes[0, 0]
        ax.plot(tr.t, tr.support_force_n, ls, color="k", lw=1, label=f"support ({label})")
        for k, side in enumerate(SIDES):
            ax.plot(
                tr.t,
                tr.weld_force_n[side][:, 2],
                ls,
                color=COLORS[k],
                lw=1,
                label=f"{side} weld, vertical ({label})",
            )
        axes[0, 1].plot(tr.t, tr.squeeze_n, ls, color=COLORS[i], lw=1, label=label)
        axes[1, 0].plot(
            tr.t, tr.centre_m[:, 2] - tr.centre_m[0, 2], ls, color=COLORS[i], lw=1, label=label
        )
        axes[1, 1].plot(tr.t, tr.tilt_deg, ls, color=COLORS[i], lw=1, label=label)
    titles = (
        ("force on the box [N]", "load transfer: support → welds"),
        ("squeeze [N] (+ compression)", "internal force of the grasp"),
        ("Δz [m]", "box centre height change"),
        ("tilt [deg]", "box tilt"),
    )
    legends = []
    for ax, (ylabel, title) in zip(axes.ravel(), titles, strict=True):
        _motion_span(ax, motion)
        ax.set(ylabel=ylabel, title=title)
        ax.grid(alpha=0.3)
        legends.append(ax.legend(fontsize=7))
    for ax in axes[1]:
        ax.set_xlabel("t [s]")
    fig.tight_layout()
    for legend in legends:
        pin_best(legend)
    return fig
