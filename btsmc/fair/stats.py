"""The bench's statistics over draws: a mean with its bootstrap interval, the CVaR of the worst
draws, a rate with its Wilson interval, and a paired difference with its Wilcoxon p-value.

Every function takes plain numbers (a sequence of floats, counts) and returns plain numbers, so
that a reader can recompute any cell of a bench's summary from its per-draw CSV with
scipy.stats (docs/fair.md#the-numbers). A bootstrap draws its resamples from
`numpy.random.default_rng(seed)`, made afresh for every interval: the same values and seed give
the same interval, bit for bit.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

BOOTSTRAP_METHOD = "BCa"
BOOTSTRAP_RESAMPLES = 9999
CVAR_SHARE = 0.1
"""the CVaR's tail: the worst 10 % of the draws"""


@dataclass(frozen=True)
class Interval:
    """A point estimate with its confidence interval [low, high] (NaN when there is none)."""

    value: float
    low: float
    high: float


def mean_interval(
    values: Sequence[float],
    confidence: float,
    seed: int,
    resamples: int = BOOTSTRAP_RESAMPLES,
) -> Interval:
    """The mean of `values` with its bootstrap interval (scipy.stats.bootstrap, method BCa,
    `resamples` resamples from default_rng(seed)).

    No values: all NaN. One value, or values all equal (no spread to resample): the interval is
    the mean itself when they are equal, NaN for a single value."""
    x = np.asarray(values, dtype=float)
    if x.size == 0:
        return Interval(math.nan, math.nan, math.nan)
    mean = float(np.mean(x))
    if x.size == 1:
        return Interval(mean, math.nan, math.nan)
    if np.all(x == x[0]):
        return Interval(mean, mean, mean)
    from scipy.stats import bootstrap

    with warnings.catch_warnings():  # a degenerate resample: its NaN interval says so
        warnings.simplefilter("ignore")
        res = bootstrap(
            (x,),
            np.mean,
            n_resamples=resamples,
            confidence_level=confidence,
            method=BOOTSTRAP_METHOD,
            rng=np.random.default_rng(seed),
        )
    ci = res.confidence_interval
    return Interval(mean, float(ci.low), float(ci.high))


def cvar(values: Sequence[float], share: float = CVAR_SHARE) -> float:
    """The conditional value at risk of the worst `share` of `values` (larger is worse): the
    mean of the ceil(share * n) largest values; NaN for no values."""
    x = np.sort(np.asarray(values, dtype=float))
    if x.size == 0:
        return math.nan
    tail = max(1, math.ceil(share * x.size - 1e-9))
    return float(np.mean(x[-tail:]))


def wilson_interval(successes: int, trials: int, confidence: float) -> Interval:
    """The rate successes / trials with its Wilson score interval (Wilson 1927):
    (p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n), z the two-sided normal
    quantile of `confidence`. No trials: all NaN."""
    if trials <= 0:
        return Interval(math.nan, math.nan, math.nan)
    from scipy.stats import norm

    n = float(trials)
    p = successes / n
    z = float(norm.ppf(0.5 + confidence / 2.0))
    z2 = z * z
    centre = (p + z2 / (2.0 * n)) / (1.0 + z2 / n)
    half = z / (1.0 + z2 / n) * math.sqrt(p * (1.0 - p) / n + z2 / (4.0 * n * n))
    return Interval(p, max(0.0, centre - half), min(1.0, centre + half))


@dataclass(frozen=True)
class PairedDifference:
    """The mean of paired differences (entrant minus baseline, draw by draw) with its bootstrap
    interval, and the two-sided Wilcoxon signed-rank p-value of the differences."""

    mean: Interval
    p_value: float
    pairs: int


def paired_difference(
    values: Sequence[float],
    baseline: Sequence[float],
    confidence: float,
    seed: int,
    resamples: int = BOOTSTRAP_RESAMPLES,
) -> PairedDifference:
    """`values[i] - baseline[i]` over the pairs: the mean with its bootstrap interval
    (`mean_interval`) and the Wilcoxon signed-rank test's two-sided p-value
    (scipy.stats.wilcoxon, zero differences dropped; 1.0 when every difference is zero, NaN
    for no pairs)."""
    d = np.asarray(values, dtype=float) - np.asarray(baseline, dtype=float)
    interval = mean_interval(d, confidence, seed, resamples)
    if d.size == 0:
        return PairedDifference(interval, math.nan, 0)
    if np.all(d == 0.0):
        return PairedDifference(interval, 1.0, int(d.size))
    from scipy.stats import wilcoxon

    with warnings.catch_warnings():  # few pairs: scipy warns the normal approximation is rough
        warnings.simplefilter("ignore")
        p = float(wilcoxon(d).pvalue)
    return PairedDifference(interval, p, int(d.size))
