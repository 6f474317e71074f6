"""Genetic operators of paper §3.2.1: selection, crossover eq (10), mutation eq (11), elitism.

The standard GA (SGA) uses the textbook operators: fitness-proportional (roulette)
selection on 1/f, one-point crossover that swaps tails, and uniform-reset mutation. The
elite GA (ESGA) replaces them by a binary tournament with a cap on copies, the
arithmetic crossover of eq (10) on the tail after a random cut point, the mutation of
eq (11), and elite retention over parents ∪ offspring. Every random choice draws from the
``numpy.random.Generator`` passed in.
"""

from __future__ import annotations

import math

import numpy as np

from dualarm_cli.optimize.result import Bounds
from dualarm_cli.runtime.kernel_switch import use_numba


def roulette(f: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """Indices (N,) drawn with probability ∝ 1/f (f > 0, minimization)."""
    w = 1.0 / np.maximum(f, 1e-300)
    return rng.choice(len(f), size=len(f), p=w / w.sum())


def tournament(f: np.ndarray, max_copies: int, rng: np.random.Generator) -> np.ndarray:
    """Binary tournament: N winners of random pairs, each candidate copied ≤ ``max_copies``.

    Compiled (:mod:`.operators_kernel`, the same draws and winners) unless
    ``DUALARM_KERNEL=numpy``; :func:`tournament_reference` is the definition.
    """
    if use_numba() and isinstance(rng, np.random.Generator):
        from dualarm_cli.optimize.operators_kernel import tournament_compiled

        return tournament_compiled(np.ascontiguousarray(f, float), int(max_copies), rng)
    return tournament_reference(f, max_copies, rng)


def warm() -> None:
    """Loads the compiled tournament, as :func:`dualarm_cli.trajectory.kernel_api.warm` the
    fitness, so that workers forked afterwards have it ready."""
    tournament(np.zeros(2), 1, np.random.default_rng(0))


def tournament_reference(f: np.ndarray, max_copies: int, rng: np.random.Generator) -> np.ndarray:
    """:func:`tournament` in Python: each slot draws two distinct eligible candidates."""
    n = len(f)
    copies = np.zeros(n, int)
    out = np.empty(n, int)
    for slot in range(n):
        eligible = np.flatnonzero(copies < max_copies)
        if len(eligible) == 1:
            winner = eligible[0]
        else:
            a, b = rng.choice(eligible, size=2, replace=False)
            winner = a if f[a] <= f[b] else b
        copies[winner] += 1
        out[slot] = winner
    return out


def _pairs(n: int, p: float, rng: np.random.Generator) -> np.ndarray:
    """Random disjoint pairs (k, 2) of rows, each pair kept with probability p."""
    order = rng.permutation(n)[: n - n % 2].reshape(-1, 2)
    return order[rng.random(len(order)) < p]


def _tails(cuts: np.ndarray, d: int) -> np.ndarray:
    """Mask (k, d): the genes of each pair from its cut point on."""
    return np.arange(d) >= cuts[:, None]


def one_point_crossover(pop: np.ndarray, p: float, rng: np.random.Generator):
    """SGA crossover: swap the tails after a random cut. Returns (children, changed rows)."""
    out = pop.copy()
    pairs = _pairs(len(pop), p, rng)
    cuts = rng.integers(1, pop.shape[1], size=len(pairs))
    tail = _tails(cuts, pop.shape[1])
    x1, x2 = pop[pairs[:, 0]], pop[pairs[:, 1]]
    out[pairs[:, 0]] = np.where(tail, x2, x1)
    out[pairs[:, 1]] = np.where(tail, x1, x2)
    return out, np.unique(pairs)


def arithmetic_crossover(pop: np.ndarray, p: float, rng: np.random.Generator):
    """Eq (10) ``v = r x2 + (1 − r) x1`` on the genes from a random cut point on.

    Returns:
        ``(children, changed rows)``; the second child uses ``r x1 + (1 − r) x2``.
    """
    out = pop.copy()
    pairs = _pairs(len(pop), p, rng)
    cuts = rng.integers(0, pop.shape[1], size=len(pairs))
    r = rng.random(len(pairs))[:, None]
    tail = _tails(cuts, pop.shape[1])
    x1, x2 = pop[pairs[:, 0]], pop[pairs[:, 1]]
    # Elementwise the operations of eq (10) gene by gene: the same bits.
    out[pairs[:, 0]] = np.where(tail, r * x2 + (1 - r) * x1, x1)
    out[pairs[:, 1]] = np.where(tail, r * x1 + (1 - r) * x2, x2)
    return out, np.unique(pairs)


def _mutants(n: int, p: float, rng: np.random.Generator) -> np.ndarray:
    return np.flatnonzero(rng.random(n) < p)


def uniform_mutation(pop: np.ndarray, p: float, bounds: Bounds, rng: np.random.Generator):
    """SGA mutation: each individual with probability p gets one gene reset uniformly."""
    out = pop.copy()
    rows = _mutants(len(pop), p, rng)
    cols = rng.integers(0, pop.shape[1], size=len(rows))
    out[rows, cols] = rng.uniform(bounds.lower[cols], bounds.upper[cols])
    return out, rows


def eq11_mutation(
    pop: np.ndarray,
    p: float,
    gen: int,
    gen_max: int,
    bounds: Bounds,
    rng: np.random.Generator,
    form: str = "printed",
):
    """Eq (11) on one random gene of each individual picked with probability p.

    ``f(p) = (1 − gen/gen_max)²``. ``printed``: ``|x + (x − x_max) f|`` if r1 > 0.5 else
    ``|x + (x_min − x) f|`` (both branches move x down, as printed); ``michalewicz``:
    ``x + (x_max − x) f`` or ``x − (x − x_min) f``. The result is clipped to the bounds.
    """
    out = pop.copy()
    rows = _mutants(len(pop), p, rng)
    cols = rng.integers(0, pop.shape[1], size=len(rows))
    x = pop[rows, cols]
    lo, hi = bounds.lower[cols], bounds.upper[cols]
    fp = (1.0 - gen / gen_max) ** 2
    up = rng.random(len(rows)) > 0.5
    if form == "printed":
        v = np.abs(np.where(up, x + (x - hi) * fp, x + (lo - x) * fp))
    else:
        v = np.where(up, x + (hi - x) * fp, x - (x - lo) * fp)
    out[rows, cols] = np.clip(v, lo, hi)
    return out, rows


def elite_retention(
    parents: np.ndarray,
    f_parents: np.ndarray,
    offspring: np.ndarray,
    f_offspring: np.ndarray,
    share: float,
):
    """Next population: the best ⌈share·N⌉ of parents ∪ offspring, then the best offspring left.

    With ``share = 1`` this is (μ + λ) selection; the paper's coefficient is 1/2.
    """
    n = len(parents)
    merged = np.vstack([parents, offspring])
    f = np.concatenate([f_parents, f_offspring])
    k = min(n, math.ceil(share * n))
    order = np.argsort(f, kind="stable")
    elite = order[:k]
    rest = np.argsort(f_offspring, kind="stable") + n
    rest = rest[~np.isin(rest, elite)]
    keep = np.concatenate([elite, rest[: n - k]])
    return merged[keep], f[keep]
