"""``python -m dualarm_cli.cli``: the ``dualarm`` command."""

import sys

from dualarm_cli.cli import main

sys.exit(main())
