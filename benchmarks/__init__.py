"""Benchmarks (``make bench``): medians of repeated runs and ratios against a baseline.

Each section is a module here exposing ``run(repeats: int) -> pandas.DataFrame`` with the
columns of :data:`COLUMNS`; ``python -m benchmarks`` runs every section that exists
and writes ``results/bench/bench.csv`` and ``bench.md``.
"""

COLUMNS = ["section", "benchmark", "median", "unit", "baseline", "baseline_median", "ratio", "note"]
SECTIONS = ("startup", "optimize", "threads", "control", "transport", "commands")
