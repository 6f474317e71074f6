"""The machine a run computed on: what a reader needs to judge whether two runs can agree.

On one machine the same seed gives the same bytes. Across machines the last bits of some
values depend on the CPU: the BLAS kernel OpenBLAS picks (``OPENBLAS_CORETYPE`` overrides
it), the SIMD paths NumPy dispatches to (``NPY_DISABLE_CPU_FEATURES`` switches them off),
the C library's FMA or non-FMA variants of its maths functions (``GLIBC_TUNABLES``) and the
CPU Numba compiles for. :func:`machine_facts` records each of them in a run's manifest.
"""

from __future__ import annotations

import os
import platform
from pathlib import Path
from typing import Any

#: Environment variables that change which CPU code paths a run takes.
CODE_PATH_VARIABLES = (
    "OPENBLAS_CORETYPE",
    "OPENBLAS_L2_SIZE",
    "NPY_DISABLE_CPU_FEATURES",
    "NPY_ENABLE_CPU_FEATURES",
    "GLIBC_TUNABLES",
    "NUMBA_CPU_NAME",
    "NUMBA_CPU_FEATURES",
)


def cpu_model() -> str:
    """The CPU's model name (``/proc/cpuinfo`` on Linux), else what ``platform`` says."""
    try:
        for line in Path("/proc/cpuinfo").read_text(errors="replace").splitlines():
            if line.lower().startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def blas_cores() -> list[str]:
    """The kernel family of every loaded BLAS (e.g. ``openblas Haswell``), by threadpoolctl."""
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        return []
    return [
        f"{info.get('internal_api', '?')} {info.get('architecture') or '?'} "
        f"{info.get('version') or ''}".strip()
        for info in threadpool_info()
        if info.get("user_api") == "blas"
    ]


def numpy_features() -> dict[str, list[str]]:
    """NumPy's baseline instruction sets and the dispatch targets enabled at run time."""
    import numpy as np

    try:
        from numpy._core._multiarray_umath import (
            __cpu_baseline__,
            __cpu_dispatch__,
            __cpu_features__,
        )
    except ImportError:  # older NumPy
        return {"version": [np.__version__]}
    return {
        "baseline": list(__cpu_baseline__),
        "dispatch_enabled": [t for t in __cpu_dispatch__ if __cpu_features__.get(t)],
        "dispatch_disabled": [t for t in __cpu_dispatch__ if not __cpu_features__.get(t)],
    }


def numba_target() -> str:
    """The CPU Numba compiles the kernels for (``NUMBA_CPU_NAME`` or the host's)."""
    try:
        import numba
        from llvmlite import binding
    except ImportError:
        return "numba not importable"
    return numba.config.CPU_NAME or binding.get_host_cpu_name()


def machine_facts() -> dict[str, Any]:
    """CPU model, BLAS kernels, NumPy's CPU features, the Numba target and the switches set."""
    import numpy  # noqa: F401 (loads its BLAS, so that threadpoolctl sees it)

    return {
        "cpu": cpu_model(),
        "machine": platform.machine(),
        "blas": blas_cores(),
        "numpy_cpu": numpy_features(),
        "numba_target": numba_target(),
        "code_path_variables": {k: os.environ[k] for k in CODE_PATH_VARIABLES if k in os.environ},
    }
