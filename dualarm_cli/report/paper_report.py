"""``results/REPORT.md``: every table and figure of the paper beside ours.

Reads the stage outputs under a results folder (``plan/``, ``optimize/table1``,
``optimize/table2``, ``control/``, ``transport/``) and writes one Markdown report with the
paper's numbers beside ours, the differences named, the figures embedded, and the
references from beyond the paper (gradient optimizer, toppra bound, computed torque).
Every number comes from the result files; a stage that was not run is reported as such.
The comparison sentences are computed from the numbers, not written in advance.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pandas as pd

from dualarm_cli import paper
from dualarm_cli.errors import DualarmError
from dualarm_cli.report.doc_blocks import sync_doc_blocks
from dualarm_cli.report.front_report import section_front
from dualarm_cli.report.peer_report import section_peers
from dualarm_cli.report.provenance import provenance
from dualarm_cli.report.verdicts import PARTLY, WITHIN, Verdict, markdown, verdicts
from dualarm_cli.runtime.files import atomic_write_text, markdown_table, replace_between_markers

#: The verdict rows of REPORT.md as a table, beside it.
VERDICTS_CSV = "verdicts.csv"

#: Medians of the paper's Tables 1 and 2 (dualarm_cli.paper), by run label.
PAPER_TABLE1 = {run: paper.TABLES[run].median_best for run in paper.TABLE1_RUNS}
PAPER_TABLE2 = {run: paper.TABLES[run].median_best for run in paper.TABLE2_RUNS}


class IncompleteResultError(DualarmError):
    """A result file the report reads is truncated, not JSON, or lacks a field."""


def _json(path: Path) -> dict[str, Any] | None:
    """A stage's JSON summary, or ``None`` when the stage was not run."""
    if not path.is_file():
        return None
    try:
        doc = json.loads(path.read_bytes().decode("utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise IncompleteResultError(
            f"{path}: not a valid JSON summary ({type(exc).__name__}); re-run its stage"
        ) from None
    if not isinstance(doc, dict):
        raise IncompleteResultError(f"{path}: expected a JSON object; re-run its stage")
    return doc


def _section(root: Path, stage: str, build) -> str:
    """One section; a result file that lacks what it needs is one error naming the stage."""
    try:
        return build(root)
    except IncompleteResultError:
        raise
    except (KeyError, IndexError, TypeError, ValueError, pd.errors.ParserError) as exc:
        raise IncompleteResultError(
            f"{root / stage}: the results are incomplete or from another version "
            f"({type(exc).__name__}: {exc}); re-run `dualarm {stage}` or `make reproduce`"
        ) from None


def _fig(root: Path, rel: str, caption: str) -> str:
    return f"![{caption}]({rel})\n" if (root / rel).is_file() else f"*({rel} not produced)*\n"


def _fmt(x: float, digits: int = 4) -> str:
    return f"{x:.{digits}g}"


def section_plan(root: Path) -> str:
    s = _json(root / "plan" / "summary.json")
    if s is None:
        return "## Planning (§2, §5.1)\n\nNot run.\n"
    rows = pd.DataFrame(
        [
            ("IK residual (max, both arms)", "—", _fmt(s["max_ik_residual"], 3)),
            (
                "drift of T_L⁻¹T_R from T_LR",
                "fixed by eq (3)",
                _fmt(s["max_relative_pose_error"], 3),
            ),
            (
                "slave velocity: differential (eqs 4–7) − exact [rad/s]",
                "—",
                _fmt(s["max_differential_error"], 3),
            ),
            (
                "slave acceleration: differential − exact [rad/s²]",
                "—",
                _fmt(s["max_differential_acceleration_error_rad_s2"], 3),
            ),
            (
                "grasp twist residual, differential / exact",
                "—",
                f"{_fmt(s['max_twist_residual_differential'], 3)} / "
                f"{_fmt(s['max_twist_residual_exact'], 3)}",
            ),
            ("lift of the master flange [m]", "0.3", _fmt(s["lift_m"])),
        ],
        columns=["quantity", "paper", "ours"],
    )
    return (
        "## Planning (§2, §5.1; Figure 7(d))\n\n" + markdown_table(rows) + "\n"
        "The paper's differential method is a finite difference of the IK path: its error "
        "is of order Δt (velocity) and Δt/Δt_a + Δt_a (acceleration, see docs/plan.md). The "
        "exact twist map has neither error.\n\n"
        + _fig(root, "plan/figure_7d.png", "Figure 7(d)")
        + "\n"
    )


def _median_table(trials: pd.DataFrame, paper: dict[str, float]) -> pd.DataFrame:
    med = trials.groupby("run", sort=False)["best_fitness"].median()
    rows = [
        (run, paper.get(run.split(" (")[0], float("nan")), value)
        for run, value in med.items()
        if "(reference)" not in run
    ]
    out = pd.DataFrame(rows, columns=["run", "paper median best fitness", "our median"])
    out["ours − paper"] = out["our median"] - out["paper median best fitness"]
    return out


def section_optimize(root: Path) -> str:
    parts = ["## Trajectory optimization (§3, §5.2; Tables 1–2, Figures 5–7)\n"]
    for name, paper_medians, fig in (
        ("table1", PAPER_TABLE1, "figure_5"),
        ("table2", PAPER_TABLE2, "figure_6"),
    ):
        table = root / "optimize" / name / f"{name}.csv"
        if not table.is_file():
            parts.append(f"### {name.title()}\n\nNot run.\n")
            continue
        df = pd.read_csv(table)
        parts.append(
            f"### {name.replace('table', 'Table ')} (ours beside the paper's)\n\n"
            + provenance(root, f"optimize/{name}")
            + markdown_table(df, ".4g")
            + "\n"
        )
        parts.append(
            "Medians:\n\n" + markdown_table(_median_table(df, paper_medians), ".4g") + "\n"
        )
        med = df.groupby("run", sort=False)["best_fitness"].median()
        if name == "table1" and {"improved", "ESGA", "SGA"} <= set(med.index):
            tests = df.pivot_table(index="test", columns="run", values="best_fitness")
            order = bool(
                ((tests["improved"] < tests["ESGA"]) & (tests["ESGA"] < tests["SGA"])).all()
            )
            target = PAPER_TABLE1["improved"]
            parts.append(
                f"improved < ESGA < SGA in every test: **{'yes' if order else 'no'}**. "
                f"Improved median {_fmt(med['improved'])} vs the paper's {target:g} "
                f"({'met' if med['improved'] <= target else 'not met'}); see "
                "docs/optimize.md for why eq (12) as printed cannot get there.\n\n"
            )
        if name == "table2" and {"scheme 1", "scheme 2", "scheme 3"} <= set(med.index):
            below = med["scheme 2"] < med["scheme 1"] and med["scheme 3"] < med["scheme 1"]
            parts.append(
                f"Schemes 2 and 3 below scheme 1 (medians): **{'yes' if below else 'no'}**.\n\n"
            )
        s = _json(root / "optimize" / name / "summary.json") or {}
        if "gradient" in s:
            grad = _fmt(s["gradient"]["best_fitness"])
            cma = s.get("cma")
            cma_text = (
                f"; CMA-ES {_fmt(cma['best_fitness'])} (t_f {_fmt(cma['t_f'])} s, "
                f"{cma['evaluations']} evaluations)"
                if cma
                else ""
            )
            parts.append(
                f"Beyond the paper, same fitness: gradient optimizer {grad}"
                f" (t_f {_fmt(s['gradient']['t_f'])} s){cma_text}; toppra's time-optimal t_f "
                f"{_fmt(s['toppra']['time_optimal_t_f'])} s (a lower bound). Best GA trajectory: "
                f"{s['best_run']} test {s['best_test']}, f = {_fmt(s['best_fitness'])}, "
                f"t_f = {_fmt(s['t_f'])} s, master peaks "
                f"{_fmt(s['master_peaks_check_sampling']['velocity_rad_s'])} rad/s and "
                f"{_fmt(s['master_peaks_check_sampling']['acceleration_rad_s2'])} rad/s² "
                f"(limits {s['limits']['max_velocity_rad_s']:g} and "
                f"{s['limits']['max_acceleration_rad_s2']:g}).\n\n"
            )
        parts.append(_fig(root, f"optimize/{name}/{fig}.png", fig.replace("_", " ")))
        for panel in ("7a", "7b", "7c"):
            if name == "table2":
                parts.append(_fig(root, f"optimize/{name}/figure_{panel}.png", f"Figure {panel}"))
        parts.append("\n")
    return "".join(parts)


def _control_setup(root: Path) -> str:
    """The test as run, from the run's own resolved config (``manifest.json``)."""
    m = _json(root / "control" / "manifest.json") or {}
    c = m.get("config") or {}
    ref, b, sim = c.get("reference", {}), c.get("bounds", {}), c.get("simulation", {})
    try:
        return (
            f"θd = {ref['offset_rad']:g} + {ref['amplitude_rad']:g} "
            f"sin({ref['frequency_rad_s']:g} t) "
            f"on every joint, bounds ({b['lower_gain']:g}θd {b['lower_offset_rad']:+g}, "
            f"{b['upper_gain']:g}θd {b['upper_offset_rad']:+g}), {sim['duration_s']:g} s with a "
            f"{sim['timestep_s'] * 1000:g} ms step and control at {sim['control_rate_hz']:g} Hz "
            "in MuJoCo. The paper shows Figure 8 only as plots (no numbers).\n\n"
        )
    except KeyError:
        return "The paper shows Figure 8 only as plots (no numbers).\n\n"


def section_control(root: Path) -> str:
    table = root / "control" / "tracking.csv"
    if not table.is_file():
        return "## Control (§4, §6; Figure 8)\n\nNot run.\n"
    df = pd.read_csv(table)
    cols = [
        "label",
        "max_abs_e1_rad",
        "rms_e1_rad",
        "max_abs_e2_rad_s",
        "mean_abs_e2_rad_s",
        "min_barrier_margin_rad",
        "peak_torque_nm",
        "saturated_fraction",
        "status",
    ]
    out = [
        "## Control, single arm (§4, §6; Figure 8)\n\n",
        _control_setup(root),
        markdown_table(df[[c for c in cols if c in df]], ".4g"),
        "\n",
    ]
    s = _json(root / "control" / "summary.json") or {}
    runs = s.get("runs", {})
    if "blf" in runs and "pd" in runs:
        held = s.get("barrier_held_by_proposed")
        out.append(
            f"Barrier held by the proposed controller for the whole run: "
            f"**{'yes' if held else 'no'}** (smallest margin "
            f"{_fmt(runs['blf']['min_barrier_margin_rad'])} rad). Its max |e1| is "
            f"{_fmt(runs['blf']['max_abs_e1_rad'])} rad against the tuned PD's "
            f"{_fmt(runs['pd']['max_abs_e1_rad'])} rad: the paper's claim that PD errors "
            "are far larger holds only against a PD with the proposed law's own gains "
            "(docs/control.md).\n\n"
        )
    rob = root / "control" / "robustness.csv"
    if rob.is_file():
        r = pd.read_csv(rob)
        piv = r.pivot_table(index="case", columns="run", values="max_abs_e1_rad", sort=False)
        out.append(
            "Robustness, max |e1| [rad] (beyond the paper):\n\n"
            + markdown_table(piv.reset_index(), ".4g")
            + "\n"
        )
    out.append(_fig(root, "control/figure_8.png", "Figure 8"))
    out.append(_fig(root, "control/figure_8_computed_torque.png", "Figure 8, computed torque"))
    return "".join(out) + "\n"


def section_transport(root: Path) -> str:
    s = _json(root / "transport" / "summary.json")
    if s is None:
        return "## Transport (§4.3, §6; Figures 9–10)\n\nNot run.\n"
    out = [
        "## Transport, 10 kg lift (§4.3, §6; Figures 9–10)\n\n",
        f"Master trajectory: {s['intervals_source']} (eq (9) fitness "
        f"{_fmt(s['master_fitness_eq9'])}, {_fmt(s['master_duration_s'])} s of motion from "
        f"t = {_fmt(s['motion_start_s'])} s; the paper's runs from about "
        f"{paper.TRANSPORT.motion_start_s:g} s to {paper.TRANSPORT.motion_end_s:g} s). "
        f"Slave: {s['slave_method']} method. Run length {_fmt(s['duration_s'])} s.\n\n",
    ]
    claims = root / "transport" / "claims.csv"
    if claims.is_file():
        c = pd.read_csv(claims)
        out.append(
            "The paper's claims (and our own box targets) against ours:\n\n"
            + markdown_table(c, ".4g")
            + "\n"
        )
        for run, group in c.groupby("run", sort=False):
            met = bool(group["met"].astype(str).str.lower().eq("true").all())
            missed = group.loc[~group["met"].astype(str).str.lower().eq("true"), "quantity"]
            out.append(f"* {run}: {'all met' if met else 'missed: ' + ', '.join(missed)}\n")
        out.append("\n")
    table = root / "transport" / "transport.csv"
    if table.is_file():
        t = pd.read_csv(table)
        cols = [
            c
            for c in (
                "run",
                "arm",
                "status",
                "max_abs_e1_rad",
                "mean_abs_e1_rad",
                "max_abs_e2_rad_s",
                "mean_abs_e2_rad_s",
                "max_torque_rate_in_motion_nm_s",
                "box_height_change_m",
                "box_max_tilt_deg",
                "box_max_internal_force_n",
                "weld_max_gap_mm",
            )
            if c in t
        ]
        out.append(
            "Errors, torques and the box (all runs):\n\n" + markdown_table(t[cols], ".4g") + "\n"
        )
    mismatch = root / "transport" / "mismatch.csv"
    if mismatch.is_file():
        out.append(
            "On a plant that is not the model (beyond the paper; docs/transport.md §12):\n\n"
            + markdown_table(pd.read_csv(mismatch), ".4g")
            + "\n"
        )
    out.append(f"Rendering: {s.get('rendering')}.\n\n")
    for rel, cap in (
        ("transport/figure_9.png", "Figure 9"),
        ("transport/figure_10.png", "Figure 10"),
        ("transport/figure_10g.png", "Figure 10(g)"),
        ("transport/figure_load_transfer.png", "load transfer"),
    ):
        out.append(_fig(root, rel, cap))
    return "".join(out) + "\n"


def _with_source(root: Path, folder: str, text: str) -> str:
    """``text`` with the run's provenance after its first heading line."""
    if "Not run." in text.split("\n\n", 2)[1:2] or not (root / folder).is_dir():
        return text
    head, sep, rest = text.partition("\n\n")
    return head + sep + provenance(root, folder) + rest


def _docs_prefix(root: Path) -> str:
    """Prefix of the verdict table's ``docs/…`` links, so that they open where the report is
    read: in a checkout the path from ``root`` to its ``docs/``'s parent (relative, so the
    checkout may move); in an installed package the absolute path of the docs the wheel
    carries (``dualarm_cli/_data/docs``, :func:`~dualarm_cli.config.resources.docs_dir`),
    which a relative path into site-packages would lose when the results folder moves. The
    project has no published address to link to instead."""
    import os

    from dualarm_cli.config.resources import PACKAGE_DIR, docs_dir

    docs = docs_dir()
    if docs is None:
        return ""
    if docs == PACKAGE_DIR.parent / "docs":
        return os.path.relpath(docs.parent, root.resolve()) + "/"
    return str(docs.parent) + "/"


def write_report(root: Path) -> Path:
    """Writes ``<root>/REPORT.md`` from the stage outputs under ``root``.

    The verdict table comes first (:mod:`dualarm_cli.report.verdicts`); each section starts
    with where its numbers come from (:mod:`dualarm_cli.report.provenance`). When ``root``
    is the project's own ``results/``, the README's table between its verdict markers is
    rewritten with the same rows.
    """
    if not root.is_dir():
        raise DualarmError(f"results folder {str(root)!r} not found; run `make reproduce` first")
    rows = verdicts(root)
    text = (
        "# dualarm: the paper beside our reproduction\n\n"
        "Generated by `dualarm report` from the result files in this folder; every number "
        "below comes from a run that `make reproduce` repeats with the same seeds. The "
        "choices behind each difference are in `docs/`.\n\n"
        "## Does the paper hold?\n\n"
        + markdown(rows, _docs_prefix(root))
        + "\nyes: the paper's figure is reached (for fitness medians: at most "
        f"{round((WITHIN - 1) * 100)} % above it); partly: within {round((PARTLY - 1) * 100)} %; "
        "—: not run or no value.\n\n"
        + _with_source(root, "plan", _section(root, "plan", section_plan))
        + _section(root, "optimize", section_optimize)
        + _section(root, "optimize", section_peers)
        + _section(root, "optimize", section_front)
        + _with_source(root, "control", _section(root, "control", section_control))
        + _with_source(root, "transport", _section(root, "transport", section_transport))
    )
    path = root / "REPORT.md"
    atomic_write_text(path, text)
    # the same rows as a table, so that `dualarm compare` checks every verdict exactly
    verdict_table = pd.DataFrame(rows, columns=list(Verdict._fields))
    atomic_write_text(root / VERDICTS_CSV, verdict_table.to_csv(index=False))
    sync_readme(root, rows)
    return path


README_BEGIN, README_END = "<!-- verdicts:begin -->", "<!-- verdicts:end -->"


def sync_readme(root: Path, rows) -> Path | None:
    """Rewrites the README's verdict table, and every results block of the docs
    (:mod:`.doc_blocks`), when ``root`` is the project's ``results/``."""
    from dualarm_cli.config.resources import PACKAGE_DIR

    project = PACKAGE_DIR.parent
    readme = project / "README.md"
    if root.resolve() != (project / "results").resolve():
        return None
    sync_doc_blocks(project, root)
    return (
        readme
        if replace_between_markers(readme, README_BEGIN, README_END, markdown(rows))
        else None
    )
