"""Shared fixtures: the arm models are loaded once per session; figures drafted on request."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

# The helper modules of tests/support (on the path through pyproject's `pythonpath`) get
# pytest's assertion messages too; registered before any of them is imported.
pytest.register_assert_rewrite(
    *sorted(path.stem for path in (Path(__file__).parent / "support").glob("*_support.py"))
)

from figure_support import drafting_figures  # noqa: E402

os.environ.setdefault("MUJOCO_GL", "egl")
# No test reuses another's results: the result cache is off unless a test points it somewhere.
os.environ["DUALARM_CACHE"] = "off"


def pytest_collection_modifyitems(config, items):
    """The slow and heavy tests first (stable otherwise), so that under ``-n 2`` neither
    worker is left with a long test after the other has run out of work."""
    items.sort(
        key=lambda item: not any(item.iter_markers("slow")) and not any(item.iter_markers("heavy"))
    )


@pytest.fixture(scope="session")
def arm():
    from dualarm_cli.robot.model import Arm

    return Arm()


@pytest.fixture(scope="session")
def dual():
    from dualarm_cli.config import RobotConfig
    from dualarm_cli.robot.dual import build_dual_arm

    return build_dual_arm(RobotConfig())


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


@pytest.fixture
def draft_figures():
    """The test's stage runs build their figures but do not draw them (support/figure_support.py).

    Only for tests that check no figure's pixels; the file names are still written.
    """
    with drafting_figures():
        yield
