"""PV and wind disturbances: analytic limits, grid independence, seeded reproducibility, and
the statistics of the Ornstein-Uhlenbeck turbulence against its closed form."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lfc
from lfc.sim import renewables
from lfc.sim.renewables import PhotovoltaicProfile, WindProfile


def test_clear_sky_pv_is_the_analytic_ramp():
    pv = renewables.photovoltaic([1.0, 0.0, 0.5], seed=0, n_areas=3, cloud_rate=0.0,
                                      start_level=0.2, end_level=0.8, ramp_time=100.0, t0=10.0)
    t = np.array([0.0, 10.0, 60.0, 110.0, 500.0])
    level = np.array([0.2, 0.2, 0.5, 0.8, 0.8])
    np.testing.assert_allclose(pv.output(t), level[:, None] * [1.0, 0.0, 0.5])
    # generation is negative load, relative to the output at t0; zero before t0
    np.testing.assert_allclose(pv.sample(t), -(level[:, None] - 0.2) * [1.0, 0.0, 0.5] *
                               (t >= 10.0)[:, None])


def test_cloud_count_is_poisson_with_the_stated_rate():
    rate, horizon = 1 / 30, 30000.0
    pv = PhotovoltaicProfile(1.0, seed=3, n_areas=4, cloud_rate=rate)
    start, duration, depth = pv._shadows(horizon)
    counts = (start < horizon).sum(axis=0)
    mean = rate * horizon                                    # 1000 shadows expected per area
    assert np.all(np.abs(counts - mean) < 4 * np.sqrt(mean))
    assert np.mean(duration[start < horizon]) == pytest.approx(pv.cloud_duration, rel=0.1)
    assert np.all((depth >= 0.5 * pv.cloud_depth) & (depth <= pv.cloud_depth))


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), depth=st.floats(0.0, 1.0))
def test_pv_output_stays_between_zero_and_clear_sky(seed, depth):
    pv = PhotovoltaicProfile([1.0, 2.0], seed=seed, n_areas=2, cloud_depth=depth,
                             cloud_rate=0.1)
    clear = PhotovoltaicProfile([1.0, 2.0], seed=seed, n_areas=2, cloud_rate=0.0)
    t = np.linspace(0, 300, 601)
    out = pv.output(t)
    assert np.all(out >= 0) and np.all(out <= clear.output(t) + 1e-12)


@pytest.mark.parametrize("make", [
    lambda: renewables.photovoltaic([1.0, 0.3], seed=5, n_areas=2),
    lambda: renewables.wind([0.4, 1.0], seed=5, n_areas=2),
])
def test_profiles_do_not_depend_on_the_time_grid(make):
    fine, coarse = np.arange(0, 400, 0.01), np.arange(0, 400, 0.5)
    a, b = make(), make()
    np.testing.assert_array_equal(a.sample(fine)[::50], b.sample(coarse))
    # a longer query only appends: the first values are unchanged
    c = make()
    early = c.sample(coarse[:100])
    c.sample(np.arange(0, 4000, 1.0))
    np.testing.assert_array_equal(c.sample(coarse[:100]), early)


def test_ou_turbulence_matches_its_stationary_moments():
    w = WindProfile(1.0, seed=11, n_areas=2, mean_speed=10.0, turbulence_intensity=0.1,
                    length_scale=50.0, hold_time=0.5)
    u = w._turbulence(200_000)
    sigma, a = 0.1 * 10.0, np.exp(-0.5 / w.time_constant)     # σ = I U, a = e^{-h/T}, T = L/U
    assert np.std(u) == pytest.approx(sigma, rel=0.03)
    lag1 = np.mean(u[1:] * u[:-1]) / np.var(u)
    assert lag1 == pytest.approx(a, abs=0.01)
    lag = int(round(w.time_constant / 0.5))                   # autocorrelation e^{-1} at T
    assert np.mean(u[lag:] * u[:-lag]) / np.var(u) == pytest.approx(np.exp(-1), abs=0.03)


def test_power_curve_limits():
    w = WindProfile(2.0, seed=0, n_areas=1)
    v = np.array([0.0, 3.0, 11.4, 20.0, 25.0, 30.0])
    np.testing.assert_allclose(w.power(v), [0, 0, 1, 1, 0, 0])
    mid = 8.0
    assert w.power(mid) == pytest.approx((mid**3 - 27) / (11.4**3 - 27))
    # zero turbulence: the scheduled output, no disturbance
    calm = WindProfile(2.0, seed=0, n_areas=1, turbulence_intensity=0.0)
    np.testing.assert_array_equal(calm.sample(np.arange(0, 100, 0.1)), 0.0)


def test_profiles_compose_seeded_and_reproducible():
    d = (renewables.photovoltaic([1, 0, 0], seed=1, n_areas=3)
         + renewables.wind([0, 1, 0], seed=2, n_areas=3) + lfc.disturbance.step([0.1] * 3))
    t = np.arange(0, 120, 0.1)
    again = (renewables.photovoltaic([1, 0, 0], seed=1, n_areas=3)
             + renewables.wind([0, 1, 0], seed=2, n_areas=3)
             + lfc.disturbance.step([0.1] * 3))
    np.testing.assert_array_equal(d.sample(t), again.sample(t))
    assert d.seeds == [1, 2]
    other = renewables.wind([0, 1, 0], seed=3, n_areas=3)
    assert not np.array_equal(other.sample(t), renewables.wind([0, 1, 0], seed=2,
                                                                    n_areas=3).sample(t))
    assert "PV" in d.describe() and "wind" in d.describe()
    three_area = lfc.load_system("data/systems/three_area.toml")
    trace = lfc.simulate(three_area, None, d, t_end=5.0)
    np.testing.assert_allclose(trace.dPL, d.sample(trace.t))


@pytest.mark.parametrize("make, name", [
    (lambda: PhotovoltaicProfile([1, -1], seed=0, n_areas=2), "'capacity' parameter of photovoltaic"),
    (lambda: PhotovoltaicProfile(1, seed=0, n_areas=1, cloud_depth=1.5), "'cloud_depth'"),
    (lambda: PhotovoltaicProfile(1, seed=-1, n_areas=1), "'seed'"),
    (lambda: WindProfile(1, seed=0, n_areas=1, mean_speed=0.0), "'mean_speed'"),
    (lambda: WindProfile(1, seed=0, n_areas=1, rated_speed=30.0), "between cut_in"),
])
def test_bad_inputs_fail_with_one_line(make, name):
    with pytest.raises((ValueError, TypeError), match=name) as info:
        make()
    assert "\n" not in str(info.value)
