"""Compilation of the package's kernels: the one place that imports numba.

Every compiled kernel (the eq (9) fitness and its gradient, the barrier-Lyapunov PD step,
the simulation step's checks) is plain Python over NumPy arrays compiled by :func:`kernel`:
nopython mode, no fastmath (the compiled arithmetic rounds as the NumPy reference does),
the GIL released. The machine code is cached on disk beside the kernel's source file, so a
process pays the compilation once per install; where no cache folder can be written (a
read-only install) the kernel is compiled in memory at each start instead, with a warning.

Which backend runs — the compiled kernels or their NumPy references — is chosen by
:mod:`dualarm_cli.runtime.kernel_switch`, not here. A module that holds kernels is imported
only when a kernel is first called, so that importing the package does not import numba.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable

import numba


def kernel(func: Callable) -> Callable:
    """``func`` as a numba dispatcher: compiled on its first call, cached on disk.

    Used as a decorator; the kernels call one another by their module-level names, which
    are the dispatchers themselves. The plain function stays at ``.py_func``.
    """
    try:
        return numba.njit(cache=True, nogil=True)(func)
    except RuntimeError as exc:  # numba found no writable cache folder for this file
        warnings.warn(
            f"numba cannot cache {func.__module__}.{func.__qualname__} ({exc}); "
            "compiling it in memory",
            RuntimeWarning,
            stacklevel=2,
        )
        return numba.njit(cache=False, nogil=True)(func)
