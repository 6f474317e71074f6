"""The steps of ``dualarm reproduce`` and the ``--set`` overrides a profile adds to each.

``experiments/profiles.yaml`` maps a profile (``full``: the paper's settings, ``ci``: the
same pipeline with smaller settings) to per-step lists of ``dotted.key=value`` overrides.
:data:`STEPS` is the order of the pipeline (:mod:`dualarm_cli.stages.reproduce` runs it;
:mod:`dualarm_cli.report.provenance` compares a run with the ``full`` profile's config).
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

from dualarm_cli.config.base import read_yaml
from dualarm_cli.errors import ConfigError


class Step(NamedTuple):
    """One step of the pipeline: its name, stage, experiment file and output folder."""

    name: str
    stage: str
    experiment: str
    out: str


STEPS = (
    Step("plan", "plan", "plan.yaml", "plan"),
    Step("table1", "optimize", "table1.yaml", "optimize/table1"),
    Step("table2", "optimize", "table2.yaml", "optimize/table2"),
    # the improved algorithm's readings of §3.2-3.3 against Tables 1-2
    Step("readings", "sweep", "readings.yaml", "readings"),
    Step("control", "control", "control.yaml", "control"),
    Step("transport", "transport", "transport.yaml", "transport"),
    # the gradient optimizer's motion (t_f 3.7 s) lifted within the paper's bounds
    Step("fastest", "transport", "transport_fastest.yaml", "transport_fastest"),
)


def load_profile(path: Path, profile: str, results: Path) -> dict[str, list[str]]:
    """The ``--set`` overrides of each step for ``profile``, ``{results}`` filled in.

    ``{reference}`` is the committed CI reference (``results/reference`` of the checkout):
    the CI profile's simulation stages read their intervals from it, so that their tables
    do not inherit the forks of this run's GA trials.
    """
    doc = read_yaml(path)
    if profile not in doc:
        raise ConfigError(path, profile, f"unknown profile; profiles are: {', '.join(doc)}")
    body = doc[profile] or {}
    if not isinstance(body, dict):
        raise ConfigError(path, profile, "must map step names to lists of overrides")
    names = [s.name for s in STEPS]
    out: dict[str, list[str]] = {}
    for step, items in body.items():
        if step not in names:
            raise ConfigError(
                path, f"{profile}.{step}", f"unknown step; steps are: {', '.join(names)}"
            )
        if not isinstance(items, list) or not all(isinstance(i, str) for i in items):
            raise ConfigError(path, f"{profile}.{step}", "must be a list of 'dotted.key=value'")
        if any("{reference}" in i for i in items) and not reference_dir().is_dir():
            raise ConfigError(
                path,
                f"{profile}.{step}",
                f"reads the CI reference {reference_dir()}, which this installation does "
                "not have; run it from a checkout of the project",
            )
        out[step] = [
            i.replace("{results}", str(results)).replace("{reference}", str(reference_dir()))
            for i in items
        ]
    return out


def reference_dir() -> Path:
    """The committed CI reference tables, ``results/reference`` beside the package."""
    from dualarm_cli.config.resources import PACKAGE_DIR

    return PACKAGE_DIR.parent / "results" / "reference"
