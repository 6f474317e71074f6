"""The experiment and config files the package carries, found from any working folder.

The project's one editable source of them is the top-level ``experiments/`` and
``configs/`` of the checkout. A built wheel carries a copy made at build time
(``setup.py`` copies both folders into ``dualarm_cli/_data/``); an editable install or a
checkout reads the top-level folders themselves. :func:`data_root` finds whichever
exists, so ``dualarm plan`` with no ``--config`` works in any folder.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from dualarm_cli.errors import DualarmError

PACKAGE_DIR = Path(__file__).resolve().parents[1]
FOLDERS = ("configs", "experiments")
#: Stage (and ``dualarm config`` name) → its default experiment file and config model.
STAGES: dict[str, tuple[str, str]] = {
    "plan": ("plan.yaml", "dualarm_cli.config.plan:PlanStageConfig"),
    "optimize": ("optimize.yaml", "dualarm_cli.config.optimize:OptimizeStageConfig"),
    "table1": ("table1.yaml", "dualarm_cli.config.optimize:OptimizeStageConfig"),
    "table2": ("table2.yaml", "dualarm_cli.config.optimize:OptimizeStageConfig"),
    "control": ("control.yaml", "dualarm_cli.config.control:ControlStageConfig"),
    "transport": ("transport.yaml", "dualarm_cli.config.transport:TransportStageConfig"),
    "sweep": ("sweep.yaml", "dualarm_cli.config.sweep:SweepStageConfig"),
}


def data_root() -> Path:
    """The folder holding ``configs/`` and ``experiments/`` (wheel copy or checkout)."""
    for root in (PACKAGE_DIR / "_data", PACKAGE_DIR.parent):
        if all((root / f).is_dir() for f in FOLDERS):
            return root
    raise DualarmError(
        f"the default experiment files are missing (looked in {PACKAGE_DIR / '_data'} and "
        f"{PACKAGE_DIR.parent}); reinstall the package or pass --config"
    )


def docs_dir() -> Path | None:
    """The project's ``docs/`` pages: the wheel's copy, else the checkout's (``None``: neither,
    e.g. a source tree without them)."""
    for root in (PACKAGE_DIR / "_data", PACKAGE_DIR.parent):
        if (root / "docs" / "api.md").is_file():
            return root / "docs"
    return None


def experiments_dir() -> Path:
    """Folder of the default experiment files (and ``profiles.yaml``)."""
    return data_root() / "experiments"


def experiment_path(stage: str) -> Path:
    """The default experiment file of a stage (``plan``, ``optimize``, ``table1``, …)."""
    if stage not in STAGES:
        raise DualarmError(f"unknown stage {stage!r}; stages are: {', '.join(STAGES)}")
    return experiments_dir() / STAGES[stage][0]


def packaged_experiments() -> list[str]:
    """Names of the experiment files the package carries (``table1``, ``transport``, …)."""
    return sorted(p.stem for p in experiments_dir().glob("*.yaml") if p.stem != "profiles")


def resolve_experiment(config: Path) -> Path:
    """``--config``: a file when one exists there, else a packaged experiment by name.

    ``--config table2`` names ``experiments/table2.yaml`` of the package in any folder (as
    ``dualarm config show table2`` does); a path that does not exist is returned unchanged,
    for the loader's one-line "file not found".

    Raises:
        ConfigError: A bare name that is neither a file nor a packaged experiment (the
            message lists the packaged ones).
    """
    from dualarm_cli.errors import ConfigError

    config = Path(config)
    if config.exists() or config.suffix or len(config.parts) != 1:
        return config
    names = packaged_experiments()
    if config.name in names:
        return experiments_dir() / f"{config.name}.yaml"
    raise ConfigError(
        str(config), "", f"no such file, nor a packaged experiment; those are: {', '.join(names)}"
    )


def default_config(stage: str, overrides: tuple[str, ...] | list[str] = ()) -> Any:
    """The validated default config of a stage, with optional ``--set``-style overrides."""
    import importlib

    from dualarm_cli.config.base import load_config

    path = experiment_path(stage)
    module, _, name = STAGES[stage][1].partition(":")
    model = getattr(importlib.import_module(module), name)
    if stage == "sweep":
        from dualarm_cli.config.sweep import load_sweep

        return load_sweep(path, list(overrides))[0]
    return load_config(model, path, list(overrides))


def len_parts(path: Path) -> int:
    """Depth of a path (sort key: parents before children)."""
    return len(path.parts)


def write_defaults(dest: Path) -> list[Path]:
    """Copies ``configs/`` and ``experiments/`` into ``dest`` for editing.

    Existing files are never overwritten and links are never written through: a path
    already there (a file, a folder, a link, even a dangling one), a destination under a
    file, or one that cannot be written is an error naming it, and nothing is written.
    On a failure part-way (a full disk) the files written so far are removed.
    """
    import os

    root = data_root()
    sources = [p for f in FOLDERS for p in sorted((root / f).rglob("*.yaml"))]
    targets = [dest / p.relative_to(root) for p in sources]
    probe = dest
    while not probe.is_symlink() and not probe.exists() and probe.parent != probe:
        probe = probe.parent
    if not probe.is_dir():
        raise DualarmError(f"{dest}: {probe} is a file, not a folder; choose a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise DualarmError(f"{dest}: {probe} is not writable; choose a folder you can write")
    for t in targets:
        clash = next((p for p in (t, *t.parents) if dest in p.parents and p.is_symlink()), None)
        if clash is not None:
            raise DualarmError(f"{clash}: is a symbolic link; choose a folder without links")
        if t.exists():
            raise DualarmError(f"{t}: already exists; choose an empty folder")
    folders = sorted({p for t in targets for p in t.parents if not p.exists()}, key=len_parts)
    written: list[Path] = []
    try:
        for src, dst in zip(sources, targets, strict=True):
            dst.parent.mkdir(parents=True, exist_ok=True)
            # O_EXCL|O_NOFOLLOW: never through a link, never over a file that appeared
            fd = os.open(dst, os.O_WRONLY | os.O_CREAT | os.O_EXCL | os.O_NOFOLLOW, 0o644)
            written.append(dst)
            with os.fdopen(fd, "wb") as fh:
                fh.write(src.read_bytes())
    except OSError as exc:
        for path in written:
            path.unlink(missing_ok=True)
        for folder in reversed(folders):  # only those this call created, deepest first
            if folder.is_dir() and not any(folder.iterdir()):
                folder.rmdir()
        raise DualarmError(
            f"{exc.filename or dest}: cannot write ({exc.strerror or exc}); nothing was kept"
        ) from None
    return targets
