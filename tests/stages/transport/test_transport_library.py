"""The transport stage as a library (§6): intervals or a q(t) array given directly, and the
result's tables and figures without files, equal to what the stage writes."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from transport_support import EXPERIMENT, INTERVALS, TINY_LIFT

import dualarm_cli as da
from dualarm_cli.config.base import load_config
from dualarm_cli.config.transport import TransportStageConfig
from dualarm_cli.errors import ConfigError
from dualarm_cli.runtime.io import open_run
from dualarm_cli.stages.transport.outputs import write_outputs
from dualarm_cli.stages.transport.run import read_intervals

TINY = [f"motion.intervals_csv={INTERVALS}", *TINY_LIFT]


def _cfg(*extra: str) -> TransportStageConfig:
    return load_config(TransportStageConfig, EXPERIMENT, [*TINY, *extra])


@pytest.fixture(scope="module")
def from_csv():
    return da.compute_transport(_cfg())


@pytest.mark.slow
def test_tables_equal_the_written_csvs_and_figures_write_nothing(from_csv, tmp_path):
    out = tmp_path / "transport"
    with open_run(out, "transport", from_csv.setup.cfg, 0) as run_dir:
        write_outputs(run_dir, from_csv)
    tables = from_csv.tables()
    written = {
        p.relative_to(out).with_suffix("").as_posix()
        for p in out.rglob("*.csv")
        if p.name != "timings.csv"
    }
    assert set(tables) == written
    for name, df in tables.items():
        # the CSVs hold 10 significant digits
        pd.testing.assert_frame_equal(
            pd.read_csv(out / f"{name}.csv"), df, check_dtype=False, rtol=1e-9
        )
    e1 = from_csv.errors("blf")["left"].e1
    assert e1.shape == (len(from_csv.outcomes["blf"].t), 7)
    before = set(tmp_path.rglob("*"))
    figures = from_csv.figures()
    assert {"figure_10", "figure_10g", "figure_load_transfer"} <= set(figures)
    assert all(isinstance(f, plt.Figure) for f in figures.values())
    assert set(tmp_path.rglob("*")) == before
    for f in figures.values():
        plt.close(f)


@pytest.mark.slow
def test_intervals_and_a_master_array_given_directly_are_the_files_motions(from_csv, tmp_path):
    """The (n,) array read from the CSV, and the CSV's path, give the same lift; a master
    trajectory as (t, q) arrays the same lift as the same samples in a master CSV."""
    x = read_intervals(INTERVALS, 50)
    given = da.compute_transport(_cfg("motion.intervals_csv=null"), intervals=x)
    np.testing.assert_array_equal(given.setup.timing.intervals_s, from_csv.setup.timing.intervals_s)
    np.testing.assert_array_equal(
        given.outcomes["blf"].arms["left"].q, from_csv.outcomes["blf"].arms["left"].q
    )
    csv = tmp_path / "master.csv"
    from dualarm_cli.examples.master_trajectory import write_master_csv

    write_master_csv(csv, duration_s=4.5)  # within the velocity limit
    table = pd.read_csv(csv)
    arrays = (table["t"].to_numpy(), table[[f"q{j}" for j in range(1, 8)]].to_numpy())
    master = ["motion.intervals_csv=null", "motion.time_scale=1"]
    by_file = da.compute_transport(_cfg(*master, f"motion.master_csv={csv}"))
    by_array = da.compute_transport(_cfg(*master), master=arrays)
    np.testing.assert_array_equal(
        by_file.outcomes["blf"].arms["right"].q, by_array.outcomes["blf"].arms["right"].q
    )


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"intervals": np.full((2, 50), 0.2)}, "expected shape (50,)"),
        ({"intervals": np.full(49, 0.2)}, "has 49 intervals"),
        ({"intervals": np.r_[np.full(49, 0.2), -1.0]}, "finite number > 0"),
        ({"intervals": np.full(50, 0.2), "master": (np.zeros(3), np.zeros((3, 7)))}, "not both"),
        ({"master": (np.arange(3.0), np.zeros((3, 6)))}, "expected t (m,) and q (m, 7)"),
    ],
)
def test_bad_intervals_or_master_arrays_are_one_line(kwargs, message):
    with pytest.raises(ConfigError, match=message.replace("(", r"\(").replace(")", r"\)")) as exc:
        da.compute_transport(_cfg(), **kwargs)
    assert "\n" not in str(exc.value)


def test_the_masters_samples_not_the_files_name_are_in_a_lifts_cache_key(tmp_path):
    """Two master trajectories with the same times but other joints are two lifts; the
    same samples named by another file are the same lift."""
    from dualarm_cli.stages.transport.cached import run_keys
    from dualarm_cli.stages.transport.types import MasterTiming

    def key(csv: str, q: np.ndarray):
        cfg = _cfg("motion.intervals_csv=null", f"motion.master_csv={tmp_path / csv}")
        timing = MasterTiming(np.full(2, 0.5), "master_csv", 0.0, 0.0, 0.0, q)
        return run_keys(cfg, [(timing.intervals_s, cfg.runs[0])], "transport.run", timing=timing)[0]

    for name in ("a.csv", "b.csv"):
        (tmp_path / name).write_text("t,q1,q2,q3,q4,q5,q6,q7\n")
    q = np.zeros((3, 7))
    moved = q.copy()
    moved[2, 3] = 0.1
    assert key("a.csv", q) == key("b.csv", q)
    assert key("a.csv", q) != key("a.csv", moved)
