"""The one switch between the compiled kernels and their NumPy references.

``DUALARM_KERNEL`` names the backend of every compiled kernel of the package (the eq (9)
fitness, the barrier-Lyapunov PD step, the simulation step): ``numba`` (the default) or
``numpy``, the reference each kernel is tested against. It is read here and nowhere else.
"""

from __future__ import annotations

import os
from functools import lru_cache

from dualarm_cli.errors import ModelError

#: Environment variable choosing the backend: ``numba`` (default) or ``numpy``.
ENV = "DUALARM_KERNEL"
BACKENDS = ("numba", "numpy")


def requested_backend() -> str:
    """The backend named by :data:`ENV` (default ``numba``).

    Raises:
        ModelError: The variable names neither ``numba`` nor ``numpy``.
    """
    return _backend(os.environ.get(ENV))


@lru_cache(maxsize=16)
def _backend(raw: str | None) -> str:
    # Held per raw value: the fitness asks on every call, and a changed variable is a new key.
    name = (raw or "numba").strip().lower() or "numba"
    if name not in BACKENDS:
        raise ModelError(f"{ENV}={name!r} is not a kernel backend; backends are: numba, numpy")
    return name


def use_numba() -> bool:
    """Whether :data:`ENV` asks for the compiled kernels (the default)."""
    return requested_backend() == "numba"
