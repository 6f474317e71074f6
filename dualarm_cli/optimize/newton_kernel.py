"""The bookkeeping of one eq (12) iteration (paper §3.2.3) compiled, for the printed mode.

:func:`dualarm_cli.optimize.newton._printed` spends, besides its fitness calls, some twenty
NumPy calls per iteration on arrays of one population (the step, its clip, the revisits,
the rows still to evaluate, the batch, the best point seen); :func:`step` and :func:`take`
do the same element by element, in one call each, with the same IEEE operations
(subtraction, division, comparison, addition of δ): the same iterates and values
to the last bit (tested against the NumPy loop). NumPy's error model: a zero divisor gives
±inf or NaN as in NumPy, which the step then replaces by the iterate itself.
"""

from __future__ import annotations

import numpy as np

from dualarm_cli.runtime.jit import lane_kernel


@lane_kernel
def step(
    x,
    fx,
    f_plus,
    delta,
    lo,
    hi,
    seen_x,
    seen_f,
    n_seen,
    base,
    cols,
    plus,
    x_new,
    f_new,
    todo,
    batch,
):  # pragma: no cover
    """One iterate of eq (12) for every individual, and the batch to evaluate.

    ``x_new = clip(x − fx / ((f_plus − fx) / δ), lo, hi)`` (x where that is not finite);
    ``f_new`` the value of an earlier iterate at the same point (rows 0..n_seen − 1 of
    ``seen_x``, ``seen_f``, first match), else NaN, and those rows' indices in ``todo``.
    ``batch`` receives the rows of ``base`` (N, d) still to evaluate with their gene
    ``cols`` set to the new iterate, then, with ``plus``, every row at the iterate + δ.

    Returns:
        The number k of rows still to evaluate (batch rows 0..k − 1; then N more with
        ``plus``).
    """
    N, d = base.shape
    k = 0
    for i in range(N):
        v = x[i] - fx[i] / ((f_plus[i] - fx[i]) / delta)
        if not np.isfinite(v):
            v = x[i]
        v = min(max(v, lo[i]), hi[i])
        x_new[i] = v
        f = np.nan
        for s in range(n_seen):  # revisits cost nothing
            if np.isnan(f) and v == seen_x[s, i]:
                f = seen_f[s, i]
        f_new[i] = f
        if np.isnan(f):
            todo[k] = i
            k += 1
    for t in range(k):
        i = todo[t]
        for c in range(d):
            batch[t, c] = base[i, c]
        batch[t, cols[i]] = x_new[i]
    if plus:
        for i in range(N):
            for c in range(d):
                batch[k + i, c] = base[i, c]
            batch[k + i, cols[i]] = x_new[i] + delta
    return k


@lane_kernel
def take(values, k, todo, plus, x_new, f_new, f_plus, best_x, best_f):  # pragma: no cover
    """The batch's values into ``f_new`` (rows ``todo[:k]``) and, with ``plus``, ``f_plus``;
    then the best point seen per individual (a strictly lower f replaces it)."""
    N = x_new.shape[0]
    for t in range(k):
        f_new[todo[t]] = values[t]
    if plus:
        for i in range(N):
            f_plus[i] = values[k + i]
    for i in range(N):
        if f_new[i] < best_f[i]:
            best_x[i] = x_new[i]
            best_f[i] = f_new[i]
