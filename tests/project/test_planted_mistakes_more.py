"""More tests written to catch plausible mistakes that the rest of the suite let through.

Each expected value is computed here another way (by hand, in closed form, by a direct
loop), never imported from the module under test.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from dualarm_cli import (
    Bounds,
    ErrorBounds,
    GradientParams,
    JointReference,
    SimSettings,
    SimulationError,
    SlotTask,
    arm_slot,
    build_model,
    gradient,
    make_fitness,
    simulate,
)

LO, HI = 0.05, 1.0  # the interval box of the 1-D Newton cases [s]


def _concave(c: float):
    """``f(x) = c − (x − 0.5)²`` on the first coordinate, batched (B, 1) → (B,)."""

    def f(x: np.ndarray) -> np.ndarray:
        return c - (np.atleast_2d(x)[:, 0] - 0.5) ** 2

    return f


def _newton_1d(f, x0: float, iterations: int, mode: str, step: float = 1e-5) -> float:
    """One individual, one interval: the Newton pass's end point."""
    from dualarm_cli.optimize.newton import newton_pass

    pop = np.array([[x0]])
    new, best = newton_pass(
        f,
        pop,
        f(pop),
        Bounds.uniform(1, LO, HI),
        iterations,
        (1.0, 1.0),
        mode,
        step,
        np.random.default_rng(0),
    )
    assert best[0] == pytest.approx(f(new)[0], abs=1e-12)  # the value is the point's
    return float(new[0, 0])


@pytest.mark.parametrize(("x0", "direction"), [(0.3, -1.0), (0.7, 1.0)])
def test_a_concave_newton_step_goes_a_quarter_of_the_box_downhill(x0, direction):
    # f″ = −2 < 0: −f′/f″ would climb to the maximum at 0.5; the step must instead go
    # against f′ = −2 (x0 − 0.5) by a quarter of the box
    f = _concave(1.0)
    expected = x0 + direction * 0.25 * (HI - LO)
    assert _newton_1d(f, x0, 1, "minimize") == pytest.approx(expected, abs=1e-9)
    # further steps keep going downhill until the bound stops them
    assert _newton_1d(f, x0, 4, "minimize") == (LO if direction < 0 else HI)


@pytest.mark.parametrize(("x0", "expected"), [(0.3, 0.3 * (LO / HI) ** 0.25), (0.9, HI)])
def test_a_concave_newton_step_in_log_intervals_is_a_quarter_of_the_log_box(x0, expected):
    # in u = log x, g(u) = f(eᵘ) has g′ = −2 (x − 0.5) x and g″ = −2 x (2x − 0.5), both
    # negative-curvature here; a quarter of log(HI/LO) against g′ multiplies x by
    # (LO/HI)^¼ (from 0.3) or (HI/LO)^¼ (from 0.9, clipped to HI)
    x = x0
    assert -2 * x * (2 * x - 0.5) < 0
    assert _newton_1d(_concave(1.0), x0, 1, "minimize_log") == pytest.approx(expected, abs=1e-9)


def test_the_printed_step_on_a_concave_f_is_x_minus_f_over_f_prime():
    # f(0.6) = 0.01, f′(0.6) = −0.2: x − f/f′ = 0.65, inside the box, where f = −0.0025
    f = _concave(0.02)
    assert _newton_1d(f, 0.6, 1, "printed", step=1e-7) == pytest.approx(0.65, abs=1e-5)


def _few_waypoints() -> np.ndarray:
    """Eleven waypoints of three joints (one still): ten intervals to time."""
    s = np.linspace(0.0, 1.0, 11)
    return np.stack([0.8 * np.sin(np.pi * s), 0.5 * s, np.zeros_like(s)], axis=1)


def test_the_gradient_optimizer_stays_in_a_box_that_binds():
    fitness = make_fitness(_few_waypoints())
    # at most 0.2 s per interval is too fast for the limits: the unconstrained optimum is
    # slower, outside the box, so the box binds
    lo, hi = 0.05, 0.2
    box = Bounds.uniform(10, lo, hi)
    res = gradient(fitness, box, GradientParams(starts=2, max_iterations=100))
    assert np.all(res.best >= lo) and np.all(res.best <= hi)
    assert np.isclose(res.best, hi, rtol=0, atol=1e-9).any()  # on the bound
    # the reported value is that of the reported point, not of a point outside the box
    assert res.best_fitness == pytest.approx(float(fitness(res.best[None])[0]), rel=1e-9)
    # no point of a small grid inside the box does better
    rng = np.random.default_rng(3)
    uniform = np.outer(np.linspace(lo, hi, 6)[1:-1], np.ones(10))
    grid = np.vstack([uniform, rng.uniform(lo, hi, (30, 10))])
    assert res.best_fitness < fitness(grid).min()


def _margin_by_loop(e1: np.ndarray, ka: np.ndarray, kb: np.ndarray) -> np.ndarray:
    """min over time of min(k_b − e1, e1 + k_a), per joint, one element at a time."""
    n, dof = e1.shape
    out = np.full(dof, np.inf)
    for k in range(n):
        for j in range(dof):
            out[j] = min(out[j], kb[k, j] - e1[k, j], e1[k, j] + ka[k, j])
    return out


def test_the_tracking_margin_is_decided_by_the_lower_bound_when_it_is_nearer():
    from dualarm_cli.control.metrics import headline, tracking_metrics

    # k_a = 0.05 < k_b = 0.3: joint 1 at e1 = −0.04 is 0.01 from −k_a (and 0.34 from k_b);
    # joint 2 comes 0.1 from k_b (e1 = 0.2) but 0.03 from −k_a (e1 = −0.02); joint 3
    # leaves below −k_a
    e1 = np.array([[-0.04, 0.0, 0.0], [0.02, 0.2, -0.03], [0.1, -0.02, -0.07]])
    n, dof = e1.shape
    zero = np.zeros((n, dof))
    ref = JointReference(np.arange(n) * 1e-3, np.full((n, dof), 0.4), zero, zero)
    ka, kb = np.full((n, dof), 0.05), np.full((n, dof), 0.3)
    bounds = ErrorBounds(ka, kb, zero, zero)
    tau_max = np.ones(dof)
    m = tracking_metrics(ref.q + e1, zero, zero, tau_max, ref, bounds)
    np.testing.assert_allclose(m.min_margin, [0.01, 0.03, -0.02], rtol=0, atol=1e-12)
    np.testing.assert_allclose(m.min_margin, _margin_by_loop(e1, ka, kb), rtol=0, atol=1e-12)
    h = headline(m)
    assert h["min_barrier_margin_rad"] == pytest.approx(-0.02) and h["joint_min_margin"] == 3


class _Twist:
    """Test controller: a constant negative torque on joint 1, nothing elsewhere.

    Joint 1's axis is vertical, so from the upright pose the error of joint 1 runs
    downward steadily with no gravity to fight.
    """

    uses_barrier = False
    name = "twist"

    def start(self, reference, bounds, dt):
        self.tau = np.zeros(7)
        self.tau[0] = -20.0

    def torque(self, k, q, dq):
        return self.tau


def _upright_task(n: int, stop: bool):
    """A task holding the upright pose, with a narrow k_a (0.02 rad) and a wide k_b."""
    model = build_model("iiwa14.xml")
    zero = np.zeros((n, 7))
    ref = JointReference(1e-3 * np.arange(n), zero, zero, zero)
    bounds = ErrorBounds(np.full((n, 7), 0.02), np.full((n, 7), 0.5), zero, zero)
    task = SlotTask(
        arm_slot(model),
        _Twist(),
        ref,
        bounds,
        q0=np.zeros(7),
        dq0=np.zeros(7),
        stop_at_barrier=stop,
    )
    return model, task, ref, bounds


def test_a_run_whose_error_leaves_below_minus_k_a_stops_at_that_step():
    n = 300
    model, task, ref, bounds = _upright_task(n, stop=True)
    with pytest.raises(SimulationError, match=r"left the barrier .*\(joint 1\)") as info:
        simulate(model, [task], SimSettings(n, 1e-3))
    assert info.value.kind == "barrier"
    log = info.value.result.logs[0]
    e1 = log.q[:, 0] - ref.q[: len(log.q), 0]
    k = len(log.q) - 1
    assert e1[k] <= -bounds.ka[k, 0]  # the last logged step is outside, below −k_a
    assert np.all(e1[:k] > -bounds.ka[:k, 0])  # and every step before it inside


def test_a_run_below_minus_k_a_has_a_negative_margin_from_the_k_a_side():
    from dualarm_cli.control.metrics import tracking_metrics

    n = 300
    model, task, ref, bounds = _upright_task(n, stop=False)
    log = simulate(model, [task], SimSettings(n, 1e-3)).logs[0]
    m = tracking_metrics(log.q, log.dq, log.tau_cmd, log.tau_max, ref, bounds)
    e1 = log.q - ref.q
    assert e1[-1, 0] < -bounds.ka[-1, 0]
    np.testing.assert_allclose(m.min_margin, _margin_by_loop(e1, bounds.ka, bounds.kb), atol=1e-12)
    assert m.min_margin[0] == pytest.approx(e1[-1, 0] + 0.02, abs=1e-12)  # the k_a side


def test_ik_toward_a_pose_beyond_a_joint_limit_stays_within_the_limits():
    from dualarm_cli import Arm, IKSettings, solve_ik

    arm = Arm()
    lower, upper = arm.limits.q_lower, arm.limits.q_upper
    q_beyond = np.array([0.3, 0.8, -0.2, -1.2, 0.4, 0.9, 0.0])
    q_beyond[6] = upper[6] + 0.1  # the flange turned 0.1 rad past joint 7's range
    q0 = q_beyond.copy()
    q0[6] = upper[6] - 0.05  # start just inside, where the shortest way is out
    res = solve_ik(arm, arm.fk(q_beyond), q0, IKSettings(max_iterations=60))
    assert np.all(res.q >= lower) and np.all(res.q <= upper), res.q - upper


def test_the_box_share_inertia_is_the_point_cloud_inertia_in_the_flange_axes():
    """``half_at_centre`` turns the box's inertia into the flange's axes, ``R I Rᵀ``: checked
    against the inertia of point masses summed directly in flange axes (a transposed
    rotation gives a different matrix for a box that is not a cube)."""
    from scipy.spatial.transform import Rotation

    from dualarm_cli.robot.payload import box_share

    rng = np.random.default_rng(7)
    r_box = rng.normal(size=(200, 3)) * np.array([0.2, 0.1, 0.05])  # box axes [m]
    r_box -= r_box.mean(axis=0)
    m_point = 10.0 / len(r_box)

    def inertia(r):
        return m_point * sum(np.dot(p, p) * np.eye(3) - np.outer(p, p) for p in r)

    R = Rotation.from_euler("xyz", [0.4, -0.7, 1.1]).as_matrix()
    T_flange_box = np.eye(4)
    T_flange_box[:3, :3], T_flange_box[:3, 3] = R, [0.0, 0.0, 0.15]
    share = box_share("half_at_centre", 10.0, T_flange_box, inertia(r_box))
    r_flange = r_box @ R.T  # the same points, their coordinates in flange axes
    np.testing.assert_allclose(share.inertia_in_flange_kgm2, 0.5 * inertia(r_flange), atol=1e-12)
    np.testing.assert_allclose(share.com_in_flange_m, [0.0, 0.0, 0.15])


def test_best_half_targets_the_rows_of_lowest_fitness(monkeypatch):
    """``individual_targets=best_half`` runs Newton on the ⌈N/2⌉ rows of *lowest* f: every
    pass is handed exactly those values, recorded against the whole population offered to
    the tracker right after (a pass that changes nothing leaves f as it was)."""
    import importlib

    from dualarm_cli.optimize.params import GAParams
    from dualarm_cli.optimize.result import BestTracker, Bounds

    esga_module = importlib.import_module("dualarm_cli.optimize.esga")  # the module
    events = []  # ("newton", f of the rows handed) and ("offer", f of the population)

    def no_step(F, pop, f, *args, **kwargs):
        events.append(("newton", np.sort(f)))
        return pop, f

    class Recording(BestTracker):
        def offer(self, pop, f):
            events.append(("offer", np.sort(f)))
            return super().offer(pop, f)

    monkeypatch.setattr(esga_module, "newton_pass", no_step)
    monkeypatch.setattr(esga_module, "BestTracker", Recording)

    def fitness(x):
        return np.atleast_2d(x).sum(axis=1) ** 2

    cfg = GAParams(population_size=9, generations=3, individual_targets="best_half")
    esga_module.improved(fitness, Bounds.uniform(4, 0.1, 1.0), cfg, np.random.default_rng(3))
    passes = [i for i, (kind, _) in enumerate(events) if kind == "newton"]
    assert len(passes) == 12  # steps 2, 4, 6, 8 of 3 generations
    for i in passes:
        (_, sub), (kind, whole) = events[i], events[i + 1]  # the local step's own offer
        assert kind == "offer"
        np.testing.assert_array_equal(sub, whole[: math.ceil(len(whole) / 2)])


def test_the_load_share_rises_as_3x2_minus_2x3_with_no_kink_at_either_end():
    """σ of the load ramp, against the cubic written out and its zero end slopes by finite
    differences (a ramp with a kink would jolt the arms when the box's weight is taken)."""
    from dualarm_cli.control.load_ramp import load_share

    t = np.linspace(-0.5, 2.5, 301)  # the ramp from 0.5 s to 1.5 s, and beyond on each side
    x = np.clip(t - 0.5, 0.0, 1.0)
    np.testing.assert_allclose(load_share(t, 0.5, 1.0), 3 * x**2 - 2 * x**3, atol=1e-15)
    d = 1e-6
    for t_end in (0.5, 1.5):
        for side in (-1.0, 1.0):
            slope = (
                load_share(np.array([t_end + side * d]), 0.5, 1.0)[0]
                - load_share(np.array([t_end]), 0.5, 1.0)[0]
            ) / (side * d)
            assert abs(slope) < 1e-5, (t_end, side, slope)
