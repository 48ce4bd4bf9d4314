"""Identification on closed-loop LFC data, judged against the true (possibly mismatched) plant.

Every reference here is independent of the identifiers: the true plant's map discretised
exactly (lfc.control.imc.nominal_internal_model of the plant the case simulates), a finer
simulation, or the plant's own parameters.
"""

import control
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import lfc
from lfc.analysis.model_error import (identification_data, model_error_series,
                                      step_response_error)
from lfc.analysis.stats import mean_interval
from lfc.control.base import Controller
from lfc.control.imc import IMC, nominal_internal_model, swing_parameters
from lfc.control.pi import PI
from lfc.ident import GreyBoxAreaModel, LeastSquares
from lfc.study.build import build_controller, build_imc
from lfc.study.config import load_study
from lfc.study.runs import case_plant, run_case

TS = 0.1
STUDY = load_study("data/experiments/ch4.toml")


@pytest.fixture(scope="module")
def system():
    return lfc.model.load_system("data/systems/three_area.toml")


def mpc(system):
    return build_controller(system, STUDY, "mpc_pem")


# ----------------------------------------------------------------------------- interval means
class _Recorder(Controller):
    """PI that records the interval means it is given."""

    def __init__(self, system):
        self.inner = PI(system, sample_time=TS)
        super().__init__(system.n_areas, TS)
        self.means = []

    uses_interval_mean = True            # ask simulate for the means

    def reset(self):
        super().reset()
        self.inner.reset()
        self.means = []

    def _compute(self, t, m):
        self.means.append(m.interval_mean)
        return self.inner.step(t, m)


def test_interval_means_match_a_finer_simulation(system):
    dist = lfc.disturbance.step([0.2] * 3) + lfc.disturbance.noise(0.1, seed=3, n_areas=3)
    rec = _Recorder(system)
    lfc.simulate(system, rec, dist, t_end=3.0, dt=0.01)
    assert rec.means[0] is None and all(m is not None for m in rec.means[1:])
    # Independent: the same loop at dt = 1 ms, averaged over each 0.1-s sample.
    fine = lfc.simulate(system, _Recorder(system), dist, t_end=3.0, dt=0.001)
    p_fine = fine.dPm - fine.dPtie
    for k, m in enumerate(rec.means[1:], start=1):
        window = slice((k - 1) * 100, k * 100 + 1)
        exact = np.trapezoid(p_fine[window], dx=1.0, axis=0) / 100
        # trapezoid at 10 ms vs 1 ms: O(dt²), far below the 0.05-pu aliasing shown below
        np.testing.assert_allclose(m.dPm - m.dPtie, exact, atol=1e-4)
        np.testing.assert_allclose(m.df, np.trapezoid(fine.df[window], dx=1.0, axis=0) / 100,
                                   atol=1e-4)
    # ΔP moves inside a sample after the step: the start-of-interval value aliases it.
    trace = lfc.simulate(system, PI(system, sample_time=TS), dist, t_end=3.0)
    p = (trace.dPm - trace.dPtie)[:300].reshape(30, 10, 3)
    assert np.max(np.abs(p - p[:, :1])) > 0.05


# ----------------------------------------------------------------------------- case III
def test_case_iii_grey_box_error_to_true_plant_falls_below_nominal(system):
    case = STUDY.case("pem_III")
    plant = case_plant(system, case)
    truth = nominal_internal_model(plant, TS, "control")
    nominal_error = step_response_error(nominal_internal_model(system, TS, "control"), truth)
    assert 0.01 < nominal_error < 0.02              # ~1.5 %: the mismatch is small but real
    imc = build_imc(STUDY, system, "mpc_pem", "grey_box", scenario="adaptive",
                          model_input="control")
    run_case(STUDY, system, "pem_III", imc)
    series = model_error_series(imc.models_, truth)
    errors = series.values[:, 0]
    assert series.t[0] == 0.0 and errors[0] == pytest.approx(nominal_error)
    assert len(errors) > 10                          # many accepted models within the run
    assert series.t[1] <= imc.first_update_time() + 1e-9
    assert np.all(errors[1:] < nominal_error)        # below the nominal model from the start
    # ... and keeps falling (to round-off): never above its previous value by more than 1e-9
    assert np.all(np.diff(errors[1:]) <= 1e-9)
    assert errors[-1] < 1e-3 * nominal_error
    # The redesign used every identified area parameter, Tg included.
    counts = imc.adaptation_counts()
    assert counts["redesign_deployed"] == counts["accepted"] > 10
    np.testing.assert_allclose(imc.identifier.parameters_["governor_time_constant"],
                               plant.parameter("governor_time_constant"), rtol=1e-3)


# ----------------------------------------------------------------------------- case I
def test_case_i_net_power_model_gives_2h_and_reports_d_with_its_interval(system):
    true_2h, true_d = system.parameter("inertia_2h"), system.parameter("damping")
    est = {"interval_mean": [], "sample": []}
    for seed in range(7):
        trace = run_case(STUDY, system, "pem_I", mpc(system), seed=seed)
        for measurement in est:
            u, y = identification_data(trace, TS, measurement=measurement)
            ls = LeastSquares().fit(u, y)
            model = control.ss(ls.A_, ls.B_[:, :3], np.eye(3), np.zeros((3, 3)), TS)
            params = swing_parameters(model, physical_only=False)
            assert params is not None
            est[measurement].append(params)
    h = np.array([p[0] for p in est["interval_mean"]])
    d = np.array([p[1] for p in est["interval_mean"]])
    # 2H within 10 % of the true value in every area (median over seeds).
    assert np.all(np.abs(np.median(h, axis=0) / true_2h - 1) < 0.10)
    # D: reported with its interval. Its effect (~0.005 pu) is far below the load noise and
    # closed-loop least squares is biased; the interval is reported whether or not it
    # covers the truth, and the sampled (aliased) input is biased much more.
    d_sample = np.array([p[1] for p in est["sample"]])
    for i in range(3):
        interval = mean_interval(d[:, i])
        assert np.isfinite(interval.low) and np.isfinite(interval.high)
        assert np.median(np.abs(d[:, i] - true_d[i])) < np.median(np.abs(d_sample[:, i]
                                                                         - true_d[i]))
    assert np.all(np.median(d_sample, axis=0) > 5 * true_d)


# ----------------------------------------------------------------------------- structure
def _stable_models(seed):
    rng = np.random.default_rng(seed)
    A = rng.standard_normal((3, 3))
    A *= rng.uniform(0.0, 0.99) / max(np.max(np.abs(np.linalg.eigvals(A))), 1e-12)
    B = rng.uniform(-5, 5, size=(3, 3))
    return control.ss(A, B, np.eye(3), np.zeros((3, 3)), TS)


@settings(max_examples=8, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), model_input=st.sampled_from(["net_power", "control"]))
def test_unit_filter_imc_equals_the_inner_controller_for_any_model(system, seed, model_input):
    # F = 1: the inner controller sees ŷ + (y − ŷ) = y, whatever the internal model.
    dist = lfc.disturbance.step([0.2] * 3) + lfc.disturbance.noise(0.1, seed=seed % 1000,
                                                                   n_areas=3)
    plain = lfc.simulate(system, PI(system, sample_time=TS), dist, t_end=5.0)
    imc = IMC(PI(system, sample_time=TS), _stable_models(seed), system.bias,
              model_input=model_input, filter_time_constant=0.0)
    trace = lfc.simulate(system, imc, dist, t_end=5.0)
    np.testing.assert_allclose(trace.u, plain.u, rtol=0, atol=1e-12)
    np.testing.assert_allclose(trace.df, plain.df, rtol=0, atol=1e-12)


def _peak_times(trace, step):
    """Time of the first Δf peak (max |Δf| before it first falls back by half) and of the
    ΔPm overshoot (first maximum of ΔPm − step after ΔPm reaches the step)."""
    t_df, t_pm = [], []
    for i in range(trace.n_areas):
        mag = np.abs(trace.df[:, i])
        k = int(np.argmax(mag[:int(round(2.0 / 0.01))]))      # the step response's peak
        t_df.append(trace.t[k])
        over = trace.dPm[:, i] - step
        reached = int(np.flatnonzero(over >= 0)[0])
        falls = np.flatnonzero(np.diff(over[reached:]) < 0)
        t_pm.append(trace.t[reached + int(falls[0])])
    return np.array(t_df), np.array(t_pm)


@pytest.mark.parametrize("case_name", ["pem_I", "pem_III", "elm_II"])
def test_every_peak_precedes_the_first_possible_update(system, case_name):
    step = STUDY.case(case_name).step
    controller = "mpc_elm" if case_name.startswith("elm") else "mpc_pem"
    trace = run_case(STUDY, system, case_name,
                     build_controller(system, STUDY, controller))
    t_df, t_pm = _peak_times(trace, step)
    # The earliest update any study identifier allows: the smallest admissible warm-up.
    earliest = np.inf
    for name in STUDY.identifiers:
        model_input = "control" if STUDY.identifier(name).kind == "grey_box" \
            else "net_power"
        for warmup in np.arange(0.0, 10.0, TS):
            try:
                imc = build_imc(STUDY, system, controller, name, warmup=float(warmup),
                                model_input=model_input)
            except ValueError:
                continue                    # warm-up too short for this identifier
            earliest = min(earliest, imc.first_update_time())
            break
    assert 0.5 < earliest < 2.0
    assert np.all(t_df < earliest) and np.all(t_pm < earliest)
