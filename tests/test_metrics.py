"""Metrics against signals with known answers."""

import numpy as np
import pytest

from lfc.analysis import metrics


@pytest.mark.parametrize("zeta", [0.05, 0.2, 0.4])
def test_damped_sinusoid_peaks_and_decay_ratio(zeta):
    wn = 2.0
    wd = wn * np.sqrt(1 - zeta ** 2)
    t = np.arange(0, 40, 1e-3)
    y = np.exp(-zeta * wn * t) * np.sin(wd * t)
    p = metrics.peaks(t, y)
    # First peak where tan(wd t) = wd/(zeta wn); second same-sign peak one period later.
    t1 = np.arctan2(wd, zeta * wn) / wd
    assert p.t_first == pytest.approx(t1, abs=2e-3)
    assert p.t_second == pytest.approx(t1 + 2 * np.pi / wd, abs=2e-3)
    assert p.first == pytest.approx(np.exp(-zeta * wn * t1) * np.sin(wd * t1), rel=1e-5)
    assert p.decay_ratio == pytest.approx(np.exp(-2 * np.pi * zeta / np.sqrt(1 - zeta ** 2)),
                                          rel=1e-4)


def test_second_order_step_info_against_formulas():
    zeta, wn = 0.3, 3.0
    wd = wn * np.sqrt(1 - zeta ** 2)
    t = np.arange(0, 30, 1e-4)
    phi = np.arccos(zeta)
    y = 1 - np.exp(-zeta * wn * t) * np.sin(wd * t + phi) / np.sqrt(1 - zeta ** 2)
    info = metrics.step_info(t, y, final=1.0, band=0.02)
    assert info["overshoot"] == pytest.approx(100 * np.exp(-zeta * np.pi / np.sqrt(1 - zeta ** 2)),
                                              rel=1e-5)
    assert info["peak_time"] == pytest.approx(np.pi / wd, abs=1e-3)
    # Rise time: solve y = 0.1 and y = 0.9 numerically on a fine independent grid.
    from scipy.optimize import brentq
    f = lambda s, lvl: 1 - np.exp(-zeta * wn * s) * np.sin(wd * s + phi) / np.sqrt(1 - zeta ** 2) - lvl
    tr = brentq(f, 0, np.pi / wd, args=(0.9,)) - brentq(f, 0, np.pi / wd, args=(0.1,))
    assert info["rise_time"] == pytest.approx(tr, abs=1e-3)
    # Settling: the last root of |y(t) − 1| = 0.02 of the analytic response (brentq on a
    # bracketing grid), independent of the sampled signal the metric sees.
    g = lambda s: abs(f(s, 1.0)) - 0.02
    grid = np.linspace(0, 30, 30_001)
    vals = np.array([g(x) for x in grid])
    roots = [brentq(g, grid[i], grid[i + 1]) for i in np.flatnonzero(vals[:-1] * vals[1:] < 0)]
    assert info["settling_time"] == pytest.approx(max(roots), abs=2e-4)


def test_first_order_rise_time():
    tau = 0.5
    t = np.arange(0, 10, 1e-4)
    y = 2.0 * (1 - np.exp(-t / tau))
    assert metrics.rise_time(t, y, final=2.0) == pytest.approx(tau * np.log(9), rel=1e-4)
    assert metrics.overshoot(t, y, final=2.0) == 0.0


def test_por_and_dr_reproduce_thesis_worked_example():
    # Sec. 3.5a: POR = 1 + 0.4473/50 = 1.0089, DR = 0.2323/0.4473 = 0.5193.
    assert round(float(metrics.peak_overshoot_ratio(0.4473, 50)), 4) == 1.0089
    assert round(metrics.decay_ratio(0.4473, 0.2323), 4) == 0.5193
    assert metrics.decay_ratio(0.0, 0.0) == 0.0


def test_sigma_and_cp():
    rng = np.random.default_rng(0)
    y = rng.normal(0, 0.1, 200_000)
    assert metrics.standard_deviation(y) == pytest.approx(0.1, rel=0.01)
    assert metrics.standard_deviation(np.array([1.0, 3.0])) == pytest.approx(np.sqrt(2))
    assert metrics.process_capability(np.array([1.0, 3.0]), 0.5, -0.5) == pytest.approx(1 / (6 * np.sqrt(2)))
    with pytest.raises(ValueError, match="'usl' parameter of process_capability must be > lsl"):
        metrics.process_capability(y, -1, 1)


def test_integral_indices_analytic():
    t = np.linspace(0, 10, 100_001)
    e = np.exp(-t)
    assert metrics.iae(t, e) == pytest.approx(1 - np.exp(-10), rel=1e-8)
    assert metrics.ise(t, e) == pytest.approx((1 - np.exp(-20)) / 2, rel=1e-8)
    assert metrics.itae(t, -e) == pytest.approx(1 - 11 * np.exp(-10), rel=1e-7)
    two = np.column_stack([e, 2 * e])
    np.testing.assert_allclose(metrics.iae(t, two), [1 - np.exp(-10), 2 * (1 - np.exp(-10))])


def test_per_column_and_bad_input():
    t = np.arange(0, 10, 0.01)
    y = np.column_stack([np.sin(t), 2 * np.sin(t)])
    assert metrics.peak_deviation(t, y) == pytest.approx([1.0, 2.0], abs=1e-4)
    with pytest.raises(ValueError, match="NaN"):
        metrics.peaks(t, np.full_like(t, np.nan))
    with pytest.raises(ValueError, match="samples"):
        metrics.peaks(t[:-1], np.sin(t))


@pytest.mark.parametrize("call,message", [
    (lambda t, y: metrics.peaks(t, y, min_fraction=-0.1), "min_fraction"),
    (lambda t, y: metrics.settling_time(t, y, band=0.0), "band"),
    (lambda t, y: metrics.rise_time(t, y, low=0.9, high=0.1), "low"),
    (lambda t, y: metrics.iae(t, np.where(t > 1, np.nan, y)), "NaN"),
    (lambda t, y: metrics.itae(t, y, t0=5.0), "t0"),
    (lambda t, y: metrics.standard_deviation(np.where(t > 1, np.inf, y)), "NaN"),
])
def test_metric_parameters_are_validated(call, message):
    t = np.linspace(0, 2, 201)
    with pytest.raises(ValueError, match=message):
        call(t, np.sin(t))
