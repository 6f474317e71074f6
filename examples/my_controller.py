"""Example (c): your own controller in the control stage's comparison (paper §4, §6).

The controller ships with the package, :mod:`dualarm_cli.examples.my_controller` (named
``dualarm_cli.examples.my_controller:make`` from any folder); this file names it for the
checkout (``examples.my_controller:make``).
"""

from dualarm_cli.examples.my_controller import FeedForwardPD, make

__all__ = ["FeedForwardPD", "make"]
