"""lfc.ch3 against independent references: the thesis's worked examples (Sec. 3.5a/b),
analytic step and damped-oscillation formulas, python-control's ctrb, and synthetic signals
with a known number of threshold crossings."""

import math

import control
import numpy as np
import pytest

import lfc
from lfc.study import ch3

SYSTEM = "data/systems/three_area.toml"


@pytest.fixture(scope="module")
def system(request):
    return lfc.load_system(request.config.rootpath / SYSTEM)


# --- controllability ------------------------------------------------------------------------


def test_rank_matches_python_control_on_random_systems():
    rng = np.random.default_rng(3)
    for n, m in [(3, 1), (5, 2), (6, 1)]:
        A = rng.standard_normal((n, n))
        B = rng.standard_normal((n, m))
        assert ch3.controllability_rank(A, B) == np.linalg.matrix_rank(control.ctrb(A, B)) == n


def test_known_uncontrollable_block_and_pbh():
    A = np.diag([-1.0, -2.0, -3.0])
    B = np.array([1.0, 1.0, 0.0])  # the third mode is not reached
    assert ch3.controllability_rank(A, B) == 2
    np.testing.assert_allclose(ch3.uncontrollable_modes(A, B), [-3.0])
    # a full-rank A is no guarantee: rank(A) = 3 here
    assert np.linalg.matrix_rank(A) == 3


def test_area_models_controllable_interconnection_rank_4n_minus_1(system):
    n = system.n_areas
    for i in range(n):
        m = system.area_model(i)
        assert ch3.controllability_rank(m.A, m.B[:, 0]) == 4
    A, Bc, _, _ = system.matrices()
    # Σ_i ΔPtie_i is invariant: the all-ones vector on the tie-line states is a left null
    # vector of both A and B_c, so at most 4N − 1 directions are reachable.
    w = np.zeros(4 * n)
    w[3::4] = 1.0
    np.testing.assert_allclose(w @ A, 0, atol=1e-12)
    np.testing.assert_allclose(w @ Bc, 0, atol=1e-12)
    assert ch3.controllability_rank(A, Bc) == 4 * n - 1
    modes = ch3.uncontrollable_modes(A, Bc)
    assert len(modes) == 1 and abs(modes[0]) < 1e-9


def test_two_area_system_rank_7():
    areas = [dict(damping=0.015, inertia_2h=0.1667, droop=3.0, governor_time_constant=0.08,
                  turbine_time_constant=0.4, bias=0.3483)] * 2
    two = lfc.PowerSystem.from_areas(areas, [[0, 0.2], [0.2, 0]])
    A, Bc, _, _ = two.matrices()
    assert ch3.controllability_rank(A, Bc) == 7


def test_controllability_validation():
    with pytest.raises(ValueError, match="'B' parameter of controllability_rank"):
        ch3.controllability_rank(np.eye(3), np.ones(2))


# --- Tables 3.2-3.5 columns ------------------------------------------------------------------


def test_worked_examples_por_dr():
    # piecewise-linear deviation with first peak −0.4473 and next same-sign peak −0.2323
    t = np.linspace(0, 5, 5001)
    y = np.interp(t, [0, 1, 2, 3, 4, 5], [0, -0.4473, 0.1, -0.2323, 0.05, 0])[:, None]
    p = ch3.peak_properties(t, y, setpoint=50.0)
    assert p["F_B"][0] == pytest.approx(0.4473) and p["F_C"][0] == pytest.approx(0.2323)
    assert round(float(p["POR"][0]), 4) == 1.0089  # 1 + 0.4473/50
    assert round(float(p["DR"][0]), 4) == 0.5193  # 0.2323/0.4473
    assert p["t_B"][0] == pytest.approx(1.0) and p["t_C"][0] == pytest.approx(3.0)


def test_decay_ratio_of_damped_oscillation():
    zeta, wn = 0.2, 3.0
    wd = wn * math.sqrt(1 - zeta ** 2)
    t = np.linspace(0, 10, 100001)
    y = (np.exp(-zeta * wn * t) * np.sin(wd * t))[:, None]
    p = ch3.peak_properties(t, y)
    assert p["DR"][0] == pytest.approx(math.exp(-2 * math.pi * zeta / math.sqrt(1 - zeta ** 2)),
                                       rel=1e-3)


def test_reference_is_subtracted():
    t = np.linspace(0, 5, 501)
    y = np.column_stack([0.6 + 0.1 * np.exp(-t) * np.sin(3 * t)])
    p = ch3.peak_properties(t, y, reference=0.6)
    assert 0 < p["F_B"][0] < 0.1


def test_capability_worked_example():
    rng = np.random.default_rng(0)
    x = rng.standard_normal(1000)
    y = (x - x.mean()) / x.std(ddof=1) * 0.1775  # sample std exactly 0.1775
    c = ch3.capability(y[:, None], usl=0.5, lsl=-0.5)
    assert c["sigma"][0] == pytest.approx(0.1775)
    assert round(float(c["Cp_thesis"][0]), 4) == 1.8779  # 2/(6·0.1775)
    assert round(float(c["Cp"][0]), 4) == 0.9390  # (0.5 − (−0.5))/(6·0.1775)


def test_step_timing_first_order():
    tau = 0.5
    t = np.linspace(0, 10, 100001)
    y = (0.6 * (1 - np.exp(-t / tau)))[:, None]
    s = ch3.step_timing(t, y, final=[0.6])
    assert s["Tr"][0] == pytest.approx(tau * math.log(9), abs=1e-3)
    assert s["Ts"][0] == pytest.approx(tau * math.log(50), abs=1e-3)


def test_regulation_timing_peak_of_t_exp():
    t = np.linspace(0, 20, 200001)
    y = (-t * np.exp(-t))[:, None]  # peak at t = 1, value −1/e
    r = ch3.regulation_timing(t, y)
    assert r["Tp"][0] == pytest.approx(1.0, abs=1e-3)
    # 10 % and 90 % of the peak on the rise: roots of u e^(1−u) = level
    from scipy.optimize import brentq
    lo = brentq(lambda u: u * math.exp(1 - u) - 0.1, 0, 1)
    hi = brentq(lambda u: u * math.exp(1 - u) - 0.9, 0, 1)
    assert r["Tr"][0] == pytest.approx(hi - lo, abs=1e-3)


# --- 0.005 pu crossings ----------------------------------------------------------------------


def test_crossing_count_on_sine():
    t = np.arange(0, 10, 0.001)
    q = np.column_stack([np.sin(2 * np.pi * t), 0.3 * np.sin(2 * np.pi * t)])
    counts = ch3.threshold_crossings(t, q, period=2.0, n_periods=5, threshold=0.5)
    np.testing.assert_array_equal(counts[:, 0], [2, 2, 2, 2, 2])  # one per cycle
    np.testing.assert_array_equal(counts[:, 1], 0)  # amplitude below threshold


def test_crossing_starting_above_counts_once():
    t = np.arange(0, 4, 0.5)
    q = np.full((len(t), 1), 1.0)
    assert ch3.threshold_crossings(t, q, 2.0, 2, 0.5)[:, 0].tolist() == [1, 0]


def test_overshoot_quantity_ignores_the_gap_the_step_opens():
    t = np.arange(0, 20, 0.01)
    load = np.where(t >= 10, 0.02, 0.0)
    over = 0.008 * np.exp(-(t - 11) ** 2)  # bump of 0.008 pu past the new level at t = 11
    dpm = np.where(t >= 10, 0.02 * (1 - np.exp(-(t - 10) / 0.2)) + over, 0.0)
    q = ch3.crossing_quantity(dpm[:, None], load[:, None], "overshoot")
    c = ch3.threshold_crossings(t, q, 10.0, 2, 0.005)
    assert c[:, 0].tolist() == [0, 1]
    q_abs = ch3.crossing_quantity(dpm[:, None], load[:, None], "abs_deviation")
    assert ch3.threshold_crossings(t, q_abs, 10.0, 2, 0.005)[:, 0].tolist() == [0, 2]
    q_lvl = ch3.crossing_quantity(dpm[:, None], load[:, None], "abs_level")
    assert ch3.threshold_crossings(t, q_lvl, 10.0, 2, 0.005)[:, 0].tolist() == [0, 1]


def test_crossing_definition_validated():
    with pytest.raises(ValueError, match="'definition' parameter of crossing_quantity"):
        ch3.crossing_quantity(np.zeros((3, 1)), np.zeros((3, 1)), "max")


def test_regulation_rise_time_is_the_metrics_rise_time_on_a_coarse_grid():
    # One 10-90 % rise time in the package: on a 0.1-s grid the regulation Tr interpolates
    # between samples exactly as lfc.analysis.metrics.rise_time does from y[0] to the peak.
    from scipy.optimize import brentq

    from lfc.analysis import metrics
    t = np.arange(0, 10, 0.1)
    y = (-t * np.exp(-t))[:, None]
    r = ch3.regulation_timing(t, y)
    k = int(np.argmin(y[:, 0]))
    assert r["Tr"][0] == metrics.rise_time(t[: k + 1], y[: k + 1, 0], final=y[k, 0])
    lo = brentq(lambda u: u * math.exp(1 - u) - 0.1, 0, 1)
    hi = brentq(lambda u: u * math.exp(1 - u) - 0.9, 0, 1)
    assert r["Tr"][0] == pytest.approx(hi - lo, abs=0.02)   # vs 0.1-s steps without it
