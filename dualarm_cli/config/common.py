"""Config pieces the ``control`` and ``transport`` stages share (paper §4, §6).

Defined once here: the run-name pattern, the controller field (a built-in name or a
``module:attribute`` plug-in, checked by :func:`dualarm_cli.plugins.registry.check_spec`), the
fields every run has, the control-period check, and the cross-section checks that run
names are unique and that every field naming a run names one.
"""

from __future__ import annotations

from collections.abc import Iterable
from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field, model_validator

from dualarm_cli.config.base import CrossFieldError, StrictModel
from dualarm_cli.errors import PluginError
from dualarm_cli.plugins import registry

RunName = Annotated[str, Field(pattern=r"^[a-z][a-z0-9_]*$", max_length=40)]
BUILTIN_CONTROLLERS = ("blf", "pd", "computed_torque")


def _controller_spec(spec: str) -> str:
    try:  # resolved (imported, signature checked) here, so the error names the field
        registry.check_spec("controller", spec)
        registry.get_controller(spec)
        return spec
    except PluginError as exc:  # pydantic reports it as this field's error
        raise ValueError(str(exc)) from None


ControllerSpec = Annotated[str, AfterValidator(_controller_spec)]


class BaseRunConfig(StrictModel):
    """What every run of the control and transport stages has: a name and a controller."""

    name: RunName
    controller: ControllerSpec = Field(
        description="blf, pd, computed_torque, an entry point of dualarm.controllers, or a "
        "module:attribute factory (see dualarm_cli.control.plugin)."
    )
    settings: dict[str, Any] = Field(
        default_factory=dict,
        description="Passed to a plug-in controller's factory as its second argument.",
    )
    gravity_compensation: bool = Field(True, description="Add Pinocchio's g(q) (blf, pd).")
    gains: Literal["configured", "fair"] = Field(
        "configured",
        description="blf only: controllers.blf as configured (the paper's §6 gains by "
        "default), or 'fair': K_f, k2, k1 mapped so the law's linear part equals the tuned "
        "PD's (dualarm_cli.control.fair_gains).",
    )
    blf_terms: Literal["both", "barrier_only", "adaptive_only", "neither"] = Field(
        "both",
        description="blf only: which of the law's two terms beyond its linear part run — the "
        "barrier term A and the adaptive term v̂ (an ablation; 'adaptive_only' is a PID whose "
        "integral is the law's leaky one).",
    )
    required: bool = Field(True, description="The stage fails (exit 2) if this run blows up.")
    label: str | None = Field(None, max_length=80, description="Legend text; default the name.")

    @property
    def is_builtin(self) -> bool:
        return self.controller in BUILTIN_CONTROLLERS

    @model_validator(mode="after")
    def _builtin_options(self) -> BaseRunConfig:
        if self.controller == "computed_torque" and not self.gravity_compensation:
            raise CrossFieldError(
                "computed_torque always uses the full model, gravity included",
                "controller",
                "gravity_compensation",
            )
        if self.blf_terms != "both" and self.controller != "blf":
            raise CrossFieldError(
                f"blf_terms switches the barrier law's terms; it applies to controller 'blf' "
                f"only, not {self.controller!r}",
                "blf_terms",
                "controller",
            )
        if self.gains == "fair" and self.controller != "blf":
            raise CrossFieldError(
                f"gains 'fair' maps the tuned PD onto the barrier law; it applies to "
                f"controller 'blf' only, not {self.controller!r}",
                "gains",
                "controller",
            )
        if self.is_builtin and self.settings:
            raise CrossFieldError(
                f"settings apply to plug-in controllers only; {self.controller!r} reads "
                f"controllers.{self.controller}",
                "settings",
                "controller",
            )
        return self


def check_control_period(timestep_s: float, control_rate_hz: float) -> float:
    """The control period [s]; raises ``ValueError`` unless it is a whole multiple of the
    physics step (the runner holds each torque for a whole number of steps)."""
    period = 1.0 / control_rate_hz
    ratio = period / timestep_s
    if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
        raise ValueError(
            f"the control period 1/control_rate_hz = {period:g} s must be a "
            f"whole multiple of timestep_s = {timestep_s:g} s"
        )
    return period


def check_runs(runs: Iterable[BaseRunConfig], refs: dict[str, str | None]) -> dict[str, Any]:
    """Runs by name; raises ``ValueError`` on a repeated name or a field naming no run.

    Args:
        runs: The configured runs.
        refs: Field name → run name it refers to (``None``: not set).
    """
    runs = list(runs)
    names = [r.name for r in runs]
    if len(set(names)) != len(names):
        raise CrossFieldError(f"run names must be unique, got {names}", "runs")
    by_name = {r.name: r for r in runs}
    for field, value in refs.items():
        if value is not None and value not in by_name:
            raise CrossFieldError(
                f"{field} {value!r} is not a run; runs are: {', '.join(names)}", field, "runs"
            )
    return by_name


def check_fair_gains(runs: Iterable[BaseRunConfig], pd_tuning: str) -> None:
    """A fair-gains run needs the PD's design inertia, which only pole placement gives."""
    fair = [r.name for r in runs if r.gains == "fair"]
    if fair and pd_tuning != "pole_placement":
        raise CrossFieldError(
            f"runs {fair} use gains 'fair' (K_f = the PD's design inertia), which needs "
            f"controllers.pd.tuning 'pole_placement', not {pd_tuning!r}",
            "runs",
            "controllers.pd.tuning",
        )


def check_proposed(by_name: dict[str, BaseRunConfig], proposed_run: str) -> None:
    """The proposed run is the paper's law (Figure 8(c)–(d), Figure 10)."""
    if by_name[proposed_run].controller != "blf":
        raise CrossFieldError(
            f"proposed_run {proposed_run!r} must use controller 'blf', "
            f"not {by_name[proposed_run].controller!r}",
            "proposed_run",
            "runs",
        )
