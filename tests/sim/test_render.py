"""Offscreen rendering works with EGL here, and degrades to RenderUnavailable without GL."""

from __future__ import annotations

import ctypes.util
import json
import os
import subprocess
import sys

import numpy as np
import pytest
from output_support import assert_not_blank, colourful_fraction, gif_frames, pixels
from transport_support import SHORT_LIFT_GROUP

pytest_plugins = ["transport_support"]

PROBE = """
import json, sys
import numpy as np
from dualarm_cli.runtime.mujoco_import import mujoco
from dualarm_cli.sim.dual_scene import load_scene
from dualarm_cli.errors import RenderUnavailableError
from dualarm_cli.sim.render import render_states
m, _ = load_scene()
q1 = m.qpos0.copy()
q1[:7] += 0.6  # a second pose: the left arm swung away
out = {}
try:
    frames = render_states(m, [m.qpos0, q1], width=160, height=120)
except RenderUnavailableError as exc:
    out["unavailable"] = str(exc)
else:
    out["shape"] = list(frames[0].shape)
    out["dtype"] = str(frames[0].dtype)
    out["std"] = float(frames[0].std())
    out["pose_change"] = float(np.abs(frames[1].astype(int) - frames[0].astype(int)).mean())
d = mujoco.MjData(m)
for _ in range(200):
    mujoco.mj_step(m, d)
out["sim_time"] = d.time
out["sim_finite"] = bool(np.all(np.isfinite(d.qpos)))
print("RESULT " + json.dumps(out))
"""


def probe(backend: str) -> dict:
    """Runs PROBE in a fresh interpreter with ``MUJOCO_GL=backend`` (MuJoCo reads it at import)."""
    env = {**os.environ, "MUJOCO_GL": backend}
    out = subprocess.run(
        [sys.executable, "-c", PROBE], env=env, capture_output=True, text=True, timeout=180
    )
    assert out.returncode == 0, out.stderr
    line = next(ln for ln in out.stdout.splitlines() if ln.startswith("RESULT "))
    return json.loads(line.removeprefix("RESULT "))


def egl_is_expected() -> bool:
    """CI and any machine with libEGL (Mesa) must render: there a skip would hide a bug."""
    return os.environ.get("CI", "").lower() == "true" or ctypes.util.find_library("EGL") is not None


def assert_simulation_ran(res: dict) -> None:
    assert res["sim_finite"] and res["sim_time"] > 0


@pytest.mark.parametrize("backend", ["disable", "nonsense"])
def test_without_gl_rendering_is_one_line_and_simulation_still_works(backend):
    """On every machine: a disabled or invalid backend gives the one-line RenderUnavailableError.

    Guards the degraded path that a machine without GL takes: no crash at import, a message
    naming MUJOCO_GL on one line, and a simulation that still steps.
    """
    res = probe(backend)
    msg = res["unavailable"]
    assert msg.startswith("offscreen rendering unavailable") and "\n" not in msg
    assert "MUJOCO_GL" in msg and (backend == "disable" or repr(backend) in msg)
    assert_simulation_ran(res)


def test_osmesa_renders_or_says_why_not():
    """OSMesa is often missing: either a real frame or the one-line message, and sim works."""
    res = probe("osmesa")
    if "unavailable" in res:
        assert "MUJOCO_GL" in res["unavailable"] and "\n" not in res["unavailable"]
    else:
        assert res["shape"] == [120, 160, 3] and res["std"] > 5
    assert_simulation_ran(res)


def test_egl_renders_a_frame():
    """EGL (Mesa on the CPU) renders a non-blank frame that follows the pose.

    Fails, rather than skips, on CI and wherever libEGL is installed (here), so a broken
    renderer cannot hide behind "no GL". Skips only on a machine that has no EGL at all,
    where the test above still asserts the degraded path.
    """
    res = probe("egl")
    if "unavailable" in res:
        if egl_is_expected():
            pytest.fail(f"EGL is present but rendering failed: {res['unavailable']}")
        pytest.skip(f"no EGL on this machine: {res['unavailable']}")
    assert res["shape"] == [120, 160, 3] and res["dtype"] == "uint8"
    assert res["std"] > 5  # not a blank image
    assert res["pose_change"] > 0.5  # the frame shows the state it was given
    assert_simulation_ran(res)


SIM_GUARD_PROBE = """
import sys, types, pathlib
# A bare package stands in for dualarm_cli/__init__.py, so only the sim package's guard runs.
pkg = types.ModuleType("dualarm_cli")
pkg.__path__ = [str(pathlib.Path(sys.argv[1]))]
sys.modules["dualarm_cli"] = pkg
from dualarm_cli.runtime import mujoco_import as _gl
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


@pytest.mark.slow
@SHORT_LIFT_GROUP
def test_transport_renders_by_default_with_mujoco_gl_unset(short_lift):
    """With MUJOCO_GL removed and no display, a headless backend is picked: Figure 9 and the
    animation are written, and no GLFW noise reaches the terminal.

    Reads the transport tests' short lift (transport_support.py), which runs ``dualarm
    transport`` in a fresh interpreter with exactly that environment.
    """
    res, out = short_lift
    assert res.returncode == 0, res.stderr
    assert "GLFW" not in res.stderr and "DISPLAY" not in res.stderr
    # Figure 9: rendered frames in a drawn figure; the arms (orange) and the box (blue) show,
    # where black or blank frames would leave only the grey titles on white.
    figure = pixels(out / "figure_9.png")
    assert_not_blank(figure, "figure_9.png")
    assert colourful_fraction(figure) > 0.01, colourful_fraction(figure)
    # the animation (160 x 120 in the short lift): frames of the scene, changing as it moves
    frames = gif_frames(out / "transport.gif")
    assert len(frames) >= 5 and frames[0].shape == (120, 160, 3)
    for k, frame in enumerate(frames):
        assert_not_blank(frame, f"transport.gif frame {k}", min_fraction=0.2)
        assert colourful_fraction(frame) > 0.01, (k, colourful_fraction(frame))
    changes = [np.abs(f.astype(int) - frames[0].astype(int)).mean() for f in frames[1:]]
    assert max(changes) > 0.5, changes  # the lift moves the picture
