"""Confidence intervals (fuzzynav.stats) against scipy and against their coverage."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy import stats as ss

from fuzzynav.stats import bootstrap_mean_interval, paired_difference_interval, wilson_interval

# --------------------------------------------------------------------------- Wilson


@pytest.mark.parametrize("confidence", [0.8, 0.95, 0.99])
@pytest.mark.parametrize("n", [1, 2, 3, 7, 10, 25, 100])
def test_wilson_matches_scipy_for_every_count(n, confidence):
    """Oracle: scipy.stats.binomtest(k, n).proportion_ci(method="wilson"), k = 0..n."""
    for k in range(n + 1):
        ref = ss.binomtest(k, n).proportion_ci(confidence_level=confidence, method="wilson")
        low, high = wilson_interval(k, n, confidence)
        assert low == pytest.approx(ref.low, abs=1e-12)
        assert high == pytest.approx(ref.high, abs=1e-12)


def _wilson_closed_form(k: int, n: int, z: float) -> tuple[float, float]:
    """Wilson (1927) written as the roots of |p - k/n| = z sqrt(p (1 - p) / n)."""
    # (1 + z^2/n) p^2 - (2 k/n + z^2/n) p + (k/n)^2 = 0
    phat = k / n
    a = 1 + z * z / n
    b = -(2 * phat + z * z / n)
    c = phat * phat
    disc = math.sqrt(b * b - 4 * a * c)
    return (-b - disc) / (2 * a), (-b + disc) / (2 * a)


@given(n=st.integers(1, 500), data=st.data())
def test_wilson_is_the_root_pair_of_the_score_equation(n, data):
    k = data.draw(st.integers(0, n))
    low, high = wilson_interval(k, n)
    ref_low, ref_high = _wilson_closed_form(k, n, 1.959963984540054)
    assert low == pytest.approx(ref_low, abs=1e-12)
    assert high == pytest.approx(ref_high, abs=1e-12)
    assert 0.0 <= low <= k / n <= high <= 1.0
    # symmetric in successes and failures
    other_low, other_high = wilson_interval(n - k, n)
    assert other_low == pytest.approx(1 - high, abs=1e-12)
    assert other_high == pytest.approx(1 - low, abs=1e-12)


def test_wilson_edges():
    assert wilson_interval(0, 20)[0] == 0.0
    assert wilson_interval(20, 20)[1] == 1.0
    assert wilson_interval(0, 20)[1] > 0.0  # not empty, unlike the Wald interval
    assert all(math.isnan(x) for x in wilson_interval(0, 0))
    for bad in [(3, 2), (-1, 5), (1.5, 4)]:
        with pytest.raises(ValueError):
            wilson_interval(*bad)
    with pytest.raises(ValueError):
        wilson_interval(1, 2, confidence=1.0)
    # more trials, narrower interval at the same rate
    w = [np.subtract(*wilson_interval(n // 4, n)[::-1]) for n in (8, 40, 400)]
    assert w[0] > w[1] > w[2]


def test_wilson_coverage_is_close_to_95_percent():
    """Over all outcomes of Binomial(n, p), weighted by their probability."""
    for n, p in [(20, 0.1), (30, 0.5), (50, 0.8)]:
        cover = 0.0
        for k in range(n + 1):
            low, high = wilson_interval(k, n)
            if low <= p <= high:
                cover += ss.binom.pmf(k, n, p)
        assert 0.90 < cover < 0.99, (n, p, cover)


# --------------------------------------------------------------------------- bootstrap


def test_bootstrap_is_scipys_bca_with_the_seeded_generator():
    x = np.random.default_rng(1).exponential(size=25)
    ref = ss.bootstrap(
        (x,), np.mean, n_resamples=9999, method="BCa", rng=np.random.default_rng(7)
    ).confidence_interval
    low, high = bootstrap_mean_interval(x, seed=7)
    assert (low, high) == pytest.approx((ref.low, ref.high), rel=1e-12)


def test_bootstrap_is_deterministic_and_depends_on_the_seed():
    x = np.random.default_rng(2).normal(size=40)
    a = bootstrap_mean_interval(x, seed=0)
    assert bootstrap_mean_interval(list(x), seed=0) == a
    assert bootstrap_mean_interval(x, seed=1) != a
    assert a[0] < x.mean() < a[1]


def test_bootstrap_edge_cases():
    assert bootstrap_mean_interval([3.5]) == (3.5, 3.5)
    assert bootstrap_mean_interval([2.0] * 10) == (2.0, 2.0)
    assert all(math.isnan(v) for v in bootstrap_mean_interval([]))
    with pytest.raises(ValueError):
        bootstrap_mean_interval([1.0, float("nan")])
    low, high = bootstrap_mean_interval([0.0, 0.0, 0.0, 1.0])
    assert 0.0 <= low <= 0.25 <= high <= 1.0


@pytest.mark.parametrize(
    ("draw", "mean"),
    [
        (lambda g, n: g.normal(10.0, 2.0, n), 10.0),
        (lambda g, n: g.exponential(3.0, n), 3.0),  # skewed, like times to goal
    ],
)
def test_bootstrap_coverage(draw, mean):
    """About 95 % of intervals from independent samples contain the true mean."""
    g = np.random.default_rng(123)
    trials = 300
    hits = 0
    for i in range(trials):
        low, high = bootstrap_mean_interval(draw(g, 30), seed=i, n_resamples=999)
        hits += low <= mean <= high
    # binomial sd at 95 %, 300 trials: 1.3 %; BCa at n = 30 undercovers a little
    assert 0.88 <= hits / trials <= 0.99


# --------------------------------------------------------------------------- paired


def test_paired_interval_is_scipys_paired_bootstrap():
    g = np.random.default_rng(3)
    a = g.normal(size=30)
    b = a + 0.3 + g.normal(scale=0.2, size=30)
    mean, low, high = paired_difference_interval(a, b, seed=5)
    ref = ss.bootstrap(
        (a, b),
        lambda x, y, axis=-1: np.mean(x - y, axis=axis),
        paired=True,
        vectorized=True,
        n_resamples=9999,
        rng=np.random.default_rng(5),
    ).confidence_interval
    assert mean == pytest.approx(np.mean(a - b))
    assert (low, high) == pytest.approx((ref.low, ref.high), rel=1e-12)


def test_pairing_removes_the_shared_variation():
    """Planners on the same seeds: the hard seeds are hard for both."""
    g = np.random.default_rng(4)
    difficulty = g.normal(50.0, 10.0, size=40)  # per seed, shared
    a = difficulty + g.normal(0.0, 1.0, size=40)
    b = difficulty + 2.0 + g.normal(0.0, 1.0, size=40)
    mean, low, high = paired_difference_interval(a, b)
    unpaired = ss.bootstrap(
        (a, b),
        lambda x, y, axis=-1: np.mean(x, axis=axis) - np.mean(y, axis=axis),
        vectorized=True,
        n_resamples=2000,
        rng=np.random.default_rng(0),
    ).confidence_interval
    assert low < -2.0 < high < 0.0  # the true difference is -2, and it is significant
    assert mean == pytest.approx(np.mean(a) - np.mean(b))
    assert unpaired.low < 0.0 < unpaired.high  # ... which the unpaired interval misses
    assert (high - low) < 0.25 * (unpaired.high - unpaired.low)


def test_paired_coverage_and_errors():
    g = np.random.default_rng(9)
    hits = 0
    for i in range(200):
        shared = g.exponential(20.0, size=25)
        a, b = shared + g.normal(1.0, 1.0, 25), shared + g.normal(0.0, 1.0, 25)
        _, low, high = paired_difference_interval(a, b, seed=i, n_resamples=999)
        hits += low <= 1.0 <= high
    assert 0.88 <= hits / 200 <= 0.99
    with pytest.raises(ValueError):
        paired_difference_interval([1.0, 2.0], [1.0])
    assert all(math.isnan(v) for v in paired_difference_interval([], []))
