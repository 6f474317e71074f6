"""Example (b): scipy's differential evolution as an optimizer plugin (paper §5.2).

The plugin ships with the package, :mod:`dualarm_cli.examples.de_plugin` (named
``dualarm_cli.examples.de_plugin:solve`` from any folder); this file names it for the
checkout (``examples.de_plugin:solve``), as ``table1_with_de.yaml`` used to.
"""

from dualarm_cli.examples.de_plugin import solve

__all__ = ["solve"]
