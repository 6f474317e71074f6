"""The committed CI reference: the CI profile's result tables that ``dualarm compare`` checks.

``results/reference`` holds, per stage, the tables of ``make reproduce PROFILE=ci`` (no time
series, no timings, no figures) and ``tolerances.yaml``. The CI profile's simulation stages
read their intervals from the reference itself (frozen inputs), so refreshing it takes two
passes: the whole profile, whose intervals are copied in; then the stages that read them
again, on the new intervals (``make reference``). A refresh rewrites each table the run
has atomically (through a temporary name) and leaves the others and ``tolerances.yaml``
alone.

``python -m dualarm_cli.compare.reference RUN_DIR REFERENCE_DIR`` copies one pass.
"""

from __future__ import annotations

import sys
from pathlib import Path

from dualarm_cli.errors import DualarmError
from dualarm_cli.runtime.files import atomic_write_text

#: Parts of a run folder that are not reference tables.
SKIPPED_PARTS = frozenset({"timeseries"})
SKIPPED_NAMES = frozenset({"timings.csv"})


def reference_tables(run_dir: Path) -> list[Path]:
    """The CSV tables of a CI-profile run that belong in the reference (relative paths)."""
    run_dir = Path(run_dir)
    out = []
    for p in sorted(run_dir.rglob("*.csv")):
        rel = p.relative_to(run_dir)
        if any(part.startswith(".") or part in SKIPPED_PARTS for part in rel.parts):
            continue
        if p.name in SKIPPED_NAMES or rel.parts[0] in ("reference", "bench"):
            continue
        out.append(rel)
    return out


def refresh(run_dir: Path, reference_dir: Path) -> list[Path]:
    """Copies the run's tables into the reference (tables the run lacks are left alone).

    Raises:
        DualarmError: ``run_dir`` holds no table.
    """
    run_dir, reference_dir = Path(run_dir), Path(reference_dir)
    tables = reference_tables(run_dir)
    if not tables:
        raise DualarmError(f"no result tables under {run_dir}: run `make reproduce PROFILE=ci`")
    for rel in tables:
        atomic_write_text(reference_dir / rel, (run_dir / rel).read_text(encoding="utf-8"))
    return tables


def main(argv: list[str]) -> int:
    if len(argv) != 2:
        print(
            "usage: python -m dualarm_cli.compare.reference RUN_DIR REFERENCE_DIR", file=sys.stderr
        )
        return 2
    try:
        tables = refresh(Path(argv[0]), Path(argv[1]))
    except (DualarmError, OSError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"{len(tables)} tables copied from {argv[0]} to {argv[1]}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
