"""Offscreen rendering works with EGL here, and degrades to RenderUnavailable without GL."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from dualarm_cli.sim.dual_scene import load_scene

PROBE = """
from dualarm_cli.sim.dual_scene import load_scene
from dualarm_cli.errors import RenderUnavailableError
from dualarm_cli.sim.render import render_states
m, _ = load_scene()
try:
    render_states(m, [m.qpos0])
except RenderUnavailableError as exc:
    print("UNAVAILABLE", exc)
else:
    print("RENDERED")
"""


@pytest.mark.parametrize("backend", ["osmesa-missing", "nonsense"])
def test_missing_or_invalid_backend_is_reported_not_fatal(backend):
    gl = "osmesa" if backend == "osmesa-missing" else "nonsense"
    env = {**os.environ, "MUJOCO_GL": gl}
    out = subprocess.run(
        [sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, timeout=120
    )
    assert out.returncode == 0, out.stderr
    if gl == "osmesa" and "RENDERED" in out.stdout:
        pytest.skip("this machine has OSMesa")
    assert "UNAVAILABLE" in out.stdout and "MUJOCO_GL" in out.stdout


def test_egl_renders_a_frame():
    from dualarm_cli.errors import RenderUnavailableError
    from dualarm_cli.sim.render import render_states

    m, _ = load_scene()
    try:
        frames = render_states(m, [m.qpos0], width=160, height=120)
    except RenderUnavailableError as exc:
        pytest.skip(f"no GL here: {exc}")
    assert frames[0].shape == (120, 160, 3) and frames[0].dtype == np.uint8
    assert frames[0].std() > 5  # not a blank image


SIM_GUARD_PROBE = """
import sys, types, pathlib
# A bare package stands in for dualarm_cli/__init__.py, so only the sim package's guard runs.
pkg = types.ModuleType("dualarm_cli")
pkg.__path__ = [str(pathlib.Path(sys.argv[1]))]
sys.modules["dualarm_cli"] = pkg
from dualarm_cli import _mujoco as _gl
from dualarm_cli.sim.render import render_states
from dualarm_cli.sim.dual_scene import load_scene
from dualarm_cli.errors import RenderUnavailableError
m, _ = load_scene()
try:
    render_states(m, [m.qpos0])
except RenderUnavailableError as exc:
    print("UNAVAILABLE", exc)
print("REASON", _gl.RENDERING_DISABLED_REASON)
"""


def test_the_sim_package_guards_its_own_mujoco_import():
    import dualarm_cli

    env = {**os.environ, "MUJOCO_GL": "nonsense"}
    package = os.path.dirname(dualarm_cli.__file__)
    out = subprocess.run(
        [sys.executable, "-c", SIM_GUARD_PROBE, package],
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert out.returncode == 0, out.stderr
    assert "UNAVAILABLE offscreen rendering unavailable: MUJOCO_GL='nonsense'" in out.stdout
    assert "REASON MUJOCO_GL='nonsense' could not be set up" in out.stdout
