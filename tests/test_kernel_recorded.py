"""The compiled eq (9) kernel against values it gave when Tables 1–2 were computed.

The GA trials behind the committed tables follow the fitness to the last bit: a change
of rounding anywhere in the kernel (another order of a sum, a fused multiply-add) makes
trials fork and the tables move. The 1e-12 agreement with the NumPy reference
(``test_kernel.py``) cannot see that; this test compares bit for bit with parts and
gradients recorded from the kernel that computed ``results/``. Rewrite the kernel's
loops freely, but keep each element's operations and their order.

``python tests/test_kernel_recorded.py`` rewrites the record: only together with the
tables, after a deliberate change of the arithmetic.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dualarm_cli.trajectory import kernel, kernel_api

pytest_plugins = ["optimize_support"]
pytestmark = pytest.mark.skipif(kernel.compiled() is None, reason="numba is not installed")
RECORD = Path(__file__).parent / "data" / "kernel_recorded.npz"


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


def test_kernel_gives_the_recorded_values_bit_for_bit(fitness):
    want = np.load(RECORD)
    got = evaluate(fitness, recorded_inputs())
    for name, value in got.items():
        assert np.array_equal(value, want[name]), (
            f"{name}: {np.sum(value != want[name])} values changed, by up to "
            f"{np.max(np.abs(value - want[name])):.1e}"
        )


if __name__ == "__main__":
    from dualarm_cli.config.plan import PlanStageConfig
    from dualarm_cli.pipeline.plan import compute_plan
    from dualarm_cli.trajectory.fitness import FitnessSettings, make_fitness

    fit = make_fitness(compute_plan(PlanStageConfig()).waypoints.q_left, FitnessSettings())
    np.savez(RECORD, **evaluate(fit, recorded_inputs()))
    print(f"wrote {RECORD}")
