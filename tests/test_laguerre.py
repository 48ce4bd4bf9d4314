"""Laguerre network and Laguerre MPC against scipy.signal and the classical MPC limit."""

from pathlib import Path

import control
import numpy as np
import pytest
import scipy.linalg
import scipy.signal
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.polynomial import polynomial as P

import lfc
from lfc.analysis.closed_loop import closed_loop_radius
from lfc.control import (MPC, Constraints, LaguerreMPC, laguerre_network, laguerre_prediction,
                         laguerre_sequence)
from lfc.control.mpc import augment_incremental, discretise_area_models

THREE_AREA = Path(__file__).resolve().parents[1] / "data" / "systems" / "three_area.toml"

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


# ----------------------------------------------------------------------------- redesign
def reference_design(A_aug, B_aug, C_aug, a, N, Np, q, r):
    """Ω, Ψ, T, Yx, Yθ and the gain K of eqs. (4.15)-(4.23) written out step by step with
    numpy (the formulas of the implementation before the compiled recursion)."""
    n, m = B_aug.shape
    p = C_aug.shape[0]
    A_l, L = laguerre_network(a, N)
    seq = []
    for _ in range(Np):
        seq.append(L)
        L = A_l @ L                                          # (4.14)
    Q = C_aug.T @ np.diag(np.full(p, q)) @ C_aug
    nN = m * N
    Omega, Psi = np.diag(np.full(nN, r)), np.zeros((nN, n))
    phi, A_pow = np.zeros((n, nN)), np.eye(n)
    T, Yx, Ytheta = np.zeros((Np * m, nN)), [], []
    for k in range(Np):
        L_blk = np.zeros((m, nN))
        for j in range(m):
            L_blk[j, j * N:(j + 1) * N] = seq[k]
            T[k * m + j, j * N:(j + 1) * N] = seq[k]
        phi = A_aug @ phi + B_aug @ L_blk                    # (4.16)
        A_pow = A_pow @ A_aug
        Omega += phi.T @ Q @ phi                             # (4.20)
        Psi += phi.T @ Q @ A_pow
        Yx.append(C_aug @ A_pow)
        Ytheta.append(C_aug @ phi)
    K = T[:m] @ scipy.linalg.cho_solve(scipy.linalg.cho_factor(Omega, lower=True), Psi)
    return dict(E=Omega, G=Psi, T=T, Yx=np.vstack(Yx), Ytheta=np.vstack(Ytheta), K=K)


def perturbed_area_models(system, rng, spread):
    """Area models of ``system`` with 2H and D scaled by log-uniform factors in
    [1 / (1 + spread), 1 + spread], as the adaptive IMC's redesign builds them from an
    identified model."""
    n = system.n_areas
    changed = system.with_areas(
        inertia_2h=list(system.parameter("inertia_2h") * (1 + spread) ** rng.uniform(-1, 1, n)),
        damping=list(system.parameter("damping") * (1 + spread) ** rng.uniform(-1, 1, n)))
    return discretise_area_models(changed, 0.1)


@settings(max_examples=15, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), a=st.floats(0.0, 0.9), N=st.integers(1, 6),
       Np=st.integers(6, 80), decentralised=st.booleans(),
       augmentation=st.sampled_from(["velocity", "input"]))
def test_redesign_equals_the_step_by_step_formulas(seed, a, N, Np, decentralised, augmentation):
    three_area = lfc.load_system(THREE_AREA)
    rng = np.random.default_rng(seed)
    q, r = rng.uniform(0.5, 2.0, 2)
    ctrl = LaguerreMPC(three_area, a=a, N=N, sample_time=0.1, prediction_horizon=Np,
                       output_weight=q, rate_weight=r, decentralised=decentralised,
                       augmentation=augmentation)
    models = perturbed_area_models(three_area, rng, 0.3)
    if not decentralised:  # one model of the whole (perturbed) system
        models = LaguerreMPC(three_area, sample_time=0.1, prediction_horizon=Np,
                             decentralised=False).models_
        models = [(models[0][0] * rng.uniform(0.99, 1.01), *models[0][1:])]
    ctrl.set_models(models)
    for (A, B, C), design in zip(models, ctrl._designs):
        ref = reference_design(*augment_incremental(A, B, C, augmentation=augmentation),
                               a, N, Np, q, r)
        for name, value in ref.items():
            got = getattr(design, name)
            assert got.shape == value.shape, name
            np.testing.assert_allclose(got, value, rtol=0,
                                       atol=1e-12 * max(1.0, np.max(np.abs(value))),
                                       err_msg=name)


def test_laguerre_prediction_equals_the_step_by_step_formulas(three_area):
    A, B, C = discretise_area_models(three_area, 0.1)[1]
    A_aug, B_aug, C_aug = augment_incremental(A, B, C)
    ref = reference_design(A_aug, B_aug, C_aug, 0.3, 4, 61, 1.0, 0.5)
    Omega, Psi, phi_T = laguerre_prediction(A_aug, B_aug, C_aug.T @ C_aug, 0.3, 4, 61,
                                            0.5 * np.eye(4))
    np.testing.assert_allclose(Omega, ref["E"], rtol=1e-13)
    np.testing.assert_allclose(Psi, ref["G"], rtol=1e-13, atol=1e-13 * np.max(np.abs(Psi)))
    np.testing.assert_allclose(np.vstack(list(C_aug @ phi_T)), ref["Ytheta"], rtol=1e-13,
                               atol=1e-15)


@pytest.mark.parametrize("spread", [0.3, 3.0])
def test_redesign_radius_equals_python_control_closed_loop(three_area, spread):
    # closed_loop_radius after set_models against the poles of python-control's feedback
    # interconnection of the ZOH plant and the controller's state-space law. The wide spread
    # gives designs that no longer stabilise the nominal plant.
    rng = np.random.default_rng(7)
    ctrl = LaguerreMPC(three_area, sample_time=0.1, prediction_horizon=61)
    Ad, Bd = lfc.model.zoh(three_area.matrices()[0], three_area.matrices()[1], 0.1)
    ace = three_area.matrices()[3][:3]
    radii = []
    for _ in range(4):
        ctrl.set_models(perturbed_area_models(three_area, rng, spread))
        plant = control.ss(Ad, Bd, np.eye(12), 0, 0.1)
        law = control.ss(*ctrl.as_state_space(ace), 0.1)
        poles = control.feedback(plant, law, sign=+1).poles()
        k = int(np.argmin(np.abs(poles - 1.0)))          # the conserved Σ ΔPtie mode
        assert abs(poles[k] - 1.0) < 1e-8
        expected = np.max(np.abs(np.delete(poles, k)))
        radii.append(closed_loop_radius(three_area, ctrl))
        assert radii[-1] == pytest.approx(expected, rel=1e-9)
    if spread > 1.0:
        assert max(radii) > 1.0
