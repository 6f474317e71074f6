"""Plug-ins that fail one way each, for tests/plugins/test_plugin_failures.py.

Optimizers take ``(fitness, bounds, rng, budget, settings)``; controller factories take
``(context, settings)`` and fail in ``start`` or from control step 5 on (after the probe).
"""

import os

import numpy as np

from dualarm_cli import SearchResult

LATE_STEP = 5


def _mid(bounds):
    return 0.5 * (np.asarray(bounds.lower) + np.asarray(bounds.upper))


def solve_raises(fitness, bounds, rng, budget, settings):
    raise ValueError("solver failed on purpose")


def solve_returns_str(fitness, bounds, rng, budget, settings):
    return "not a result"


def solve_best_of_str(fitness, bounds, rng, budget, settings):
    return SearchResult(["x"] * len(bounds.lower), 1.0, 1)


def solve_fitness_str(fitness, bounds, rng, budget, settings):
    return SearchResult(_mid(bounds), "one", 1)


def solve_history_str(fitness, bounds, rng, budget, settings):
    best = _mid(bounds)
    return SearchResult(best, fitness(best), 1, history_best=["a", "b"])


def solve_no_history(fitness, bounds, rng, budget, settings):
    best = _mid(bounds)
    return SearchResult(best, fitness(best), 1)


def solve_exit_0(fitness, bounds, rng, budget, settings):
    raise SystemExit(0)


def solve_interrupt(fitness, bounds, rng, budget, settings):
    raise KeyboardInterrupt


def solve_calls_fitness_wrong_shape(fitness, bounds, rng, budget, settings):
    fitness(np.full(3, 0.5))


def solve_calls_fitness_nan(fitness, bounds, rng, budget, settings):
    fitness(np.full(len(bounds.lower), np.nan))


def _late(context, bad):
    """A controller that holds against gravity, then returns ``bad(k, q)`` from step 5 on."""

    class Late:
        def start(self, reference, bounds, dt):
            pass

        def torque(self, k, q, dq):
            if k >= LATE_STEP:
                return bad(k, q)
            return context.gravity_torque(q)

    return Late()


def _fail(message):
    def bad(k, q):
        raise ValueError(message)

    return bad


def raises_in_torque(context, settings):
    return _late(context, _fail("torque failed on purpose"))


def six_torques_late(context, settings):
    return _late(context, lambda k, q: np.zeros(6))


def eight_torques_late(context, settings):
    return _late(context, lambda k, q: np.zeros(8))


def huge_late(context, settings):
    return _late(context, lambda k, q: np.zeros(100_000))


def strings_late(context, settings):
    return _late(context, lambda k, q: ["a"] * 7)


def objects_late(context, settings):
    return _late(context, lambda k, q: np.array([None] * 7))


def list_late(context, settings):
    """Not an error: seven floats as a list are converted (torques [N·m])."""
    return _late(context, lambda k, q: list(context.gravity_torque(q)))


def exit_late(context, settings):
    def bad(k, q):
        raise SystemExit(3)

    return _late(context, bad)


def raises_in_start(context, settings):
    class Start:
        calls = 0

        def start(self, reference, bounds, dt):
            Start.calls += 1
            if Start.calls > 1:  # the probe's start passes, the run's fails
                raise RuntimeError("start failed on purpose")

        def torque(self, k, q, dq):
            return context.gravity_torque(q)

    return Start()


def solve_sleeps(fitness, bounds, rng, budget, settings):
    """Returns the middle of the box after 1 s or 60 s, by the trial's first draw (with
    seed 0, trial 1 after 1 s: its worker then waits idle while trial 0 runs on)."""
    import time

    time.sleep(1.0 if rng.random() < 0.8 else 60.0)
    return solve_no_history(fitness, bounds, rng, budget, settings)


#: A user's module re-exporting a standard-library function under a plugin's name.
stdlib_reexport = os.path.join
