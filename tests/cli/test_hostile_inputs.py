"""A bank of bad and hostile inputs across every subcommand: one line, exit 2, no traceback.

Each case names the subcommand's arguments (``{tmp}`` is the test's folder, ``{data}``
``tests/data``) and what the one error line must contain: the file or ``--set`` option
that set the bad value, the field, and what is allowed. Every case also runs with an
output folder that already holds a previous run, and beside a user's folders that are not
runs (``thesis/``, ``mine/plan/``): all must be left exactly as they were.
"""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from typer.testing import CliRunner

from dualarm_cli.cli import app

ROOT = Path(__file__).resolve().parents[2]
EXP = ROOT / "experiments"
runner = CliRunner()

BINARY = bytes(range(256)) * 8
NESTED = "a: " + "[" * 200 + "]" * 200 + "\n"
LAUGHS = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
    f"{c}: &{c} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n"
    for p, c in zip("abcdefgh", "bcdefghi", strict=False)
)

#: name → file content, written into the test's folder before the command runs.
FILES = {
    "binary.yaml": BINARY,
    "nested.yaml": NESTED.encode(),
    "laughs.yaml": LAUGHS.encode(),
    "list.yaml": b"- 1\n- 2\n",
    "syntax.yaml": b"robot: [1, 2\n",
    "huge.yaml": b"# " + b"x" * (1 << 20) + b"\n",
    "badsection.yaml": b"robot: nothere.yaml\n",
    "nul.yaml": b"seed: 0\x00\n",
    "binary.csv": BINARY,
    "intervals_huge.csv": b"index,interval_s\n" + b"".join(b"%d,1e10\n" % i for i in range(1, 51)),
    "intervals_nan.csv": b"index,interval_s\n" + b"".join(b"%d,nan\n" % i for i in range(1, 51)),
    "intervals_short.csv": b"index,interval_s\n1,0.2\n",
    "master_nan.csv": b"t,q1,q2,q3,q4,q5,q6,q7\n0,nan,0,0,0,0,0,0\n"
    + b"1,0,0,0,0,0,0,0\n2,0,0,0,0,0,0,0\n",
    "garbage.xml": b"<mujoco><worldbody><body name='x'><geom type='nope'/></body></mujoco>",
    "binary.xml": BINARY,
    "tolerances_bad.yaml": b"bogus_key: 1\n",
    "summary_truncated.json": b'{"max_ik_resid',
    "summary_list.json": b"[1, 2]",
    "afile": b"I am a user's file\n",
    "sweep_nosweep.yaml": (
        "robot: " + str(ROOT / "configs/robot.yaml") + "\nexperiment: {name: s}\n"
    ).encode(),
}

P = ["plan", "--quiet"]
O = ["optimize", "--quiet", "--no-cache", "--config", str(EXP / "optimize.yaml")]
C = ["control", "--quiet", "--no-cache", "--config", str(EXP / "control.yaml")]
T = ["transport", "--quiet", "--config", str(EXP / "transport.yaml")]
S = ["sweep", "--quiet", "--no-cache"]
MID = "--set=motion.intervals_csv="

CASES: list[tuple[str, list[str], list[str]]] = [
    # files that are not text or not sane, through every stage
    ("plan-binary", [*P, "-c", "{tmp}/binary.yaml"], ["binary.yaml", "not UTF-8 text"]),
    ("optimize-binary", ["optimize", "-c", "{tmp}/binary.yaml"], ["binary.yaml", "UTF-8"]),
    ("control-binary", ["control", "-c", "{tmp}/binary.yaml"], ["binary.yaml", "UTF-8"]),
    ("transport-binary", ["transport", "-c", "{tmp}/binary.yaml"], ["binary.yaml", "UTF-8"]),
    ("sweep-binary", [*S, "-c", "{tmp}/binary.yaml"], ["binary.yaml", "UTF-8"]),
    ("plan-nested", [*P, "-c", "{tmp}/nested.yaml"], ["nested.yaml", "nested deeper than"]),
    ("plan-laughs", [*P, "-c", "{tmp}/laughs.yaml"], ["laughs.yaml", "more than 100000 values"]),
    ("plan-list", [*P, "-c", "{tmp}/list.yaml"], ["list.yaml", "must be a mapping"]),
    ("plan-syntax", [*P, "-c", "{tmp}/syntax.yaml"], ["syntax.yaml", "YAML syntax error"]),
    ("plan-huge", [*P, "-c", "{tmp}/huge.yaml"], ["huge.yaml", "at most 1048576"]),
    ("plan-nul", [*P, "-c", "{tmp}/nul.yaml"], ["nul.yaml", "NUL bytes"]),
    ("plan-missing", [*P, "-c", "{tmp}/nope.yaml"], ["nope.yaml", "not found"]),
    ("plan-dir", [*P, "-c", "{tmp}"], ["not a regular file"]),
    (
        "plan-badsection",
        [*P, "-c", "{tmp}/badsection.yaml"],
        ["badsection.yaml", "robot", "not found"],
    ),
    (
        "mjcf-garbage",
        [*P, "--set", "robot.model_file={tmp}/garbage.xml"],
        ["--set robot.model_file=", "robot.model_file", "not a valid MJCF"],
    ),
    (
        "mjcf-binary",
        [*P, "--set", "robot.model_file={tmp}/binary.xml"],
        ["robot.model_file", "not a text (UTF-8) MJCF"],
    ),
    (
        "mjcf-missing",
        [*P, "--set", "robot.model_file=nope.xml"],
        ["robot.model_file", "packaged models are"],
    ),
    # unknown keys at every depth, list elements included
    ("plan-unknown-top", [*P, "--set", "bogus=1"], ["bogus", "unknown key", "allowed keys are"]),
    (
        "plan-unknown-deep",
        [*P, "--set", "planner.ik.bogus=1"],
        ["planner.ik.bogus", "allowed keys are", "max_iterations"],
    ),
    (
        "control-unknown-in-list",
        [*C, "--set", "runs=[{name: a, controller: pd, bogus: 1}]"],
        ["runs.0.bogus", "allowed keys are", "controller", "gravity_compensation"],
    ),
    (
        "optimize-unknown-in-list",
        [*O, "--set", "experiment.runs=[{label: a, wat: 1}]"],
        ["experiment.runs.0.wat", "allowed keys are", "algorithm", "label"],
    ),
    # values that pass a type check but are not physical
    (
        "nan-base",
        [*P, "--set", "robot.left_base_xyz_m=[.nan, 0, 0]"],
        ["--set robot.left_base_xyz_m", "finite number"],
    ),
    (
        "inf-displacement",
        [*P, "--set", "planner.displacement_m=[0, 0, .inf]"],
        ["planner.displacement_m", "finite number"],
    ),
    (
        "huge-start",
        [*P, "--set", "robot.q_left_start_rad=[1e308, 0, 0, 0, 0, 0, 0]"],
        ["robot.q_left_start_rad", "joint 1", "outside its range"],
    ),
    (
        "far-base",
        [*P, "--set", "robot.right_base_xyz_m=[1e6, 0, 0]"],
        ["robot.right_base_xyz_m", "within ±5 m"],
    ),
    (
        "far-displacement",
        [*P, "--set", "planner.displacement_m=[0, 0, 50]"],
        ["planner.displacement_m", "within ±2 m"],
    ),
    (
        "short-vector",
        [*P, "--set", "robot.q_left_start_rad=[0, 0]"],
        ["robot.q_left_start_rad", "exactly 7 numbers"],
    ),
    ("string-number", [*P, "--set", "planner.n_steps=many"], ["planner.n_steps", "integer"]),
    (
        "steps-too-few",
        [*P, "--set", "planner.n_steps=3"],
        ["--set planner.n_steps=3", "greater than or equal to 6"],
    ),
    (
        "intervals-reversed",
        [*O, "--set", "optimizer.interval_bounds_s=[1, 0.05]"],
        ["optimizer.interval_bounds_s", "lower interval bound must be < upper"],
    ),
    (
        "intervals-huge-bound",
        [*O, "--set", "optimizer.interval_bounds_s=[0.05, 1e10]"],
        ["optimizer.interval_bounds_s", "≤ 60 s"],
    ),
    ("scheme-4", [*O, "--scheme", "4"], ["optimizer.scheme", "less than or equal to 3"]),
    (
        "control-duration-negative",
        [*C, "--set", "simulation.duration_s=-1"],
        ["simulation.duration_s", "greater than 0"],
    ),
    (
        "control-duration-huge",
        [*C, "--set", "simulation.duration_s=1e9"],
        ["simulation.duration_s", "less than or equal to 3600"],
    ),
    (
        "control-nan-gain",
        [*C, "--set", "controllers.blf.k2=.nan"],
        ["controllers.blf.k2", "finite number"],
    ),
    (
        "control-huge-kp",
        [
            *C,
            "--set",
            "controllers.pd.tuning=explicit",
            "--set",
            "controllers.pd.kp_nm_rad=[1e30, 1, 1, 1, 1, 1, 1]",
            "--set",
            "controllers.pd.kd_nms_rad=[1, 1, 1, 1, 1, 1, 1]",
        ],
        ["controllers.pd.kp_nm_rad", "within ±1e+06"],
    ),
    (
        "control-huge-step",
        [*C, "--set", "robustness.disturbance.step_nm=[1e9, 0, 0, 0, 0, 0, 0]"],
        ["robustness.disturbance.step_nm", "within ±10000 N·m"],
    ),
    # --set syntax
    ("set-no-equals", [*P, "--set", "planner.n_steps"], ["--set", "expected dotted.key=value"]),
    ("set-empty-part", [*P, "--set", "planner..n_steps=3"], ["--set", "empty key part"]),
    ("set-unparsable", [*P, "--set", "planner.displacement_m=[1,"], ["--set", "cannot parse"]),
    ("set-into-value", [*P, "--set", "seed.x=1"], ["seed", "integer"]),
    (
        "set-deep-value",
        [*P, "--set", "planner.n_steps=" + "[" * 100 + "]" * 100],
        ["--set", "nested deeper than"],
    ),
    # checks across fields name each field and where it came from
    (
        "control-proposed-not-blf",
        [*C, "--set", "proposed_run=pd"],
        ["--set proposed_run=pd", "proposed_run", "must use controller 'blf'", "runs from"],
    ),
    (
        "control-robustness-not-runs",
        [*C, "--set", "robustness.runs=[nope]"],
        ["--set robustness.runs=[nope]", "robustness.runs", "are not runs", "runs from"],
    ),
    (
        "control-bounds-reference",
        [*C, "--set", "bounds.upper_offset_rad=-1"],
        [
            "bounds must contain the reference",
            "bounds from --set bounds.upper_offset_rad=-1",
            "reference from",
        ],
    ),
    (
        "control-plugin-missing",
        [*C, "--set", "runs.0.controller=nomod_x:f"],
        ["--set runs.0.controller=nomod_x:f", "runs.0.controller", "nomod_x", "not found"],
    ),
    (
        "control-controller-unknown",
        [*C, "--set", "runs.1.controller=lqr"],
        ["lqr", "unknown controller", "blf"],
    ),
    (
        "transport-ramp-after-hold",
        [*T, "--set", "motion.hold_before_s=0.5"],
        [
            "load ramp",
            "motion.hold_before_s from --set motion.hold_before_s=0.5",
            "box.load_ramp_s",
        ],
    ),
    (
        "transport-weld-too-stiff",
        [*T, "--set", "grasp.weld_timeconst_s=0.0001"],
        ["grasp.weld_timeconst_s", "simulation.timestep_s from"],
    ),
    (
        "transport-both-motions",
        [*T, "--set", "motion.master_csv={tmp}/m.csv"],
        ["intervals_csv", "master_csv"],
    ),
    ("transport-intervals-missing", [*T, MID + "{tmp}/none.csv"], ["none.csv", "file not found"]),
    (
        "transport-intervals-binary",
        [*T, MID + "{tmp}/binary.csv"],
        ["binary.csv", "motion.intervals_csv"],
    ),
    (
        "transport-intervals-huge",
        [*T, MID + "{tmp}/intervals_huge.csv"],
        ["intervals_huge.csv", "add up to", "at most 600 s"],
    ),
    (
        "transport-intervals-nan",
        [*T, MID + "{tmp}/intervals_nan.csv"],
        ["intervals_nan.csv", "finite number > 0"],
    ),
    (
        "transport-intervals-short",
        [*T, MID + "{tmp}/intervals_short.csv"],
        ["intervals_short.csv", "has 1 intervals"],
    ),
    (
        "transport-master-nan",
        [
            *T,
            "--set",
            "motion.intervals_csv=null",
            "--set",
            "motion.master_csv={tmp}/master_nan.csv",
        ],
        ["master_nan.csv", "finite"],
    ),
    # optimizer plugins and the cluster address
    (
        "optimize-algorithm-unknown",
        [*O, "--algorithm", "bogus"],
        ["bogus", "unknown optimizer", "improved", "module:attribute"],
    ),
    ("optimize-plugin-missing", [*O, "--algorithm", "nomod_y:solve"], ["nomod_y", "not found"]),
    (
        "optimize-scheduler-malformed",
        [*O, "--scheduler", "localhost"],
        ["--scheduler", "tcp://HOST:PORT"],
    ),
    # output folders, refused before any work; a user's file is never moved
    ("plan-out-is-file", [*P, "--out", "{tmp}/afile"], ["--out", "afile", "is a file"]),
    ("plan-out-under-file", [*P, "--out", "{tmp}/afile/sub"], ["afile", "is a file"]),
    ("optimize-out-is-file", [*O, "--out", "{tmp}/afile"], ["--out", "is a file"]),
    ("control-out-is-file", [*C, "--out", "{tmp}/afile"], ["--out", "is a file"]),
    ("transport-out-is-file", [*T, "--out", "{tmp}/afile"], ["--out", "is a file"]),
    ("sweep-out-is-file", [*S, "--out", "{tmp}/afile"], ["--out", "is a file"]),
    # a folder that is not a previous run (a user's), whatever the stage
    ("plan-out-not-a-run", [*P, "--out", "{tmp}/thesis"], ["--out {tmp}/thesis", "not empty"]),
    ("optimize-out-not-a-run", [*O, "--out", "{tmp}/thesis"], ["{tmp}/thesis", "previous run"]),
    ("control-out-not-a-run", [*C, "--out", "{tmp}/thesis"], ["{tmp}/thesis", "previous run"]),
    ("transport-out-not-a-run", [*T, "--out", "{tmp}/thesis"], ["{tmp}/thesis", "previous run"]),
    ("sweep-out-not-a-run", [*S, "--out", "{tmp}/thesis"], ["{tmp}/thesis", "previous run"]),
    ("plan-out-cwd", [*P, "--out", "."], ["--out .", "working folder"]),
    ("plan-out-cwd-abs", [*P, "--out", "{tmp}"], ["--out {tmp}:", "working folder"]),
    ("plan-out-root", [*P, "--out", "/"], ["--out /:", "root"]),
    ("plan-out-long-name", [*P, "--out", "{tmp}/" + "n" * 300], ["n" * 300, "shorter name"]),
    ("sweep-no-section", [*S, "-c", "{tmp}/sweep_nosweep.yaml"], ["sweep"]),
    (
        "sweep-unknown-axis",
        [*S, "--set", "sweep.axes={optimizer.bogus: [1]}"],
        ["sweep.axes", "bogus"],
    ),
    # compare, report, reproduce, config
    (
        "compare-missing-run",
        ["compare", "{tmp}/none", str(ROOT / "results/reference")],
        ["run folder not found", "make reproduce PROFILE=ci"],
    ),
    (
        "compare-binary-tolerances",
        [
            "compare",
            str(ROOT / "results/reference"),
            str(ROOT / "results/reference"),
            "--tolerances",
            "{tmp}/binary.yaml",
        ],
        ["binary.yaml", "UTF-8"],
    ),
    (
        "compare-bad-tolerances",
        [
            "compare",
            str(ROOT / "results/reference"),
            str(ROOT / "results/reference"),
            "--tolerances",
            "{tmp}/tolerances_bad.yaml",
        ],
        ["tolerances_bad.yaml", "bogus_key", "unknown key"],
    ),
    ("report-missing", ["report", "--results", "{tmp}/none"], ["not found"]),
    (
        "report-truncated",
        ["report", "--results", "{tmp}/rep_trunc"],
        ["summary.json", "not a valid JSON summary"],
    ),
    ("report-list", ["report", "--results", "{tmp}/rep_list"], ["summary.json", "JSON object"]),
    (
        "reproduce-only-bogus",
        ["reproduce", "--only", "bogus", "--results", "{tmp}/r"],
        ["--only", "unknown step 'bogus'", "table1"],
    ),
    (
        "reproduce-profile-bogus",
        ["reproduce", "--profile", "bogus", "--results", "{tmp}/r"],
        ["profiles.yaml", "unknown profile", "full"],
    ),
    (
        "reproduce-results-file",
        ["reproduce", "--only", "plan", "--results", "{tmp}/afile"],
        ["--results", "is a file"],
    ),
    (
        "reproduce-results-cwd",
        ["reproduce", "--only", "plan", "--results", "."],
        ["--results .", "working folder"],
    ),
    (
        "reproduce-step-not-a-run",
        ["reproduce", "--only", "plan", "--results", "{tmp}/mine"],
        ["--results {tmp}/mine", "plan's folder {tmp}/mine/plan", "previous run"],
    ),
    ("config-show-bogus", ["config", "show", "bogus"], ["unknown stage", "plan, optimize"]),
    ("config-init-file", ["config", "init", "{tmp}/afile"], ["afile", "is a file"]),
]


def _prepare(tmp: Path) -> None:
    for name, content in FILES.items():
        (tmp / name).write_bytes(content)
    (tmp / "m.csv").write_text("t,q1\n")
    for folder, name in (
        ("rep_trunc", "summary_truncated.json"),
        ("rep_list", "summary_list.json"),
    ):
        (tmp / folder / "plan").mkdir(parents=True)
        (tmp / folder / "plan" / "summary.json").write_bytes(FILES[name])
    good = tmp / "good"  # a previous run
    good.mkdir()
    (good / "summary.json").write_text('{"previous": true}\n')
    (good / "manifest.json").write_text('{"stage": "plan", "status": "ok"}\n')
    for folder in ("thesis", "mine/plan"):  # a user's folders, not runs
        (tmp / folder).mkdir(parents=True)
        (tmp / folder / "thesis.txt").write_text("a user's work\n")


def _snapshot(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in folder.rglob("*") if p.is_file()}


def test_the_bank_is_large_and_covers_every_subcommand():
    assert len(CASES) >= 60
    commands = {args[0] for _, args, _ in CASES}
    assert commands >= {
        "plan",
        "optimize",
        "sweep",
        "control",
        "transport",
        "compare",
        "report",
        "reproduce",
        "config",
    }


@pytest.mark.parametrize(("name", "args", "expected"), CASES, ids=[c[0] for c in CASES])
def test_hostile_input_is_one_line_exit_2(tmp_path, monkeypatch, name, args, expected):
    _prepare(tmp_path)
    monkeypatch.setenv("DUALARM_CACHE", "off")
    monkeypatch.chdir(tmp_path)  # nothing may depend on being run from the checkout
    argv = [a.replace("{tmp}", str(tmp_path)) for a in args]
    stage = argv[0]
    takes_out = stage in {"plan", "optimize", "control", "transport", "sweep"}
    if takes_out and "--out" not in argv:
        argv += ["--out", str(tmp_path / "good")]
    before = _snapshot(tmp_path / "good")
    user_file = (tmp_path / "afile").read_bytes()
    user_folders = _snapshot(tmp_path / "thesis"), _snapshot(tmp_path / "mine")
    res = runner.invoke(app, argv)
    text = res.output
    assert res.exit_code == 2, f"{name}: exit {res.exit_code}\n{text}"
    assert "Traceback" not in text, text
    assert res.exception is None or isinstance(res.exception, SystemExit), text
    lines = [ln for ln in text.strip().splitlines() if ln.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), text
    for fragment in expected:
        assert fragment.replace("{tmp}", str(tmp_path)) in lines[0], f"{fragment!r} not in {text}"
    assert _snapshot(tmp_path / "good") == before  # the previous results are untouched
    assert (tmp_path / "afile").read_bytes() == user_file  # the user's file is never moved
    assert (_snapshot(tmp_path / "thesis"), _snapshot(tmp_path / "mine")) == user_folders
    hidden = [p.name for p in tmp_path.iterdir() if p.name.startswith(".") and "tmp" in p.name]
    assert hidden == []


def test_read_only_output_folder_is_refused_before_any_work(tmp_path, monkeypatch):
    target = tmp_path / "ro"
    target.mkdir()
    real = os.access
    monkeypatch.setattr(os, "access", lambda p, m: False if Path(p) == target else real(p, m))
    res = runner.invoke(app, ["plan", "--quiet", "--out", str(target / "plan")])
    assert res.exit_code == 2 and "is not writable" in res.output
    assert list(target.iterdir()) == []
