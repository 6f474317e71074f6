"""The ``dualarm`` command line: thin commands over the library (:mod:`dualarm_cli.stages`).

``app`` is the typer application and ``main`` the console entry (``dualarm``,
``python -m dualarm_cli.cli``).
"""

from dualarm_cli.cli.main import app, main

__all__ = ["app", "main"]
