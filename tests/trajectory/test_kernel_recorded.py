"""The compiled eq (9) kernel against values it gave when Tables 1–2 were computed.

Parts and gradients recorded from the kernel that computed ``results/`` are compared at
1e-11 relative: tight enough to catch a changed formula (a swapped subtraction, a wrong
table entry), loose enough for the last bits that differ between machines (the waypoints
come from Pinocchio, whose maths calls the C library's FMA or non-FMA routines). That the
bits do not depend on BLAS or NumPy's SIMD paths is checked by running the CI profile
under several emulated machines (docs/runs.md), not here.

``python tests/trajectory/test_kernel_recorded.py`` rewrites the record, after a deliberate
change of the arithmetic, together with the tables.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from dualarm_cli.trajectory import kernel_api

pytest_plugins = ["optimize_support"]
RECORD = Path(__file__).resolve().parents[1] / "data" / "kernel_recorded.npz"


def recorded_inputs() -> np.ndarray:
    """Populations (66, 50): random, at the bounds, and short (every penalty active)."""
    rng = np.random.default_rng(20261217)
    pop = rng.uniform(0.05, 1.0, (30, 50))
    corners = np.where(rng.random((30, 50)) < 0.5, 0.05, 1.0)
    short = np.clip(pop[:6], 0.05, 0.07)
    return np.vstack([pop, corners, short])


def evaluate(fit, h: np.ndarray) -> dict[str, np.ndarray]:
    """Parts of B = 66, of B = 1 row by row, and gradients of the first 8 rows."""
    single = np.column_stack([kernel_api.parts(fit, x) for x in h])
    _, grad = kernel_api.value_and_gradient(fit, h[:8])
    return {"batched": kernel_api.parts(fit, h), "single": single, "gradient": grad}


#: Allowed relative change per output: the parts, and the gradient (sums of terms that
#: cancel). Measured with the C library's non-FMA routines (GLIBC_TUNABLES, docs/runs.md):
#: parts < 1e-11, gradient 1.8e-10.
RTOL = {"batched": 1e-11, "single": 1e-11, "gradient": 1e-9}


def test_kernel_gives_the_recorded_values(fitness):
    want = np.load(RECORD)
    got = evaluate(fitness, recorded_inputs())
    for name, value in got.items():
        # relative to each value, with a floor for the entries that are (near) zero
        scale = np.maximum(np.abs(want[name]), 1e-6 * np.abs(want[name]).max())
        rel = np.abs(value - want[name]) / scale
        assert np.all(rel <= RTOL[name]), (
            f"{name}: {np.sum(rel > RTOL[name])} values moved beyond {RTOL[name]:g} relative, "
            f"by up to {rel.max():.1e}"
        )


if __name__ == "__main__":
    from dualarm_cli.config.plan import PlanStageConfig
    from dualarm_cli.stages.plan import compute_plan
    from dualarm_cli.trajectory.fitness import FitnessSettings, make_fitness

    fit = make_fitness(compute_plan(PlanStageConfig()).waypoints.q_left, FitnessSettings())
    np.savez(RECORD, **evaluate(fit, recorded_inputs()))
    print(f"wrote {RECORD}")
