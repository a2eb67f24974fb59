"""Intervals and verdicts (frictionlab.studies.statistics) against known values and coverage."""

import math

import numpy as np
import pytest

from frictionlab.studies.statistics import (
    FAILS,
    HOLDS,
    UNDECIDED,
    Interval,
    best,
    difference_interval,
    judge,
    mean_interval,
    tied,
    tied_with,
    wilson,
)


def test_wilson_interval_matches_the_published_values():
    """Brown, Cai & DasGupta (2001) and Newcombe (1998, method 3) give, at 95 %: 0 of 10 →
    [0, 0.2775], 1 of 10 → [0.0179, 0.4042], 5 of 10 → [0.2366, 0.7634]."""
    for k, n, low, high in [(0, 10, 0.0, 0.2775), (1, 10, 0.0179, 0.4042), (5, 10, 0.2366, 0.7634)]:
        w = wilson(k, n)
        assert w.value == k / n
        assert w.low == pytest.approx(low, abs=1e-4) and w.high == pytest.approx(high, abs=1e-4)


def test_wilson_is_symmetric_and_narrows_as_one_over_root_n():
    a, b = wilson(3, 20), wilson(17, 20)
    assert a.low == pytest.approx(1 - b.high) and a.high == pytest.approx(1 - b.low)
    w100, w10000 = wilson(50, 100), wilson(5000, 10000)
    # half width ≈ z √(p(1−p)/n) for large n: 100× the runs, a tenth of the width (to z²/n)
    assert w100.half_width / w10000.half_width == pytest.approx(10.0, rel=0.03)


def test_mean_interval_is_student_t():
    """Two values 0 and 1: mean 0.5, s = 1/√2, t_{0.975, 1} = 12.7062 → half width 6.3531."""
    i = mean_interval([0.0, 1.0])
    assert i.n == 2 and i.value == 0.5
    assert i.half_width == pytest.approx(12.7062047 / 2, rel=1e-6)
    assert math.isnan(mean_interval([1.0]).low) and mean_interval([1.0]).value == 1.0
    assert mean_interval([math.nan, 2.0, 4.0]).n == 2  # NaN values are left out


def test_mean_interval_covers_the_mean_at_its_level():
    """Over 4000 samples of 5 normal values, the 95 % interval covers the true mean in
    95 % ± 1 % of them (3 binomial standard deviations: 0.34 %·3)."""
    rng = np.random.Generator(np.random.PCG64(7))
    hits = sum(3.0 in mean_interval(rng.normal(3.0, 2.0, 5)) for _ in range(4000))
    assert abs(hits / 4000 - 0.95) < 0.01


def test_verdicts_hold_fail_or_stay_undecided():
    below = Interval(20, 0.10, 0.08, 0.12)
    assert judge(below, 0.15).word == HOLDS
    assert judge(below, 0.05).word == FAILS
    straddles = judge(below, 0.11)
    assert straddles.word == UNDECIDED and str(straddles) == "undecided at 20 seeds"
    assert judge(below, 0.05, below=False).word == HOLDS  # above 0.05: the whole interval is
    assert judge(Interval(1, 0.1, math.nan, math.nan), 0.2).word == HOLDS  # one exact value
    assert judge(Interval(0, math.nan, math.nan, math.nan), 0.2).word == UNDECIDED


def test_tied_intervals_overlap():
    assert tied(Interval(5, 1.0, 0.9, 1.1), Interval(5, 1.15, 1.05, 1.25))
    assert not tied(Interval(5, 1.0, 0.9, 1.1), Interval(5, 1.3, 1.2, 1.4))


def test_welch_difference_interval_matches_the_textbook_case():
    """a = (1, 2, 3), b = (4, 6, 8): d = −4, SE² = 1/3 + 4/3 = 5/3, ν = (5/3)² / ((1/3)²/2 +
    (4/3)²/2) = 2.9412, t_{0.975, 2.9412} = 3.2188 → half width 4.1554: the interval reaches
    above 0, so "a below b" is undecided at 3 seeds; b shifted by 6 makes it hold."""
    d = difference_interval([1.0, 2.0, 3.0], [4.0, 6.0, 8.0])
    assert d.value == -4.0
    assert d.half_width == pytest.approx(3.2188 * math.sqrt(5 / 3), rel=1e-4)
    assert str(judge(d, 0.0)) == "undecided at 3 seeds"
    assert judge(difference_interval([1.0, 2.0, 3.0], [10.0, 12.0, 14.0]), 0.0).word == HOLDS
    assert judge(difference_interval([1.0, 1.1], [1.05, 0.95]), 0.0).word == UNDECIDED
    exact = difference_interval([2.0, 2.0], [1.0, 1.0])
    assert (exact.low, exact.high) == (1.0, 1.0)


def test_welch_covers_the_true_difference_at_its_level():
    """Unequal variances and sizes (n = 5 and 12, σ = 1 and 4): 95 % ± 1.1 % coverage over 4000
    draws (Welch's interval is approximate; 3 binomial standard deviations)."""
    rng = np.random.Generator(np.random.PCG64(11))
    hits = sum(
        -2.0 in difference_interval(rng.normal(1.0, 1.0, 5), rng.normal(3.0, 4.0, 12))
        for _ in range(4000)
    )
    assert abs(hits / 4000 - 0.95) < 0.011


def test_the_best_and_the_cells_tied_with_it():
    cells = {
        "a": Interval(20, 0.10, 0.09, 0.11),
        "b": Interval(20, 0.105, 0.100, 0.110),  # overlaps a
        "c": Interval(20, 0.13, 0.12, 0.14),  # does not
        "d": Interval(0, math.nan, math.nan, math.nan),  # every seed diverged: no mean
    }
    assert best(cells) == "a" and tied_with("a", cells) == ["b"]
    assert best({"d": cells["d"]}) is None
