"""Config of the ``optimize`` stage (paper §3, §5.2; readings in ``docs/decisions.md``).

Sections: ``trajectory`` (the fitness of eq 9: limits, weights, sampling), ``optimizer``
(the GA parameters of §5.2, Newton of eq 12, schemes of eq 13, the gradient optimizer),
``experiment`` (which runs make up a table, trials, jobs) and ``references`` (gradient,
CMA-ES and toppra beside the GA; the time–jerk front and the peer table of trajectories).
Every range is validated; a bad value is a one-line ConfigError.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import AfterValidator, Field, JsonValue, field_validator, model_validator

from dualarm_cli import paper
from dualarm_cli.config.base import CrossFieldError, StrictModel, default_of
from dualarm_cli.config.peers import PeersConfig
from dualarm_cli.config.plan import PlannerConfig
from dualarm_cli.config.robot import RobotConfig
from dualarm_cli.config.trajectory import TrajectoryConfig
from dualarm_cli.errors import PluginError
from dualarm_cli.optimize.front import FrontSettings
from dualarm_cli.optimize.params import CMAParams, GAParams, GradientParams
from dualarm_cli.plugins import registry

GA_ALGORITHMS = ("sga", "esga", "improved")
#: Largest time interval [s]: 50 of them stay within an hour of motion.
MAX_INTERVAL_S = 60.0
NewtonMode = Literal["printed", "minimize", "minimize_log"]
IndividualStep = Literal[2, 4, 6, 8]


def _check_algorithm(value: str) -> str:
    try:  # resolved (imported, signature checked) here, so the error names the field
        registry.check_spec("optimizer", value)
        registry.get_optimizer(value)
        return value
    except PluginError as exc:
        raise ValueError(str(exc)) from None


Algorithm = Annotated[str, AfterValidator(_check_algorithm)]
Settings = dict[str, JsonValue]


class GradientConfig(StrictModel):
    """Deterministic multi-start L-BFGS-B on log-intervals with the adjoint gradient."""

    starts: int = Field(
        default_of(GradientParams, "starts"),
        ge=1,
        le=1000,
        description="Uniform starts, levels spread over [0.3, 1] of the upper bound.",
    )
    max_iterations: int = Field(
        default_of(GradientParams, "max_iterations"),
        ge=1,
        le=100_000,
        description="L-BFGS-B iterations per start.",
    )
    tolerance: float = Field(
        default_of(GradientParams, "tolerance"),
        gt=0,
        le=1e-2,
        description="L-BFGS-B ftol (relative).",
    )

    def to_params(self) -> GradientParams:
        return GradientParams(**self.model_dump())


class CMAConfig(StrictModel):
    """CMA-ES (pycma) on the intervals; its budget is ``optimizer.evaluation_budget``."""

    sigma0: float = Field(
        default_of(CMAParams, "sigma0"),
        gt=0,
        le=10,
        description="Initial step in z, x = lower + (upper − lower)(1 + sin z)/2 (start z = 0).",
    )
    population_size: int = Field(
        default_of(CMAParams, "population_size"),
        ge=0,
        le=10_000,
        description="λ; 0 = pycma's 4 + 3 ln n.",
    )

    def to_params(self) -> CMAParams:
        return CMAParams(**self.model_dump())


class OptimizerConfig(StrictModel):
    """GA parameters of §5.2 and the individual optimization of §3.2.2–3.2.3."""

    algorithm: Algorithm = Field(
        "improved",
        description="sga | esga | improved | gradient | cma, an entry point of the group "
        "dualarm.optimizers, or a module:attribute string (a plugin, docs/api.md).",
    )
    scheme: int = Field(1, ge=1, le=3, description="Feature-selection scheme of eq (13).")
    feature_probabilities: tuple[float, float] | None = Field(
        None,
        description="(p1, p2) of eq (13); default from the scheme: 1 (0.5, 1), "
        "2 (0.45, 0.9), 3 (0, 0).",
    )
    population_size: int = Field(
        default_of(GAParams, "population_size"), ge=2, le=10_000, description="PS, individuals."
    )
    generations: int = Field(
        default_of(GAParams, "generations"), ge=1, le=100_000, description="gen_max."
    )
    crossover_probability: float = Field(
        default_of(GAParams, "crossover_probability"), ge=0, le=1, description="Per pair."
    )
    mutation_probability_start: float = Field(
        default_of(GAParams, "mutation_probability_start"),
        ge=0,
        le=1,
        description="p_mutation at gen 0.",
    )
    mutation_probability_end: float = Field(
        default_of(GAParams, "mutation_probability_end"), ge=0, le=1, description="At gen_max."
    )
    mutation_form: Literal["printed", "michalewicz"] = Field(
        default_of(GAParams, "mutation_form"),
        description="Eq (11) as printed (both branches shrink) or the standard "
        "non-uniform mutation (x + (x_max − x) f(p)).",
    )
    tournament_max_copies: int = Field(
        default_of(GAParams, "tournament_max_copies"),
        ge=1,
        le=1000,
        description="Copies per candidate.",
    )
    elite_retention: float = Field(
        default_of(GAParams, "elite_retention"),
        gt=0,
        le=1,
        description="Share of the next population taken as the best of "
        "parents ∪ offspring; the rest are the best offspring.",
    )
    newton_iterations: int = Field(
        default_of(GAParams, "newton_iterations"),
        ge=0,
        le=100,
        description="Upper limit k of eq (12).",
    )
    newton_mode: NewtonMode = Field(
        default_of(GAParams, "newton_mode"),
        description="§3.2.2 'x(k+1) = x(k) − f_d⁻¹(x(k)) f(x(k))' (eq 12). printed: "
        "x − f/f′ as written; minimize: the 1-D Newton minimization step x − f′/f″ "
        "('for the equation with a positive objective function, the root obtained is "
        "minimum'); minimize_log: the same step on log-intervals.",
    )
    newton_step_s: float = Field(
        default_of(GAParams, "newton_step_s"),
        gt=0,
        le=1e-2,
        description="Finite-difference step [s].",
    )
    individual_targets: Literal["all", "offspring", "best_half"] = Field(
        default_of(GAParams, "individual_targets"),
        description="§3.3 Step 2 'select a single variable in the individual for iterative "
        "optimization ... to replace the current individual to form a new population': "
        "all individuals; offspring: only the rows crossover (step 6) or mutation (step 8) "
        "just changed; best_half: the better half by fitness.",
    )
    individual_steps: tuple[IndividualStep, ...] = Field(
        default_of(GAParams, "individual_steps"),
        min_length=1,
        description="§3.3 'Step 4/6/8. Use Step 2 to optimize individuals': the steps at "
        "which the individual optimization runs.",
    )
    elite_rule: Literal["share", "mu_plus_lambda"] = Field(
        default_of(GAParams, "elite_rule"),
        description="§3.3 Step 9 'The offspring and parents were combined, and the best "
        "population was selected according to fitness'. share: the best "
        "elite_retention·PS of parents ∪ offspring (§5.2 'optimal retention coefficient "
        "1/2'), then the best offspring; mu_plus_lambda: the best PS of parents ∪ "
        "offspring (Step 9 read literally; elite_retention is then not used).",
    )
    feature_reading: Literal["index", "value"] = Field(
        default_of(GAParams, "feature_reading"),
        description="§3.2.3 'the random probability distribution is used to extract a "
        "single characteristic variable', eq (13) 'max{x1, …, xn} is the maximum value "
        "of time interval variable'. index: Newton on the max/min/random interval itself; "
        "value: that value written into a random position, then Newton there.",
    )
    newton_early_stop: bool = Field(
        default_of(GAParams, "newton_early_stop"),
        description="§3.2.3 'limit the number of iterations, find the optimal variable "
        "from the Newton numerical iteration process': also end an individual's "
        "iterations at the first that does not improve.",
    )
    max_evaluations: int = Field(
        default_of(GAParams, "max_evaluations"),
        ge=0,
        le=100_000_000,
        description="GA evaluation budget: the SGA/ESGA/improved loop stops at the end of "
        "the generation that spends it (0 = none; the paper's timings imply ≈ 8–9k for "
        "the improved algorithm, docs/optimize.md). Not evaluation_budget, which is "
        "CMA-ES's and the plugins'.",
    )
    interval_bounds_s: tuple[float, float] = Field(
        paper.INTERVAL_BOUNDS_S, description="(lower, upper) of every time interval [s]."
    )
    gradient: GradientConfig = GradientConfig()
    cma: CMAConfig = CMAConfig()
    evaluation_budget: int = Field(
        75_000,
        ge=1,
        le=100_000_000,
        description="Evaluations per trial for CMA-ES and plugged-in optimizers (about what "
        "the improved GA uses at the paper's settings); the GAs stop at their generations.",
    )
    settings: Settings = Field(
        default_factory=dict,
        description="Settings handed to a plugged-in optimizer (JSON values only).",
    )

    @field_validator("interval_bounds_s")
    @classmethod
    def _bounds(cls, v: tuple[float, float]) -> tuple[float, float]:
        if v[0] <= 0:
            raise ValueError("lower interval bound must be > 0 s")
        if v[0] >= v[1]:
            raise ValueError("lower interval bound must be < upper bound")
        if v[1] > MAX_INTERVAL_S:
            raise ValueError(f"upper interval bound must be ≤ {MAX_INTERVAL_S:g} s")
        return v

    @field_validator("feature_probabilities")
    @classmethod
    def _probabilities(cls, v: tuple[float, float] | None) -> tuple[float, float] | None:
        if v is not None and not 0 <= v[0] <= v[1] <= 1:
            raise ValueError("need 0 ≤ p1 ≤ p2 ≤ 1")
        return v

    @field_validator("individual_steps")
    @classmethod
    def _steps(cls, v: tuple[int, ...]) -> tuple[int, ...]:
        if len(set(v)) != len(v):
            raise ValueError(f"steps must be distinct, got {list(v)}")
        return v

    @model_validator(mode="after")
    def _offspring_steps(self) -> OptimizerConfig:
        if self.individual_targets == "offspring" and not {6, 8} & set(self.individual_steps):
            raise CrossFieldError(
                "individual_targets=offspring optimizes the rows changed at steps 6 and 8; "
                f"individual_steps {list(self.individual_steps)} has neither",
                "individual_targets",
                "individual_steps",
            )
        return self

    @property
    def probabilities(self) -> tuple[float, float]:
        """(p1, p2) of eq (13)."""
        return self.feature_probabilities or paper.SCHEMES[self.scheme]

    def to_params(self) -> GAParams:
        """The library's :class:`~dualarm_cli.optimize.params.GAParams` of the GA fields."""
        names = set(GAParams.__dataclass_fields__) - {"feature_probabilities"}
        values = {k: v for k, v in self.model_dump().items() if k in names}
        return GAParams(**values, feature_probabilities=self.probabilities)

    def algorithm_settings(self, algorithm: str | None = None) -> dict[str, Any]:
        """The settings mapping the optimizer protocol hands to ``algorithm``.

        The GAs get their :class:`GAParams`, the gradient optimizer and CMA-ES their
        sections, and any other method ``settings`` as given.
        """
        name = algorithm or self.algorithm
        if name in GA_ALGORITHMS:
            return _json(self.to_params().as_dict())
        if name == "gradient":
            return self.gradient.model_dump()
        if name == "cma":
            return self.cma.model_dump()
        return dict(self.settings)


def _json(d: dict[str, Any]) -> dict[str, Any]:
    return {k: list(v) if isinstance(v, tuple) else v for k, v in d.items()}


class RunSpec(StrictModel):
    """One row of a table: a label and what it changes in the optimizer section."""

    label: str = Field(min_length=1, max_length=40)
    algorithm: Algorithm | None = None
    scheme: int | None = Field(None, ge=1, le=3)
    newton_mode: NewtonMode | None = None
    settings: Settings | None = Field(
        None, description="Replaces optimizer.settings for this run (plugged-in optimizers)."
    )


class ExperimentConfig(StrictModel):
    """Which runs make up the experiment and how its trials are executed."""

    name: str = Field(
        "optimize",
        pattern=r"^[A-Za-z0-9_\-]+$",
        max_length=100,
        description="Output sub-folder (at most 100 characters: a file name's limit is 255).",
    )
    table: Literal["none", "table1", "table2"] = Field("none", description="Paper table to write.")
    runs: tuple[RunSpec, ...] = Field(
        (), max_length=20, description="Rows; empty = one run of the optimizer section."
    )
    extra_runs: tuple[RunSpec, ...] = Field(
        (),
        max_length=20,
        description="Rows added after runs (e.g. a plugged-in optimizer beside Table 1's).",
    )
    trials: int = Field(1, ge=1, le=1000, description="Independent trials per run.")
    jobs: int = Field(1, ge=1, le=256, description="Worker processes.")

    @model_validator(mode="after")
    def _unique(self) -> ExperimentConfig:
        labels = [r.label for r in (*self.runs, *self.extra_runs)]
        if len(set(labels)) != len(labels):
            raise CrossFieldError(f"run labels must be unique, got {labels}", "runs", "extra_runs")
        return self


class ReferencesConfig(StrictModel):
    """Optimizers run beside the GA: the gradient optimizer, CMA-ES, toppra's bound, and
    the equal-budget peers (:mod:`dualarm_cli.config.peers`)."""

    gradient: bool = True
    cma: bool = Field(True, description="One CMA-ES trial with optimizer.evaluation_budget.")
    toppra: bool = True
    toppra_grid_points: int = Field(1000, ge=10, le=100_000, description="TOPP-RA grid size.")
    peers: PeersConfig = PeersConfig()
    front: bool = Field(False, description="The time–jerk front of eq (9) and the peer table.")
    front_weights: int = Field(default_of(FrontSettings, "weights"), ge=2, le=200)
    front_max_iterations: int = Field(
        default_of(FrontSettings, "max_iterations"),
        ge=10,
        le=100_000,
        description="L-BFGS-B iterations per weight of the front.",
    )
    front_decades: tuple[float, float] = Field(
        (default_of(FrontSettings, "decades_below"), default_of(FrontSettings, "decades_above")),
        description="Decades of the front's weight grid below and above the paper's w2.",
    )

    @field_validator("front_decades")
    @classmethod
    def _decades(cls, v: tuple[float, float]) -> tuple[float, float]:
        if not all(0 < d <= 12 for d in v):
            raise ValueError("each of front_decades must be in (0, 12] decades")
        return v


class OptimizeStageConfig(StrictModel):
    """Everything ``dualarm optimize`` reads."""

    robot: RobotConfig = RobotConfig()
    planner: PlannerConfig = PlannerConfig()
    trajectory: TrajectoryConfig = TrajectoryConfig()
    optimizer: OptimizerConfig = OptimizerConfig()
    experiment: ExperimentConfig = ExperimentConfig()
    references: ReferencesConfig = ReferencesConfig()
    seed: int = Field(0, ge=0, le=2**63 - 1, description="Root of every trial's SeedSequence.")

    @model_validator(mode="after")
    def _front_needs_jerk(self) -> OptimizeStageConfig:
        if self.references.front and self.trajectory.weight_jerk <= 0:
            raise CrossFieldError(
                "references.front needs trajectory.weight_jerk > 0 (its log grid is centred there)",
                "references",
                "trajectory",
            )
        return self
