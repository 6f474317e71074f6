"""The verdict table's own rules: marginal figures, the claim over every trial, levels."""

from __future__ import annotations

import pytest

from dualarm_cli.report import verdicts as v


@pytest.mark.parametrize(
    ("value", "bound", "near"),
    [
        (0.00381, 0.004, True),
        (0.00419, 0.004, True),
        (0.00379, 0.004, False),
        (0.0043, 0.004, False),
    ],
)
def test_a_figure_within_five_percent_of_its_bound_is_marginal(value, bound, near):
    assert v.near_bound(value, bound) is near


def test_nan_is_never_near_a_bound():
    assert v.near_bound(float("nan"), 0.004) is False


@pytest.mark.parametrize("value", [0.0039996, 0.0040004, 0.00399999, 0.00397])
def test_a_marginal_figure_never_prints_as_its_bound(value):
    text = v.fmt_beside(value, 0.004)
    assert float(text) != 0.004
    assert (float(text) < 0.004) == (value < 0.004)  # the side of the bound is kept


def test_a_figure_equal_to_its_bound_prints_as_the_bound():
    assert float(v.fmt_beside(0.004, 0.004)) == 0.004


@pytest.mark.parametrize(("holds", "word"), [(12, "yes"), (0, "no"), (7, "partly")])
def test_a_claim_over_every_trial_counts_the_trials_that_hold(holds, word):
    trials = {"holds": holds, "trials": 12, "min": 0.00267, "max": 0.00533}
    ours, verdict = v._over_trials("0.0039 (best trial)", trials)
    assert verdict == word
    assert ours == f"0.0039 (best trial); holds in {holds} of 12 trials, 0.00267–0.00533"


@pytest.mark.parametrize(
    ("ours", "target", "word"),
    [
        (100.0, 100.0, "yes"),
        (110.0, 100.0, "yes"),
        (110.5, 100.0, "partly"),
        (125.0, 100.0, "partly"),
        (125.5, 100.0, "no"),
        (float("nan"), 100.0, v.MISSING),
    ],
)
def test_a_median_is_at_the_papers_level_within_ten_percent_partly_within_25(ours, target, word):
    assert v._level(ours, target) == word
