"""Settings of the optimizers of paper §3.2 and §5.2, as plain frozen dataclasses.

``GAParams`` holds the GA settings of §5.2 (population, generations, crossover and the
linear mutation schedule ``p = p_start + (p_end − p_start) gen / gen_max``), the ESGA
operators of §3.2.1 and the individual optimization of §3.2.2–3.2.3 (eq 12 Newton, the
eq 13 feature probabilities). The scheme table of eq (13) is :data:`dualarm_cli.paper.SCHEMES`.
Defaults are the paper's; the pydantic configs convert into these, the optimizers never
see a config.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from dualarm_cli import paper
from dualarm_cli.errors import DualarmError

NEWTON_MODES = ("printed", "minimize")
MUTATION_FORMS = ("printed", "michalewicz")


def scheme_probabilities(scheme: int) -> tuple[float, float]:
    """(p1, p2) of eq (13) for scheme 1, 2 or 3 of §5.2."""
    if scheme not in paper.SCHEMES:
        raise DualarmError(f"scheme must be one of {sorted(paper.SCHEMES)}, got {scheme!r}")
    return paper.SCHEMES[scheme]


class _FromMapping:
    """``from_mapping``/``as_dict`` for the settings mapping of the optimizer protocol."""

    @classmethod
    def from_mapping(cls, settings: Mapping[str, Any]):
        known = {f.name for f in fields(cls)}  # type: ignore[arg-type]
        unknown = sorted(set(settings) - known)
        if unknown:
            raise DualarmError(
                f"{cls.__name__}: unknown settings {unknown}; allowed: {', '.join(sorted(known))}"
            )
        values = {k: tuple(v) if isinstance(v, list) else v for k, v in settings.items()}
        return cls(**values)

    def as_dict(self) -> dict[str, Any]:
        return asdict(self)  # type: ignore[call-overload]


@dataclass(frozen=True)
class GAParams(_FromMapping):
    """Parameters of SGA, ESGA and the improved algorithm (defaults: §5.2 and §3.2).

    Attributes:
        population_size, generations: PS and gen_max.
        crossover_probability: Per pair of parents.
        mutation_probability_start, mutation_probability_end: Ends of the linear schedule.
        mutation_form: Eq (11) as printed, or the standard non-uniform (michalewicz) form.
        tournament_max_copies: Copies of one candidate in the binary tournament.
        elite_retention: Share of the next population taken from parents ∪ offspring.
        newton_iterations: Upper limit k of eq (12).
        newton_mode: ``printed`` (x − f/f′, eq 12) or ``minimize`` (x − f′/f″).
        newton_step_s: Finite-difference step of the derivatives [s].
        feature_probabilities: (p1, p2) of eq (13).
    """

    population_size: int = paper.GA.population_size
    generations: int = paper.GA.generations
    crossover_probability: float = paper.GA.crossover_probability
    mutation_probability_start: float = paper.GA.mutation_probability_start
    mutation_probability_end: float = paper.GA.mutation_probability_end
    mutation_form: str = "printed"
    tournament_max_copies: int = paper.GA.tournament_max_copies
    elite_retention: float = paper.GA.elite_retention
    newton_iterations: int = paper.GA.newton_iterations
    newton_mode: str = "printed"
    newton_step_s: float = 1e-6
    feature_probabilities: tuple[float, float] = paper.SCHEMES[1]

    def __post_init__(self) -> None:
        if self.population_size < 2 or self.generations < 1:
            raise DualarmError("GAParams: need population_size ≥ 2 and generations ≥ 1")
        if self.newton_mode not in NEWTON_MODES:
            raise DualarmError(f"GAParams: newton_mode must be one of {NEWTON_MODES}")
        if self.mutation_form not in MUTATION_FORMS:
            raise DualarmError(f"GAParams: mutation_form must be one of {MUTATION_FORMS}")
        p1, p2 = self.feature_probabilities
        if not 0 <= p1 <= p2 <= 1:
            raise DualarmError("GAParams: feature_probabilities need 0 ≤ p1 ≤ p2 ≤ 1")

    @property
    def probabilities(self) -> tuple[float, float]:
        """(p1, p2) of eq (13)."""
        return tuple(self.feature_probabilities)  # type: ignore[return-value]

    def mutation_probability(self, gen: int) -> float:
        """``p_start + (p_end − p_start) gen / gen_max`` (§5.2)."""
        p0, p1 = self.mutation_probability_start, self.mutation_probability_end
        return p0 + (p1 - p0) * gen / self.generations


@dataclass(frozen=True)
class GradientParams(_FromMapping):
    """Multi-start L-BFGS-B on log-intervals with the adjoint gradient (beyond the paper).

    Attributes:
        starts: Uniform starts, levels spread over [0.3, 1] of the upper bound.
        max_iterations: L-BFGS-B iterations per start.
        tolerance: L-BFGS-B ``ftol`` (relative).
    """

    starts: int = 1
    max_iterations: int = 1000
    tolerance: float = 1e-10


@dataclass(frozen=True)
class CMAParams(_FromMapping):
    """CMA-ES (pycma) on the intervals (beyond the paper).

    Attributes:
        sigma0: Initial step size in z, where ``x = lower + (upper − lower)(1 + sin z)/2``
            (:func:`dualarm_cli.optimize.builtins.box_map`); the start is the box's centre.
        population_size: λ; 0 = pycma's default ``4 + 3 ln n``.
    """

    sigma0: float = 0.3
    population_size: int = paper.GA.population_size

    def __post_init__(self) -> None:
        if not self.sigma0 > 0 or self.population_size < 0:
            raise DualarmError("CMAParams: need sigma0 > 0 and population_size ≥ 0")
