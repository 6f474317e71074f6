"""MuJoCo, imported once, with an OpenGL backend that works here chosen for rendering.

MuJoCo's Python package sets up its OpenGL backend at import time from ``MUJOCO_GL`` and
fails outright when that names a backend this machine lacks. This module is the one
place the package imports MuJoCo (``from dualarm_cli.runtime.mujoco_import import mujoco``), so:

* with ``MUJOCO_GL`` set, that backend is used as given;
* with it unset, a display (``DISPLAY`` or ``WAYLAND_DISPLAY``) means GLFW, MuJoCo's own
  default; without one, EGL and then OSMesa are tried (headless offscreen rendering), so
  no GLFW "DISPLAY missing" noise reaches the terminal;
* when nothing works, MuJoCo is imported with rendering disabled — simulation needs no
  GL — and :data:`RENDERING_DISABLED_REASON` says what was tried and what to install or
  set; :mod:`dualarm_cli.sim.render` reports it as one line.

Importing this module sets ``MUJOCO_GL`` for the process (MuJoCo reads it); the package's
top level does not import it.
"""

from __future__ import annotations

import os
import sys

#: Why offscreen rendering is off in this process, or ``None`` when it may work.
RENDERING_DISABLED_REASON: str | None = None
#: The backend MuJoCo was imported with (``egl``, ``osmesa``, ``glfw``, ``disable``…).
BACKEND: str | None = None
HEADLESS_BACKENDS = ("egl", "osmesa")
INSTALL_HINT = (
    "install Mesa's EGL (Debian: libegl1 libgl1-mesa-dri) or OSMesa (libosmesa6), or set "
    "MUJOCO_GL=egl|osmesa|glfw"
)
_OFF = ("disable", "disabled", "off", "false", "0")


def _forget_mujoco() -> None:
    for name in [n for n in sys.modules if n.split(".")[0] in ("mujoco", "OpenGL")]:
        del sys.modules[name]


def _try(backend: str):
    os.environ["MUJOCO_GL"] = backend
    try:
        import mujoco

        return mujoco, None
    except ModuleNotFoundError:
        raise
    except Exception as exc:  # the GL backend's set-up failed inside mujoco's import
        _forget_mujoco()
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        return None, f"{backend}: {type(exc).__name__}: {first}"


def _import_mujoco():
    global RENDERING_DISABLED_REASON, BACKEND
    given = os.environ.get("MUJOCO_GL", "").strip()
    if given:
        candidates = [given]
    elif os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"):
        candidates = ["glfw", *HEADLESS_BACKENDS]
    else:
        candidates = list(HEADLESS_BACKENDS)
    failures = []
    for backend in candidates:
        if backend.lower() in _OFF:
            break
        module, failure = _try(backend)
        if module is not None:
            BACKEND = backend
            return module
        failures.append(failure)
    module, _ = _try("disable")
    BACKEND = "disable"
    if failures and given:
        detail = failures[0].partition(": ")[2]
        RENDERING_DISABLED_REASON = (
            f"MUJOCO_GL={given!r} could not be set up ({detail}); {INSTALL_HINT}"
        )
    elif failures:
        RENDERING_DISABLED_REASON = (
            f"MUJOCO_GL is unset and no headless backend could be set up (tried "
            f"{'; '.join(failures)}); {INSTALL_HINT}"
        )
    else:
        RENDERING_DISABLED_REASON = "MUJOCO_GL disables rendering"
    return module


mujoco = _import_mujoco()
