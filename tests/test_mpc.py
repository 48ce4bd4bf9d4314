"""Classical MPC: augmentation, prediction matrices, closed loop, constraints, validation."""

import warnings

import numpy as np
import pytest

import lfc
from lfc.control import (MPC, Constraints, LaguerreMPC, augment_incremental,
                         discretise_area_models, prediction_matrices)
from lfc.control.mpc import _centralised_model
from lfc.model import zoh

from closed_loop import check_stable, closed_loop_matrix, assert_offset_free

STEP = [0.6, 0.6, 0.6]
DEFAULT = dict(sample_time=0.1, prediction_horizon=61, control_horizon=4)


def random_model(rng, n=4, m=2, p=2):
    A = rng.normal(size=(n, n)) * 0.4
    return A, rng.normal(size=(n, m)), rng.normal(size=(p, n))


@pytest.mark.parametrize("augmentation", ["velocity", "input"])
def test_augmented_model_reproduces_plant(augmentation):
    """x̃(k+1) = Ã x̃(k) + B̃ Δu(k) along a simulated trajectory of the plant itself."""
    rng = np.random.default_rng(1)
    A, B, C = random_model(rng)
    Aa, Ba, Ca = augment_incremental(A, B, C, augmentation=augmentation)
    x_prev, u_prev = rng.normal(size=4), rng.normal(size=2)
    x = A @ x_prev + B @ u_prev           # a consistent history: x(k) follows from x(k−1)
    for _ in range(10):
        du = rng.normal(size=2)
        u = u_prev + du
        x_next = A @ x + B @ u
        if augmentation == "velocity":
            z, z_next = np.r_[x - x_prev, C @ x], np.r_[x_next - x, C @ x_next]
        else:
            z, z_next = np.r_[x, u_prev], np.r_[x_next, u]
        np.testing.assert_allclose(Aa @ z + Ba @ du, z_next, atol=1e-12)
        np.testing.assert_allclose(Ca @ z_next, C @ x_next, atol=1e-12)
        x_prev, x, u_prev = x, x_next, u


def test_prediction_matrices_match_simulation():
    rng = np.random.default_rng(2)
    A, B, C = augment_incremental(*random_model(rng))
    Np, Nc = 7, 3
    F, Phi = prediction_matrices(A, B, C, Np, Nc)
    assert F.shape == (Np * 2, A.shape[0]) and Phi.shape == (Np * 2, Nc * 2)
    x0 = rng.normal(size=A.shape[0])
    dU = rng.normal(size=(Nc, 2))
    x, ys = x0.copy(), []
    for k in range(Np):
        x = A @ x + B @ (dU[k] if k < Nc else np.zeros(2))
        ys.append(C @ x)
    np.testing.assert_allclose(F @ x0 + Phi @ dU.reshape(-1), np.concatenate(ys), atol=1e-10)


def test_prediction_matrix_errors():
    A, B, C = np.eye(2), np.ones((2, 1)), np.ones((1, 2))
    with pytest.raises(ValueError, match="'Np' parameter of prediction_matrices must be >= Nc"):
        prediction_matrices(A, B, C, 2, 3)
    with pytest.raises(ValueError, match=r"'B' parameter of augment_incremental must be a finite "
                                         r"real array of shape \(2,\) or .* \(2, n\)"):
        augment_incremental(A, np.ones((3, 1)), C)
    with pytest.raises(ValueError, match="'augmentation'"):
        augment_incremental(A, B, C, augmentation="state")


def test_unconstrained_gain_is_least_squares_solution(three_area):
    """K against an independent least-squares solve of (4.10) for one area."""
    ctrl = MPC(three_area, sample_time=0.1, prediction_horizon=20, control_horizon=3,
               output_weight=2.0, rate_weight=0.5)
    A, B, C = discretise_area_models(three_area, 0.1)[1]
    Aa, Ba, Ca = augment_incremental(A, B, C)
    F, Phi = prediction_matrices(Aa, Ba, Ca, 20, 3)
    x = np.random.default_rng(3).normal(size=5)
    # min 2|F x + Φ ΔU|² + 0.5|ΔU|²  <=>  least squares on the stacked residual
    stacked = np.vstack([np.sqrt(2.0) * Phi, np.sqrt(0.5) * np.eye(3)])
    rhs = -np.concatenate([np.sqrt(2.0) * F @ x, np.zeros(3)])
    dU = np.linalg.lstsq(stacked, rhs, rcond=None)[0]
    np.testing.assert_allclose(-ctrl.gains_[1] @ x, dU[:1], atol=1e-12)


def test_area_models_match_python_control_c2d(three_area):
    """lfc.model.zoh (used by the MPC) against python-control's c2d: bit-identical matrices
    (both are the Van Loan block exponential through scipy.linalg.expm)."""
    import control

    for i, (A, B, C) in enumerate(discretise_area_models(three_area, 0.1)):
        ref = control.c2d(three_area.area_model(i), 0.1, method="zoh")
        np.testing.assert_array_equal(A, ref.A)
        np.testing.assert_array_equal(B, ref.B[:, :1])
        np.testing.assert_array_equal(C, ref.C[:1])
    A, Bc, _, C = three_area.matrices()
    ref = control.c2d(control.ss(A, Bc, C[:3], np.zeros((3, 3))), 0.1, method="zoh")
    (Ad, Bd, Cd), = _centralised_model(three_area, 0.1)
    np.testing.assert_array_equal(Ad, ref.A)
    np.testing.assert_array_equal(Bd, ref.B)
    np.testing.assert_array_equal(Cd, ref.C)


@pytest.mark.parametrize("decentralised", [True, False])
def test_default_mpc_stable_and_offset_free(three_area, decentralised):
    ctrl = MPC(three_area, decentralised=decentralised, **DEFAULT)
    check_stable(three_area, closed_loop_matrix(three_area, ctrl))
    trace = lfc.simulate(three_area, ctrl, lfc.disturbance.step(STEP), t_end=60.0, dt=0.01)
    assert_offset_free(trace, STEP, atol=1e-6)


def test_unequal_loads_each_area_serves_its_own(three_area):
    load = [0.1, -0.05, 0.2]
    ctrl = LaguerreMPC(three_area, sample_time=0.1, prediction_horizon=61)
    trace = lfc.simulate(three_area, ctrl, lfc.disturbance.step(load), t_end=60.0, dt=0.01)
    np.testing.assert_allclose(trace.dPm[-1], load, atol=1e-6)
    np.testing.assert_allclose(trace.dPtie[-1], 0.0, atol=1e-6)


def test_simulation_matches_linear_law_and_decays(three_area):
    """step() against as_state_space(); a load pulse decays to zero."""
    ctrl = MPC(three_area, **DEFAULT)
    pulse = lfc.disturbance.sequence([[0.1, 0.2, -0.1], [0.0, 0.0, 0.0]], period=5.0)
    trace = lfc.simulate(three_area, ctrl, pulse, t_end=120.0, dt=0.1)
    A, Bc, Bl, C = three_area.matrices()
    Ad, Bd = zoh(A, np.hstack([Bc, Bl]), 0.1)
    Ak, Bk, Ck, Dk = ctrl.as_state_space(C[:3])
    x, xi = np.zeros(12), np.zeros(Ak.shape[0])
    for k in range(len(trace.t)):
        u = Ck @ xi + Dk @ x
        np.testing.assert_allclose(trace.u[k], u, atol=1e-12)
        xi = Ak @ xi + Bk @ x
        x = Ad @ x + Bd @ np.r_[u, trace.dPL[k]]
    peak = np.abs(trace.df).max()
    assert peak > 0.1
    assert np.abs(trace.df[-100:]).max() < 1e-6 * peak
    assert np.abs(trace.u[-1]).max() < 1e-6


def test_input_form_leaves_an_offset(three_area):
    """The printed augmentation (4.6)-(4.7) has no integral action against the load."""
    ctrl = MPC(three_area, augmentation="input", **DEFAULT)
    check_stable(three_area, closed_loop_matrix(three_area, ctrl))
    trace = lfc.simulate(three_area, ctrl, lfc.disturbance.step(STEP), t_end=60.0, dt=0.01)
    assert np.abs(trace.ace[-1]).min() > 0.1


def test_rate_and_amplitude_bounds_hold_in_closed_loop(three_area):
    cons = Constraints(du_min=-0.02, du_max=0.02, u_min=-0.5, u_max=0.5, input_horizon=2)
    ctrl = MPC(three_area, constraints=cons, **DEFAULT)
    trace = lfc.simulate(three_area, ctrl, lfc.disturbance.step(STEP), t_end=30.0, dt=0.01)
    u = trace.u[::10]
    du = np.diff(np.vstack([np.zeros(3), u]), axis=0)
    assert du.max() <= 0.02 + 1e-12 and du.min() >= -0.02 - 1e-12
    assert u.max() <= 0.5 + 1e-12 and u.min() >= -0.5 - 1e-12
    assert np.isclose(du.max(), 0.02) and np.isclose(u.max(), 0.5)   # both bounds bind
    assert ctrl.qp_failures_ == 0 and any(ctrl.qp_active_)
    unconstrained = lfc.simulate(three_area, MPC(three_area, **DEFAULT),
                                 lfc.disturbance.step(STEP), t_end=30.0, dt=0.01)
    assert np.abs(np.diff(unconstrained.u[::10], axis=0)).max() > 0.05   # bounds were needed


def test_soft_output_bound_is_met_or_slack_reported(three_area):
    load = lfc.disturbance.step([0.05, 0.05, 0.05])
    inputs = dict(du_min=-0.01, du_max=0.01, u_min=-0.1, u_max=0.1)
    kw = dict(sample_time=0.1, prediction_horizon=30)
    ref_ctrl = LaguerreMPC(three_area, constraints=Constraints(**inputs), **kw)
    ref = lfc.simulate(three_area, ref_ctrl, load, t_end=20.0)
    peak = np.abs(ref.ace).max()
    bound = 0.8 * peak            # unattainable near the step: the slack must take it
    cons = Constraints(**inputs, y_min=-bound, y_max=bound, output_horizon=10,
                       slack_weight=100.0)
    ctrl = LaguerreMPC(three_area, constraints=cons, **kw)
    trace = lfc.simulate(three_area, ctrl, load, t_end=20.0)
    assert ctrl.qp_failures_ == 0
    slack = np.array(ctrl.slack_)
    assert slack.max() > 0                               # violation announced by the slack
    # where no slack is used, the predicted bound holds, so the next measured ACE is inside
    ace_at_samples = np.abs(trace.ace[::10])
    no_slack = np.flatnonzero(slack[:-1] == 0)
    assert len(no_slack) > 100
    assert np.all(ace_at_samples[no_slack + 1] <= bound + 1e-9)
    assert "mpc/slack" in trace.extras
    np.testing.assert_allclose(trace.ace[-1], 0.0, atol=1e-6)


def test_failed_qp_falls_back_to_clipped_move_and_warns_once(three_area):
    cons = Constraints(du_min=-0.01, du_max=0.01, u_min=-0.2, u_max=0.2, input_horizon=3)
    ctrl = MPC(three_area, constraints=cons, **DEFAULT)
    ctrl.qp_max_iter = 1                # force non-convergence
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        trace = lfc.simulate(three_area, ctrl, lfc.disturbance.step(STEP), t_end=10.0)
    mine = [w for w in caught if "QP not solved" in str(w.message)]
    assert len(mine) == 1 and "t = " in str(mine[0].message)
    assert ctrl.qp_failures_ > 1
    u = trace.u[::10]
    du = np.diff(np.vstack([np.zeros(3), u]), axis=0)
    assert np.abs(du).max() <= 0.01 + 1e-12 and np.abs(u).max() <= 0.2 + 1e-12


def test_from_models_and_set_models(three_area):
    models = discretise_area_models(three_area, 0.1)
    a = MPC(three_area, **DEFAULT)
    b = MPC.from_models(models, **DEFAULT)
    for ka, kb in zip(a.gains_, b.gains_):
        np.testing.assert_allclose(ka, kb, atol=1e-14)
    slower = discretise_area_models(three_area.with_areas(
        governor_time_constant=[0.16, 0.12, 0.14]), 0.1)
    b.set_models(slower)
    assert np.abs(b.gains_[0] - a.gains_[0]).max() > 1e-3
    np.testing.assert_allclose(b.gains_[0],
                               MPC.from_models(slower, **DEFAULT).gains_[0], atol=1e-14)
    with pytest.raises(ValueError, match="must hold 3"):
        b.set_models(models[:2])
    with pytest.raises(ValueError, match="4 states"):
        MPC.from_models([(np.eye(2), np.ones((2, 1)), np.ones((1, 2)))] * 3, **DEFAULT)


@pytest.mark.parametrize("kwargs, error, message", [
    (dict(control_horizon=10, prediction_horizon=5), ValueError,
     "'prediction_horizon' parameter of MPC must be >= control_horizon"),
    (dict(control_horizon=0), ValueError, "'control_horizon'"),
    (dict(output_weight=-1.0), ValueError, "'output_weight'"),
    (dict(rate_weight=-0.1), ValueError, "'rate_weight'"),
    (dict(sample_time=0.0), ValueError, "'sample_time'"),
    (dict(sample_time=-1.0), ValueError, "'sample_time'"),
    (dict(constraints="tight"), TypeError, "'constraints'"),
    (dict(decentralised="yes"), TypeError, "'decentralised'"),
])
def test_validation(three_area, kwargs, error, message):
    params = dict(DEFAULT)
    params.update(kwargs)
    with pytest.raises(error, match=message):
        MPC(three_area, **params)


@pytest.mark.parametrize("kwargs, message", [
    (dict(du_min=0.1, du_max=-0.1), r"'du_min' parameter of Constraints must be a float <= 0 "
                                    r"or None\. Got 0\.1 instead\."),
    (dict(u_min=1.0, u_max=0.5), "'u_min'"),
    (dict(y_min=0.2, y_max=0.1), "'y_min' parameter of Constraints must be <= 'y_max' = 0.1"),
    (dict(input_horizon=10**6), r"'input_horizon' parameter of Constraints must be an int in "
                                r"\[1, 1000\]"),
    (dict(du_min=0.1), "'du_min'"),
    (dict(u_max=-0.1), "'u_max'"),
    (dict(slack_weight=0.0), "'slack_weight'"),
    (dict(input_horizon=0), "'input_horizon'"),
])
def test_constraint_validation(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Constraints(**kwargs)


@pytest.mark.parametrize("cls", [MPC, LaguerreMPC])
def test_constrained_move_is_the_qp_optimum(three_area, cls):
    """The applied move against SLSQP on the QP written out from the Constraints definition."""
    from scipy.optimize import minimize

    cons = Constraints(du_min=-0.01, du_max=0.01, u_min=-0.15, u_max=0.15, input_horizon=3)
    kw = dict(sample_time=0.1, prediction_horizon=30, constraints=cons)
    kw.update(control_horizon=4) if cls is MPC else kw.update(a=0.3, N=4)
    ctrl = cls(three_area, **kw)
    d = ctrl._designs[0]
    rng = np.random.default_rng(4)
    n_checked = 0
    for _ in range(20):
        x_aug = rng.normal(size=5) * 0.05
        u_prev = rng.uniform(0.1, 0.15)
        du, active, _ = ctrl._constrained_move(0.0, d, x_aug, np.array([u_prev]),
                                               -d.K @ x_aug)
        T = d.T[:3]                                    # Δu(k+i) = T_i θ, i = 0..2
        S = np.cumsum(T, axis=0)                       # u(k+i) − u(k−1)
        ineq = np.vstack([T, -T, S, -S])
        rhs = np.concatenate([np.full(3, 0.01), np.full(3, 0.01),
                              np.full(3, 0.15 - u_prev), np.full(3, u_prev + 0.15)])
        g = d.G @ x_aug
        ref = minimize(lambda th: 0.5 * th @ d.E @ th + g @ th, np.zeros(4),
                       jac=lambda th: d.E @ th + g, method="SLSQP",
                       constraints=[{"type": "ineq", "fun": lambda th: rhs - ineq @ th,
                                     "jac": lambda th: -ineq}],
                       options={"ftol": 1e-14, "maxiter": 500})
        np.testing.assert_allclose(du, T[0] @ ref.x, atol=1e-6)
        n_checked += active
    assert n_checked >= 5 and ctrl.qp_failures_ == 0
