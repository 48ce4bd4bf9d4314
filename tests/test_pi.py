"""PI controller: the discrete law, the closed loop against python-control, validation."""

import control
import numpy as np
import pytest

import lfc
from lfc.control import PI, Measurement

from closed_loop import check_stable, closed_loop_matrix, assert_offset_free


def measurement(ace):
    z = np.zeros_like(ace)
    return Measurement(df=z, dPtie=ace, ace=ace, dPm=z, dPg=z, neighbour_df=z)


def test_discrete_law_is_forward_euler():
    rng = np.random.default_rng(0)
    ki, kp, ts = np.array([-0.3, -0.2, -0.4]), np.array([0.1, 0.0, -0.05]), 0.05
    ctrl = PI(3, integral_gain=ki, proportional_gain=kp, sample_time=ts)
    aces = rng.normal(size=(20, 3))
    for k, ace in enumerate(aces):
        u = ctrl.step(k * ts, measurement(ace))
        expected = kp * ace + ki * ts * aces[:k].sum(axis=0)    # I(k) = Ts Σ_{j<k} ACE(j)
        np.testing.assert_allclose(u, expected, atol=1e-14)
    ctrl.reset()
    np.testing.assert_array_equal(ctrl.step(0.0, measurement(aces[0])), kp * aces[0])


def test_thesis_defaults(three_area):
    ctrl = PI(three_area)
    np.testing.assert_array_equal(ctrl.integral_gain, [-0.3, -0.2, -0.4])
    np.testing.assert_array_equal(ctrl.proportional_gain, 0.0)
    assert ctrl.sample_time == 0.01 and ctrl.n_areas == 3


def test_default_pi_closed_loop_stable_and_offset_free(three_area):
    ctrl = PI(three_area)
    check_stable(three_area, closed_loop_matrix(three_area, ctrl))
    trace = lfc.simulate(three_area, ctrl, lfc.disturbance.step([0.6, 0.6, 0.6]),
                         t_end=250.0, dt=0.01)
    assert_offset_free(trace, 0.6, atol=1e-5)


def test_closed_loop_matches_continuous_pi_in_python_control(three_area):
    """Against the continuous PI + plant; the gap is the O(Ts) sampling error of the PI."""
    A, Bc, Bl, C = three_area.matrices()
    n = 3
    Ki = np.diag([-0.3, -0.2, -0.4])
    closed = control.ss(np.block([[A, Bc @ Ki], [C[:n], np.zeros((n, n))]]),
                        np.vstack([Bl, np.zeros((n, n))]),
                        np.hstack([C[:n], np.zeros((n, n))]), 0)
    load = lfc.disturbance.step([0.1, 0.2, 0.15], t0=1.0)
    errors = []
    for ts in (0.01, 0.002):
        trace = lfc.simulate(three_area, PI(three_area, sample_time=ts), load,
                             t_end=20.0, dt=ts)
        ref = control.input_output_response(closed, trace.t, trace.dPL.T,
                                            solve_ivp_kwargs=dict(rtol=1e-9, atol=1e-12))
        errors.append(np.abs(ref.outputs.T - trace.ace).max())
    peak = np.abs(trace.ace).max()
    assert errors[0] < 0.02 * peak
    assert 3.0 < errors[0] / errors[1] < 7.0          # first order in Ts (ratio 5 expected)


@pytest.mark.parametrize("kwargs, error, message", [
    (dict(integral_gain=(-0.3, -0.2)), ValueError, r"'integral_gain' parameter of PI must be a finite float or a finite real array of shape \(3,\)"),
    (dict(integral_gain=(np.nan, 0, 0)), ValueError, "'integral_gain'"),
    (dict(integral_gain="fast"), TypeError, "'integral_gain'"),
    (dict(integral_gain="-0.3"), TypeError, "'integral_gain'"),          # strings are refused
    (dict(proportional_gain=["1", "2", "3"]), TypeError, "'proportional_gain'"),
    (dict(proportional_gain=[1, 2, 3, 4]), ValueError, "'proportional_gain'"),
    (dict(sample_time=0.0), ValueError, "'sample_time'"),
    (dict(sample_time=-0.01), ValueError, "'sample_time'"),
])
def test_validation(three_area, kwargs, error, message):
    with pytest.raises(error, match=message):
        PI(three_area, **kwargs)
