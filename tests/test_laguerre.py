"""Laguerre network and Laguerre MPC against scipy.signal and the classical MPC limit."""

import numpy as np
import pytest
import scipy.signal
from numpy.polynomial import polynomial as P

import lfc
from lfc.control import MPC, Constraints, LaguerreMPC, laguerre_network, laguerre_sequence

from closed_loop import check_stable, closed_loop_matrix, assert_offset_free


def test_network_matches_wang_discrete_form():
    a, b = 0.4, 1 - 0.4 ** 2
    A_l, L0 = laguerre_network(a, 4)
    expected = np.array([[a, 0, 0, 0],
                         [b, a, 0, 0],
                         [-a * b, b, a, 0],
                         [a * a * b, -a * b, b, a]])
    np.testing.assert_allclose(A_l, expected, rtol=0, atol=1e-15)
    np.testing.assert_allclose(L0, np.sqrt(b) * np.array([1, -a, a * a, -a ** 3]), atol=1e-15)


@pytest.mark.parametrize("a", [0.0, 0.1, 0.3, 0.7])
def test_sequence_is_orthonormal(a):
    L = laguerre_sequence(a, 6, 600)
    np.testing.assert_allclose(L.T @ L, np.eye(6), atol=1e-10)


@pytest.mark.parametrize("a", [0.0, 0.3, 0.8])
def test_sequence_is_impulse_response_of_eq_4_12(a):
    N, n_steps = 5, 80
    L = laguerre_sequence(a, N, n_steps)
    impulse = np.zeros(n_steps)
    impulse[0] = 1.0
    beta = 1 - a * a
    for i in range(1, N + 1):
        # Γ_i(z) = √β (z⁻¹ − a)^(i−1) / (1 − a z⁻¹)^i, coefficients ascending in z⁻¹
        num = np.sqrt(beta) * P.polypow([-a, 1.0], i - 1)
        den = P.polypow([1.0, -a], i)
        y = scipy.signal.lfilter(num, den, impulse)
        np.testing.assert_allclose(L[:, i - 1], y, atol=1e-12)
    # and L(k+1) = A_l L(k) (4.14)
    A_l, _ = laguerre_network(a, N)
    np.testing.assert_allclose(L[1:], L[:-1] @ A_l.T, atol=1e-14)


@pytest.mark.parametrize("augmentation", ["velocity", "input"])
@pytest.mark.parametrize("decentralised", [True, False])
def test_a_zero_equals_classical_mpc(three_area, augmentation, decentralised):
    kw = dict(sample_time=0.1, prediction_horizon=25, output_weight=2.0, rate_weight=0.7,
              augmentation=augmentation, decentralised=decentralised)
    lag = LaguerreMPC(three_area, a=0.0, N=3, **kw)
    mpc = MPC(three_area, control_horizon=3, **kw)
    for k_lag, k_mpc in zip(lag.gains_, mpc.gains_):
        np.testing.assert_allclose(k_lag, k_mpc, rtol=1e-9, atol=1e-9)


def test_a_nonzero_differs_from_classical(three_area):
    kw = dict(sample_time=0.1, prediction_horizon=25)
    lag = LaguerreMPC(three_area, a=0.3, N=3, **kw)
    mpc = MPC(three_area, control_horizon=3, **kw)
    assert np.max(np.abs(lag.gains_[0] - mpc.gains_[0])) > 1e-3


def test_default_laguerre_closed_loop_is_stable_and_offset_free(three_area):
    ctrl = LaguerreMPC(three_area, sample_time=0.1, prediction_horizon=61)
    check_stable(three_area, closed_loop_matrix(three_area, ctrl))
    trace = lfc.simulate(three_area, ctrl, lfc.disturbance.step([0.6, 0.6, 0.6]),
                         t_end=60.0, dt=0.01)
    assert_offset_free(trace, 0.6, atol=1e-6)


def test_ch4_elm_parameters_are_stable(three_area):
    ctrl = LaguerreMPC(three_area, a=0.1, N=4, sample_time=0.1, prediction_horizon=61)
    check_stable(three_area, closed_loop_matrix(three_area, ctrl))


def test_constrained_laguerre_respects_bounds(three_area):
    cons = Constraints(du_min=-0.01, du_max=0.01, u_min=-0.4, u_max=0.4, input_horizon=3)
    ctrl = LaguerreMPC(three_area, sample_time=0.1, prediction_horizon=30, constraints=cons)
    trace = lfc.simulate(three_area, ctrl, lfc.disturbance.step([0.6, 0.3, 0.6]),
                         t_end=20.0, dt=0.01)
    u = trace.u[::10]
    du = np.diff(np.vstack([np.zeros(3), u]), axis=0)
    assert np.all(du <= 0.01 + 1e-12) and np.all(du >= -0.01 - 1e-12)
    assert np.all(np.abs(u) <= 0.4 + 1e-12)
    assert np.any(ctrl.qp_active_) and ctrl.qp_failures_ == 0
    assert np.isclose(np.max(u), 0.4)       # the amplitude bound is reached


@pytest.mark.parametrize("kwargs, message", [
    (dict(a=1.2), r"'a' parameter of LaguerreMPC must be a float in \[0, 1\). Got 1.2"),
    (dict(a=-0.1), "'a' parameter"),
    (dict(a=1.0), "'a' parameter"),
    (dict(N=0), "'N' parameter"),
    (dict(N=5, prediction_horizon=4), "'prediction_horizon' parameter of LaguerreMPC must be >= N"),
    (dict(output_weight=-1.0), "'output_weight'"),
    (dict(rate_weight=-1.0), "'rate_weight'"),
    (dict(rate_weight=0.0), "'rate_weight'"),
    (dict(sample_time=0.0), "'sample_time'"),
    (dict(sample_time=-0.1), "'sample_time'"),
    (dict(augmentation="position"), "'augmentation'"),
])
def test_validation(three_area, kwargs, message):
    params = dict(sample_time=0.1, prediction_horizon=10)
    params.update(kwargs)
    with pytest.raises(ValueError, match=message):
        LaguerreMPC(three_area, **params)


def test_network_validation():
    with pytest.raises(ValueError, match="'a' parameter of laguerre_network"):
        laguerre_network(1.0, 3)
    with pytest.raises(ValueError, match="'N' parameter"):
        laguerre_network(0.5, 0)
    with pytest.raises(TypeError, match="'a' parameter"):
        laguerre_network("0.5", 2)
