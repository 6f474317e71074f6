"""The 10 kg lift over every GA trial: how much the §6 claims depend on which trial won.

The lifted master trajectory is the best of Table 2's trials (paper §5.2), the outcome of
a stochastic search: another seed, or the last bits of another machine, picks another
trial, and a claim measured on one lift (max |e1| < 0.004 rad, paper §6) can hold for one
trial and fail for the next. With ``motion.trial_intervals_csv`` (every trial's reported
intervals, as ``optimize`` writes ``trial_intervals.csv``) the proposed run is lifted once
per trial, each on its own reference built exactly as the main lift's, and every claim is
reported as "holds in k of N trials" with its range (``over_trials.csv``, ``summary.json``).
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from dualarm_cli.config.transport import TransportStageConfig
from dualarm_cli.errors import ConfigError
from dualarm_cli.runtime.cache import ResultCache
from dualarm_cli.sim.dual_scene import SIDES
from dualarm_cli.stages.transport.cached import cached_rows, run_keys
from dualarm_cli.stages.transport.tables import PAPER_CLAIMS, arm_metrics, meets
from dualarm_cli.stages.transport.types import TransportSetup

log = logging.getLogger(__name__)

FIELD = "motion.trial_intervals_csv"
#: Largest file read [bytes]: 100 trials × 50 intervals is ≈ 0.2 MB.
MAX_BYTES = 8 << 20
COLUMNS = ("run", "test", "index", "interval_s")
#: The run label of the gradient optimum's lift among the trials.
GRADIENT = "gradient"


def read_trial_intervals(path: str, n: int) -> list[tuple[str, int, np.ndarray]]:
    """Every trial's intervals from a CSV with columns run, test, index, interval_s.

    Args:
        path: The CSV (``optimize`` writes it as ``trial_intervals.csv``).
        n: Intervals per trial (the planner's steps).

    Returns:
        ``(run, test, intervals [s] (n,))`` per trial, in file order.

    Raises:
        ConfigError: Missing or oversized file, missing columns, a trial without n
            intervals, or an interval that is not a finite number > 0.
    """
    p = Path(path)
    if not p.is_file():
        raise ConfigError(
            path, FIELD, "file not found (optimize writes it beside best_intervals.csv)"
        )
    if p.stat().st_size > MAX_BYTES:
        raise ConfigError(path, FIELD, f"larger than {MAX_BYTES} bytes")
    try:
        df = pd.read_csv(p)
    except (pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ConfigError(path, FIELD, f"cannot read CSV: {first}") from None
    missing = [c for c in COLUMNS if c not in df.columns]
    if missing:
        raise ConfigError(
            path, FIELD, f"missing column(s) {missing}; needs {list(COLUMNS)}, has {list(df)}"
        )
    out = []
    for (run, test), g in df.groupby(["run", "test"], sort=False):
        x = pd.to_numeric(g.sort_values("index")["interval_s"], errors="coerce").to_numpy(float)
        if len(x) != n:
            raise ConfigError(
                path, FIELD, f"trial {run!r} test {test} has {len(x)} intervals, not {n}"
            )
        if not np.all(np.isfinite(x) & (x > 0)):
            raise ConfigError(
                path, FIELD, f"trial {run!r} test {test}: every interval must be finite, > 0 s"
            )
        out.append((str(run), int(test), x))
    if not out:
        raise ConfigError(path, FIELD, "holds no trial")
    return out


def _lift(shared: tuple[TransportSetup, Any], item: tuple[str, int, np.ndarray]) -> list[dict]:
    """One trial's lift of the proposed run: its claim rows (module level: for workers)."""
    from dualarm_cli.stages.transport.run import master_timing, setup_for
    from dualarm_cli.stages.transport.simulate import run_transport

    main, run_cfg = shared
    cfg, (label, test, x) = main.cfg, item
    timing = master_timing(cfg, main.timing.waypoints, given=(x, f"{label} test {test}"))
    setup = setup_for(cfg, main.dual, timing)
    out = run_transport(setup, run_cfg)
    rows = []
    for side in SIDES:
        m = arm_metrics(setup, out, side) if out.completed else {}
        for key in PAPER_CLAIMS:
            value = m.get(key, float("nan"))
            rows.append(
                {
                    "run": label,
                    "test": test,
                    "arm": side,
                    "quantity": key,
                    "ours": value,
                    "met": bool(out.completed and meets(key, value)),
                    "status": "ok" if out.completed else "failed",
                }
            )
    return rows


def lift_over_trials(
    setup: TransportSetup,
    jobs: int = 1,
    cache: ResultCache | None = None,
    scheduler: str | None = None,
) -> pd.DataFrame:
    """The proposed run lifted on every trial of ``motion.trial_intervals_csv``, in ``jobs``
    processes or on the Dask cluster at ``scheduler``.

    A trial lifted before with the same config, run and intervals is read from ``cache``
    (its claim rows); each new one is stored as it finishes.

    Returns:
        One row per trial, arm and claim: run, test, arm, quantity, ours, met, status
        (empty when the option is not set).
    """
    cfg: TransportStageConfig = setup.cfg
    path = cfg.motion.trial_intervals_csv
    if path is None:
        return pd.DataFrame(columns=["run", "test", "arm", "quantity", "ours", "met", "status"])
    trials = read_trial_intervals(path, cfg.planner.n_steps)
    if cfg.motion.gradient_intervals_csv is not None:  # the gradient optimum, as one trial
        from dualarm_cli.stages.transport.run import read_intervals

        grad = read_intervals(cfg.motion.gradient_intervals_csv, cfg.planner.n_steps)
        trials.append((GRADIENT, 1, grad))
    run_cfg = next(r for r in cfg.all_runs if r.name == cfg.proposed_run)
    keys = (
        run_keys(cfg, [(x, run_cfg) for _, _, x in trials], "transport.trial")
        if cache is not None
        else []
    )
    rows = cached_rows(cache, keys, trials, _lift, (setup, run_cfg), jobs, scheduler)
    return pd.DataFrame(rows)


def median_trial(cfg: TransportStageConfig) -> tuple[np.ndarray, str]:
    """The winning scheme's trial of median fitness (``motion.lifted_trial: median``).

    The scheme is that of the lowest ``best_fitness`` in optimize's ``trials.csv`` beside
    ``trial_intervals_csv`` (among the runs that file holds); of an even number of trials
    the better of the middle two.

    Returns:
        Its intervals [s] (n,) and where they come from (for the figures and tables).

    Raises:
        ConfigError: No ``trials.csv``, or none of its rows is a trial of the file.
    """
    path = cfg.motion.trial_intervals_csv
    trials = read_trial_intervals(path, cfg.planner.n_steps)
    ranks = Path(path).with_name("trials.csv")
    try:
        df = pd.read_csv(ranks)
        df["best_fitness"] = pd.to_numeric(df["best_fitness"])
    except (OSError, ValueError, KeyError, pd.errors.ParserError):
        raise ConfigError(
            str(ranks), FIELD, "cannot rank the trials (optimize's trials.csv)"
        ) from None
    df = df[df["run"].isin({run for run, _, _ in trials})]
    if df.empty:
        raise ConfigError(str(ranks), FIELD, "ranks none of trial_intervals_csv's trials")
    scheme = df.loc[df["best_fitness"].idxmin(), "run"]
    ranked = df[df["run"] == scheme].sort_values("best_fitness")
    row = ranked.iloc[(len(ranked) - 1) // 2]
    x = next(x for run, test, x in trials if run == scheme and test == int(row["test"]))
    return x, (
        f"the median trial of {scheme} by fitness: test {int(row['test'])} of "
        f"{len(ranked)} ({path})"
    )


def counted_runs(cfg: TransportStageConfig, lifted: pd.DataFrame) -> list[str] | None:
    """The runs of the trials a claim is counted over (``motion.counted_trials``), or
    ``None`` for every trial: the scheme of the winning trial — the lowest
    ``best_fitness`` of optimize's ``trials.csv`` beside ``trial_intervals_csv`` — and
    the gradient optimum when it is lifted; among the runs ``lifted`` holds (GA trials,
    not optimize's deterministic references). Without that file every trial counts (a
    warning)."""
    m = cfg.motion
    if m.counted_trials == "all" or m.trial_intervals_csv is None:
        return None
    path = Path(m.trial_intervals_csv).with_name("trials.csv")
    try:
        df = pd.read_csv(path)
        df = df[df["run"].isin(set(lifted["run"]))]
        best = df.loc[pd.to_numeric(df["best_fitness"]).idxmin(), "run"]
    except (OSError, ValueError, KeyError, TypeError, pd.errors.ParserError):
        log.warning("%s names no winning trial: the claims count every trial", path)
        return None
    return [str(best)] + ([GRADIENT] if m.gradient_intervals_csv is not None else [])


def summarize(table: pd.DataFrame, runs: list[str] | None = None) -> dict[str, dict[str, Any]]:
    """Per ``arm/quantity``: trials, how many hold, and the range of the values — over the
    rows of ``runs`` (the trials' run labels, :func:`counted_runs`), or every row."""
    out: dict[str, dict[str, Any]] = {}
    if runs is not None:
        table = table[table["run"].isin(runs)]
    if table.empty:
        return out
    for (arm, quantity), g in table.groupby(["arm", "quantity"], sort=False):
        values = g["ours"].to_numpy(float)
        out[f"{arm}/{quantity}"] = {
            "trials": len(g),
            "holds": int(g["met"].sum()),
            "min": round(float(np.nanmin(values)), 6) if np.isfinite(values).any() else None,
            "max": round(float(np.nanmax(values)), 6) if np.isfinite(values).any() else None,
            "runs": list(dict.fromkeys(g["run"])),
        }
    return out
