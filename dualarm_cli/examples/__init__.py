"""The documented examples, shipped with the package (``docs/api.md`` (a)–(d)).

Each is written as a user writes their own code — it uses only the public API — and is
importable from any folder once the package is installed:

* :mod:`.fitness_of_my_intervals` — (a) the eq (9) fitness of your intervals (§3.1):
  ``python -m dualarm_cli.examples.fitness_of_my_intervals``;
* :mod:`.de_plugin` — (b) scipy's differential evolution as an optimizer plugin (§5.2):
  ``dualarm_cli.examples.de_plugin:solve``;
* :mod:`.my_controller` — (c) a controller plugin beside the paper's (§4, §6):
  ``dualarm_cli.examples.my_controller:make``;
* :mod:`.master_trajectory` — (d) a master trajectory ``t, q1 … q7`` for the transport
  stage (§6): ``python -m dualarm_cli.examples.master_trajectory master.csv``.

The checkout's ``examples/`` folder holds the YAML files that use them and thin scripts
that import them from here.
"""
