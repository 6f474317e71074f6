"""Example (a): the eq (9) fitness of your own 50 intervals (paper §3.1, §5.2).

The code ships with the package: :mod:`dualarm_cli.examples.fitness_of_my_intervals`
(``python -m dualarm_cli.examples.fitness_of_my_intervals`` from any folder).
"""

from dualarm_cli.examples.fitness_of_my_intervals import main

if __name__ == "__main__":
    main()
