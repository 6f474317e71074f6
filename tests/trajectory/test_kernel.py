"""The compiled eq (9) kernel against the NumPy reference.

The agreement asked for is 1e-12 relative on f. Each part is compared to 1e-12 of f as
well: Pv and Pa are sums of squared small excesses ``|x| − limit``, whose own relative
error is unbounded as an excess goes to zero, while their share of f is what the
optimizers see.
"""

from __future__ import annotations

import dataclasses
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from dualarm_cli.config.trajectory import TrajectoryConfig
from dualarm_cli.errors import DualarmError
from dualarm_cli.runtime import kernel_switch
from dualarm_cli.trajectory import kernel_api
from dualarm_cli.trajectory.fitness import make_fitness

pytest_plugins = ["optimize_support"]
RTOL = 1e-12


def assert_agree(fit, h):
    got, ref = fit.parts(h), fit.parts_reference(h)
    scale = np.abs(np.asarray(ref.total))
    for name, a, b in zip(ref._fields, got, ref, strict=True):
        err = np.abs(np.asarray(a) - np.asarray(b))
        assert np.all(err <= RTOL * scale), f"{name}: worst {np.max(err / scale):.2e} of f"
    assert np.array_equal(got.t_f, ref.t_f)  # the same pairwise sum as NumPy's


def populations(rng, n, lo=0.05, hi=1.0):
    """Random populations, B = 30 and B = 1, and ones at and next to the interval bounds."""
    pop = rng.uniform(lo, hi, (30, n))
    corners = np.where(rng.random((30, n)) < 0.5, lo, hi)
    yield pop
    yield pop[:1]
    yield corners
    yield np.full((2, n), lo)
    yield np.full((2, n), hi)
    yield np.clip(pop, lo, lo + 0.02)  # short intervals: every penalty active


def test_kernel_matches_reference_on_the_default_plan(fitness):
    for h in populations(np.random.default_rng(0), 50):
        assert_agree(fitness, h)


@pytest.mark.parametrize("n_waypoints", [3, 4, 9, 26, 130, 201, 401])
def test_kernel_matches_reference_on_other_waypoint_counts(waypoints, n_waypoints):
    # Resample the planned joint path: other counts, same shape of motion.
    s = np.linspace(0.0, 1.0, n_waypoints)
    src = np.linspace(0.0, 1.0, len(waypoints))
    q = np.column_stack([np.interp(s, src, waypoints[:, j]) for j in range(7)])
    fit = make_fitness(q, TrajectoryConfig())
    rng = np.random.default_rng(n_waypoints)
    for h in populations(
        rng, n_waypoints - 1, 0.05 * 50 / (n_waypoints - 1), 50 / (n_waypoints - 1)
    ):
        assert_agree(fit, h)


def test_kernel_with_static_joints_and_other_settings(waypoints):
    cfg = TrajectoryConfig(
        static_joint_tolerance_rad=0.0,
        samples_per_interval=7,
        weight_time=2,
        weight_jerk=3,
        weight_velocity=4,
        weight_acceleration=5,
    )
    every = make_fitness(waypoints, cfg)
    assert len(every.moving) == 7
    for h in populations(np.random.default_rng(5), 50):
        assert_agree(every, h)


def test_single_vector_gives_floats(fitness):
    h = np.random.default_rng(1).uniform(0.05, 1.0, 50)
    parts = fitness.parts(h)
    assert all(isinstance(p, float) for p in parts)
    assert parts.total == pytest.approx(fitness.parts_reference(h).total, rel=RTOL)
    assert fitness(h[None])[0] == parts.total


def test_rows_are_independent_of_the_batch(fitness):
    pop = np.random.default_rng(2).uniform(0.05, 1.0, (7, 50))
    assert np.array_equal(fitness(pop), [fitness(x) for x in pop])


def test_bad_intervals_raise(fitness):
    h = np.full((3, 50), 0.2)
    for bad in (0.0, -0.1, np.nan, np.inf):
        h2 = h.copy()
        h2[1, 7] = bad
        with pytest.raises(DualarmError, match="finite number > 0"):
            fitness(h2)
    with pytest.raises(DualarmError, match="intervals"):
        fitness(np.full((3, 49), 0.2))


def test_environment_selects_the_numpy_reference(fitness, monkeypatch):
    h = np.random.default_rng(3).uniform(0.05, 1.0, (4, 50))
    monkeypatch.setenv(kernel_switch.ENV, "numpy")
    assert kernel_api.parts(fitness, h) is None
    assert np.array_equal(fitness(h), fitness.parts_reference(h).total)
    monkeypatch.setenv(kernel_switch.ENV, "fortran")
    with pytest.raises(DualarmError, match="backends are: numba, numpy"):
        fitness(h)


def test_fitness_pickles_for_worker_processes(fitness):
    import pickle

    h = np.full(50, 0.3)
    fitness(h)  # fills the cached kernel inputs
    again = pickle.loads(pickle.dumps(fitness))
    assert again(h) == fitness(h)
    assert dataclasses.is_dataclass(again)


CHECK_NO_CACHE = """
import warnings
import numba.core.caching as caching
def refuse(self):
    raise OSError("read-only")
caching._CacheLocator.ensure_cache_path = refuse
import numpy as np
with warnings.catch_warnings(record=True) as caught:
    warnings.simplefilter("always")
    from dualarm_cli.trajectory import kernel
assert any("cannot cache" in str(w.message) for w in caught), caught
from dualarm_cli.config.trajectory import TrajectoryConfig
from dualarm_cli.trajectory.fitness import make_fitness
q = np.linspace(0, 1, 11)[:, None] * np.array([1.0, 0.5])
fit = make_fitness(q, TrajectoryConfig())
h = np.full((2, 10), 0.5)
assert abs(fit(h)[0] - fit.parts_reference(h).total[0]) <= 1e-12 * fit(h)[0]
# compiled from scratch here (no cache to hide an error), the gradient kernel too
from dualarm_cli.trajectory.adjoint import value_and_gradient, value_and_gradient_reference
g, ref = value_and_gradient(fit, h).gradient, value_and_gradient_reference(fit, h).gradient
assert np.allclose(g, ref, rtol=1e-9, atol=1e-12 * abs(ref).max())
print("ok")
"""


@pytest.mark.heavy
def test_works_without_a_writable_cache_folder():
    res = subprocess.run(
        [sys.executable, "-c", CHECK_NO_CACHE], capture_output=True, text=True, timeout=600
    )
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "ok"


def test_importing_the_package_does_not_import_numba():
    code = (
        "import sys, dualarm_cli.trajectory.fitness, dualarm_cli.stages.trials; "
        "print('numba' in sys.modules)"
    )
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "False"


@pytest.mark.parametrize("low, high", [(0.05, 1.0), (0.05, 0.12), (0.3, 1.0)])
def test_compiled_gradient_matches_the_reference(fitness, low, high):
    from dualarm_cli.trajectory.adjoint import value_and_gradient, value_and_gradient_reference

    x = np.random.default_rng(int(100 * high)).uniform(low, high, (4, 50))
    got, ref = value_and_gradient(fitness, x), value_and_gradient_reference(fitness, x)
    assert np.allclose(got.value, ref.value, rtol=RTOL, atol=0)
    scale = np.abs(ref.gradient).max(axis=1, keepdims=True)
    assert np.all(np.abs(got.gradient - ref.gradient) <= 1e-10 * scale)


WARM_CHECK = """
import os, sys
from concurrent.futures import ProcessPoolExecutor
from dualarm_cli.runtime.parallel import fork_context
from dualarm_cli.stages.trials import warm_kernels
warm_kernels()
def loaded():
    from dualarm_cli.optimize import newton_kernel
    from dualarm_cli.optimize.operators_kernel import tournament_compiled
    from dualarm_cli.trajectory.kernel import _fitness_rows
    from dualarm_cli.trajectory.kernel_gradient import _value_gradient_rows
    kernels = (_fitness_rows, _value_gradient_rows, tournament_compiled, newton_kernel.step,
               newton_kernel.take)
    return tuple(len(k.signatures) for k in kernels)
if __name__ == "__main__":
    with ProcessPoolExecutor(1, mp_context=fork_context()) as ex:
        print(loaded(), ex.submit(loaded).result())
"""


def test_warm_loads_the_kernels_for_workers_forked_afterwards(tmp_path):
    """After :func:`stages.trials.warm_kernels` (what a trial pool does before it forks) the
    fitness, gradient, tournament and Newton-pass kernels hold a compiled signature here and
    in a worker forked afterwards, before any call there."""
    script = tmp_path / "warm.py"
    script.write_text(WARM_CHECK)
    res = subprocess.run([sys.executable, str(script)], capture_output=True, text=True, timeout=300)
    assert res.returncode == 0, res.stderr
    assert res.stdout.strip() == "(1, 1, 1, 1, 1) (1, 1, 1, 1, 1)"


def test_warm_does_nothing_on_the_numpy_reference(monkeypatch):
    monkeypatch.setenv(kernel_switch.ENV, "numpy")
    calls = []
    monkeypatch.setattr(kernel_api, "parts", lambda *a: calls.append(a))
    kernel_api.warm(gradient=True)
    assert calls == []


def test_a_bad_row_in_a_batch_is_nan_and_leaves_its_neighbours_bits(fitness):
    """Rows are factored several at a time (trajectory/kernel_lanes.py): a row with a bad
    interval must not disturb the others of its group, which must equal their one-row
    evaluations bit for bit, for batches that fill groups exactly and that do not."""
    from dualarm_cli.trajectory.kernel import _fitness_rows

    k = fitness.kernel_inputs
    rng = np.random.default_rng(11)
    for B in (2, 8, 13, 33, 70):
        h = rng.uniform(0.05, 1.0, (B, 50))
        bad = rng.choice(B, size=max(1, B // 5), replace=False)
        h[bad, rng.integers(0, 50, len(bad))] = [
            (0.0, -1.0, np.nan, np.inf)[i % 4] for i in range(len(bad))
        ]
        out = np.empty((5, B))
        assert _fitness_rows(h, k.q, k.tables, k.scalars, k.program, out) == len(bad)
        assert np.isnan(out[:, bad]).all()
        good = np.setdiff1d(np.arange(B), bad)
        single = np.column_stack([kernel_api.parts(fitness, h[i]) for i in good])
        assert np.array_equal(out[:, good], single)


def test_an_overflowing_row_does_not_reach_the_next_group(fitness):
    """A valid but extreme interval (1/h³ overflows) makes inf and NaN in its lane; the
    next group reuses that lane's arrays and must compute as if alone."""
    from dualarm_cli.trajectory.kernel import _fitness_rows
    from dualarm_cli.trajectory.kernel_lanes import LANES

    k = fitness.kernel_inputs
    h = np.random.default_rng(12).uniform(0.05, 1.0, (2 * LANES + 5, 50))
    h[3, 10] = 1e-120
    out = np.empty((5, len(h)))
    _fitness_rows(h, k.q, k.tables, k.scalars, k.program, out)
    rest = np.arange(LANES, len(h))
    single = np.column_stack([kernel_api.parts(fitness, h[i]) for i in rest])
    assert np.array_equal(out[:, rest], single)


EVALUATE = """
import numpy as np
from dualarm_cli.trajectory import kernel_api
from dualarm_cli.trajectory.fitness import make_fitness
q = np.linspace(0, 1, 11)[:, None] * np.array([1.0, 0.5])
fit = make_fitness(q)
assert "{root}" in kernel_api.__file__, kernel_api.__file__
print(repr(float(fit(np.full((9, 10), 0.21))[3])))
"""


@pytest.mark.heavy
def test_an_edit_of_a_called_kernel_file_alone_recompiles_its_callers(tmp_path):
    """Numba keys a cached kernel to its own file; the fitness's machine code holds the
    knot system of another file (kernel_lanes.py). Edit only that file: the next run must
    compute with the edit, not hand back the cached fitness."""
    root = tmp_path / "src"
    shutil.copytree(
        Path(kernel_api.__file__).parents[1],
        root / "dualarm_cli",
        ignore=shutil.ignore_patterns("__pycache__"),
    )
    env = {**os.environ, "PYTHONPATH": str(root)}
    env.pop("NUMBA_CACHE_DIR", None)

    def run() -> float:
        res = subprocess.run(
            [sys.executable, "-c", EVALUATE.format(root=root)],
            capture_output=True,
            text=True,
            timeout=600,
            env=env,
            cwd=tmp_path,
        )
        assert res.returncode == 0, res.stderr
        return float(res.stdout.strip())

    before = run()
    assert run() == before  # from the cache
    lanes = root / "dualarm_cli" / "trajectory" / "kernel_lanes.py"
    text = lanes.read_text()
    planted = text.replace("x = 1.0 / hl[i, s]", "x = 1.0 / (hl[i, s] * 1.5)")
    assert planted != text
    lanes.write_text(planted)
    assert run() != before
