"""Example (d): your own master trajectory ``t, q1 … q7`` into the transport stage (§6).

The code ships with the package: :mod:`dualarm_cli.examples.master_trajectory`
(``python -m dualarm_cli.examples.master_trajectory master.csv`` from any folder).
"""

import sys

from dualarm_cli.examples.master_trajectory import write_master_csv

if __name__ == "__main__":
    write_master_csv(sys.argv[1] if len(sys.argv) > 1 else "master.csv")
