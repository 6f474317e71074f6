"""``dualarm config show`` and ``dualarm config init``: the default configs, resolved or copied."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from dualarm_cli.cli.guard import out_console, run_guarded
from dualarm_cli.cli.options import ConfigOpt, SetOpt
from dualarm_cli.errors import DualarmError

config_app = typer.Typer(
    add_completion=False, no_args_is_help=True, help="Show or copy the default configs."
)
StageArg = Annotated[
    str,
    typer.Argument(help="plan | optimize | table1 | table2 | control | transport | sweep"),
]


@config_app.command("show")
def config_show(stage: StageArg, set_: SetOpt = None, config: ConfigOpt = None) -> None:
    """Prints the fully resolved config of a stage (its default experiment, or --config)."""

    def _run() -> None:
        from dualarm_cli.config.base import load_config
        from dualarm_cli.config.resources import STAGES, default_config
        from dualarm_cli.runtime.files import dump_resolved

        if config is None:
            cfg = default_config(stage, set_ or [])
        else:
            import importlib

            if stage not in STAGES:
                raise DualarmError(f"unknown stage {stage!r}; stages are: {', '.join(STAGES)}")
            module, _, name = STAGES[stage][1].partition(":")
            model = getattr(importlib.import_module(module), name)
            cfg = load_config(model, config, set_ or [])
        out_console.print(dump_resolved(cfg), markup=False, highlight=False, end="")

    run_guarded(_run, True)


@config_app.command("init")
def config_init(
    dest: Annotated[Path, typer.Argument(help="Folder to write configs/ and experiments/ into.")],
) -> None:
    """Writes the default configs/ and experiments/ YAML files into DEST for editing."""

    def _run() -> None:
        from dualarm_cli.config.resources import write_defaults

        written = write_defaults(dest)
        out_console.print(
            f"wrote {len(written)} files into {dest} (configs/, experiments/); run e.g. "
            f"dualarm plan --config {dest / 'experiments' / 'plan.yaml'}",
            markup=False,
            highlight=False,
        )

    run_guarded(_run, True)
