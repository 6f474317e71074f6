"""Config of the equal-budget peers of Tables 1–2 (``references.peers``; beyond paper §5.2).

The peers (:mod:`dualarm_cli.optimize.peers`, plus CMA-ES or any registered method) run
on the same trial seeds as the GAs, each with one evaluation budget: ``matched`` takes
the median ``evaluations`` of the trials of ``budget_run`` (default: the first run of the
improved algorithm), so that they get what the improved GA itself spent; a number fixes
it. The median over the trials gets a bootstrap interval of ``confidence`` from
``bootstrap_resamples`` resamples drawn by a generator seeded with ``bootstrap_seed``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import AfterValidator, Field, field_validator

from dualarm_cli.config.base import StrictModel, default_of
from dualarm_cli.errors import PluginError
from dualarm_cli.optimize.peers import PeerParams
from dualarm_cli.plugins import registry


def _check_method(value: str) -> str:
    try:
        registry.check_spec("optimizer", value)
        registry.get_optimizer(value)
        return value
    except PluginError as exc:
        raise ValueError(str(exc)) from None


class PeersConfig(StrictModel):
    """Simple optimizers run at the improved GA's own evaluation budget."""

    methods: tuple[Annotated[str, AfterValidator(_check_method)], ...] = Field(
        (),
        max_length=20,
        description="Registry names (es_log, de, dual_annealing, random_search, cma, …) "
        "run on every trial; empty (the default; experiments/table1.yaml and "
        "table2.yaml name four) = no peers. The gradient and CMA-ES references "
        "(references.gradient, references.cma) join the peers' table as they ran.",
    )
    budget: Literal["matched"] | int = Field(
        "matched",
        description="Evaluations per peer trial: 'matched' = the median evaluations of "
        "budget_run's trials, or a number (≥ 1).",
    )
    budget_run: str | None = Field(
        None,
        min_length=1,
        max_length=40,
        description="Label of the run whose evaluations set a matched budget "
        "(default: the first run of the improved algorithm).",
    )
    bootstrap_resamples: int = Field(
        2000, ge=100, le=1_000_000, description="Bootstrap resamples of the median."
    )
    bootstrap_seed: int = Field(
        0, ge=0, le=2**63 - 1, description="Seed of the bootstrap's generator."
    )
    confidence: float = Field(
        0.95, gt=0.5, lt=1.0, description="Level of the bootstrap interval of the median."
    )
    es_offspring: int = Field(
        default_of(PeerParams, "es_offspring"), ge=1, le=10_000, description="λ of the ES."
    )
    es_sigma0: float = Field(
        default_of(PeerParams, "es_sigma0"),
        gt=0,
        le=5,
        description="Initial ES step in ln(interval / 1 s).",
    )
    de_popsize: int = Field(
        default_of(PeerParams, "de_popsize"),
        ge=1,
        le=1000,
        description="scipy's population multiplier (population = de_popsize · n).",
    )
    random_batch: int = Field(
        default_of(PeerParams, "random_batch"),
        ge=1,
        le=1_000_000,
        description="Samples per batch of the random search.",
    )

    @field_validator("budget")
    @classmethod
    def _budget(cls, v: str | int) -> str | int:
        if isinstance(v, int) and not 1 <= v <= 100_000_000:
            raise ValueError(f"budget must be 'matched' or 1 … 100000000 evaluations, got {v}")
        return v

    @field_validator("methods")
    @classmethod
    def _distinct(cls, v: tuple[str, ...]) -> tuple[str, ...]:
        if len(set(v)) != len(v):
            raise ValueError(f"methods must be distinct, got {list(v)}")
        return v

    def peer_settings(self) -> dict[str, int | float]:
        """The settings mapping of :mod:`dualarm_cli.optimize.peers`'s methods."""
        return {k: getattr(self, k) for k in PeerParams.__dataclass_fields__}
