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

NEWTON_MODES = ("printed", "minimize", "minimize_log")
MUTATION_FORMS = ("printed", "michalewicz")
#: Who gets the individual optimization (§3.3 Step 2): every individual, the rows a
#: crossover or mutation has just changed, or the better half of the population.
INDIVIDUAL_TARGETS = ("all", "offspring", "best_half")
#: The §3.3 steps at which the individual optimization may run.
INDIVIDUAL_STEPS = (2, 4, 6, 8)
#: Elite retention (§3.3 Step 9): the share rule of the retention coefficient, or the best
#: PS of parents ∪ offspring (μ + λ).
ELITE_RULES = ("share", "mu_plus_lambda")
#: Eq (13) read as the index of the max/min/random interval, or as its value written
#: into a random position.
FEATURE_READINGS = ("index", "value")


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
        newton_mode: ``printed`` (x − f/f′, eq 12), ``minimize`` (x − f′/f″) or
            ``minimize_log`` (the same step on u = log x).
        newton_step_s: Finite-difference step of the derivatives [s] (in u for
            ``minimize_log``: a relative step).
        feature_probabilities: (p1, p2) of eq (13).
        individual_targets: ``all``, ``offspring`` (rows just changed by crossover or
            mutation; none at steps 2 and 4) or ``best_half`` (the better ⌈N/2⌉).
        individual_steps: §3.3 steps (of 2, 4, 6, 8) at which the individual optimization runs.
        elite_rule: ``share`` (``elite_retention`` of parents ∪ offspring, the rest the best
            offspring) or ``mu_plus_lambda`` (the best PS of parents ∪ offspring).
        feature_reading: Eq (13) as an ``index`` or as a ``value`` written into a random
            position before the Newton iterations.
        newton_early_stop: End an individual's Newton iterations at the first one that
            does not improve on its best.
        max_evaluations: Stop the GA at the end of the generation in which this many
            fitness evaluations are spent (0 = no budget).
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
    individual_targets: str = "all"
    individual_steps: tuple[int, ...] = INDIVIDUAL_STEPS
    elite_rule: str = "share"
    feature_reading: str = "index"
    newton_early_stop: bool = False
    max_evaluations: int = 0

    def __post_init__(self) -> None:
        if self.population_size < 2 or self.generations < 1:
            raise DualarmError("GAParams: need population_size ≥ 2 and generations ≥ 1")
        if self.newton_mode not in NEWTON_MODES:
            raise DualarmError(f"GAParams: newton_mode must be one of {NEWTON_MODES}")
        if self.mutation_form not in MUTATION_FORMS:
            raise DualarmError(f"GAParams: mutation_form must be one of {MUTATION_FORMS}")
        for name, value, allowed in (
            ("individual_targets", self.individual_targets, INDIVIDUAL_TARGETS),
            ("elite_rule", self.elite_rule, ELITE_RULES),
            ("feature_reading", self.feature_reading, FEATURE_READINGS),
        ):
            if value not in allowed:
                raise DualarmError(f"GAParams: {name} must be one of {allowed}, got {value!r}")
        steps = tuple(self.individual_steps)
        if any(k not in INDIVIDUAL_STEPS for k in steps) or len(set(steps)) != len(steps):
            raise DualarmError(
                f"GAParams: individual_steps must be distinct steps of {INDIVIDUAL_STEPS}, "
                f"got {steps}"
            )
        if self.individual_targets == "offspring" and not {6, 8} & set(steps):
            raise DualarmError(
                "GAParams: individual_targets=offspring optimizes the rows changed at steps "
                f"6 and 8; individual_steps {steps} has neither"
            )
        if self.max_evaluations < 0:
            raise DualarmError("GAParams: max_evaluations must be ≥ 0 (0 = no budget)")
        p1, p2 = self.feature_probabilities
        if not 0 <= p1 <= p2 <= 1:
            raise DualarmError("GAParams: feature_probabilities need 0 ≤ p1 ≤ p2 ≤ 1")

    @property
    def probabilities(self) -> tuple[float, float]:
        """(p1, p2) of eq (13)."""
        return tuple(self.feature_probabilities)  # type: ignore[return-value]

    @property
    def retention_share(self) -> float:
        """Share of the next population taken from parents ∪ offspring (Step 9)."""
        return 1.0 if self.elite_rule == "mu_plus_lambda" else self.elite_retention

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
