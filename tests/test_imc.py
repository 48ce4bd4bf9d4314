"""Internal Model Control (4.29)-(4.31): the Garcia-Morari properties and adaptation."""

import control
import numpy as np
import pytest

import lfc
from lfc.control.imc import IMC, nominal_internal_model
from lfc.control.pi import PI
from lfc.ident import LeastSquares

from closed_loop import assert_offset_free

TS = 0.1


def pi(system):
    return PI(system, sample_time=TS)


def bad_model(n):
    # A deliberately wrong but stable internal model.
    return control.ss(0.5 * np.eye(n), 0.3 * np.ones((n, n)), np.eye(n), np.zeros((n, n)), TS)


def test_unit_filter_equals_underlying_controller_for_any_model(three_area):
    dist = lfc.disturbance.step([0.2] * 3) + lfc.disturbance.noise(0.1, seed=4, n_areas=3)
    plain = lfc.simulate(three_area, pi(three_area), dist, t_end=20.0)
    for model in (nominal_internal_model(three_area, TS), bad_model(3)):
        imc = IMC(pi(three_area), model, three_area.bias, filter_time_constant=0.0)
        trace = lfc.simulate(three_area, imc, dist, t_end=20.0)
        np.testing.assert_allclose(trace.u, plain.u, atol=1e-12)
        np.testing.assert_allclose(trace.df, plain.df, atol=1e-12)


@pytest.mark.parametrize("tau", [0.3, 1.0, 3.0])
def test_exact_model_zero_offset_and_stability_with_filter(three_area, tau):
    model = nominal_internal_model(three_area, TS)
    imc = IMC(pi(three_area), model, three_area.bias, filter_time_constant=tau)
    trace = lfc.simulate(three_area, imc, lfc.disturbance.step([0.2] * 3), t_end=300.0)
    # Zero offset: ACE and Δf return to zero and each area carries its own load.
    assert_offset_free(trace, 0.2, atol=1e-3)
    # The filter changes the transient (the model matters through F).
    plain = lfc.simulate(three_area, pi(three_area), lfc.disturbance.step([0.2] * 3), t_end=300.0)
    assert np.max(np.abs(trace.u - plain.u)) > 1e-4


def test_case_iii_mismatch_is_applied_to_the_plant_only(three_area):
    plant = three_area.with_areas(governor_time_constant=[0.09, 0.05, 0.08])
    model = nominal_internal_model(three_area, TS)
    imc = IMC(pi(three_area), model, three_area.bias, filter_time_constant=0.5)
    trace = lfc.simulate(plant, imc, lfc.disturbance.step([0.2] * 3), t_end=10.0)
    np.testing.assert_array_equal(imc.model.A, nominal_internal_model(three_area, TS).A)
    # A mismatched plant makes the disturbance estimate differ from the exact-model run.
    exact = lfc.simulate(three_area, IMC(pi(three_area), model, three_area.bias,
                                         filter_time_constant=0.5),
                         lfc.disturbance.step([0.2] * 3), t_end=10.0)
    assert np.max(np.abs(trace.df - exact.df)) > 1e-4


@pytest.mark.parametrize("measurement", ["interval_mean", "sample"])
def test_adaptive_least_squares_updates_every_second(three_area, measurement):
    dist = lfc.disturbance.step([0.2] * 3, t0=1.0) + lfc.disturbance.noise(0.1, seed=1, n_areas=3)
    imc = IMC(pi(three_area), nominal_internal_model(three_area, TS), three_area.bias,
              identifier=LeastSquares(window=300), update_period=1.0, warmup=5.0,
              filter_time_constant=0.5, measurement=measurement)
    trace = lfc.simulate(three_area, imc, dist, t_end=30.0)
    times = [e.t for e in imc.model_updates_]
    np.testing.assert_allclose(np.diff(times), 1.0, atol=1e-9)
    assert times[0] >= 5.0 - 1e-9
    # Every re-identification has a decision, and the counts add up.
    counts = imc.adaptation_counts()
    assert counts["updates"] == len(times) == counts["accepted"] + counts["frozen"] + \
        counts["unstable"]
    for e in imc.model_updates_:
        assert e.frozen == (e.decision != "accepted")
        if e.decision == "unstable":
            assert float(e.reason.split("radius ")[1].split(" ")[0]) >= 1.0
        if e.decision == "frozen":
            assert e.reason
    assert len(imc.models_) == counts["accepted"] + 1
    decisions = trace.extras["model/decisions"]
    np.testing.assert_array_equal(decisions.values[-1, :3],
                                  [counts["accepted"], counts["frozen"], counts["unstable"]])
    assert imc.model.nstates == 3                          # first-order MIMO model (4.33)
    assert np.all(np.isfinite(trace.df)) and "model/parameters" in trace.extras
    fit = trace.extras["model/fit"].values
    assert fit.shape[1] == 3 and np.all(fit > 0) and np.all(fit <= 100)
    assert np.max(np.abs(np.linalg.eigvals(imc.model.A))) < 1


def test_no_excitation_freezes_and_keeps_the_initial_model(three_area):
    model = nominal_internal_model(three_area, TS)
    imc = IMC(pi(three_area), model, three_area.bias, identifier=LeastSquares(),
              update_period=1.0, warmup=2.0, filter_time_constant=0.5)
    trace = lfc.simulate(three_area, imc, None, t_end=10.0)
    assert imc.model is model
    assert all(e.frozen for e in imc.model_updates_)
    assert all(e.decision == "frozen" and e.reason.startswith("data too poor")
               for e in imc.model_updates_)
    assert np.all(np.isfinite(trace.u)) and np.all(trace.u == 0)


def test_validation(three_area):
    model = nominal_internal_model(three_area, TS)
    with pytest.raises(ValueError, match="update_period"):
        IMC(pi(three_area), model, three_area.bias, update_period=0.25)
    with pytest.raises(ValueError, match="filter_time_constant"):
        IMC(pi(three_area), model, three_area.bias, filter_time_constant=-1)
    with pytest.raises(ValueError, match="sample time"):
        IMC(pi(three_area), nominal_internal_model(three_area, 0.2), three_area.bias)
    with pytest.raises(ValueError, match="bias"):
        IMC(pi(three_area), model, [0.3, 0.3])
    with pytest.raises(TypeError, match="controller"):
        IMC("mpc", model, three_area.bias)


def test_exact_model_estimate_is_the_open_loop_load_response(three_area):
    # With G = P for ΔPc -> Δf, d̂ = y − G u removes the controller's own effect exactly: it is
    # the frequency response to the load alone, whatever the controller does (Garcia and
    # Morari 1982). The reference is an independent uncontrolled simulation.
    dist = lfc.disturbance.step([0.2] * 3) + lfc.disturbance.noise(0.1, seed=2, n_areas=3)
    model = nominal_internal_model(three_area, TS, model_input="control")
    imc = IMC(pi(three_area), model, three_area.bias, model_input="control",
              filter_time_constant=0.7)
    trace = lfc.simulate(three_area, imc, dist, t_end=20.0)
    open_loop = lfc.simulate(three_area, None, dist, t_end=20.0)
    d_hat = trace.extras["imc/disturbance_estimate"]
    samples = np.round(d_hat.t / 0.01).astype(int)
    np.testing.assert_allclose(d_hat.values, open_loop.df[samples], atol=1e-9)
    assert np.max(np.abs(trace.u)) > 0.1          # the controller did act meanwhile


def test_elm_with_intercept_is_linearised_where_it_was_trained(three_area):
    # With the constant regressor the ELM saw the input 1 in training; its linearisation must
    # be taken there (u0 = [0, 0, 0, 1]), not at 0.
    from lfc.ident import ExtremeLearningMachine

    calls = []

    class Recording(ExtremeLearningMachine):
        def to_state_space(self, dt, *, y0=None, u0=None):
            calls.append(None if u0 is None else np.asarray(u0).copy())
            return super().to_state_space(dt, y0=y0, u0=u0)

    dist = lfc.disturbance.step([0.2] * 3) + lfc.disturbance.noise(0.1, seed=3, n_areas=3)
    imc = IMC(pi(three_area), nominal_internal_model(three_area, TS), three_area.bias,
              identifier=Recording(n_hidden=10, regularisation=1e-3), intercept=True,
              warmup=5.0)
    trace = lfc.simulate(three_area, imc, dist, t_end=12.0)
    assert calls and all(c is not None and c[-1] == 1.0 and np.all(c[:-1] == 0) for c in calls)
    assert np.all(np.isfinite(trace.df))


def test_identifier_errors_are_not_swallowed(three_area):
    model = nominal_internal_model(three_area, TS)
    # Misconfigured: refused when the IMC is built, before any simulation.
    with pytest.raises(ValueError, match="The 'window' parameter of LeastSquares must be at "
                                         "least 8 samples"):
        IMC(pi(three_area), model, three_area.bias, identifier=LeastSquares(window=5))
    with pytest.raises(ValueError, match="The 'warmup' parameter of IMC must collect at least"):
        IMC(pi(three_area), model, three_area.bias, identifier=LeastSquares(), warmup=0.3)
    with pytest.raises(ValueError, match="The 'measurement' parameter of IMC"):
        IMC(pi(three_area), model, three_area.bias, measurement="mean")

    # A ValueError that is not "data too poor" is a bug: it propagates.
    class Broken(LeastSquares):
        def _update(self, u_new, y_new):
            raise ValueError("a bug in the identifier")

    imc = IMC(pi(three_area), model, three_area.bias, identifier=Broken(), warmup=2.0)
    dist = lfc.disturbance.step([0.2] * 3) + lfc.disturbance.noise(0.1, seed=5, n_areas=3)
    with pytest.raises(ValueError, match="a bug in the identifier"):
        lfc.simulate(three_area, imc, dist, t_end=5.0)


def test_first_update_time_is_when_the_first_update_happens(three_area):
    dist = lfc.disturbance.step([0.2] * 3) + lfc.disturbance.noise(0.1, seed=6, n_areas=3)
    for warmup in (0.8, 2.0, 2.35):
        imc = IMC(pi(three_area), nominal_internal_model(three_area, TS), three_area.bias,
                  identifier=LeastSquares(), warmup=warmup)
        lfc.simulate(three_area, imc, dist, t_end=4.0)
        assert imc.model_updates_[0].t == pytest.approx(imc.first_update_time())


def swing_equation_zoh(system, dt):
    """Per-area ZOH discretisation (a, b) of 2H sΔf = ΔP − D Δf (2.11), by scipy."""
    from scipy.signal import cont2discrete
    out = []
    for m, d in zip(system.parameter("inertia_2h"), system.parameter("damping")):
        a, b, *_ = cont2discrete((np.array([[-d / m]]), np.array([[1 / m]]), np.eye(1),
                                  np.zeros((1, 1))), dt, method="zoh")
        out.append((a[0, 0], b[0, 0]))
    return np.array(out)


def test_interval_mean_estimate_is_the_swing_response_to_the_load(three_area):
    # With the exact net-power model (4.32) fed the interval means, d̂ = y − ŷ is the swing
    # equation's response to the load alone, sampled at the controller instants: ΔPm and
    # ΔPtie are measured, only ΔPL is not. The reference is the swing equation driven by
    # −ΔPL alone, discretised by scipy at the plant step. A one-sample shift of the model
    # input (or the start-of-interval sample) misses it by > 0.1 Hz; the interval-mean
    # approximation of the convolution leaves 3e-4 Hz.
    dist = lfc.disturbance.step([0.2] * 3) + lfc.disturbance.noise(0.1, seed=2, n_areas=3)
    imc = IMC(pi(three_area), nominal_internal_model(three_area, TS), three_area.bias,
              filter_time_constant=0.7, measurement="interval_mean")
    trace = lfc.simulate(three_area, imc, dist, t_end=20.0)
    d_hat = trace.extras["imc/disturbance_estimate"]
    dt = trace.t[1] - trace.t[0]
    ref = np.zeros_like(trace.df)
    for i, (a, b) in enumerate(swing_equation_zoh(three_area, dt)):
        for j in range(1, len(trace.t)):
            ref[j, i] = a * ref[j - 1, i] - b * trace.dPL[j - 1, i]
    samples = np.round(d_hat.t / dt).astype(int)
    assert np.max(np.abs(ref)) > 1.0                      # the load response is large
    np.testing.assert_allclose(d_hat.values, ref[samples], atol=2e-3)
    assert np.max(np.abs(trace.u)) > 0.1                  # the controller did act meanwhile


@pytest.mark.parametrize("load", [[0.2, 0.2, 0.2], [0.2, -0.1, 0.05]])
def test_interval_mean_regression_recovers_the_swing_equation(three_area, load):
    # The identifier's rows pair Δf[k] with the mean of ΔP over [t_k, t_k+1]: on noise-free
    # data, least squares (with the constant regressor for the load step) must return the
    # exact ZOH swing equation (scipy), diagonal A and B, off-diagonals zero. Any one-sample
    # misalignment of the regressor, or the start-of-interval sample, misses by > 0.03.
    imc = IMC(pi(three_area), nominal_internal_model(three_area, TS), three_area.bias,
              identifier=LeastSquares(window=300), warmup=5.0, filter_time_constant=0.5,
              measurement="interval_mean")
    lfc.simulate(three_area, imc, lfc.disturbance.step(load), t_end=7.0)
    assert [e.decision for e in imc.model_updates_] == ["accepted"] * 3
    ab = swing_equation_zoh(three_area, TS)
    np.testing.assert_allclose(imc.model.A, np.diag(ab[:, 0]), atol=2e-3)
    np.testing.assert_allclose(imc.model.B, np.diag(ab[:, 1]), atol=2e-3)


def _switch_inputs(system, imc, n=40, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(size=(n, system.n_areas)), rng.normal(size=(n, system.n_areas))


@pytest.mark.parametrize("switching", ["bumpless", "plain"])
def test_model_switch_keeps_the_inner_input_continuous_only_when_bumpless(three_area,
                                                                          switching):
    """Bumpless transfer: ŷ + d_F, what the inner controller sees, is unchanged by a switch."""
    imc = IMC(pi(three_area), nominal_internal_model(three_area, TS), three_area.bias,
              filter_time_constant=0.5, switching=switching)
    imc._x = np.array([0.01, -0.02, 0.005])
    imc._d_filtered = np.array([0.003, 0.001, -0.002])
    before = imc.model.C @ imc._x + imc._d_filtered
    u, y = _switch_inputs(three_area, imc)
    imc._switch_model(bad_model(3), 0.01 * u, 0.01 * y)
    after = imc.model.C @ imc._x + imc._d_filtered
    jump = np.max(np.abs(after - before))
    if switching == "bumpless":
        assert jump < 1e-15
    else:
        assert jump > 1e-3


def test_loop_check_refuses_a_model_and_records_why(three_area):
    calls = []

    def refuse(controller, model):
        calls.append(model)
        return "unsafe IMC loop: radius 1.5 on the nominal plant"

    dist = lfc.disturbance.step([0.2] * 3) + lfc.disturbance.noise(0.1, seed=4, n_areas=3)
    imc = IMC(pi(three_area), nominal_internal_model(three_area, TS), three_area.bias,
              identifier=LeastSquares(window=300), filter_time_constant=0.5,
              loop_check=refuse)
    lfc.simulate(three_area, imc, dist, t_end=12.0)
    assert calls and len(imc.models_) == 1                  # nothing deployed
    assert all(u.decision in ("unstable", "frozen") for u in imc.model_updates_)
    assert sum("unsafe IMC loop" in (u.reason or "") for u in imc.model_updates_) == len(calls)
    # with every model refused the IMC keeps the nominal model: the trace is the static one
    static = IMC(pi(three_area), nominal_internal_model(three_area, TS), three_area.bias,
                 filter_time_constant=0.5)
    np.testing.assert_array_equal(lfc.simulate(three_area, static, dist, t_end=12.0).u,
                                  lfc.simulate(three_area, imc, dist, t_end=12.0).u)


def test_switching_and_loop_check_are_validated(three_area):
    model = nominal_internal_model(three_area, TS)
    with pytest.raises(ValueError, match="'switching' parameter of IMC"):
        IMC(pi(three_area), model, three_area.bias, switching="smooth")
    with pytest.raises(TypeError, match="'loop_check' parameter of IMC"):
        IMC(pi(three_area), model, three_area.bias, loop_check=True)


def test_adaptation_counts_tell_the_loop_check_apart(three_area):
    dist = lfc.disturbance.step([0.2] * 3) + lfc.disturbance.noise(0.1, seed=4, n_areas=3)
    imc = IMC(pi(three_area), nominal_internal_model(three_area, TS), three_area.bias,
              identifier=LeastSquares(window=300), filter_time_constant=0.5,
              loop_check=lambda c, m: "unsafe IMC loop: radius 2 on the nominal plant")
    lfc.simulate(three_area, imc, dist, t_end=12.0)
    counts = imc.adaptation_counts()
    refused = sum((u.reason or "").startswith("unsafe IMC loop") for u in imc.model_updates_)
    assert counts["unsafe_loop"] == refused > 0
    assert counts["unstable"] >= counts["unsafe_loop"] and counts["accepted"] == 0
