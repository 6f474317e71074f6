"""Individual optimization of paper §3.2.2–3.2.3: one interval per individual by eq (13),
then at most k Newton iterations of eq (12) on it, keeping the best value seen.

Eq (12) as printed, ``x ← x − f(x)/f′(x)``, is a root-finding step; f of eq (9) is
positive and has no root, so the step is large and is clipped to the interval bounds,
which makes it a three-point probe along one coordinate. ``minimize`` mode takes the
proper 1-D Newton step ``x ← x − f′/f″`` (f″ ≤ 0: a step of a quarter of the box against
f′), safeguarded by backtracking: a step that does not lower f is halved for the next
iteration. ``minimize_log`` takes the same step on u = log x (the problem is badly scaled
in x: the valley floor is the uniform scaling of all intervals). Derivatives are finite
differences of the fitness. All individuals given are optimized at once, one batched
fitness call per iteration and derivative.

Readings of the text (docs/optimize.md, "Readings"): eq (13) picks "a single
characteristic variable", read as the *index* of the max/min/random interval (default)
or as its *value*, written into a random position before the iterations; "limit the
number of iterations" can also end an individual's iterations at the first one that
does not improve (``early_stop``).
"""

from __future__ import annotations

import numpy as np

from dualarm_cli import numerics
from dualarm_cli.optimize.result import BatchFitness, Bounds
from dualarm_cli.runtime.kernel_switch import use_numba


def select_features(pop: np.ndarray, p1: float, p2: float, rng: np.random.Generator):
    """Eq (13): per individual, the index of its largest interval if r < p1, its smallest if
    p1 ≤ r < p2, else a random one. Returns indices (N,)."""
    n, d = pop.shape
    r = rng.random(n)
    rand = rng.integers(0, d, size=n)
    return np.where(r < p1, pop.argmax(axis=1), np.where(r < p2, pop.argmin(axis=1), rand))


def select_values(pop: np.ndarray, p1: float, p2: float, rng: np.random.Generator):
    """Eq (13) read as a value: per individual, its largest interval if r < p1, its
    smallest if p1 ≤ r < p2, else the value of a random one, to be written into a random
    position. Returns (positions (N,), values (N,) [s])."""
    n, d = pop.shape
    r = rng.random(n)
    source = rng.integers(0, d, size=n)
    position = rng.integers(0, d, size=n)
    rand = pop[np.arange(n), source]
    value = np.where(r < p1, pop.max(axis=1), np.where(r < p2, pop.min(axis=1), rand))
    return position, value


def _identity(u: np.ndarray) -> np.ndarray:
    return u


def _with(pop: np.ndarray, rows: np.ndarray, cols: np.ndarray, values: np.ndarray):
    out = pop[rows]  # fancy indexing: already a copy
    out[np.arange(len(rows)), cols] = values
    return out


def newton_pass(
    fitness: BatchFitness,
    pop: np.ndarray,
    f: np.ndarray,
    bounds: Bounds,
    iterations: int,
    probabilities: tuple[float, float],
    mode: str,
    step: float,
    rng: np.random.Generator,
    reading: str = "index",
    early_stop: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Optimizes one feature of every individual; returns the new (population, fitness).

    Args:
        fitness: Batch fitness (B, n) → (B,).
        pop: Population (N, n) [s]; f: its fitness (N,).
        bounds: Interval box; iterates are clipped into it.
        iterations: Upper limit k of Newton iterations.
        probabilities: (p1, p2) of eq (13).
        mode: ``printed`` (eq 12), ``minimize`` (f′/f″ with backtracking) or
            ``minimize_log`` (the same on u = log x).
        step: Finite-difference step δ [s] (in u for ``minimize_log``).
        rng: Draws the features.
        reading: Eq (13) as an ``index`` or a ``value`` written into a random position
            (one more evaluation per individual; runs even with ``iterations = 0``).
        early_stop: End an individual's iterations at the first that does not improve.

    Returns:
        Every individual is replaced by the best point seen, itself included: no
        individual gets worse.
    """
    if len(pop) == 0 or (iterations == 0 and reading == "index"):
        return pop, f
    N = len(pop)
    rows = np.arange(N)
    if reading == "value":
        cols, start_x = select_values(pop, *probabilities, rng)
        start = _with(pop, rows, cols, start_x)
        f_start = fitness(start)
    else:
        cols = select_features(pop, *probabilities, rng)
        start, f_start = pop, f
    lo, hi = bounds.lower[cols], bounds.upper[cols]
    x0 = start[rows, cols].copy()
    if iterations == 0:
        best_x, best_f = x0, f_start
    elif mode == "printed":
        best_x, best_f = _printed(
            fitness, start, f_start, rows, cols, x0, lo, hi, iterations, step, early_stop
        )
    elif mode == "minimize":
        best_x, best_f = _minimize(
            fitness, start, f_start, rows, cols, x0, lo, hi, iterations, step, early_stop
        )
    else:
        best_u, best_f = _minimize(
            fitness,
            start,
            f_start,
            rows,
            cols,
            numerics.log(x0),
            numerics.log(lo),
            numerics.log(hi),
            iterations,
            step,
            early_stop,
            numerics.exp,
        )  # exp(log x0) may differ from x0 in the last bit: keep x0 where nothing improved
        best_x = np.where(best_f < f_start, numerics.exp(best_u), x0)
    if reading == "value":  # the individual as it was is one of the points seen
        keep = best_f < f
        best_x = np.where(keep, best_x, pop[rows, cols])
        best_f = np.where(keep, best_f, f)
    out = pop.copy()
    out[rows, cols] = best_x
    return out, best_f


def _printed(fitness, pop, f, rows, cols, x, lo, hi, iterations, step, early_stop=False):
    """Eq (12) as printed, x ← x − f/f′ (forward-difference f′), keeping the best seen.

    f at a new iterate and f at the iterate + δ (the next iteration's f′) depend on the
    iterate only, so both go to the fitness in one batched call; the last iterate gets no
    derivative. With ``early_stop`` an individual whose iterate did not improve on its
    best is left where it is (its derivative is not computed, its point is a revisit):
    there the next derivatives wait for this iteration's values.
    """
    if not early_stop and use_numba():
        return _printed_compiled(fitness, pop, f, rows, cols, x, lo, hi, iterations, step)
    N = len(rows)
    fx = f.copy()
    best_x, best_f = x.copy(), f.copy()
    seen_x, seen_f = [x], [fx]
    active = np.ones(N, bool)
    base = pop[rows]  # every candidate below is a copy of its row with one gene set
    every = np.arange(N)
    f_plus = fitness(_with(base, every, cols, x + step))
    for it in range(iterations):
        with np.errstate(divide="ignore", invalid="ignore"):
            x_new = x - fx / ((f_plus - fx) / step)
        x_new = np.clip(np.where(np.isfinite(x_new), x_new, x), lo, hi)
        f_new = np.full(N, np.nan)
        for sx, sf in zip(seen_x, seen_f, strict=True):  # revisits cost nothing
            hit = np.isnan(f_new) & (x_new == sx)
            f_new[hit] = sf[hit]
        todo = np.flatnonzero(np.isnan(f_new))
        last = it + 1 == iterations
        if not early_stop and not last:
            # one batch: the new iterates still to evaluate, then every iterate + δ
            k = len(todo)
            batch = np.concatenate([base[todo], base])
            batch[np.arange(k + N), np.concatenate([cols[todo], cols])] = np.concatenate(
                [x_new[todo], x_new + step]
            )
            both = fitness(batch)
            f_new[todo], f_plus = both[:k], both[k:]
        elif len(todo):
            f_new[todo] = fitness(_with(base, todo, cols[todo], x_new[todo]))
        better = f_new < best_f
        best_x[better], best_f[better] = x_new[better], f_new[better]
        seen_x.append(x_new)
        seen_f.append(f_new)
        x, fx = x_new, f_new
        if early_stop and not last:
            active &= better
            idx = np.flatnonzero(active)
            if len(idx) == 0:
                break
            f_plus = np.full(N, np.nan)
            f_plus[idx] = fitness(_with(base, idx, cols[idx], x[idx] + step))
    return best_x, best_f


def warm() -> None:
    """Loads the compiled bookkeeping of :func:`_printed` (one pass on a two-gene toy
    problem), so that workers forked afterwards have it ready; nothing on NumPy."""
    if use_numba():
        pop = np.full((2, 2), 0.5)
        box = Bounds.uniform(2, 0.1, 1.0)
        newton_pass(lambda p: np.sum(p * p, axis=1), pop, np.ones(2), box, 2, (0.5, 1.0),
                    "printed", 1e-3, np.random.default_rng(0))  # fmt: skip


def _printed_compiled(fitness, pop, f, rows, cols, x, lo, hi, iterations, step):
    """:func:`_printed` without ``early_stop``, each iteration's bookkeeping one compiled
    call before its batch and one after (:mod:`.newton_kernel`): the same iterates, batches
    and values."""
    from dualarm_cli.optimize import newton_kernel

    N = len(rows)
    base = np.ascontiguousarray(pop[rows], dtype=float)
    cols = np.ascontiguousarray(cols, dtype=np.int64)
    lo, hi = np.ascontiguousarray(lo, dtype=float), np.ascontiguousarray(hi, dtype=float)
    seen_x, seen_f = np.empty((iterations + 1, N)), np.empty((iterations + 1, N))
    seen_x[0], seen_f[0] = x, f
    best_x, best_f = seen_x[0].copy(), seen_f[0].copy()
    f_plus = np.array(fitness(_with(base, np.arange(N), cols, x + step)), dtype=float)
    todo = np.empty(N, np.int64)
    for it in range(iterations):
        plus = it + 1 < iterations
        batch = np.empty((2 * N if plus else N, base.shape[1]))  # new each time: the
        # fitness may keep what it is given
        k = newton_kernel.step(
            seen_x[it], seen_f[it], f_plus, step, lo, hi, seen_x, seen_f, it + 1, base, cols,
            plus, seen_x[it + 1], seen_f[it + 1], todo, batch,
        )  # fmt: skip
        m = k + N if plus else k
        values = np.ascontiguousarray(fitness(batch[:m]), dtype=float) if m else np.empty(0)
        newton_kernel.take(
            values, k, todo, plus, seen_x[it + 1], seen_f[it + 1], f_plus, best_x, best_f
        )
    return best_x, best_f


def _newton_step(fitness, pop, rows, cols, x, fx, lo, hi, step, to_x=_identity):
    """Safeguarded 1-D Newton step −f′/f″ (central differences) within a quarter of the box.

    ``x``, ``lo``, ``hi`` and the step are in the search coordinate u; ``to_x`` maps u to
    the interval [s] (identity, or exp for log-intervals).
    """
    n = len(rows)
    both = fitness(
        np.vstack([_with(pop, rows, cols, to_x(x + step)), _with(pop, rows, cols, to_x(x - step))])
    )
    d1 = (both[:n] - both[n:]) / (2 * step)
    d2 = (both[:n] - 2 * fx + both[n:]) / step**2
    trust = 0.25 * (hi - lo)
    with np.errstate(divide="ignore", invalid="ignore"):
        newton = np.clip(-d1 / d2, -trust, trust)
    return np.where(d2 > 0, newton, -np.sign(d1) * trust)


def _minimize(
    fitness, pop, f, rows, cols, x, lo, hi, iterations, step, early_stop=False, to_x=_identity
):
    """1-D Newton minimization with backtracking: a step that does not lower f is halved.

    Each iteration is one trial point; derivatives are recomputed only where the previous
    step succeeded, so a failed step costs one evaluation. With ``early_stop`` a failed
    step ends the individual's iterations. ``x``, ``lo``, ``hi`` are in the search
    coordinate u (``to_x`` maps u to the interval); the best u is returned.
    """
    fx = f.copy()
    active = np.ones(len(rows), bool)
    dx = _newton_step(fitness, pop, rows, cols, x, fx, lo, hi, step, to_x)
    for it in range(iterations):
        x_new = np.clip(x + dx, lo, hi)
        if early_stop:
            idx = np.flatnonzero(active)
            if len(idx) == 0:
                break
            f_new = fx.copy()
            f_new[idx] = fitness(_with(pop, rows[idx], cols[idx], to_x(x_new[idx])))
        else:
            f_new = fitness(_with(pop, rows, cols, to_x(x_new)))
        ok = f_new < fx
        x, fx = np.where(ok, x_new, x), np.where(ok, f_new, fx)
        dx = dx / 2
        if early_stop:
            active &= ok
        if it + 1 < iterations and ok.any():
            idx = np.flatnonzero(ok)
            dx[idx] = _newton_step(
                fitness,
                pop[idx],
                np.arange(len(idx)),
                cols[idx],
                x[idx],
                fx[idx],
                lo[idx],
                hi[idx],
                step,
                to_x,
            )
    return x, fx
