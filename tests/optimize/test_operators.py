"""Genetic operators of §3.2.1 (and the SGA's textbook ones)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from dualarm_cli.optimize import operators as op
from dualarm_cli.optimize.result import Bounds

BOUNDS = Bounds.uniform(8, 0.05, 1.0)


def _compiled(f, max_copies, rng):
    from dualarm_cli.optimize.operators_kernel import tournament_compiled

    return tournament_compiled(np.asarray(f, float), max_copies, rng)


#: The Python definition and the compiled tournament: every property is checked on both.
TOURNAMENTS = pytest.mark.parametrize("tournament", [op.tournament_reference, _compiled])


@TOURNAMENTS
@settings(max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), copies=st.integers(1, 3))
def test_tournament_caps_copies(tournament, seed, copies):
    rng = np.random.default_rng(seed)
    f = rng.random(30)
    sel = tournament(f, copies, rng)
    assert len(sel) == 30 and np.bincount(sel).max() <= copies


@TOURNAMENTS
def test_tournament_prefers_better(tournament):
    rng = np.random.default_rng(0)
    f = np.arange(30.0)
    assert np.mean(tournament(f, 2, rng)) < 14.5


@TOURNAMENTS
def test_tournament_first_slot_is_a_uniform_pair(tournament):
    """Before any cap binds, a binary tournament of two distinct uniform candidates picks
    the candidate of rank r (0 best) with probability 2 (n − 1 − r) / (n (n − 1))."""
    n, draws, rng = 6, 10000, np.random.default_rng(3)
    f = np.arange(float(n))
    first = [tournament(f, 2, rng)[0] for _ in range(draws)]
    freq = np.bincount(first, minlength=n) / draws
    expect = 2 * (n - 1 - np.arange(n)) / (n * (n - 1))
    sigma = np.sqrt(expect * (1 - expect) / draws)
    assert np.all(np.abs(freq - expect) <= 4 * sigma + 1e-12)


@TOURNAMENTS
def test_tournament_fills_every_slot_from_the_last_eligible(tournament):
    """With a cap of 1 the N slots are a permutation: the last slot takes the one left."""
    for s in range(50):
        sel = tournament(np.random.default_rng(s).random(7), 1, np.random.default_rng(s))
        assert sorted(sel) == list(range(7))


def test_the_compiled_tournament_draws_numpys_numbers():
    """Same winners and the generator left in the same state as the Python definition, on
    populations of 2–40 with ties, NaN and caps 1–3 (the GA's random stream is unchanged)."""
    for s in range(1500):
        g = np.random.default_rng(s)
        n, cap = int(g.integers(2, 41)), int(g.integers(1, 4))
        f = g.random(n)
        if s % 3 == 0:
            f = np.round(4 * f)  # ties: the first of the pair wins
        if s % 7 == 0:
            f[g.integers(0, n)] = np.nan
        r1, r2 = np.random.default_rng(s + 10**6), np.random.default_rng(s + 10**6)
        assert np.array_equal(op.tournament_reference(f, cap, r1), _compiled(f, cap, r2)), s
        assert r1.bit_generator.state == r2.bit_generator.state, s


@pytest.mark.parametrize("bits", [np.random.Philox, np.random.SFC64, np.random.MT19937])
def test_the_compiled_tournament_draws_numpys_numbers_from_other_bit_generators(bits):
    for s in range(100):
        f = np.random.default_rng(s).random(30)
        r1, r2 = np.random.Generator(bits(s)), np.random.Generator(bits(s))
        assert np.array_equal(op.tournament_reference(f, 2, r1), _compiled(f, 2, r2)), s
        assert r1.random() == r2.random(), s


def test_tournament_follows_the_backend_switch(monkeypatch):
    f = np.random.default_rng(0).random(30)
    for backend in ("numba", "numpy"):
        monkeypatch.setenv("DUALARM_KERNEL", backend)
        got = op.tournament(f, 2, np.random.default_rng(4))
        assert np.array_equal(got, op.tournament_reference(f, 2, np.random.default_rng(4)))


def test_arithmetic_crossover_eq10():
    rng = np.random.default_rng(1)
    pop = BOUNDS.sample(rng, 10)
    out, changed = op.arithmetic_crossover(pop, 1.0, rng)
    assert len(changed) == 10
    assert np.all(out >= pop.min(axis=0) - 1e-12) and np.all(out <= pop.max(axis=0) + 1e-12)
    # each pair keeps its sum gene by gene (v1 + v2 = x1 + x2)
    assert np.isclose(out.sum(), pop.sum())


def test_one_point_crossover_swaps_genes():
    rng = np.random.default_rng(2)
    pop = BOUNDS.sample(rng, 6)
    out, _ = op.one_point_crossover(pop, 1.0, rng)
    assert sorted(out.ravel()) == sorted(pop.ravel())


@settings(max_examples=30, deadline=None)
@given(
    seed=st.integers(0, 2**31 - 1),
    gen=st.integers(0, 100),
    form=st.sampled_from(["printed", "michalewicz"]),
)
def test_mutations_stay_in_bounds(seed, gen, form):
    rng = np.random.default_rng(seed)
    pop = BOUNDS.sample(rng, 20)
    for out, rows in (
        op.eq11_mutation(pop, 0.5, gen, 100, BOUNDS, rng, form),
        op.uniform_mutation(pop, 0.5, BOUNDS, rng),
    ):
        assert np.all(out >= 0.05) and np.all(out <= 1.0)
        changed = np.flatnonzero(np.any(out != pop, axis=1))
        assert set(changed) <= set(rows)
        assert np.all(np.sum(out != pop, axis=1) <= 1)


class RecordingGenerator:
    """A seeded Generator that remembers every draw, so a test can redo the formula by hand."""

    def __init__(self, seed: int):
        self._rng = np.random.default_rng(seed)
        self.draws: list[tuple[str, np.ndarray]] = []

    def __getattr__(self, name):
        method = getattr(self._rng, name)

        def recorded(*args, **kwargs):
            out = method(*args, **kwargs)
            self.draws.append((name, np.array(out, copy=True)))
            return out

        return recorded

    def of(self, name: str) -> list[np.ndarray]:
        return [d for n, d in self.draws if n == name]


def eq11_by_hand(x, lo, hi, gen, gen_max, r1, form):
    """One gene of eq (11) in plain floats, written from the paper (and docs/optimize.md)."""
    fp = (1.0 - gen / gen_max) ** 2
    if form == "printed":  # v = |x3 + (x3 − xmax) f(p)| if r1 > 0.5 else |x3 + (xmin − x3) f(p)|
        v = abs(x + (x - hi) * fp) if r1 > 0.5 else abs(x + (lo - x) * fp)
    else:  # Michalewicz's non-uniform mutation: towards xmax or towards xmin
        v = x + (hi - x) * fp if r1 > 0.5 else x - (x - lo) * fp
    return min(max(v, lo), hi)


#: Bounds wide enough that the printed upper branch goes negative (the abs matters) and
#: that the clip to the bounds acts on some genes and not on others.
WIDE = Bounds(np.array([0.05, 0.2, 0.5, 0.05, 0.3, 0.05]), np.array([1.0, 3.0, 2.0, 0.4, 0.9, 5.0]))


@pytest.mark.parametrize("form", ["printed", "michalewicz"])
@pytest.mark.parametrize("gen", [0, 17, 50, 99, 100])
def test_eq11_each_branch_matches_the_formula_on_the_same_draws(form, gen):
    """Every mutated gene equals eq (11) redone by hand from the very draws the operator made.

    Guards against a wrong sign or bound in either branch, a swapped r1 comparison, a wrong
    f(p), a lost abs() or clip; the earlier check passed through an ``or`` almost always true.
    """
    seen = set()
    for seed in range(8):
        rng = RecordingGenerator(seed)
        pop = WIDE.sample(np.random.default_rng(100 + seed), 40)
        out, rows = op.eq11_mutation(pop, 0.7, gen, 100, WIDE, rng, form)
        picked, r1 = rng.of("random")  # first: who mutates; last: r1 of each mutant
        (cols,) = rng.of("integers")
        np.testing.assert_array_equal(rows, np.flatnonzero(picked < 0.7))
        assert len(cols) == len(r1) == len(rows) > 0
        expect = pop.copy()
        for i, c, r in zip(rows, cols, r1, strict=True):
            expect[i, c] = eq11_by_hand(pop[i, c], WIDE.lower[c], WIDE.upper[c], gen, 100, r, form)
            seen.add(bool(r > 0.5))
        np.testing.assert_allclose(out, expect, rtol=0, atol=1e-15)
    assert seen == {True, False}  # both branches were exercised


class StubGenerator:
    """Hands out fixed uniforms: first all 0 (every row mutates), then ``r1``; gene 0 always."""

    def __init__(self, r1):
        self._uniforms = [None, np.asarray(r1, float)]

    def random(self, n):
        u = self._uniforms.pop(0)
        return np.zeros(n) if u is None else u[:n]

    def integers(self, low, high, size):
        return np.zeros(size, int)


@pytest.mark.parametrize(
    ("form", "x", "lo", "hi", "gen", "r1", "v"),
    [
        ("printed", 0.3, 0.05, 1.0, 0, 0.9, 0.4),  # |0.3 + (0.3 − 1)| = |−0.4|: abs acts
        ("printed", 0.1, 0.05, 5.0, 0, 0.9, 4.8),  # |0.1 + (0.1 − 5)|
        ("printed", 0.8, 0.05, 1.0, 50, 0.6, 0.75),  # 0.8 + (0.8 − 1)·0.25
        ("printed", 0.3, 0.05, 1.0, 0, 0.1, 0.05),  # 0.3 + (0.05 − 0.3): x_min
        ("printed", 0.45, 0.05, 1.0, 50, 0.4, 0.35),  # 0.45 + (0.05 − 0.45)·0.25
        ("printed", 0.06, 0.05, 1.0, 0, 0.9, 0.88),  # |0.06 − 0.94|
        ("printed", 0.52, 0.05, 1.0, 0, 0.9, 0.05),  # |0.52 − 0.48| = 0.04: clipped to x_min
        ("michalewicz", 0.2, 0.05, 1.0, 50, 0.9, 0.4),  # 0.2 + (1 − 0.2)·0.25
        ("michalewicz", 0.2, 0.05, 1.0, 50, 0.1, 0.1625),  # 0.2 − (0.2 − 0.05)·0.25
        ("michalewicz", 0.2, 0.05, 1.0, 0, 0.9, 1.0),  # to x_max
    ],
)
def test_eq11_on_hand_worked_genes(form, x, lo, hi, gen, r1, v):
    """Eq (11) on single genes worked out by hand, the branch chosen by a stubbed r1."""
    bounds = Bounds(np.array([lo]), np.array([hi]))
    out, rows = op.eq11_mutation(np.array([[x]]), 0.5, gen, 100, bounds, StubGenerator([r1]), form)
    assert list(rows) == [0]
    assert out[0, 0] == pytest.approx(v, abs=1e-12)
    assert eq11_by_hand(x, lo, hi, gen, 100, r1, form) == pytest.approx(v, abs=1e-12)


def test_eq11_vanishes_at_the_last_generation():
    """f(p) = 0 at gen = gen_max: no gene moves, in either form."""
    pop = BOUNDS.sample(np.random.default_rng(3), 50)
    for form in ("printed", "michalewicz"):
        same, _ = op.eq11_mutation(pop, 1.0, 100, 100, BOUNDS, np.random.default_rng(4), form)
        np.testing.assert_array_equal(same, pop)


def test_roulette_picks_in_proportion_to_one_over_f():
    """SGA minimizes: roulette must favour small f, each index drawn with probability ∝ 1/f.

    60 000 seeded draws; picking on f (or on 1/f²) puts the group shares far outside 1 %.
    """
    f = np.tile([1.0, 2.0, 4.0, 8.0], 15_000)
    group = np.tile(np.arange(4), 15_000)
    picks = op.roulette(f, np.random.default_rng(11))
    assert picks.shape == f.shape and picks.min() >= 0 and picks.max() < len(f)
    share = np.bincount(group[picks], minlength=4) / len(picks)
    expect = np.array([1, 1 / 2, 1 / 4, 1 / 8]) / (1 + 1 / 2 + 1 / 4 + 1 / 8)
    np.testing.assert_allclose(share, expect, atol=0.01)


def test_elite_retention():
    parents, offspring = np.arange(8.0)[:, None], 10 + np.arange(8.0)[:, None]
    fp, fo = np.arange(8.0), np.arange(8.0) + 0.5
    _, f = op.elite_retention(parents, fp, offspring, fo, 0.5)
    assert list(f[:4]) == [0.0, 0.5, 1.0, 1.5]
    assert set(f[4:]) == {2.5, 3.5, 4.5, 5.5}  # best offspring not already taken
    _, ff = op.elite_retention(parents, fp, offspring, fo, 1.0)
    assert list(ff) == sorted(np.concatenate([fp, fo]))[:8]
