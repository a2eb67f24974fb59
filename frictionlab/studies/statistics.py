"""Intervals and verdicts for noisy results: a result over noise seeds is a distribution, so it is
given as n, a mean and an interval, and a verdict is `holds`, `fails` or `undecided at n seeds`
when the interval straddles its criterion.

- `mean_interval(values)`: the Student t confidence interval of the mean of n i.i.d. values,
  mean ± t_{1−α/2, n−1} s/√n (s the sample standard deviation, ddof 1).
- `wilson(k, n)`: the Wilson score interval of a proportion (k of n runs diverged; Wilson 1927,
  Brown, Cai & DasGupta 2001 recommend it over the normal approximation for small n and p near
  0 or 1): (p̂ + z²/2n ± z √(p̂(1−p̂)/n + z²/4n²)) / (1 + z²/n), z = Φ⁻¹(1 − α/2).
- `quantile_interval(values, q)`: the distribution-free interval of the q-quantile from order
  statistics, [x_(l), x_(u)] with l, u the binomial(n, q) quantiles around n q (Hahn & Meeker,
  *Statistical Intervals*, 1991, §5.2): coverage at least the level, NaN bounds when n is too
  small to reach it.
- `judge(interval, criterion, below)`: `holds` when the whole interval is on the criterion's side,
  `fails` when the whole of it is on the other side, else `undecided at n seeds`.
- `tied(a, b)`: two intervals that overlap: their means cannot be told apart at that level.
- `difference_interval(a, b)`: Welch's t interval of mean(a) − mean(b) (unequal variances,
  Welch–Satterthwaite degrees of freedom): whether a is below b is `judge(it, 0)`.
- `best(intervals)` and `tied_with(best, intervals)`: the lowest mean, and every candidate whose
  interval overlaps it (what a "best" found over noise seeds has to be named with).

Levels are two-sided confidence levels (0.95 by default).
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from statistics import NormalDist
from typing import Any

import numpy as np

LEVEL = 0.95  # the confidence level of every interval unless told otherwise
HOLDS, FAILS, UNDECIDED = "holds", "fails", "undecided"


@dataclass(frozen=True)
class Interval:
    """An estimate from n values: `value` (the mean, or a proportion) within [low, high] at
    `level`; bounds are NaN where n is too small to give one."""

    n: int
    value: float
    low: float
    high: float
    level: float = LEVEL

    @property
    def half_width(self) -> float:
        return (self.high - self.low) / 2.0

    def __contains__(self, x: float) -> bool:
        return self.low <= x <= self.high

    def text(self, spec: str = ".4g", unit: str = "") -> str:
        """`mean [low, high] unit (n = …, 95 %)`."""
        u = f" {unit}" if unit else ""
        if math.isnan(self.low):
            return f"{self.value:{spec}}{u} (n = {self.n})"
        return (
            f"{self.value:{spec}} [{self.low:{spec}}, {self.high:{spec}}]{u} "
            f"(n = {self.n}, {self.level:.0%})"
        )


def t_quantile(p: float, dof: int) -> float:
    """The p-quantile of Student's t with `dof` degrees of freedom."""
    from scipy.stats import t  # deferred: scipy.stats takes about a second to import

    return float(t.ppf(p, dof))


def mean_interval(values: Iterable[float], level: float = LEVEL) -> Interval:
    """The t interval of the mean of the values that are not NaN (NaN bounds for n < 2; all NaN
    for n = 0)."""
    a = [float(v) for v in values if not math.isnan(v)]
    n = len(a)
    if n == 0:
        return Interval(0, math.nan, math.nan, math.nan, level)
    mean = math.fsum(a) / n
    if n == 1:
        return Interval(1, mean, math.nan, math.nan, level)
    s = math.sqrt(math.fsum((x - mean) ** 2 for x in a) / (n - 1))
    half = t_quantile(0.5 + level / 2.0, n - 1) * s / math.sqrt(n)
    return Interval(n, mean, mean - half, mean + half, level)


def quantile_interval(values: Iterable[float], q: float, level: float = LEVEL) -> Interval:
    """The q-quantile of the values that are not NaN (numpy's linear interpolation) and its
    order-statistic interval: the narrowest [x_(l), x_(u)] (1-based ranks) symmetric in
    probability with P(l ≤ B < u) ≥ level, B ~ binomial(n, q); NaN bounds when even [x_(1),
    x_(n)] covers less than the level."""
    from scipy.stats import binom  # deferred: scipy.stats takes about a second to import

    a = np.sort(np.asarray([float(v) for v in values if not math.isnan(v)]))
    n = a.size
    if n == 0:
        return Interval(0, math.nan, math.nan, math.nan, level)
    value = float(np.quantile(a, q))
    tail = (1.0 - level) / 2.0
    low_rank = int(binom.ppf(tail, n, q))  # P(B < l) <= tail for l = this rank
    high_rank = int(binom.ppf(1.0 - tail, n, q)) + 1
    while low_rank >= 1 and binom.cdf(high_rank - 1, n, q) - binom.cdf(low_rank - 1, n, q) < level:
        low_rank -= 1
    if low_rank < 1 or high_rank > n:
        return Interval(n, value, math.nan, math.nan, level)
    return Interval(n, value, float(a[low_rank - 1]), float(a[high_rank - 1]), level)


def wilson(k: int, n: int, level: float = LEVEL) -> Interval:
    """The Wilson score interval of the proportion k/n (NaN for n = 0)."""
    if n <= 0:
        return Interval(0, math.nan, math.nan, math.nan, level)
    if not 0 <= k <= n:
        raise ValueError(f"wilson: k = {k} of n = {n}")
    z = NormalDist().inv_cdf(0.5 + level / 2.0)
    p = k / n
    z2n = z * z / n
    centre = (p + z2n / 2.0) / (1.0 + z2n)
    half = z / (1.0 + z2n) * math.sqrt(p * (1.0 - p) / n + z2n / (4.0 * n))
    return Interval(n, p, max(0.0, centre - half), min(1.0, centre + half), level)


@dataclass(frozen=True)
class Verdict:
    """`holds`, `fails` or `undecided` of a criterion judged on an interval of n values."""

    word: str
    n: int

    def __str__(self) -> str:
        return f"undecided at {self.n} seeds" if self.word == UNDECIDED else self.word


def judge(interval: Interval, criterion: float, below: bool = True) -> Verdict:
    """Whether the quantity is below `criterion` (`below`, e.g. an error under a bound) or above
    it: `holds` when the whole interval is on that side, `fails` when the whole of it is on the
    other side, `undecided` when it straddles the criterion (or has no bounds: n < 2, unless the
    single value is all there is to judge and n = 1 is what was asked)."""
    low, high = interval.low, interval.high
    if math.isnan(low) or math.isnan(high):
        if interval.n == 1 and not math.isnan(interval.value):  # one deterministic value
            low = high = interval.value
        else:
            return Verdict(UNDECIDED, interval.n)
    inside = high < criterion if below else low > criterion
    outside = low >= criterion if below else high <= criterion
    word = HOLDS if inside else FAILS if outside else UNDECIDED
    return Verdict(word, interval.n)


def tied(a: Interval, b: Interval) -> bool:
    """Whether the two intervals overlap (their values cannot be told apart at their level)."""
    return a.low <= b.high and b.low <= a.high


def difference_interval(a: Iterable[float], b: Iterable[float], level: float = LEVEL) -> Interval:
    """Welch's t interval of mean(a) − mean(b) over the values that are not NaN:
    d ± t_{1−α/2, ν} √(s_a²/n_a + s_b²/n_b), ν = (s_a²/n_a + s_b²/n_b)² / Σ (s_i²/n_i)²/(n_i − 1)
    (B. L. Welch, Biometrika 34, 1947). n is the smaller sample's size; NaN bounds when a sample
    has fewer than two values. Two samples without spread give the exact difference (ν undefined,
    width 0)."""
    xa = [float(v) for v in a if not math.isnan(v)]
    xb = [float(v) for v in b if not math.isnan(v)]
    n = min(len(xa), len(xb))
    if not xa or not xb:
        return Interval(n, math.nan, math.nan, math.nan, level)
    ia, ib = mean_interval(xa, level), mean_interval(xb, level)
    d = ia.value - ib.value
    if len(xa) < 2 or len(xb) < 2:
        return Interval(n, d, math.nan, math.nan, level)
    va = math.fsum((x - ia.value) ** 2 for x in xa) / (len(xa) - 1) / len(xa)
    vb = math.fsum((x - ib.value) ** 2 for x in xb) / (len(xb) - 1) / len(xb)
    if va + vb == 0.0:
        return Interval(n, d, d, d, level)
    dof = (va + vb) ** 2 / (va * va / (len(xa) - 1) + vb * vb / (len(xb) - 1))
    half = t_quantile_real(0.5 + level / 2.0, dof) * math.sqrt(va + vb)
    return Interval(n, d, d - half, d + half, level)


def t_quantile_real(p: float, dof: float) -> float:
    """The p-quantile of Student's t with a real number of degrees of freedom (Welch)."""
    from scipy.stats import t  # deferred: scipy.stats takes about a second to import

    return float(t.ppf(p, dof))


def best(intervals: dict) -> Any:
    """The key of the lowest mean among `intervals` (key → Interval; NaN means left out); None
    when none has a mean."""
    candidates = {k: i for k, i in intervals.items() if not math.isnan(i.value)}
    return min(candidates, key=lambda k: candidates[k].value) if candidates else None


def tied_with(key: Any, intervals: dict) -> list:
    """The other keys whose interval overlaps that of `key` (in the order given): the candidates
    that cannot be told from it at their level."""
    chosen = intervals[key]
    return [k for k, i in intervals.items() if k != key and tied(chosen, i)]
