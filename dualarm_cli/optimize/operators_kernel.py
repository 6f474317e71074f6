"""The binary tournament of paper §3.2.1 compiled, drawing NumPy's numbers.

:func:`dualarm_cli.optimize.operators.tournament` fills N slots one by one; each slot asks
NumPy for two distinct candidates among those not yet copied ``max_copies`` times
(``Generator.choice(eligible, 2, replace=False)``), and that call's Python overhead made
the selection a tenth of an improved-GA trial. Here the same loop runs compiled, and the
two candidates are drawn as ``choice`` draws them for a sample of two (Floyd's algorithm,
then a shuffle of the pair): ``i0`` uniform in [0, m − 2], ``i1`` in [0, m − 1] (m − 1 if
it equals ``i0``), and a uniform bit that swaps them. Each draw is ``Generator.integers``,
which numba implements on the generator's own bit stream, so the winners and the state
the generator is left in are NumPy's (tested against the reference on thousands of
populations). Numba imports with this module, on the first tournament.
"""

from __future__ import annotations

import numpy as np

from dualarm_cli.runtime.jit import kernel


@kernel
def tournament_compiled(f, max_copies, rng):  # pragma: no cover
    """Winner indices (N,) of N binary tournaments over ``f`` (N,), each ≤ ``max_copies``."""
    n = f.shape[0]
    copies = np.zeros(n, np.int64)
    out = np.empty(n, np.int64)
    eligible = np.arange(n)
    m = n
    for slot in range(n):
        if m == 1:
            winner = eligible[0]
        else:
            i0 = rng.integers(0, m - 1)
            i1 = rng.integers(0, m)
            if i1 == i0:
                i1 = m - 1
            if rng.integers(0, 2) == 0:
                i0, i1 = i1, i0
            a, b = eligible[i0], eligible[i1]
            winner = a if f[a] <= f[b] else b
        copies[winner] += 1
        out[slot] = winner
        if copies[winner] >= max_copies:  # drop the winner, keep the others' order
            k = 0
            for i in range(m):
                if eligible[i] != winner:
                    eligible[k] = eligible[i]
                    k += 1
            m = k
    return out
