"""Where a section's numbers come from, and whether its run is the paper's full experiment.

Every run folder's ``manifest.json`` records the experiment file, the ``--set`` overrides,
the profile, the seed, the git revision and the date (:func:`dualarm_cli.runtime.io.invocation`).
:func:`provenance` turns that into the first lines of a ``REPORT.md`` section and compares
the run's resolved config with what ``make reproduce`` (the ``full`` profile) would run for
the same step: a run that differs is marked *exploratory*, with the differing keys.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

#: Keys that choose where or how fast a run goes, not what it computes.
NOT_COMPARED = ("experiment.jobs", "motion.intervals_csv", "motion.master_csv")
#: Stage folder (relative to a results folder) → step of ``dualarm reproduce``.
FOLDER_STEP = {
    "plan": "plan",
    "optimize/table1": "table1",
    "optimize/table2": "table2",
    "control": "control",
    "transport": "transport",
}


def _flat(d: Any, prefix: str = "") -> dict[str, Any]:
    """Dotted keys of nested dicts and lists (list items by index; lengths as ``#``)."""
    out: dict[str, Any] = {}
    if isinstance(d, dict):
        for k, v in d.items():
            out.update(_flat(v, f"{prefix}{k}."))
    elif isinstance(d, list) and d and all(isinstance(v, dict) for v in d):
        out[f"{prefix}#"] = len(d)
        for i, v in enumerate(d):
            out.update(_flat(v, f"{prefix}{i}."))
    else:
        out[prefix.rstrip(".")] = d
    return out


def full_profile_config(step: str, root: Path) -> dict[str, Any] | None:
    """The resolved config ``make reproduce`` runs for ``step`` (results under ``root``)."""
    from dualarm_cli.config.base import load_config
    from dualarm_cli.config.profiles import STEPS, load_profile
    from dualarm_cli.config.resources import STAGES, experiments_dir
    from dualarm_cli.errors import DualarmError

    step_of = {s.name: s for s in STEPS}
    if step not in step_of:
        return None
    try:
        exp = experiments_dir()
        overrides = load_profile(exp / "profiles.yaml", "full", root).get(step, [])
        module, _, name = STAGES[step_of[step].stage][1].partition(":")
        import importlib

        model = getattr(importlib.import_module(module), name)
        cfg = load_config(model, exp / step_of[step].experiment, overrides)
    except DualarmError:
        return None
    return cfg.model_dump(mode="json")


def differences(ours: dict[str, Any], full: dict[str, Any]) -> list[tuple[str, Any, Any]]:
    """(key, ours, full) for every resolved value that differs, :data:`NOT_COMPARED` aside."""
    a, b = _flat(ours), _flat(full)
    out = []
    # keys only one side has are fields added or removed between versions: not differences
    for key in sorted(set(a) & set(b)):
        if any(key == k or key.startswith(k + ".") for k in NOT_COMPARED):
            continue
        if a[key] != b[key]:
            out.append((key.replace(".#", " (count)"), a[key], b[key]))
    return out


def provenance(root: Path, folder: str) -> str:
    """Markdown lines: the run's source, and an *exploratory* mark naming what differs."""
    path = root / folder / "manifest.json"
    try:
        manifest = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return f"*Source: no readable manifest in `{folder}/`.*\n\n"
    inv = manifest.get("invocation") or {}
    sets = inv.get("overrides") or []
    where = f"`{inv.get('experiment') or 'unknown experiment'}`"
    if sets:
        where += " with " + ", ".join(f"`--set {s}`" for s in sets)
    profile = f", profile `{inv['profile']}`" if inv.get("profile") else ""
    text = (
        f"*Source:* {where}{profile}; seed {manifest.get('seed')}; revision "
        f"`{manifest.get('git_revision', 'unknown')}`; {manifest.get('date', 'undated')}.\n\n"
    )
    step = FOLDER_STEP.get(folder)
    full = full_profile_config(step, root) if step else None
    if full is not None and isinstance(manifest.get("config"), dict):
        diffs = differences(manifest["config"], full)
        if diffs:
            shown = "; ".join(f"`{k}` {a!r} (full: {b!r})" for k, a, b in diffs[:8])
            more = f"; and {len(diffs) - 8} more" if len(diffs) > 8 else ""
            text += (
                f"**Exploratory run**: this section's numbers are not the paper's full "
                f"experiment (`make reproduce`); it differs in {shown}{more}.\n\n"
            )
    return text
