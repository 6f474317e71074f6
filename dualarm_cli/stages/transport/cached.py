"""The transport stage's result cache: a lift done before is read back, not simulated.

One lift's outcome depends on the stage config (scene, grasp, box, bounds, controllers'
gains, simulation settings), the run (controller × box model), the master's time
intervals and the code that simulates it; its key (:func:`run_keys`) holds exactly those —
the intervals by value, not the CSV path they were read from, and none of the fields that
only choose or label runs — so adding a run to an experiment simulates that run alone.
The lifts over every GA trial (:mod:`.trials`) are cached the same way, as their claim
rows.
"""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

from dualarm_cli.config.transport import TransportRunConfig, TransportStageConfig
from dualarm_cli.robot.model import NQ, resolve_model_file
from dualarm_cli.runtime.cache import CacheKey, ResultCache, file_digest, make_key
from dualarm_cli.stages import controllers
from dualarm_cli.stages.transport.types import MasterTiming, RunOutcome

#: Config fields that choose, label or draw runs, or name the intervals' files.
NOT_IN_KEY = {"runs", "extra_runs", "proposed_run", "baseline_run", "render", "seed", "mismatch"}
#: The module whose imports within the package are the code a lift runs.
SIMULATE_MODULE = "dualarm_cli.stages.transport.simulate"


def run_keys(
    cfg: TransportStageConfig,
    lifts: list[tuple[np.ndarray, TransportRunConfig]],
    stage: str,
    extra: dict[str, Any] | None = None,
    timing: MasterTiming | None = None,
) -> list[CacheKey]:
    """Keys of lifts, each ``(master's intervals [s] (n,), run)``, of one config.

    ``stage``: ``transport.run`` (a whole outcome) or ``transport.trial`` (claim rows). The
    config's part of the key and the model file's digest are the same for every lift.
    ``extra``: more of the lift's inputs (e.g. a plant-mismatch case) into the key.
    ``timing``: the master's knots, in the key by value (a master trajectory from a file or
    arrays: its samples, not the file's name).
    """
    config = cfg.model_dump(mode="json", exclude=NOT_IN_KEY)
    for name in (
        "intervals_csv",
        "trial_intervals_csv",
        "gradient_intervals_csv",
        "counted_trials",
        "optimize_trials",
        "master_csv",
    ):
        config["motion"].pop(name, None)
    # the intervals decide the motion; how they were found (on the spot) does not
    config.pop("optimizer", None)
    model = file_digest(resolve_model_file(cfg.robot.model_file))
    keys = []
    for intervals_s, run in lifts:
        task = {
            "config": config,
            "run": run.model_dump(mode="json", exclude={"label", "required"}),
            "intervals_s": [float(h) for h in np.asarray(intervals_s, float)],
            "model_file": model,
            **(extra or {}),
        }
        if timing is not None:
            task["waypoints_rad"] = hashlib.sha256(
                np.ascontiguousarray(timing.waypoints, float).tobytes()
            ).hexdigest()
        sources = (SIMULATE_MODULE, *controllers.controller_modules([run]))
        keys.append(make_key(stage, task, None, sources))
    return keys


def outcome_problem(out: RunOutcome) -> str | None:
    """Why a stored outcome does not hold a consistent log, or ``None``."""
    n = out.t.shape[0] if out.t.ndim == 1 else -1
    for side, a in out.arms.items():
        for name in ("q", "dq", "tau_cmd"):
            x = getattr(a, name)
            if n < 0 or x.shape != (n, NQ) or x.dtype.kind != "f":
                return f"{side}.{name} has shape {x.shape}; expected ({n}, {NQ}) floats"
        if a.tau_max.shape != (NQ,):
            return f"{side}.tau_max has shape {a.tau_max.shape}; expected ({NQ},)"
    return None


def load_outcome(cache: ResultCache, key: CacheKey, run: TransportRunConfig) -> RunOutcome | None:
    """A stored lift of ``run``, or ``None`` (stored without its config: put back here)."""
    hit = cache.load(key, RunOutcome, outcome_problem)
    return None if hit is None else hit._replace(run=run)


def store_outcome(cache: ResultCache, key: CacheKey, out: RunOutcome) -> None:
    """Stores a lift; its run's config is the key's, not part of the entry."""
    cache.store(key, out._replace(run=out.run.name))


def rows_problem(rows: Any) -> str | None:
    """Why stored trial rows are not a list of claim rows, or ``None``."""
    if not isinstance(rows, list) or not all(isinstance(r, dict) for r in rows):
        return "not a list of rows"
    return None


def cached_rows(
    cache: ResultCache | None,
    keys: list[CacheKey],
    items: list,
    lift,
    shared,
    jobs: int,
    scheduler: str | None = None,
):
    """Claim rows of every item: read from ``cache`` under ``keys`` when stored, else
    ``lift(shared, item)`` in ``jobs`` processes or on the Dask cluster at ``scheduler``
    (each stored as it finishes); in item order.
    """
    from dualarm_cli.runtime.pool import map_shared

    rows: list[list[dict] | None] = [None] * len(items)
    for i, key in enumerate(keys):
        rows[i] = cache.load(key, list, rows_problem)
    todo = [i for i, r in enumerate(rows) if r is None]

    def finished(j: int, batch: list[dict]) -> None:
        rows[todo[j]] = batch
        if cache is not None:
            cache.store(keys[todo[j]], batch)

    map_shared(lift, shared, [items[i] for i in todo], jobs, finished, scheduler)
    return [r for batch in rows for r in batch]
