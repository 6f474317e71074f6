"""Run folders: atomic publication, nothing half-written, failed simulations keep their log."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from dualarm_cli.config import PlanStageConfig
from dualarm_cli.errors import IKError, SimulationError
from dualarm_cli.runtime import io as io_module
from dualarm_cli.runtime.files import atomic_write_text
from dualarm_cli.runtime.io import git_revision, open_run


def test_successful_run_publishes_everything(tmp_path):
    out = tmp_path / "plan"
    with open_run(out, "plan", PlanStageConfig(), seed=3) as run:
        run.write_table("t", pd.DataFrame({"a": [1.0, 2.0]}))
        run.write_json("summary.json", {"x": 1})
        assert not out.exists()  # nothing visible before the end
    names = {p.name for p in out.iterdir()}
    assert {"t.csv", "t.md", "summary.json", "config.yaml", "manifest.json"} <= names
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["status"] == "ok" and manifest["seed"] == 3 and manifest["stage"] == "plan"
    assert manifest["config"]["planner"]["n_steps"] == 50
    assert {"numpy", "mujoco", "pin"} <= set(manifest["versions"])
    assert "wall_time_s" not in manifest and manifest["git_revision"]
    timings = json.loads((out / "timings.json").read_text())
    assert timings["manifest.json"]["wall_time_s"] >= 0
    assert not list(tmp_path.glob(".*tmp*"))


def test_failed_run_leaves_previous_results_untouched(tmp_path):
    out = tmp_path / "plan"
    with open_run(out, "plan", PlanStageConfig(), seed=0) as run:
        run.write_json("summary.json", {"version": 1})
    with pytest.raises(IKError), open_run(out, "plan", PlanStageConfig(), seed=0) as run:
        run.write_json("summary.json", {"version": 2})
        raise IKError("unreachable")
    assert json.loads((out / "summary.json").read_text()) == {"version": 1}
    assert not list(tmp_path.glob(".*tmp*"))


def test_simulation_failure_keeps_partial_log_beside_the_good_results(tmp_path):
    out = tmp_path / "control"
    with open_run(out, "control", PlanStageConfig(), 0) as run:
        run.write_json("summary.json", {"good": True})
    for attempt in (1, 2):  # a second failure replaces the first failed folder
        with (
            pytest.raises(SimulationError) as exc,
            open_run(out, "control", PlanStageConfig(), 0) as run,
        ):
            run.write_table("timeseries", pd.DataFrame({"t": [0.0, attempt]}), markdown=False)
            raise SimulationError(f"NaN state at t = 0.002 s, joint 7 ({attempt})", time_s=0.002)
    failed = tmp_path / "control.failed"
    assert exc.value.log_path == str(failed)
    manifest = json.loads((failed / "manifest.json").read_text())
    assert manifest["status"] == "failed" and "joint 7 (2)" in manifest["error"]
    assert pd.read_csv(failed / "timeseries.csv")["t"].tolist() == [0.0, 2.0]
    assert json.loads((out / "summary.json").read_text()) == {"good": True}
    assert sorted(p.name for p in tmp_path.iterdir()) == ["control", "control.failed"]


def test_atomic_write_text_replaces(tmp_path):
    p = tmp_path / "a" / "f.txt"
    atomic_write_text(p, "one")
    atomic_write_text(p, "two")
    assert p.read_text() == "two" and len(list(p.parent.iterdir())) == 1


def _git(cwd, *args: str) -> str:
    cmd = ["git", "-c", "user.name=t", "-c", "user.email=t@example.org", *args]
    return subprocess.run(cmd, cwd=cwd, check=True, capture_output=True, text=True).stdout.strip()


@pytest.fixture
def package_in(monkeypatch, tmp_path):
    """Makes :func:`git_revision` look for the checkout from a folder of the test's choosing."""
    monkeypatch.setenv("GIT_CEILING_DIRECTORIES", str(tmp_path))  # never find an outer repo
    for name in ("GIT_DIR", "GIT_WORK_TREE", "GIT_INDEX_FILE"):
        monkeypatch.delenv(name, raising=False)

    def place(folder: Path) -> None:
        (folder / "dualarm_cli" / "runtime").mkdir(parents=True, exist_ok=True)
        fake = folder / "dualarm_cli" / "runtime" / "io.py"
        monkeypatch.setattr(io_module, "__file__", str(fake))

    return place


def test_git_revision_is_the_checkouts_head_and_marks_uncommitted_changes(tmp_path, package_in):
    """A fresh repository: the sha of HEAD, ``+dirty`` once a tracked file changes, and back.

    Guards against a revision that is always "unknown", a truncated or wrong sha, a lost
    ``+dirty`` marker, and untracked files (run outputs) counted as changes.
    """
    repo = tmp_path / "repo"
    package_in(repo)
    tracked = repo / "dualarm_cli" / "runtime" / "io.py"
    tracked.write_text("one\n")
    _git(repo, "init", "-q")
    _git(repo, "add", ".")
    _git(repo, "commit", "-qm", "first")
    head = _git(repo, "rev-parse", "HEAD")
    assert len(head) == 40 and git_revision() == head
    (repo / "untracked.csv").write_text("a\n")
    assert git_revision() == head  # untracked files are not uncommitted changes
    tracked.write_text("two\n")
    assert git_revision() == head + "+dirty"
    _git(repo, "commit", "-qam", "second")
    second = _git(repo, "rev-parse", "HEAD")
    assert second != head and git_revision() == second


def test_git_revision_is_unknown_outside_a_repository(tmp_path, package_in):
    """No repository above the package (an installed wheel): exactly "unknown"."""
    package_in(tmp_path / "site-packages")
    assert git_revision() == "unknown"


def test_git_revision_of_this_checkout():
    """Inside the project's own checkout the manifest names its HEAD (skipped in an sdist)."""
    root = Path(io_module.__file__).resolve().parents[2]
    try:
        head = _git(root, "rev-parse", "HEAD")
    except (OSError, subprocess.CalledProcessError):
        pytest.skip("the tests do not run inside a git checkout")
    dirty = _git(root, "status", "--porcelain", "--untracked-files=no")
    assert git_revision() == head + ("+dirty" if dirty else "")


def test_timings_leave_the_tables_and_json_and_figures_are_byte_identical(tmp_path):
    import matplotlib.pyplot as plt

    outs = []
    for name in ("a", "b"):
        out = tmp_path / name
        with open_run(out, "plan", PlanStageConfig(), seed=0) as run:
            run.write_table("t", pd.DataFrame({"run": ["x"], "best": [1.5], "time_s": [0.1]}))
            run.write_json("summary.json", {"best": 1.5, "gradient": {"time_s": 2.0, "f": 3}})
            fig, ax = plt.subplots()
            ax.plot([0, 1], [0, 1])
            run.save_figure("fig", fig)
        outs.append(out)
    a, b = outs
    assert "time_s" not in (a / "t.csv").read_text()
    assert json.loads((a / "summary.json").read_text()) == {"best": 1.5, "gradient": {"f": 3}}
    timings = pd.read_csv(a / "timings.csv")
    assert timings.to_dict("records") == [
        {"table": "t", "key": "run=x", "column": "time_s", "value": 0.1}
    ]
    assert json.loads((a / "timings.json").read_text())["summary.json"] == {
        "gradient": {"time_s": 2.0}
    }
    for f in ("t.csv", "t.md", "summary.json", "fig.png", "fig.pdf", "manifest.json"):
        assert (a / f).read_bytes() == (b / f).read_bytes(), f


def _pandas_csv(tmp_path, df, float_format="%.10g") -> bytes:
    p = tmp_path / "pandas.csv"
    df.to_csv(p, index=False, float_format=float_format)
    return p.read_bytes()


def test_write_csv_writes_pandas_bytes_for_float_tables(tmp_path, rng):
    from dualarm_cli.runtime.files import write_csv

    special = [np.nan, np.inf, -np.inf, -0.0, 0.0, 5e-324, 1e300, 123456789012.0, 0.1 + 0.2]
    for shape, with_special in (((50, 3), False), ((200, 9), True), ((1, 2), True)):
        values = rng.normal(size=shape) * 10.0 ** rng.integers(-15, 15, size=shape)
        if with_special:
            cells = rng.integers(0, values.size, size=min(values.size, 2 * len(special)))
            values.flat[cells] = np.resize(special, len(cells))
        df = pd.DataFrame(values, columns=[f"e1_j{j}" for j in range(shape[1])])
        for fmt in ("%.10g", "%.6g"):
            write_csv(tmp_path / "ours.csv", df, fmt)
            assert (tmp_path / "ours.csv").read_bytes() == _pandas_csv(tmp_path, df, fmt)


def test_write_csv_matches_pandas_on_edge_tables(tmp_path):
    from dualarm_cli.runtime.files import write_csv

    frames = [
        pd.DataFrame({"a": [1, 2], "b": [0.5, np.nan]}),  # an int column
        pd.DataFrame({"run": ["blf", "pd"], "x": [0.1, 0.2]}),  # a string column
        pd.DataFrame({"x": [np.nan, 1.0]}),  # one column: a lone empty field is quoted
        pd.DataFrame({"a,b": [1.0, 2.0], 'say "x"': [3.0, np.nan]}),  # names to quote
        pd.DataFrame({"a": [], "b": []}, dtype=float),  # no rows
        pd.DataFrame({"": [1.0, np.nan], " t s": [2.0, 3.0], "e1 ": [-0.0, 4.0]}),  # fast path
    ]
    for df in frames:
        write_csv(tmp_path / "ours.csv", df)
        assert (tmp_path / "ours.csv").read_bytes() == _pandas_csv(tmp_path, df)


def test_a_markdown_table_shows_a_missing_value_as_an_empty_cell_not_nan():
    import numpy as np
    import pandas as pd

    from dualarm_cli.runtime.files import markdown_table

    df = pd.DataFrame({"run": ["a", "b"], "x": [1.23456789, np.nan], "paper": [None, 2.5]})
    text = markdown_table(df)
    assert "nan" not in text.lower() and "None" not in text
    rows = [[c.strip() for c in ln.strip("|").split("|")] for ln in text.splitlines()[2:]]
    assert rows == [["a", "1.23457", ""], ["b", "", "2.5"]]
