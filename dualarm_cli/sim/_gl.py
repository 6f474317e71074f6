"""MuJoCo imported once, guarded against a GL backend this machine lacks (paper §6, Figure 9).

MuJoCo's Python package sets up its OpenGL backend at import time and fails outright when
``MUJOCO_GL`` names a backend that cannot be made here (or an invalid one). Simulation
needs no GL, so on such a failure the import is retried with rendering disabled and the
reason is kept in :data:`RENDERING_DISABLED_REASON`; only offscreen rendering
(:mod:`dualarm_cli.sim.render`) then reports itself unavailable. Every module of the
package that needs MuJoCo imports it from here (``from dualarm_cli.sim._gl import mujoco``)
so the guard runs first whatever is imported first.
"""

from __future__ import annotations

import os
import sys

#: Values of ``MUJOCO_GL`` that switch rendering off on purpose.
DISABLED_VALUES = ("disable", "disabled", "off", "false", "0")
#: Why offscreen rendering is off in this process, or ``None`` when it may work.
RENDERING_DISABLED_REASON: str | None = None


def _import_mujoco():
    global RENDERING_DISABLED_REASON
    try:
        import mujoco
    except ModuleNotFoundError:
        raise
    except Exception as exc:  # GL backend set-up failed inside mujoco's import
        backend = os.environ.get("MUJOCO_GL", "")
        first = str(exc).splitlines()[0] if str(exc) else ""
        RENDERING_DISABLED_REASON = (
            f"MUJOCO_GL={backend!r} could not be set up ({type(exc).__name__}: {first})"
        )
        # A half-imported mujoco/OpenGL would keep the failed backend: drop it and retry.
        for name in [n for n in sys.modules if n.split(".")[0] in ("mujoco", "OpenGL")]:
            del sys.modules[name]
        os.environ["MUJOCO_GL"] = "disable"
        import mujoco
    else:
        if os.environ.get("MUJOCO_GL", "").lower() in DISABLED_VALUES:
            RENDERING_DISABLED_REASON = "MUJOCO_GL disables rendering"
    return mujoco


mujoco = _import_mujoco()

__all__ = ["RENDERING_DISABLED_REASON", "mujoco"]
