"""Seed statistics against scipy and simulated coverage."""

import numpy as np
import pytest
from scipy import stats as st

from lfc.analysis.stats import mean_interval, paired_difference, verdict


def test_interval_matches_scipy_t_interval():
    x = np.random.default_rng(0).normal(1.0, 2.0, 25)
    iv = mean_interval(x)
    low, high = st.t.interval(0.95, len(x) - 1, loc=x.mean(), scale=st.sem(x))
    assert iv.low == pytest.approx(low) and iv.high == pytest.approx(high)


def test_coverage_is_about_95_percent():
    rng = np.random.default_rng(1)
    hits = sum(mean_interval(rng.normal(0.3, 1.0, 20)).contains(0.3) for _ in range(2000))
    assert 0.93 < hits / 2000 < 0.97


def test_verdicts():
    rng = np.random.default_rng(2)
    base = rng.normal(0, 1, 30)
    smaller = paired_difference(base - 0.5, base + rng.normal(0, 0.01, 30))
    assert verdict(smaller, -1) == "confirmed"
    assert verdict(smaller, +1) == "not confirmed"
    # No true difference: the interval straddles 0, so neither direction is confirmed.
    same = paired_difference(base + rng.normal(0, 0.1, 30), base)
    assert same.low < 0 < same.high
    assert verdict(same, -1) == "not confirmed" and verdict(same, +1) == "not confirmed"
    assert verdict(None, -1) == "not testable"
    single = mean_interval([-0.01])
    assert single.n == 1 and verdict(single, -1) == "confirmed"


def test_bad_input():
    with pytest.raises(ValueError, match="NaN"):
        mean_interval([1.0, np.nan])
    with pytest.raises(ValueError, match="length"):
        paired_difference([1, 2], [1])


def test_format_interval_and_claimed_direction():
    from lfc.analysis.stats import claimed_direction
    from lfc.study.artefacts import format_interval
    assert format_interval(mean_interval([-1e-9])) == "0.0000"          # no negative zero
    iv = mean_interval([1.0, 2.0, 3.0])
    low, high = st.t.interval(0.95, 2, loc=2.0, scale=st.sem([1.0, 2.0, 3.0]))
    assert format_interval(iv, ".2f") == f"2.00 [{low:.2f}, {high:.2f}]"
    assert claimed_direction(0.2582, 0.2574) == ("smaller", -1)
    assert claimed_direction(0.4049, 0.4049) == ("n/a (equal)", 0)
    assert claimed_direction(0.1, 0.2, erratum=True) == ("n/a (erratum)", 0)
