"""`dualarm calibrate`: tolerance classes set from synthetic perturbed re-runs.

A reference with a deterministic table (its values moved by a few 1e-12 in the re-runs),
a GA-like table (trials forked: medians and ranges moved by a few per cent) and a table
of verdicts (unchanged); the calibrated classes are ``factor ×`` what moved, with floors,
and compare then passes the re-runs and still fails a real regression.
"""

from __future__ import annotations

import shutil
from pathlib import Path

import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from dualarm_cli.cli import app
from dualarm_cli.compare import compare_dirs
from dualarm_cli.compare.calibrate import calibrate, round_up

runner = CliRunner()
TOLERANCES = """\
# Tolerances of the synthetic reference.
classes:
  deterministic: {mode: value, abs: 1.0e-9, rel: 1.0e-6}
  statistic: {mode: statistic, abs: 0, rel: 0.5, range_rel: 0.5}
  quiet: {mode: value, rel: 0.1}
  verdict: {mode: exact}
tables:
  "plan/*.csv": {class: deterministic}
  "ga/trials.csv": {class: statistic, key: [run, test], group: [run]}
  "claims.csv": {class: verdict, key: [claim]}
  "other/*.csv": {class: quiet}
"""
Q = [1.0, 0.5, 0.0, -2.0, 3e-17]  # the last: round-off beside a 0, as in the plan tables
FITNESS = {"a": [100.0, 110.0], "b": [200.0, 220.0]}


def write(folder: Path, q: list[float], fitness: dict[str, list[float]]) -> Path:
    for sub in ("plan", "ga", "other"):
        (folder / sub).mkdir(parents=True, exist_ok=True)
    pd.DataFrame({"arm": ["left"] * len(q), "index": range(len(q)), "q": q}).to_csv(
        folder / "plan" / "q.csv", index=False
    )
    rows = [(run, t + 1, f) for run, fs in fitness.items() for t, f in enumerate(fs)]
    pd.DataFrame(rows, columns=["run", "test", "best_fitness"]).to_csv(
        folder / "ga" / "trials.csv", index=False
    )
    pd.DataFrame({"claim": ["c1", "c2"], "met": [True, False]}).to_csv(
        folder / "claims.csv", index=False
    )
    pd.DataFrame({"point": [1], "x": [3.0]}).to_csv(folder / "other" / "x.csv", index=False)
    return folder


@pytest.fixture
def folders(tmp_path) -> tuple[Path, list[Path]]:
    ref = write(tmp_path / "reference", Q, FITNESS)
    (ref / "tolerances.yaml").write_text(TOLERANCES)
    q1 = [x * (1 + 2e-12) for x in Q[:-1]] + [2.03e-15]  # beside zero: 2e-15 is absolute
    q1[2] = 4e-16
    run1 = write(tmp_path / "blas", q1, {"a": [105.0, 100.0], "b": [200.0, 220.0]})
    run2 = write(tmp_path / "seed", Q, {"a": [100.0, 110.0], "b": [200.0, 240.0]})
    return ref, [run1, run2]


def classes(path: Path) -> dict:
    return yaml.safe_load(path.read_text())["classes"]


def test_round_up_keeps_two_digits_and_never_goes_below():
    for x in (1.0, 0.142857, 2.0001e-12, 6.0e-12, 0.27272727, 9.99e-5, 123456.0):
        y = round_up(x)
        assert x <= y <= x * 1.1 and float(f"{y:.2g}") == y, (x, y)
    assert round_up(0.0) == 0.0


def test_classes_are_factor_times_the_measured_spread(folders, tmp_path):
    ref, runs = folders
    out = tmp_path / "calibrated.yaml"
    cal = calibrate(runs, ref, factor=3.0, out=out)
    got = classes(out)
    det = got["deterministic"]
    assert 6.0e-12 <= det["rel"] <= 6.2e-12  # 3 × 2e-12 (rounded up, never down)
    assert det["abs"] == pytest.approx(6e-15)  # 3 × the 2e-15 where the reference is 3e-17
    # the largest |Δ|/|ref| is that round-off beside 0 (2e-15 on 3e-17): abs covers it, not rel
    assert "max |Δ| 4e-12 (plan/q.csv q); max |Δ|/|ref| 67 (plan/q.csv q)" in det["measured"]
    assert "least covering 2e-15 + 2e-12·|ref|; 2 run(s), factor 3" in det["measured"]
    stat = got["statistic"]
    assert stat["rel"] == round_up(3 * 10 / 210)  # b's median: 210 → 220
    assert stat["range_rel"] == round_up(3 * 20 / 220)  # b's max: 220 → 240
    assert stat["abs"] == 1e-15  # nothing near zero moved: the floor
    assert "medians: max |Δ| 10 (ga/trials.csv best_fitness)" in stat["measured"]
    assert "least covering 0 + 0.048·|median|, 0.091·|min/max|" in stat["measured"]
    assert got["quiet"]["rel"] == 1e-12  # nothing moved: the floor, not zero
    assert got["verdict"] == {"mode": "exact", "measured": "unchanged; 2 run(s), factor 3"}
    assert yaml.safe_load(out.read_text())["tables"] == yaml.safe_load(TOLERANCES)["tables"]
    assert out.read_text().startswith("# Tolerances of the synthetic reference.\n# calibrated:")
    assert {c.name for c in cal.classes} == {"deterministic", "statistic", "quiet", "verdict"}
    assert not cal.notes


def test_the_calibrated_file_passes_the_reruns_and_fails_a_regression(folders, tmp_path):
    ref, runs = folders
    calibrate(runs, ref, factor=3.0)  # --out defaults to the reference's file
    assert "measured" in classes(ref / "tolerances.yaml")["deterministic"]
    for run in runs:
        assert not compare_dirs(run, ref).regressed, run
    bad = write(tmp_path / "bad", Q, {"a": [100.0, 110.0], "b": [200.0, 300.0]})
    assert compare_dirs(bad, ref).regressed  # max +36 % > 3 × 9 %
    shift = write(tmp_path / "shift", [x * (1 + 1e-10) for x in Q], FITNESS)
    assert compare_dirs(shift, ref).regressed  # 1e-10 > 3 × 2e-12


def test_a_default_only_file_calibrates_its_default(tmp_path):
    ref = write(tmp_path / "reference", Q, FITNESS)
    (ref / "tolerances.yaml").write_text("default: {abs: 1.0e-8, rel: 1.0e-5}\n")
    run = write(tmp_path / "run", [x * (1 + 5e-9) for x in Q], FITNESS)
    calibrate([run], ref, factor=2.0)
    written = yaml.safe_load((ref / "tolerances.yaml").read_text())
    assert 1.0e-8 <= written["default"]["rel"] <= 1.1e-8
    assert "classes" not in written


def test_structural_differences_are_noted_not_measured(folders):
    ref, runs = folders
    (runs[0] / "claims.csv").unlink()
    cal = calibrate(runs, ref, factor=3.0)
    assert len(cal.notes) == 1 and "1 finding(s) no tolerance covers" in cal.notes[0]
    assert "claims.csv" in cal.notes[0]


def test_the_cli(folders, tmp_path):
    ref, runs = folders
    before = (ref / "tolerances.yaml").read_text()
    out = tmp_path / "t.yaml"
    args = ["calibrate", *map(str, runs), "--reference", str(ref), "--factor", "3", "--out"]
    res = runner.invoke(app, [*args, str(out)])
    assert res.exit_code == 0, res.output
    assert f"wrote {out}" in res.output and "deterministic" in res.output
    assert "max |Δ|/|ref| 67" in res.output  # the measured spread is shown
    assert (ref / "tolerances.yaml").read_text() == before
    res = runner.invoke(app, [*args[:-2], "0.5"])
    assert res.exit_code == 2 and "0.5" in res.output
    res = runner.invoke(app, ["calibrate", str(tmp_path / "none"), "--reference", str(ref)])
    assert res.exit_code == 2 and "run folder not found" in res.output
    shutil.rmtree(ref / "plan")
    assert runner.invoke(app, [*args, str(out)]).exit_code == 0
