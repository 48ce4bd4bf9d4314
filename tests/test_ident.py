"""Tests of lfc.ident against known systems, batch least squares and filter identities."""

import control
import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from lfc.ident import (
    ExtremeLearningMachine,
    KalmanIdentifier,
    LeastSquares,
    NotFittedError,
    PredictionErrorSS,
    RecursiveLeastSquares,
    equilibrated_condition,
)

# A stable, coupled 3-area first-order system (eigenvalues ~0.93, 0.78, 0.59).
A_TRUE = np.array([[0.90, 0.05, 0.02], [0.03, 0.80, 0.04], [0.01, 0.05, 0.60]])
B_TRUE = np.array([[0.10, 0.02, 0.00], [0.01, 0.20, 0.03], [0.00, 0.02, 0.30]])
SIGMA = 0.01


def arx_data(n=1500, sigma=SIGMA, seed=0, prbs=False):
    """y[k+1] = A y[k] + B u[k] + e[k+1]: the innovations model with C = I, K = A."""
    rng = np.random.default_rng(seed)
    if prbs:
        u = np.repeat(rng.choice([-1.0, 1.0], size=(n // 3 + 1, 3)), 3, axis=0)[:n]
    else:
        u = rng.standard_normal((n, 3))
    y = np.zeros((n, 3))
    e = sigma * rng.standard_normal((n, 3))
    for k in range(n - 1):
        y[k + 1] = A_TRUE @ y[k] + B_TRUE @ u[k] + e[k + 1]
    return u, y


def armax_data(n=1500, sigma=0.05, c=0.7, seed=1):
    """Innovations model x+ = A x + B u + K e, y = x + e with K = A + c I (MA(1) noise)."""
    rng = np.random.default_rng(seed)
    u = rng.standard_normal((n, 3))
    e = sigma * rng.standard_normal((n, 3))
    K = A_TRUE + c * np.eye(3)
    x = np.zeros(3)
    y = np.zeros((n, 3))
    for k in range(n):
        y[k] = x + e[k]
        x = A_TRUE @ x + B_TRUE @ u[k] + K @ e[k]
    return u, y


def markov(A, B, C, n=6):
    out, Ak = [], np.eye(A.shape[0])
    for _ in range(n):
        out.append(C @ Ak @ B)
        Ak = Ak @ A
    return np.array(out)


def standard_error(u, y, sigma=SIGMA):
    """Largest standard error of the LS parameters: sigma sqrt(max diag (Φ'Φ)^-1)."""
    phi = np.hstack([y[:-1], u[:-1]])
    return sigma * np.sqrt(np.max(np.diag(np.linalg.inv(phi.T @ phi))))


def sorted_eigs(A):
    w = np.linalg.eigvals(A)
    return w[np.lexsort((w.imag, w.real))]


def assert_recovers(model, se, factor, n_eigs=3):
    tol = factor * se
    m_hat = markov(model.A_, model.B_, model.C_)
    m_true = markov(A_TRUE, B_TRUE, np.eye(3))
    err = np.max(np.abs(m_hat - m_true))
    assert err < tol, f"Markov parameters off by {err:.2e} > {tol:.2e}"
    w_hat = sorted_eigs(model.A_)[-n_eigs:]
    err = np.max(np.abs(w_hat - sorted_eigs(A_TRUE)))
    assert err < tol, f"eigenvalues off by {err:.2e} > {tol:.2e}"


# ----------------------------------------------------------------------------- recovery
@pytest.mark.parametrize("prbs", [False, True])
def test_least_squares_recovers_known_system(prbs):
    u, y = arx_data(prbs=prbs)
    model = LeastSquares().fit(u, y)
    assert_recovers(model, standard_error(u, y), 6.0)
    # noise-free data: exact
    u0, y0 = arx_data(sigma=0.0, prbs=prbs)
    exact = LeastSquares().fit(u0, y0)
    np.testing.assert_allclose(exact.A_, A_TRUE, atol=1e-10)
    np.testing.assert_allclose(exact.B_, B_TRUE, atol=1e-10)


def test_least_squares_would_detect_a_wrong_model():
    # The recovery check is sharp: a 0.02 change of one entry is many standard errors.
    u, y = arx_data()
    model = LeastSquares().fit(u, y)
    model.A_ = model.A_.copy()
    model.A_[0, 0] -= 0.02
    with pytest.raises(AssertionError):
        assert_recovers(model, standard_error(u, y), 6.0)


def test_rls_recovers_known_system():
    u, y = arx_data()
    lam = 0.995
    model = RecursiveLeastSquares(forgetting=lam).fit(u, y)
    # forgetting keeps ~1/(1-λ) samples: standard error grows by sqrt(N (1-λ)/2)
    inflation = np.sqrt(len(u) * (1 - lam) / 2)
    assert_recovers(model, standard_error(u, y) * inflation, 6.0)


def test_kalman_tracking_variant_recovers_known_system():
    u, y = arx_data()
    model = KalmanIdentifier(forgetting=1.0, process_noise=1e-10,
                             measurement_variance=SIGMA**2, p0=1.0).fit(u, y)
    assert_recovers(model, standard_error(u, y), 6.0)


def test_pem_recovers_known_system():
    u, y = arx_data()
    model = PredictionErrorSS().fit(u, y)
    assert_recovers(model, standard_error(u, y), 6.0)
    # higher order in block observer form: Markov parameters still recovered
    model6 = PredictionErrorSS(n_states=6).fit(u, y)
    m_err = np.max(np.abs(markov(model6.A_, model6.B_, model6.C_)
                          - markov(A_TRUE, B_TRUE, np.eye(3))))
    assert m_err < 10 * standard_error(u, y)


def test_elm_linearisation_recovers_known_system():
    # The ELM approximates a linear map by tanh features: its error is the approximation
    # error (~1e-2 with 100 neurons), not the noise level.
    u, y = arx_data()
    model = ExtremeLearningMachine().fit(u, y)
    m_err = np.max(np.abs(markov(model.A_, model.B_, model.C_)
                          - markov(A_TRUE, B_TRUE, np.eye(3))))
    assert m_err < 0.03
    assert np.max(np.abs(sorted_eigs(model.A_) - sorted_eigs(A_TRUE))) < 0.03
    assert np.all(np.abs(model.offset_) < 0.01)


# ----------------------------------------------------------------------------- limit cases
def test_rls_lambda_one_matches_batch_lstsq():
    u, y = arx_data(n=500)
    rls = RecursiveLeastSquares(forgetting=1.0, p0=1e8).fit(u, y)
    phi, target = np.hstack([y[:-1], u[:-1]]), y[1:]
    theta, *_ = np.linalg.lstsq(phi, target, rcond=None)
    assert np.max(np.abs(rls.theta_ - theta)) / np.max(np.abs(theta)) < 1e-8
    # and update() in chunks continues the same recursion
    rls2 = RecursiveLeastSquares(forgetting=1.0, p0=1e8).fit(u[:100], y[:100])
    for i in range(100, 500, 10):
        rls2.update(u[i:i + 10], y[i:i + 10])
    assert np.max(np.abs(rls2.theta_ - theta)) / np.max(np.abs(theta)) < 1e-8


def test_rls_forgetting_matches_weighted_lstsq():
    u, y = arx_data(n=400)
    lam = 0.97
    rls = RecursiveLeastSquares(forgetting=lam, p0=1e8, max_covariance=np.inf).fit(u, y)
    phi, target = np.hstack([y[:-1], u[:-1]]), y[1:]
    w = np.sqrt(lam ** np.arange(len(phi) - 1, -1, -1.0))[:, None]  # row k weight λ^(n-k)
    theta, *_ = np.linalg.lstsq(w * phi, w * target, rcond=None)
    assert np.max(np.abs(rls.theta_ - theta)) / np.max(np.abs(theta)) < 1e-6


def test_least_squares_matches_normal_equations_with_ridge():
    u, y = arx_data(n=300)
    reg = 5.0
    model = LeastSquares(regularisation=reg).fit(u, y)
    phi, target = np.hstack([y[:-1], u[:-1]]), y[1:]
    theta = np.linalg.solve(phi.T @ phi + reg * np.eye(6), phi.T @ target)  # eq. (4.35)
    np.testing.assert_allclose(model.theta_, theta, rtol=1e-10, atol=1e-12)


def test_kalman_equals_rls_step_by_step():
    u, y = arx_data(n=400, seed=3)
    lam = 0.98
    rls = RecursiveLeastSquares(forgetting=lam).fit(u[:50], y[:50])
    kf = KalmanIdentifier(forgetting=lam, process_noise=0.0).fit(u[:50], y[:50])
    assert kf.filter_.alpha == pytest.approx(1 / np.sqrt(lam))
    for i in range(50, 400, 10):
        rls.update(u[i:i + 10], y[i:i + 10])
        kf.update(u[i:i + 10], y[i:i + 10])
        scale = np.max(np.abs(rls.theta_))
        assert np.max(np.abs(kf.theta_ - rls.theta_)) / scale < 1e-9
        # P of the filter is kron(I_ny, P_rls)
        np.testing.assert_allclose(kf.P_, np.kron(np.eye(3), rls.P_), rtol=1e-9,
                                   atol=1e-9 * np.max(np.abs(rls.P_)))
    assert rls.n_updates_ == kf.n_updates_ == 35


def test_kalman_with_other_R_needs_scaled_prior():
    # The filter is invariant to scaling (P, R): R = r with P0 = r p0 is RLS with p0 ...
    u, y = arx_data(n=300, seed=4)
    r = 0.04
    rls = RecursiveLeastSquares(forgetting=0.98, p0=1e4).fit(u, y)
    kf = KalmanIdentifier(forgetting=0.98, measurement_variance=r, p0=r * 1e4,
                          max_covariance=r * 1e8).fit(u, y)
    assert np.max(np.abs(kf.theta_ - rls.theta_)) / np.max(np.abs(rls.theta_)) < 1e-9
    np.testing.assert_allclose(kf.P_, r * np.kron(np.eye(3), rls.P_), rtol=1e-8,
                               atol=1e-9 * r * np.max(np.abs(rls.P_)))
    # ... while R = r with the same P0 is a different (less vague) prior.
    u_s, y_s = u[:30], y[:30]
    rls_s = RecursiveLeastSquares(forgetting=0.98, p0=1.0).fit(u_s, y_s)
    kf_s = KalmanIdentifier(forgetting=0.98, measurement_variance=r, p0=1.0).fit(u_s, y_s)
    assert np.max(np.abs(kf_s.theta_ - rls_s.theta_)) > 1e-4


def test_kalman_process_noise_tracks_a_parameter_change():
    # After A changes, the random-walk filter (Q > 0) follows; λ = 1, Q = 0 cannot.
    u1, y1 = arx_data(n=600, seed=5)
    rng = np.random.default_rng(6)
    A2 = A_TRUE.copy()
    A2[0, 0] = 0.6
    u2 = rng.standard_normal((600, 3))
    y2 = np.zeros((600, 3))
    y2[0] = y1[-1]
    for k in range(599):
        y2[k + 1] = A2 @ y2[k] + B_TRUE @ u2[k] + SIGMA * rng.standard_normal(3)
    kw = dict(forgetting=1.0, measurement_variance=SIGMA**2, p0=1.0)
    tracking = KalmanIdentifier(process_noise=1e-6, **kw).fit(u1, y1)
    static = KalmanIdentifier(process_noise=0.0, **kw).fit(u1, y1)
    for i in range(1, 600, 10):
        tracking.update(u2[i:i + 10], y2[i:i + 10])
        static.update(u2[i:i + 10], y2[i:i + 10])
    assert abs(tracking.A_[0, 0] - 0.6) < 0.02
    assert abs(static.A_[0, 0] - 0.6) > 0.05


def test_os_elm_lambda_one_equals_batch_ridge():
    u, y = arx_data(n=400, seed=7)
    elm = ExtremeLearningMachine(n_hidden=30, forgetting=1.0, regularisation=1e-3).fit(
        u[:200], y[:200])
    for i in range(200, 400, 10):
        elm.update(u[i:i + 10], y[i:i + 10])
    x, t = np.hstack([y[:-1], u[:-1]]), y[1:]
    H = elm._hidden(x)
    beta = np.linalg.solve(H.T @ H + 1e-3 * np.eye(30), H.T @ t)  # eq. (4.41), ridge
    np.testing.assert_allclose(elm.beta_, beta, rtol=1e-6, atol=1e-8)


# ----------------------------------------------------------------------------- PEM
def test_pem_initial_guess_is_least_squares_and_loss_never_worse():
    u, y = arx_data(n=600, seed=8)
    ls = LeastSquares().fit(u, y)
    pem = PredictionErrorSS().fit(u, y)
    assert pem.initial_loss_ == pytest.approx(ls.loss_, rel=1e-12)
    assert pem.loss_ <= pem.initial_loss_
    assert np.max(np.abs(np.linalg.eigvals(pem.A_ - pem.K_ @ pem.C_))) < 1.0
    assert np.max(np.abs(np.linalg.eigvals(pem.A_))) < 1.0


def test_pem_beats_least_squares_on_coloured_noise():
    sigma = 0.1
    u, y = armax_data(sigma=sigma)
    ls = LeastSquares().fit(u, y)
    pem = PredictionErrorSS().fit(u, y)
    assert pem.optimised_
    assert pem.loss_ < 0.8 * ls.loss_
    # the optimal one-step predictor leaves only the innovations: loss -> sigma²
    assert pem.loss_ == pytest.approx(sigma**2, rel=0.1)
    assert np.max(np.abs(np.linalg.eigvals(pem.A_ - pem.K_ @ pem.C_))) < 1.0
    # and its poles are consistent while the ARX ones are biased by the coloured noise
    err_pem = np.max(np.abs(sorted_eigs(pem.A_) - sorted_eigs(A_TRUE)))
    err_ls = np.max(np.abs(sorted_eigs(ls.A_) - sorted_eigs(A_TRUE)))
    assert err_pem < 0.015 < err_ls
    m_true = markov(A_TRUE, B_TRUE, np.eye(3))
    assert (np.max(np.abs(markov(pem.A_, pem.B_, pem.C_) - m_true))
            < np.max(np.abs(markov(ls.A_, ls.B_, ls.C_) - m_true)))
    # one-step predictions and loss_ agree
    e = y[1:] - pem.predict(u, y)[:-1]
    assert np.mean(e**2) == pytest.approx(pem.loss_, rel=1e-9)


@pytest.mark.parametrize("bad", ["unstable", "worse"])
def test_pem_rejects_unstable_or_worse_optimiser_result(monkeypatch, bad):
    import lfc.ident.pem as pem_module

    def fake_optimiser(theta0, u, y, x0, n_states, estimate_x0, big, *args):
        x = theta0.copy()
        if bad == "unstable":
            x[:9] = (1.5 * np.eye(3)).ravel()  # A = 1.5 I (with K, A - K C unstable)
        else:
            x[9:18] = 0.0  # B = 0: stable but a much worse predictor
        E, _ = pem_module._prediction_errors(x, u, y, x0, n_states, estimate_x0, False, big)
        return x, 0.5 * float(E @ E), 1, 0

    u, y = arx_data(n=300, seed=25)
    monkeypatch.setattr(pem_module, "_levenberg_marquardt", fake_optimiser)
    pem = PredictionErrorSS().fit(u, y)
    ls = LeastSquares().fit(u, y)
    assert not pem.optimised_
    assert pem.loss_ == pem.initial_loss_ == pytest.approx(ls.loss_, rel=1e-12)
    np.testing.assert_allclose(pem.A_, ls.A_, atol=1e-12)


def test_pem_errors_of_an_unstable_predictor_are_clipped_not_nan():
    # A trial predictor that diverges (A - K C = 3 I) overflows to inf and then nan; the
    # errors and the Jacobian the optimiser sees are ±big instead (a huge cost, rejected).
    import lfc.ident.pem as pem_module
    u, y = arx_data(n=1000, seed=3)
    pem = PredictionErrorSS(max_nfev=1).fit(u, y)
    theta = pem._pack(3.0 * np.eye(3), np.ones((3, 3)), np.zeros((3, 3)), None)
    E, J = pem._errors(theta, u, y, with_jacobian=True)
    big = pem_module._overflow_guard(y)
    for a in (E, J):
        assert np.all(np.isfinite(a)) and np.max(np.abs(a)) == big
    # the stable part before the overflow is untouched: the first error is the exact one
    x1 = 3.0 * y[0] + np.ones((3, 3)) @ u[0]
    np.testing.assert_allclose(E[:3], y[1] - x1, rtol=1e-12)
    # and the optimiser started there returns a finite, stable or rejected result
    us, ys = u / pem._u_unit, y / pem._y_unit
    theta1, loss1 = pem._optimise(theta, us, ys, 30)
    assert np.all(np.isfinite(theta1)) and np.isfinite(loss1)


def test_pem_update_warm_start_is_bounded_and_not_worse():
    u, y = armax_data(n=800, seed=9)
    pem = PredictionErrorSS(window=300, max_nfev_update=5).fit(u[:300], y[:300])
    for i in range(300, 800, 10):
        pem.update(u[i:i + 10], y[i:i + 10])
        assert pem.nfev_ <= 5
        assert pem.loss_ <= pem.initial_loss_
        assert np.max(np.abs(np.linalg.eigvals(pem.A_ - pem.K_ @ pem.C_))) < 1.0
    assert pem.n_updates_ == 50 and pem.n_frozen_ == 0
    assert pem._u_buf.shape == (300, 3)


def central_difference_jacobian(fun, theta, h=1e-6):
    """∂fun/∂θ by central differences, column by column (independent of the sensitivity
    recursion)."""
    cols = []
    for i in range(theta.size):
        step = np.zeros_like(theta)
        step[i] = h * max(1.0, abs(theta[i]))
        cols.append((fun(theta + step) - fun(theta - step)) / (2.0 * step[i]))
    return np.column_stack(cols)


def random_stable_pem_parameters(pem, rng):
    """θ of a random model whose predictor F = A - K C is stable (ρ < 0.95), as packed."""
    n, ny, nu = pem.n_states_, pem.n_outputs_, pem.n_inputs_
    C = pem._C()
    while True:
        F_col = 0.4 * rng.standard_normal((n, ny))
        F = np.zeros((n, n))
        F[:, :ny] = F_col
        F[np.arange(n - ny), np.arange(ny, n)] = 1.0  # observer form: F keeps A's shape
        if np.max(np.abs(np.linalg.eigvals(F))) < 0.95:
            break
    K = 0.5 * rng.standard_normal((n, ny))
    A = F + K @ C
    B = rng.standard_normal((n, nu))
    return pem._pack(A, B, K, rng.standard_normal(n))


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), m=st.sampled_from([1, 2]),
       estimate_x0=st.booleans())
def test_pem_jacobian_matches_central_differences(seed, m, estimate_x0):
    rng = np.random.default_rng(seed)
    u, y = armax_data(n=200, seed=seed % 1000)
    pem = PredictionErrorSS(n_states=3 * m, estimate_initial_state=estimate_x0,
                            max_nfev=1).fit(u, y)
    theta = random_stable_pem_parameters(pem, rng)
    u_, y_ = u[:60], y[:60]
    J = pem._jacobian(theta, u_, y_)
    J_fd = central_difference_jacobian(lambda th: pem._errors(th, u_, y_), theta)
    assert J.shape == (59 * 3, theta.size)
    assert np.linalg.norm(J - J_fd) <= 1e-6 * np.linalg.norm(J_fd)
    np.testing.assert_allclose(J, J_fd, rtol=1e-5, atol=1e-7 * np.max(np.abs(J_fd)))


def innovations_data(pem, theta, n, sigma, rng):
    """Data of the innovations model θ (as packed by ``pem``): x+ = A x + B u + K e,
    y = C x + e, white e of standard deviation sigma and white unit inputs."""
    A, B, K, _ = pem._unpack_batch(theta[None, :])
    A, B, K, C = A[0], B[0], K[0], pem._C()
    u = rng.standard_normal((n, B.shape[1]))
    e = sigma * rng.standard_normal((n, C.shape[0]))
    x = np.zeros(A.shape[0])
    y = np.empty((n, C.shape[0]))
    for k in range(n):
        y[k] = C @ x + e[k]
        x = A @ x + B @ u[k] + K @ e[k]
    return u, y


def scipy_pem_solution(pem, u, y, jac):
    """θ and mean squared error of MINPACK's Levenberg-Marquardt (scipy ``least_squares``,
    method "lm", default tolerances) on the same unit-scaled errors from the same ARX start:
    the optimiser PredictionErrorSS used before its compiled one (``jac="2-point"``: before
    the exact Jacobian)."""
    from scipy.optimize import least_squares
    us, ys = u / pem._u_unit, y / pem._y_unit
    jacobian = (lambda th: pem._jacobian(th, us, ys)) if jac == "exact" else jac
    res = least_squares(lambda th: pem._errors(th, us, ys), pem._arx_init(us, ys),
                        jac=jacobian, method="lm", max_nfev=pem.max_nfev)
    return res.x, float(np.mean(res.fun ** 2)), res.status


@settings(max_examples=10, deadline=None)
@given(seed=st.integers(0, 2**31 - 1), jac=st.sampled_from(["exact", "2-point"]))
def test_pem_fit_equals_scipy_least_squares_on_random_true_systems(seed, jac):
    # The compiled Levenberg-Marquardt finds MINPACK's minimum from the same start: the
    # model of the previous implementations, to the optimisers' tolerance (1e-8).
    rng = np.random.default_rng(seed)
    shape = PredictionErrorSS(max_nfev=1).fit(*arx_data(n=50, seed=0))
    while True:  # a random true innovations model with A and A - K C stable (ρ < 0.95)
        A, K = 0.4 * rng.standard_normal((3, 3)), 0.5 * rng.standard_normal((3, 3))
        if max(np.max(np.abs(np.linalg.eigvals(M))) for M in (A, A - K)) < 0.95:
            break
    theta_true = shape._pack(A, rng.standard_normal((3, 3)), K, None)
    u, y = innovations_data(shape, theta_true, 400, 0.05, rng)
    pem = PredictionErrorSS().fit(u, y)
    theta_ref, loss_ref, status = scipy_pem_solution(pem, u, y, jac)
    assume(status > 0 and pem.optimised_)  # both converged (not max_nfev), stable result
    assert pem.loss_ / pem._y_unit ** 2 == pytest.approx(loss_ref, rel=1e-7)
    # A relative cost tolerance of 1e-8 leaves the parameters of the flattest direction
    # determined to about sqrt(1e-8) = 1e-4 (stopping at 1e-4 instead moves them by ~1e-3).
    scale = max(1.0, np.max(np.abs(theta_ref)))
    np.testing.assert_allclose(pem.theta_, theta_ref, rtol=0, atol=1e-4 * scale)


def test_pem_fit_equals_scipy_least_squares_for_two_lags():
    # n_states = 2 n_outputs (block observer form, m = 2) on ARMAX data: the same minimum.
    u, y = armax_data(n=600, seed=4)
    pem = PredictionErrorSS(n_states=6).fit(u, y)
    theta_ref, loss_ref, status = scipy_pem_solution(pem, u, y, "exact")
    assert status > 0 and pem.optimised_
    assert pem.loss_ / pem._y_unit ** 2 == pytest.approx(loss_ref, rel=1e-6)
    np.testing.assert_allclose(pem.theta_, theta_ref, rtol=0, atol=2e-3)


# ----------------------------------------------------------------------------- ELM
def nonlinear_data(n, seed):
    rng = np.random.default_rng(seed)
    u = rng.uniform(-2.0, 2.0, size=(n, 1))
    y = np.zeros((n, 1))
    for k in range(n - 1):
        y[k + 1] = 0.8 * np.tanh(y[k]) + 0.5 * u[k]
    return u, y


def test_elm_fits_known_nonlinear_map():
    u, y = nonlinear_data(800, seed=10)
    elm = ExtremeLearningMachine(n_hidden=40).fit(u, y)
    u_v, y_v = nonlinear_data(400, seed=11)
    err = np.max(np.abs(elm.predict(u_v, y_v)[:-1] - y_v[1:]))
    assert err < 5e-3
    assert np.all(elm.fit_percent(u_v, y_v) > 99.5)
    assert np.all(elm.fit_percent(u_v, y_v, mode="simulate") > 98.0)
    # a linear model cannot do this
    ls = LeastSquares().fit(u, y)
    assert np.all(ls.fit_percent(u_v, y_v) < 97.0)


def test_elm_is_reproducible_and_seeded():
    u, y = nonlinear_data(300, seed=12)
    a = ExtremeLearningMachine(n_hidden=20, seed=3).fit(u, y)
    b = ExtremeLearningMachine(n_hidden=20, seed=3).fit(u, y)
    c = ExtremeLearningMachine(n_hidden=20, seed=4).fit(u, y)
    assert np.array_equal(a.input_weights_, b.input_weights_)
    assert np.array_equal(a.biases_, b.biases_)
    assert np.array_equal(a.beta_, b.beta_)
    assert np.array_equal(a.predict(u, y), b.predict(u, y))
    assert not np.allclose(a.input_weights_, c.input_weights_)


@pytest.mark.parametrize("activation", ["tanh", "sigmoid"])
def test_elm_jacobian_matches_finite_differences(activation):
    u, y = arx_data(n=400, seed=13)
    elm = ExtremeLearningMachine(n_hidden=30, activation=activation).fit(u, y)
    rng = np.random.default_rng(14)
    y0, u0 = 0.3 * rng.standard_normal(3), rng.standard_normal(3)
    A, B = elm.linearise(y0, u0)

    def f(yy, uu):
        return elm.predict(uu[None, :], yy[None, :])[0]

    h = 1e-6
    A_fd = np.column_stack([(f(y0 + h * e, u0) - f(y0 - h * e, u0)) / (2 * h) for e in np.eye(3)])
    B_fd = np.column_stack([(f(y0, u0 + h * e) - f(y0, u0 - h * e)) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(A, A_fd, rtol=1e-6, atol=1e-8)
    np.testing.assert_allclose(B, B_fd, rtol=1e-6, atol=1e-8)
    sys = elm.to_state_space(0.1, y0=y0, u0=u0)
    np.testing.assert_allclose(sys.A, A)
    np.testing.assert_allclose(elm.offset_, f(y0, u0) - A @ y0 - B @ u0, atol=1e-14)


# ----------------------------------------------------------------------------- interface
ALL = [
    lambda: LeastSquares(),
    lambda: RecursiveLeastSquares(),
    lambda: KalmanIdentifier(),
    lambda: PredictionErrorSS(),
    lambda: ExtremeLearningMachine(n_hidden=30),
]
IDS = ["ls", "rls", "kalman", "pem", "elm"]


@pytest.mark.parametrize("make", ALL, ids=IDS)
def test_state_space_matches_simulate_and_python_control(make):
    u, y = arx_data(n=300, seed=15)
    model = make().fit(u, y)
    sys = model.to_state_space(0.1)
    assert isinstance(sys, control.StateSpace) and sys.dt == 0.1
    if isinstance(model, ExtremeLearningMachine):
        return  # its state space is a linearisation, checked in the Jacobian test
    resp = control.forced_response(sys, U=u.T, X0=np.linalg.pinv(model.C_) @ y[0])
    np.testing.assert_allclose(resp.outputs.T, model.simulate(u, y[0]), atol=1e-10)


@pytest.mark.parametrize("make", ALL, ids=IDS)
def test_predict_alignment_and_fit_percent(make):
    u, y = arx_data(n=300, seed=16)
    model = make().fit(u, y)
    pred = model.predict(u, y)
    assert pred.shape == y.shape
    manual = 100 * (1 - np.linalg.norm(y[1:] - pred[:-1], axis=0)
                    / np.linalg.norm(y[1:] - y[1:].mean(axis=0), axis=0))
    np.testing.assert_allclose(model.fit_percent(u, y), manual)
    assert np.all(model.fit_percent(u, y) > 90)


def test_least_squares_prediction_row_k_predicts_sample_k_plus_1():
    u, y = arx_data(n=100, sigma=0.0, seed=17)
    model = LeastSquares().fit(u, y)
    pred = model.predict(u, y)
    np.testing.assert_allclose(pred[:-1], y[1:], atol=1e-12)
    np.testing.assert_allclose(model.fit_percent(u, y), 100.0)
    np.testing.assert_allclose(model.simulate(u, y[0]), y, atol=1e-10)


# The outlier gate is off here: these tests are about excitation only.
POOR = [
    lambda: LeastSquares(window=50),
    lambda: RecursiveLeastSquares(forgetting=0.9, outlier_threshold=np.inf),
    lambda: KalmanIdentifier(forgetting=0.9, outlier_threshold=np.inf),
    lambda: PredictionErrorSS(window=50),
    lambda: ExtremeLearningMachine(n_hidden=30, forgetting=0.9, outlier_threshold=np.inf),
]


@pytest.mark.parametrize("make", POOR, ids=IDS)
def test_update_freezes_when_the_data_the_fit_uses_are_poor(make):
    u, y = arx_data(n=300, seed=18)
    model = make().fit(u, y)
    # A short unexciting chunk does not make the data the estimate rests on poor.
    model.update(np.ones((10, 3)), 0.5 * np.ones((10, 3)))
    assert not model.frozen_ and model.freeze_reason_ is None
    assert model.excitation_ < 1e4
    # Constant data until the window (or the forgetting memory) holds nothing else.
    A, B = model.A_.copy(), model.B_.copy()
    n_frozen = 0
    for _ in range(50):
        model.update(np.ones((10, 3)), 0.5 * np.ones((10, 3)))
        if model.frozen_:
            n_frozen += 1
            assert model.freeze_reason_.startswith("poor excitation: condition number")
            assert "exceeds max_condition=1e8" in model.freeze_reason_
            assert model.excitation_ > 1e8
            break
        A, B = model.A_.copy(), model.B_.copy()
    assert n_frozen == 1 and model.n_frozen_ == 1
    assert np.array_equal(model.A_, A) and np.array_equal(model.B_, B)
    assert np.all(np.isfinite(model.predict(u, y)))


@pytest.mark.parametrize("make", POOR, ids=IDS)
def test_excitation_is_judged_on_the_window_not_the_newest_chunk(make):
    # Ten rows of smooth data are nearly collinear; the window they join is not.
    u, y = arx_data(n=300, seed=18)
    model = make().fit(u, y)
    t = np.arange(10)[:, None] * 0.01
    smooth_u, smooth_y = 1.0 + t * np.ones((1, 3)), 0.5 + 0.5 * t * np.ones((1, 3))
    assert equilibrated_condition(np.hstack([smooth_y, smooth_u])) > 1e8
    model.update(smooth_u, smooth_y)
    assert not model.frozen_ and model.n_updates_ == 1


@pytest.mark.parametrize("make", ALL, ids=IDS)
def test_fit_with_hopeless_data_raises(make):
    u = np.zeros((100, 3))
    _, y = arx_data(n=100, seed=20)
    with pytest.raises(ValueError, match=r"data too poor to identify from: regressor "
                                         r"condition number inf exceeds max_condition=1e8$"):
        make().fit(u, y)
    with pytest.raises(ValueError, match="data too poor"):
        make().fit(np.zeros((100, 3)), np.zeros((100, 3)))


def test_excitation_measure():
    rng = np.random.default_rng(21)
    phi = rng.standard_normal((50, 4))
    scaled = phi * np.array([1e-3, 1.0, 1e3, 5.0])  # units do not matter
    assert equilibrated_condition(phi) == pytest.approx(equilibrated_condition(scaled))
    assert equilibrated_condition(phi) < 10
    phi[:, 2] = 2 * phi[:, 1]
    assert equilibrated_condition(phi) > 1e12
    assert equilibrated_condition(np.zeros((5, 2))) == np.inf
    u, y = arx_data(n=300)
    with pytest.raises(ValueError, match=r"condition number \d\.\d+ exceeds max_condition=1\.5$"):
        LeastSquares(max_condition=1.5).fit(u, y)


def test_rls_covariance_is_bounded_and_symmetric():
    u, y = arx_data(n=100, seed=22)
    rls = RecursiveLeastSquares(forgetting=0.9, p0=1e2, max_covariance=1e3).fit(u, y)
    # 200 poorly exciting samples: only u[0] moves, the rest of φ is (near) constant
    rng = np.random.default_rng(23)
    u_poor = np.zeros((200, 3))
    u_poor[:, 0] = rng.standard_normal(200)
    rls.max_condition = np.inf  # let it adapt anyway: the cap must hold
    for i in range(0, 200, 10):
        rls.update(u_poor[i:i + 10], np.zeros((10, 3)) + 1e-3 * rng.standard_normal((10, 3)))
        assert np.array_equal(rls.P_, rls.P_.T)
        assert np.max(np.linalg.eigvalsh(rls.P_)) <= 1e3 * (1 + 1e-12)
    assert np.all(np.isfinite(rls.theta_))


# ----------------------------------------------------------------------------- validation
@pytest.mark.parametrize("cls", [RecursiveLeastSquares, KalmanIdentifier, ExtremeLearningMachine])
@pytest.mark.parametrize("bad", [0.0, -0.5, 1.2])
def test_bad_forgetting(cls, bad):
    u, y = arx_data(n=100)
    with pytest.raises(ValueError, match=rf"The 'forgetting' parameter of {cls.__name__} "
                                         r"must be a float in \(0, 1\]\. Got"):
        cls(forgetting=bad).fit(u, y)


def test_bad_parameters():
    u, y = arx_data(n=100)
    with pytest.raises(ValueError, match="'n_hidden' parameter of ExtremeLearningMachine"):
        ExtremeLearningMachine(n_hidden=0).fit(u, y)
    with pytest.raises(TypeError, match="'n_hidden'"):
        ExtremeLearningMachine(n_hidden=2.5).fit(u, y)
    with pytest.raises(ValueError, match="'activation'"):
        ExtremeLearningMachine(activation="relu").fit(u, y)
    with pytest.raises(ValueError, match="'regularisation' parameter of LeastSquares"):
        LeastSquares(regularisation=-1.0).fit(u, y)
    with pytest.raises(ValueError, match="'p0' parameter of RecursiveLeastSquares"):
        RecursiveLeastSquares(p0=1e9, max_covariance=1e8).fit(u, y)
    with pytest.raises(ValueError, match="'process_noise'"):
        KalmanIdentifier(process_noise=-1e-3).fit(u, y)
    with pytest.raises(ValueError, match="'measurement_variance'"):
        KalmanIdentifier(measurement_variance=0.0).fit(u, y)
    with pytest.raises(ValueError, match="'n_states' parameter of PredictionErrorSS must be a "
                                         "multiple of n_outputs=3"):
        PredictionErrorSS(n_states=4).fit(u, y)
    with pytest.raises(TypeError):
        LeastSquares(forgetting=0.9)  # unknown keyword
    with pytest.raises(TypeError):
        LeastSquares(0.1)  # keyword-only


@pytest.mark.parametrize("make", ALL, ids=IDS)
def test_bad_data(make):
    u, y = arx_data(n=100)
    with pytest.raises(ValueError, match="same number of rows"):
        make().fit(u[:-1], y)
    y_nan = y.copy()
    y_nan[5, 1] = np.nan
    with pytest.raises(ValueError, match="'y' parameter .* contains NaN"):
        make().fit(u, y_nan)
    with pytest.raises(ValueError, match="at least"):
        make().fit(u[:3], y[:3])
    with pytest.raises(ValueError, match="2-D array"):
        make().fit(u[:, :, None], y)
    model = make().fit(u, y)
    with pytest.raises(ValueError, match="'u' parameter .* must have 3 columns"):
        model.update(u[:10, :2], y[:10])
    u_inf = u[:10].copy()
    u_inf[0, 0] = np.inf
    with pytest.raises(ValueError, match="'u' parameter .* contains NaN or inf"):
        model.update(u_inf, y[:10])
    with pytest.raises(ValueError, match="'mode'"):
        model.fit_percent(u, y, mode="sim")
    with pytest.raises(NotFittedError):
        make().predict(u, y)


def test_update_on_unfitted_recursive_identifier_starts_from_prior():
    u, y = arx_data(n=301, seed=24)
    a = RecursiveLeastSquares().update(u, y)
    b = RecursiveLeastSquares().fit(u, y)
    np.testing.assert_allclose(a.theta_, b.theta_, rtol=1e-12)
    assert a.n_updates_ == 1


# ----------------------------------------------------------------------------- reliability
SCALED = [
    lambda: LeastSquares(),
    lambda: RecursiveLeastSquares(),
    lambda: KalmanIdentifier(),
    lambda: PredictionErrorSS(),
    lambda: ExtremeLearningMachine(n_hidden=10, regularisation=1e-3),
]


@pytest.mark.parametrize("make", SCALED, ids=IDS)
@pytest.mark.parametrize("scale", [1e-4, 1e4, 1e200])
def test_same_model_after_rescaling_the_data(make, scale):
    # Both u and y scaled by c: y[k+1] = A y[k] + B u[k] is unchanged, so A and B must be.
    u, y = arx_data(n=400, seed=30)
    ref = make().fit(u[:300], y[:300])
    scaled = make().fit(u[:300] * scale, y[:300] * scale)
    for i in range(300, 400, 10):
        ref.update(u[i:i + 10], y[i:i + 10])
        scaled.update(u[i:i + 10] * scale, y[i:i + 10] * scale)
    assert not scaled.frozen_
    assert scaled.excitation_ == pytest.approx(ref.excitation_, rel=1e-6)
    np.testing.assert_allclose(scaled.A_, ref.A_, atol=1e-6)
    np.testing.assert_allclose(scaled.B_, ref.B_, atol=1e-6)


def test_excitation_measure_does_not_overflow():
    u, y = arx_data(n=100, seed=31)
    phi = np.hstack([y, u])
    for scale in (1e-200, 1e200):
        assert equilibrated_condition(phi * scale) == pytest.approx(equilibrated_condition(phi))


@pytest.mark.parametrize("make", [
    lambda: RecursiveLeastSquares(),
    lambda: ExtremeLearningMachine(n_hidden=10, regularisation=1e-3),
], ids=["rls", "elm"])
def test_an_outlier_burst_is_refused(make):
    u, y = arx_data(n=600, seed=3)
    model = make().fit(u[:300], y[:300])
    A = model.A_.copy()
    model.update(100 * u[300:310], 100 * y[300:310])
    assert model.frozen_ and model.freeze_reason_.startswith("outlier:")
    assert np.array_equal(model.A_, A)
    for i in range(310, 600, 10):
        model.update(u[i:i + 10], y[i:i + 10])
    # The burst did not send the model away (unguarded, the ELM's diag(A) reaches ~3-30).
    assert np.max(np.abs(np.diag(model.A_) - np.diag(A_TRUE))) < 0.3


def test_misconfiguration_raises_at_construction():
    with pytest.raises(ValueError, match="The 'regularisation' parameter of LeastSquares must"):
        LeastSquares(regularisation=-1)
    with pytest.raises(ValueError, match="The 'window' parameter of PredictionErrorSS must"):
        PredictionErrorSS(window=1)
    with pytest.raises(ValueError, match="The 'forgetting' parameter of RecursiveLeastSquares"):
        RecursiveLeastSquares(forgetting=0.0)
    with pytest.raises(ValueError, match="The 'outlier_threshold' parameter of "
                                         "ExtremeLearningMachine"):
        ExtremeLearningMachine(outlier_threshold=0.5)
    # A window shorter than the regressors can never be identified from.
    with pytest.raises(ValueError, match=r"The 'window' parameter of LeastSquares must be at "
                                         r"least 8 samples"):
        LeastSquares(window=5).check_dimensions(4, 3)
    LeastSquares(window=8).check_dimensions(4, 3)


# ----------------------------------------------------------------------------- grey box
def _grey_box_data(true_system, n=200, seed=40):
    """Open-loop ΔPc PRBS through the true system plus a constant load 0.05 pu in area 1."""
    rng = np.random.default_rng(seed)
    u = np.repeat(rng.choice([-0.1, 0.1], size=(n // 5 + 1, 3)), 5, axis=0)[:n]
    A, Bc, Bl, _ = true_system.matrices()
    sys_d = control.c2d(control.ss(A, np.hstack([Bc, Bl]), np.eye(12), 0), 0.1, method="zoh")
    x = np.zeros(12)
    y = np.zeros((n, 3))
    load = np.array([0.05, 0.0, 0.0])
    for k in range(n):
        y[k] = x[2::4]
        x = sys_d.A @ x + sys_d.B @ np.r_[u[k], load]
    return np.hstack([u, np.ones((n, 1))]), y


def test_grey_box_recovers_the_physical_parameters_and_the_true_map():
    from lfc.ident import GreyBoxAreaModel
    from lfc.model import load_system

    nominal = load_system("data/systems/three_area.toml")
    true = nominal.with_areas(governor_time_constant=[0.09, 0.05, 0.08],
                              inertia_2h=list(1.1 * nominal.parameter("inertia_2h")))
    u, y = _grey_box_data(true)
    gb = GreyBoxAreaModel(system=nominal, sample_time=0.1, noise_model="none").fit(u, y)
    for name in ("governor_time_constant", "inertia_2h", "damping", "droop"):
        np.testing.assert_allclose(gb.parameters_[name], true.parameter(name), rtol=1e-5)
    # The loads are determined up to the conserved Σ ΔPtie mode (a constant tie offset acts
    # like a load), so only their total effect is checked: the prediction below.
    # Independent reference: python-control's ZOH of the true system, ΔPc -> Δf.
    A, Bc, _, _ = true.matrices()
    C = np.zeros((3, 12))
    C[np.arange(3), 4 * np.arange(3) + 2] = 1.0
    ref = control.c2d(control.ss(A, Bc, C, 0), 0.1, method="zoh")
    model = gb.to_state_space(0.1)
    np.testing.assert_allclose(model.A, ref.A, atol=1e-6)
    np.testing.assert_allclose(model.B[:, :3], ref.B, atol=1e-6)
    assert gb.excitation_ < 1e4
    # One-step predictions are aligned as for the other identifiers.
    pred = gb.predict(u, y)
    np.testing.assert_allclose(pred[:-1], y[1:], atol=1e-6)


def test_grey_box_validation():
    from lfc.ident import GreyBoxAreaModel
    from lfc.model import load_system

    nominal = load_system("data/systems/three_area.toml")
    with pytest.raises(TypeError, match="The 'system' parameter of GreyBoxAreaModel"):
        GreyBoxAreaModel(system="three_area", sample_time=0.1)
    with pytest.raises(ValueError, match="The 'parameters' parameter of GreyBoxAreaModel"):
        GreyBoxAreaModel(system=nominal, sample_time=0.1, parameters=("inertia",))
    with pytest.raises(ValueError, match="The 'noise_model' parameter of GreyBoxAreaModel"):
        GreyBoxAreaModel(system=nominal, sample_time=0.1, noise_model="white")
    with pytest.raises(ValueError, match="The 'sample_time' parameter of GreyBoxAreaModel"):
        GreyBoxAreaModel(system=nominal, sample_time=0.0)
    gb = GreyBoxAreaModel(system=nominal, sample_time=0.1)
    with pytest.raises(ValueError, match="at least 3 input columns"):
        gb.fit(np.ones((100, 2)), np.ones((100, 3)))


@pytest.mark.parametrize("make, name, bad", [
    (lambda: ExtremeLearningMachine(n_hidden=10, seed=0), "forgetting", 1.5),
    (lambda: LeastSquares(window=300), "window", 0),
    (lambda: RecursiveLeastSquares(forgetting=0.99), "forgetting", -0.1),
    (lambda: PredictionErrorSS(n_states=3, window=300), "max_nfev_update", 0),
])
def test_update_revalidates_a_parameter_changed_after_fit(make, name, bad):
    """update skips re-validating unchanged parameters, but never a changed one."""
    u, y = arx_data(n=400)
    ident = make().fit(u[:300], y[:300])
    ident.update(u[300:310], y[300:310])               # unchanged: accepted
    setattr(ident, name, bad)
    with pytest.raises(ValueError, match=f"'{name}' parameter"):
        ident.update(u[310:320], y[310:320])


def test_update_revalidates_numpy_scalar_parameters():
    """A numpy-scalar parameter changed after fit is compared by value, not by identity."""
    u, y = arx_data(n=400)
    for _ in range(50):
        ls = LeastSquares(window=np.int64(300)).fit(u[:300], y[:300])
        ls.window = np.int64(250)
        ls.window = np.int64(-7)
        with pytest.raises(ValueError, match="'window' parameter"):
            ls.update(u[300:305], y[300:305])
