"""Confidence intervals for the benchmark: Wilson intervals of rates, bootstrap intervals
of means, and paired bootstrap intervals of differences between planners.

Pure functions of their arguments. Bootstrap intervals use :func:`scipy.stats.bootstrap`
with a generator seeded from the ``seed`` argument, so the same data and seed always give
the same interval. ``docs/metrics.md`` says which metric gets which interval.

scipy is an optional dependency (the ``report`` extra), imported when an interval is
first computed.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from fuzzynav.extras import require

__all__ = [
    "BOOTSTRAP_RESAMPLES",
    "CONFIDENCE",
    "bootstrap_mean_interval",
    "paired_difference_interval",
    "wilson_interval",
]

#: Confidence level of every interval of the benchmark.
CONFIDENCE = 0.95

#: Number of bootstrap resamples.
BOOTSTRAP_RESAMPLES = 9999


def _scipy_stats() -> Any:
    """``scipy.stats``, or :class:`~fuzzynav.extras.MissingExtraError` naming the extra."""
    return require("scipy.stats", "confidence intervals (fuzzynav report)")


def wilson_interval(successes: int, n: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Wilson score interval of a binomial proportion (Wilson 1927), without continuity
    correction.

    With ``p = k / n`` and ``z`` the two-sided normal quantile of ``confidence``::

        centre = (p + z^2 / (2 n)) / (1 + z^2 / n)
        half   = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / (4 n^2))

    Unlike the normal (Wald) interval it stays inside [0, 1] and is not empty at
    ``k = 0`` or ``k = n``.

    Parameters
    ----------
    successes : number of successes k, 0 <= k <= n
    n : number of trials
    confidence : confidence level in (0, 1)

    Returns
    -------
    (low, high)
        ``(nan, nan)`` when ``n = 0``.

    Examples
    --------
    >>> low, high = wilson_interval(0, 10)
    >>> low, round(high, 4)
    (0.0, 0.2775)
    """
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    k, trials = int(successes), int(n)
    if k != successes or trials != n or not 0 <= k <= trials:
        raise ValueError(f"need whole numbers 0 <= successes <= n, got {successes}, {n}")
    if trials == 0:
        return math.nan, math.nan
    z = float(_scipy_stats().norm.ppf(0.5 + confidence / 2.0))
    p = k / trials
    z2n = z * z / trials
    centre = (p + z2n / 2.0) / (1.0 + z2n)
    half = z / (1.0 + z2n) * math.sqrt(p * (1.0 - p) / trials + z2n / (4.0 * trials))
    # At k = 0 (k = n) the bound is 0 (1) exactly; rounding could leave 1e-17.
    low = 0.0 if k == 0 else max(0.0, centre - half)
    high = 1.0 if k == trials else min(1.0, centre + half)
    return low, high


def _rng(seed: int) -> np.random.Generator:
    return np.random.default_rng(np.random.SeedSequence(seed))


def _mean_statistic(x: NDArray[np.float64], axis: int = -1) -> NDArray[np.float64]:
    return np.mean(x, axis=axis)


def bootstrap_mean_interval(
    values: Sequence[float] | ArrayLike,
    *,
    seed: int = 0,
    confidence: float = CONFIDENCE,
    n_resamples: int = BOOTSTRAP_RESAMPLES,
) -> tuple[float, float]:
    """Bootstrap confidence interval of the mean of ``values`` (BCa, Efron 1987).

    Deterministic: the resampling generator is seeded from ``seed``.

    Parameters
    ----------
    values : 1-D sample (NaN not allowed)
    seed : seed of the resampling generator
    confidence : confidence level in (0, 1)
    n_resamples : number of bootstrap resamples

    Returns
    -------
    (low, high)
        ``(nan, nan)`` for an empty sample; ``(x, x)`` when every value is ``x`` (the
        bootstrap distribution is a point).

    Examples
    --------
    >>> bootstrap_mean_interval([2.0, 2.0, 2.0])
    (2.0, 2.0)
    """
    x = np.asarray(values, dtype=float).ravel()
    if np.isnan(x).any():
        raise ValueError("values must not contain NaN")
    if x.size == 0:
        return math.nan, math.nan
    if np.all(x == x[0]):
        return float(x[0]), float(x[0])
    res = _scipy_stats().bootstrap(
        (x,),
        _mean_statistic,
        n_resamples=n_resamples,
        confidence_level=confidence,
        method="BCa",
        vectorized=True,
        rng=_rng(seed),
    )
    low, high = float(res.confidence_interval.low), float(res.confidence_interval.high)
    if not (math.isfinite(low) and math.isfinite(high)):  # pragma: no cover - BCa degenerate
        res = _scipy_stats().bootstrap(
            (x,),
            _mean_statistic,
            n_resamples=n_resamples,
            confidence_level=confidence,
            method="percentile",
            vectorized=True,
            rng=_rng(seed),
        )
        low, high = float(res.confidence_interval.low), float(res.confidence_interval.high)
    return low, high


def paired_difference_interval(
    a: Sequence[float] | ArrayLike,
    b: Sequence[float] | ArrayLike,
    *,
    seed: int = 0,
    confidence: float = CONFIDENCE,
    n_resamples: int = BOOTSTRAP_RESAMPLES,
) -> tuple[float, float, float]:
    """Mean of ``a - b`` over paired samples and its bootstrap confidence interval.

    ``a[i]`` and ``b[i]`` are two planners' values on the same task (same family,
    parameters and seed); resampling draws whole pairs, so what the two planners share
    (the same hard seed) cancels out. This is the interval of the mean of the
    differences ``a - b`` (:func:`bootstrap_mean_interval`).

    Parameters
    ----------
    a, b : 1-D samples of the same length
    seed, confidence, n_resamples : as :func:`bootstrap_mean_interval`

    Returns
    -------
    (mean_difference, low, high)
        nan for empty samples.

    Examples
    --------
    >>> paired_difference_interval([1.0, 2.0, 3.0], [0.5, 1.5, 2.5])
    (0.5, 0.5, 0.5)
    """
    xa = np.asarray(a, dtype=float).ravel()
    xb = np.asarray(b, dtype=float).ravel()
    if xa.shape != xb.shape:
        raise ValueError(f"paired samples differ in length: {xa.size} and {xb.size}")
    diff = xa - xb
    low, high = bootstrap_mean_interval(
        diff, seed=seed, confidence=confidence, n_resamples=n_resamples
    )
    mean = float(diff.mean()) if diff.size else math.nan
    return mean, low, high
