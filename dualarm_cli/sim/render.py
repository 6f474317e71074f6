"""Offscreen frames of a MuJoCo scene (paper Figure 9), degrading to a warning without GL.

MuJoCo's offscreen renderer needs an OpenGL backend; on a headless machine that is EGL
(``MUJOCO_GL=egl``, Mesa on the CPU; the Makefile sets it). Where no backend can be made
(see the guarded import in :mod:`dualarm_cli.runtime.mujoco_import`) or no context can be created,
:func:`render_states` raises :class:`~dualarm_cli.errors.RenderUnavailableError`, which
callers turn into a one-line warning while every other output is still written.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Sequence

import numpy as np

from dualarm_cli.errors import RenderUnavailableError
from dualarm_cli.runtime import mujoco_import as _gl
from dualarm_cli.runtime.mujoco_import import mujoco

log = logging.getLogger(__name__)


def render_states(
    m: mujoco.MjModel,
    qpos: Sequence[np.ndarray],
    width: int = 640,
    height: int = 480,
    lookat=(0.25, 0.45, 0.5),
    distance: float = 1.9,
    azimuth: float = -120.0,
    elevation: float = -20.0,
) -> list[np.ndarray]:
    """RGB frames (height, width, 3) uint8 of the scene at each joint state ``qpos[i]`` (nq,).

    Raises:
        RenderUnavailableError: When no GL backend works here (the message says which was tried).
    """
    if _gl.RENDERING_DISABLED_REASON:
        raise RenderUnavailableError(
            f"offscreen rendering unavailable: {_gl.RENDERING_DISABLED_REASON}"
        )
    width = min(width, m.vis.global_.offwidth)
    height = min(height, m.vis.global_.offheight)
    try:
        renderer = mujoco.Renderer(m, height=height, width=width)
    except Exception as exc:  # GL failures surface as several exception types
        raise RenderUnavailableError(
            f"offscreen rendering unavailable (MUJOCO_GL={os.environ.get('MUJOCO_GL')}): "
            f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}"
        ) from None
    cam = mujoco.MjvCamera()
    cam.lookat[:] = lookat
    cam.distance, cam.azimuth, cam.elevation = distance, azimuth, elevation
    d = mujoco.MjData(m)
    frames = []
    try:
        for q in qpos:
            d.qpos[:] = q
            mujoco.mj_forward(m, d)
            renderer.update_scene(d, camera=cam)
            frames.append(renderer.render().copy())
    finally:
        renderer.close()
    return frames


def write_animation(path, frames: Sequence[np.ndarray], fps: float) -> None:
    """Writes frames as an animated GIF (imageio)."""
    import imageio.v3 as iio

    iio.imwrite(path, np.stack(frames), duration=1000.0 / fps, loop=0)
