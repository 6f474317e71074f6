"""Example (b): scipy's differential evolution as an optimizer plugin.

Run it beside the paper's algorithms in Table 1, from any folder::

    dualarm optimize --config table1 \
        --set 'experiment.extra_runs=[{label: DE,
            algorithm: "dualarm_cli.examples.de_plugin:solve"}]'

or, in the checkout, with ``--config examples/table1_with_de.yaml``. Its rows land in
``table1.csv``, its curve in Figure 5 and its median in ``REPORT.md`` (``dualarm report``).
"""

from scipy.optimize import differential_evolution

from dualarm_cli import SearchResult


def solve(fitness, bounds, rng, budget, settings):
    """The optimizer protocol: batched fitness, bounds, Generator, budget, settings."""
    n, popsize = len(bounds.lower), int(settings.get("popsize", 15))
    history = []
    res = differential_evolution(
        lambda x: fitness(x.T),  # vectorized: scipy passes (n, S), the fitness takes (S, n)
        list(zip(bounds.lower, bounds.upper, strict=True)),
        popsize=popsize,
        maxiter=max(1, budget // (popsize * n) - 1),
        vectorized=True,
        updating="deferred",
        polish=False,
        tol=0.0,
        seed=rng,
        callback=lambda intermediate_result: history.append(intermediate_result.fun),
    )
    return SearchResult(res.x, res.fun, res.nfev, history_best=history or None)
