"""Tests written to catch plausible mistakes that the rest of the suite let through.

Each test checks a formula against an independent statement of it (a literal, a direct
transcription, a count), not against values imported from the code under test.
"""

from __future__ import annotations

import io
import json

import numpy as np
import pytest

from dualarm_cli.runtime import datafile

pytest_plugins = ["optimize_support"]


def test_the_fixed_sample_fractions_of_eq_9_are_k_over_K():
    from dualarm_cli.trajectory.fitness import sample_fractions

    expected = [0.0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9]  # k/K, k = 0…9, K = 10
    assert np.allclose(sample_fractions(10), expected, rtol=0, atol=1e-15)
    assert len(sample_fractions(10)) == 10


@pytest.mark.parametrize("ratio", [1.0, 1.05, 1.0999])
def test_a_result_within_10_percent_above_the_target_holds(ratio):
    from dualarm_cli.report.verdicts import _level

    assert _level(ratio * 100.0, 100.0) == "yes"


@pytest.mark.parametrize(("ratio", "level"), [(1.15, "partly"), (1.3, "no")])
def test_a_result_further_above_the_target_does_not_hold(ratio, level):
    from dualarm_cli.report.verdicts import _level

    assert _level(ratio * 100.0, 100.0) == level


@pytest.mark.parametrize(
    ("ka", "kb"),
    [(0.01, 0.05), (0.05, 0.01), (0.02, 0.02)],
    ids=["ka<kb", "ka>kb", "equal"],
)
def test_the_barrier_margin_is_the_distance_to_the_nearer_bound(rng, ka, kb):
    from dualarm_cli.control.reference import barrier_margin

    e1 = rng.uniform(-0.08, 0.08, size=(50, 7))
    a, b = np.full(7, ka), np.full(7, kb)
    direct = np.empty_like(e1)
    for i, j in np.ndindex(*e1.shape):  # to the upper bound kb − e1, to the lower e1 + ka
        direct[i, j] = min(kb - e1[i, j], e1[i, j] + ka)
    assert np.allclose(barrier_margin(e1, a, b), direct, rtol=0, atol=1e-15)
    # an error below −k_a leaves the barrier: the margin is negative there
    below = np.full(7, -ka - 1e-3)
    assert (barrier_margin(below, a, b) < 0).all()
    assert np.allclose(barrier_margin(below, a, b), -1e-3)


def test_eq_13_shares_at_p1_045_and_p2_09(rng):
    from dualarm_cli.optimize.newton import select_features

    n, d = 40_000, 50
    pop = rng.uniform(0.05, 1.0, size=(n, d))
    idx = select_features(pop, 0.45, 0.9, rng)
    largest = np.mean(idx == pop.argmax(axis=1))
    smallest = np.mean(idx == pop.argmin(axis=1))
    # r < p1: the largest (45 %); p1 ≤ r < p2: the smallest (45 %); else random (10 %, of
    # which 1/d lands on either by chance)
    assert abs(largest - (0.45 + 0.1 / d)) < 0.01
    assert abs(smallest - (0.45 + 0.1 / d)) < 0.01


def test_feasibility_scaling_puts_the_binding_peak_at_one_over_one_plus_margin(fitness):
    from dualarm_cli.optimize.feasible import make_feasible

    c = fitness.cfg
    for seconds in (0.05, 0.08):  # too fast: acceleration binds at 0.05 s, velocity may too
        x = np.full(fitness.n_intervals, seconds)
        res = make_feasible(fitness, x)
        peaks = fitness.peaks(res.intervals)
        ratio = max(
            float(peaks.velocity[0]) / c.max_velocity_rad_s,
            float(peaks.acceleration[0]) / c.max_acceleration_rad_s2,
        )
        assert res.scale > 1.0
        # time × s scales v by 1/s and a by 1/s²: the binding one lands just inside
        assert ratio == pytest.approx(1.0 / (1.0 + c.feasibility_margin), rel=3e-4)
        assert ratio <= 1.0


def _well_formed(tree: dict, arrays: dict[str, np.ndarray]) -> bytes:
    """A data file with a valid checksum, as anyone with numpy could write it."""
    doc = {"format": datafile.FORMAT, "value": tree, "checksum": datafile.checksum(tree, arrays)}
    buf = io.BytesIO()
    meta = np.frombuffer(json.dumps(doc).encode(), np.uint8)
    np.savez(buf, __meta__=meta, **arrays)
    return buf.getvalue()


@pytest.mark.parametrize(
    ("name", "why"),
    [
        ("urllib.parse:SplitResult", "not one of the package's"),  # a NamedTuple elsewhere
        ("os:system", "not one of the package's"),
        ("dualarm_cli_evil:Thing", "not one of the package's"),  # a prefix, not the package
        ("dualarm_cli.cli:app", "is not a result type"),  # the package's, not a type
        ("dualarm_cli.errors:DualarmError", "is not a result type"),  # a plain class
        ("dualarm_cli.runtime.datafile:dumps", "is not a result type"),
    ],
)
def test_a_well_formed_data_file_naming_a_disallowed_class_is_refused(name, why):
    fields = {"scheme": "http", "netloc": "x", "path": "", "query": "", "fragment": ""}
    blob = _well_formed({"__type__": name, "fields": fields}, {})
    with pytest.raises(datafile.DataFileError, match=why):
        datafile.loads(blob)


def test_a_well_formed_data_file_naming_a_result_type_loads():
    tree = {
        "__type__": "dualarm_cli.optimize.feasible:FeasibleResult",
        "fields": {"intervals": {"__array__": "a0"}, "scale": 1.0, "fitness": 2.0},
    }
    back = datafile.loads(_well_formed(tree, {"a0": np.ones(3)}))
    assert type(back).__name__ == "FeasibleResult" and back.scale == 1.0


def test_the_model_file_enters_the_control_key(tmp_path, monkeypatch):
    from dualarm_cli.config.control import ControlStageConfig
    from dualarm_cli.stages.control import run as stage
    from dualarm_cli.stages.control.types import Case

    cfg = ControlStageConfig()
    run = cfg.runs[0]
    key = stage.run_key(cfg, run, Case("nominal"))
    model = stage.resolve_model_file(cfg.robot.model_file)
    copy = tmp_path / "model.xml"
    copy.write_text(model.read_text(encoding="utf-8") + "<!-- edited -->\n", encoding="utf-8")
    monkeypatch.setattr(stage, "resolve_model_file", lambda _name: copy)
    assert stage.run_key(cfg, run, Case("nominal")) != key


def test_the_package_model_files_enter_every_code_fingerprint():
    from pathlib import Path

    import dualarm_cli
    from dualarm_cli.runtime.cache import module_files

    models = set(Path(dualarm_cli.__file__).resolve().parent.rglob("*.xml"))
    assert models and models <= set(module_files(("dualarm_cli.errors",)))


def test_a_sparse_q_of_t_file_exceeding_its_limit_only_between_samples_is_refused(tmp_path):
    from dualarm_cli.errors import ConfigError
    from dualarm_cli.planning.timeline import clamped_quintic
    from dualarm_cli.stages.master_csv import check_master_csv

    q0 = np.array([-1.768, -0.321, 0.0, 1.588, 0.0, -1.233, -1.768])
    t = np.array([0.0, 0.4, 2.0])
    step = np.zeros(7)
    step[0] = 0.3
    q = np.vstack([q0, q0 + step, q0])
    csv = tmp_path / "m.csv"
    rows = [",".join(f"{x:.17g}" for x in (ti, *qi)) for ti, qi in zip(t, q, strict=True)]
    csv.write_text("t,q1,q2,q3,q4,q5,q6,q7\n" + "\n".join(rows) + "\n")
    spline = clamped_quintic(t, q)
    at_samples = np.abs(spline(t, 2)).max()
    dense = np.abs(spline(np.linspace(0.0, 2.0, 2001), 2)).max()
    assert dense > 1.2 * at_samples  # the peak lies between the samples
    limit = 0.5 * (at_samples + dense)
    lo, hi = np.full(7, -3.0), np.full(7, 3.0)
    with pytest.raises(ConfigError, match="acceleration"):
        check_master_csv(str(csv), q0, lo, hi, 10.0, limit, 1e-6)
    ok = check_master_csv(str(csv), q0, lo, hi, 10.0, 1.01 * dense, 1e-6)
    assert ok.peak_acceleration_rad_s2 == pytest.approx(dense, rel=1e-2)
