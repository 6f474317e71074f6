"""Every number the paper states that the project defaults to or compares against.

One source: config defaults, tables, console summaries and ``REPORT.md`` read these names;
``tests/project/test_paper.py`` fails when one of the distinctive values below is typed as a
literal anywhere else in the package. Section and equation numbers are those of the paper,
"Optimization Control of Cooperative Trajectory towards Dual Arms Based on Time-Varying
Constrained Output State" (the README cites it in full); where the paper garbles a value the
reading used is named (the readings and their reasons: ``docs/decisions.md``).
Importing this module costs nothing (plain tuples and frozen dataclasses).
"""

from __future__ import annotations

from dataclasses import dataclass
from statistics import median

# §5.1: the dual-arm set-up and the planned path (eq 30 read as p_i = p_0 + i (p_f − p_0)/N).
Q_LEFT_START_RAD = (-1.768, -0.321, 0.0, 1.588, 0.0, -1.233, -1.768)
LEFT_BASE_XYZ_M = (0.0, 0.0, 0.0)
RIGHT_BASE_XYZ_M = (0.5, 0.0, 0.0)
LIFT_DISPLACEMENT_M = (0.0, 0.0, 0.3)
PATH_STEPS = 50
BOX_MASS_KG = 10.0

# §5.2: the time intervals, the limits of eq (8) and the weights of eq (9).
INTERVAL_BOUNDS_S = (0.05, 1.0)
MAX_VELOCITY_RAD_S = 0.4
MAX_ACCELERATION_RAD_S2 = 1.0
FITNESS_WEIGHTS = (1.0, 1.0, 1.0, 1.0)  # w1, w2, n, m


@dataclass(frozen=True)
class GASettings:
    """The GA settings of §5.2 (every algorithm of Tables 1–2)."""

    population_size: int = 30
    generations: int = 100
    crossover_probability: float = 0.6
    mutation_probability_start: float = 0.2
    mutation_probability_end: float = 0.001
    newton_iterations: int = 3  # upper limit k of eq (12)
    tournament_max_copies: int = 2  # §3.2.1: a candidate is copied at most twice
    elite_retention: float = 0.5  # §3.2.1: retention coefficient 1/2


GA = GASettings()

#: (p1, p2) of eq (13) for the three schemes of §5.2 / Table 2.
SCHEMES: dict[int, tuple[float, float]] = {1: (0.5, 1.0), 2: (0.45, 0.9), 3: (0.0, 0.0)}


class PaperRow:
    """One row of Table 1 or 2: best fitness, final average fitness, time [s] per test."""

    def __init__(self, best: tuple[float, ...], avg: tuple[float, ...], time_s: tuple[float, ...]):
        self.best, self.avg, self.time_s = best, avg, time_s

    @property
    def median_best(self) -> float:
        return float(median(self.best))

    @property
    def time_range_s(self) -> tuple[float, float]:
        return min(self.time_s), max(self.time_s)


#: Table 1 (5 tests each) and Table 2 (3 tests each), keyed by the project's run labels.
TABLES: dict[str, PaperRow] = {
    "improved": PaperRow(
        (107.7, 133.7, 129.2, 130.1, 112.7),
        (107.7, 133.7, 129.2, 130.1, 112.3),
        (103.6, 115.4, 119.4, 126.0, 112.3),
    ),
    "ESGA": PaperRow(
        (346.1, 347.8, 388.6, 256.9, 266.2),
        (346.5, 342.5, 388.6, 256.9, 266.2),
        (29.2, 28.8, 29.7, 26.0, 26.4),
    ),
    "SGA": PaperRow(
        (446.0, 477.3, 538.2, 540.1, 544.9),
        (689.6, 672.7, 699.4, 676.7, 696.4),
        (28.3, 29.2, 26.6, 28.6, 33.7),
    ),
    "scheme 1": PaperRow((107.7, 133.7, 129.2), (107.7, 133.7, 129.2), (103.6, 115.4, 119.4)),
    "scheme 2": PaperRow((85.0, 80.2, 91.9), (85.1, 80.6, 91.8), (122.6, 122.5, 132.8)),
    "scheme 3": PaperRow((103.4, 70.5, 92.6), (103.4, 70.7, 93.1), (143.5, 130.8, 132.4)),
}
TABLE1_RUNS = ("improved", "ESGA", "SGA")
TABLE2_RUNS = ("scheme 1", "scheme 2", "scheme 3")


@dataclass(frozen=True)
class ControlGains:
    """§6, single-arm test: the barrier PD's gains (eqs 15–21)."""

    k1: float = 0.1
    beta: float = 0.2
    k2: float = 30.0
    k3: float = 5.0
    k4: float = 1.0
    kf_scale: float = 0.4
    kf_diag: tuple[float, ...] = (3.0, 4.0, 4.0, 4.0, 4.0, 3.0, 2.0)


GAINS = ControlGains()


@dataclass(frozen=True)
class SingleArmTest:
    """§6: θd = A sin(ω t) on every joint; bounds (g_l θd + o_l, g_h θd + o_h)."""

    amplitude_rad: float = 1.0
    frequency_rad_s: float = 1.0
    lower_gain: float = 0.2
    lower_offset_rad: float = -3.0
    upper_gain: float = 1.2
    upper_offset_rad: float = 0.8


SINGLE_ARM = SingleArmTest()


@dataclass(frozen=True)
class TransportClaims:
    """§6, the 10 kg lift: the error bounds claimed and the timeline of Figure 10."""

    max_position_error_rad: float = 0.004  # "less than 0.004 rad"
    max_velocity_error_rad_s: float = 0.03  # "at most 0.03 rad/s"
    mean_velocity_error_rad_s: float = 0.01  # "on average below 0.01 rad/s"
    motion_start_s: float = 4.0  # Figure 10: the motion runs from about 4 s
    motion_end_s: float = 14.0  # … to about 14 s


TRANSPORT = TransportClaims()

#: §6: the Gazebo simulation ran at 0.92–0.97 × real time.
GAZEBO_REAL_TIME_FACTOR = (0.92, 0.97)
