"""Compilation of the package's kernels: the one place that imports numba.

Every compiled kernel (the eq (9) fitness and its gradient, the barrier-Lyapunov PD step,
the simulation step's checks) is plain Python over NumPy arrays compiled by :func:`kernel`:
nopython mode, no fastmath (the compiled arithmetic rounds as the NumPy reference does),
the GIL released. The machine code is cached on disk beside the kernel's source file, so a
process pays the compilation once per install; where no cache folder can be written (a
read-only install) the kernel is compiled in memory at each start instead, with a warning.

Numba keys a cached kernel to its own source file only, yet the machine code of a kernel
holds the kernels it calls from other files (the fitness calls the knot system's): after
an edit or an upgrade of one of those alone, the cache would hand back the old arithmetic.
So every kernel's cache entry is keyed to all the ``.py`` files of its folder
(:func:`_folder_stamp`); a change to any of them recompiles the folder's kernels once.

Which backend runs — the compiled kernels or their NumPy references — is chosen by
:mod:`dualarm_cli.runtime.kernel_switch`, not here. A module that holds kernels is imported
only when a kernel is first called, so that importing the package does not import numba.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from functools import cache
from pathlib import Path

import numba


def kernel(func: Callable) -> Callable:
    """``func`` as a numba dispatcher: compiled on its first call, cached on disk.

    Used as a decorator; the kernels call one another by their module-level names, which
    are the dispatchers themselves. The plain function stays at ``.py_func``.
    """
    return _compile(func, {})


def lane_kernel(func: Callable) -> Callable:
    """:func:`kernel` with NumPy's error model, for loops over independent lanes.

    Python's model tests every float divisor for zero so that it can raise, and that test
    keeps a loop that divides from becoming vector instructions. A lane kernel guards its
    divisors itself (a bad lane gets a harmless stand-in), so it needs neither the test
    nor the exception; every result is the same IEEE value.
    """
    return _compile(func, {"error_model": "numpy"})


def _compile(func: Callable, options: dict) -> Callable:
    try:
        dispatcher = numba.njit(cache=True, nogil=True, **options)(func)
    except RuntimeError as exc:  # numba found no writable cache folder for this file
        warnings.warn(
            f"numba cannot cache {func.__module__}.{func.__qualname__} ({exc}); "
            "compiling it in memory",
            RuntimeWarning,
            stacklevel=3,
        )
        return numba.njit(cache=False, nogil=True, **options)(func)
    _key_to_folder(dispatcher, func)
    return dispatcher


def on_disk(dispatcher) -> bool:
    """Whether numba's disk cache holds an index for this kernel (written by an earlier
    compile in any process; a stale one is still recompiled on the kernel's first call).
    ``False`` where the numba version keeps its cache differently."""
    index = getattr(
        getattr(getattr(dispatcher, "_cache", None), "_cache_file", None), "_index_path", None
    )
    return index is not None and Path(index).is_file()


@cache
def _folder_stamp(folder: Path) -> tuple:
    """(name, mtime, size) of every ``.py`` file in ``folder``, sorted; read once per
    process (every kernel of a folder shares it)."""
    stamps = []
    for path in sorted(folder.glob("*.py")):
        st = path.stat()
        stamps.append((path.name, st.st_mtime, st.st_size))
    return tuple(stamps)


def _key_to_folder(dispatcher, func: Callable) -> None:
    """Makes the dispatcher's cache entry valid only for the folder's current sources.

    Numba compares the stamp stored in a cache index with ``_source_stamp`` of the
    dispatcher's index file (its own file's mtime and size); adding the folder's stamps
    to it invalidates the entry when any file of the folder changes. Where a numba
    version keeps the stamp elsewhere, caching goes on as numba does it.
    """
    index = getattr(getattr(dispatcher, "_cache", None), "_cache_file", None)
    if index is None or not hasattr(index, "_source_stamp"):
        return
    folder = Path(func.__code__.co_filename).parent
    index._source_stamp = (index._source_stamp, _folder_stamp(folder))
