"""Hildreth's QP procedure against scipy (SLSQP), brute-force KKT and eq. (4.28)."""

import itertools

import numpy as np
import pytest
from scipy.optimize import minimize

from lfc.control import hildreth


def random_qp(rng, n, n_con):
    L = rng.normal(size=(n, n))
    E = L @ L.T + 0.5 * np.eye(n)
    F = rng.normal(size=n) * 3
    M = rng.normal(size=(n_con, n))
    gamma = rng.uniform(-0.5, 1.0, size=n_con)
    x_feasible = rng.normal(size=n) * 0.1       # make the problem feasible by construction
    gamma = np.maximum(gamma, M @ x_feasible + 0.05)
    return E, F, M, gamma


def brute_force(E, F, M, gamma):
    """Exact solution by enumerating active sets and checking the KKT conditions."""
    n_con = len(gamma)
    for size in range(n_con + 1):
        for act in itertools.combinations(range(n_con), size):
            act = list(act)
            if size:
                Ma, ga = M[act], gamma[act]
                K = np.block([[E, Ma.T], [Ma, np.zeros((size, size))]])
                try:
                    sol = np.linalg.solve(K, np.concatenate([-F, ga]))
                except np.linalg.LinAlgError:
                    continue
                x, lam = sol[:len(F)], sol[len(F):]
            else:
                x, lam = np.linalg.solve(E, -F), np.zeros(0)
            if np.all(lam >= -1e-10) and np.all(M @ x <= gamma + 1e-10):
                return x
    raise RuntimeError("no KKT point")


def test_unconstrained_optimum_returned_when_feasible():
    rng = np.random.default_rng(0)
    E, F, M, _ = random_qp(rng, 4, 3)
    x0 = -np.linalg.solve(E, F)
    res = hildreth(E, F, M, M @ x0 + 1.0)
    np.testing.assert_allclose(res.x, x0, rtol=0, atol=1e-12)
    assert res.converged and res.n_iter == 0 and not res.active.any()
    np.testing.assert_array_equal(res.lambda_, 0.0)


@pytest.mark.parametrize("seed", range(8))
def test_random_convex_qps_match_slsqp_and_brute_force(seed):
    rng = np.random.default_rng(seed)
    n, n_con = rng.integers(2, 6), rng.integers(2, 8)
    E, F, M, gamma = random_qp(rng, n, n_con)
    res = hildreth(E, F, M, gamma, max_iter=5000, tol=1e-13)
    assert res.converged
    exact = brute_force(E, F, M, gamma)
    np.testing.assert_allclose(res.x, exact, atol=1e-6)
    ref = minimize(lambda x: 0.5 * x @ E @ x + F @ x, np.zeros(n), jac=lambda x: E @ x + F,
                   method="SLSQP",
                   constraints=[{"type": "ineq", "fun": lambda x: gamma - M @ x,
                                 "jac": lambda x: -M}],
                   options={"ftol": 1e-12, "maxiter": 500})
    # SLSQP may stop on its line-search precision limit; its point is what we compare
    assert ref.status in (0, 8)
    np.testing.assert_allclose(res.x, ref.x, atol=1e-6)
    # KKT: stationarity and complementary slackness
    np.testing.assert_allclose(E @ res.x + F + M.T @ res.lambda_, 0.0, atol=1e-6)
    np.testing.assert_allclose(res.lambda_ * (M @ res.x - gamma), 0.0, atol=1e-6)


def test_active_multipliers_satisfy_eq_4_28():
    rng = np.random.default_rng(3)
    E, F, M, gamma = random_qp(rng, 4, 6)
    res = hildreth(E, F, M, gamma, max_iter=5000, tol=1e-14)
    assert res.converged and res.active.any()
    Ma, ga = M[res.active], gamma[res.active]
    Einv = np.linalg.inv(E)
    lam_act = -np.linalg.solve(Ma @ Einv @ Ma.T, ga + Ma @ Einv @ F)     # (4.28)
    np.testing.assert_allclose(res.lambda_[res.active], lam_act, rtol=1e-6, atol=1e-8)


def test_infeasible_constraints_reported_without_nan():
    E, F = np.eye(2), np.array([1.0, -2.0])
    M = np.array([[1.0, 0.0], [-1.0, 0.0]])            # x0 <= -1 and x0 >= 1
    gamma = np.array([-1.0, -1.0])
    res = hildreth(E, F, M, gamma, max_iter=200)
    assert not res.converged
    assert np.all(np.isfinite(res.x)) and np.all(np.isfinite(res.lambda_))
    assert res.max_violation > 0


def test_zero_row_with_negative_bound_is_infeasible():
    res = hildreth(np.eye(2), np.ones(2), np.array([[0.0, 0.0], [1.0, 0.0]]),
                   np.array([-1.0, -5.0]))
    assert not res.converged and np.all(np.isfinite(res.x))


def test_iteration_limit_reports_non_convergence():
    # strongly coupled constraints converge slowly; one sweep cannot be enough
    E = np.array([[1.0, 0.999], [0.999, 1.0]])
    F = np.array([-3.0, -3.0])
    M = np.array([[1.0, 0.0], [0.0, 1.0]])
    res = hildreth(E, F, M, np.array([0.1, 0.1]), max_iter=1)
    assert not res.converged and res.n_iter == 1
    assert np.all(np.isfinite(res.x))


@pytest.mark.parametrize("E, message", [
    (np.array([[1.0, 2.0], [0.0, 1.0]]), "symmetric"),
    (np.array([[1.0, 0.0], [0.0, -1.0]]), "positive definite"),
    (np.array([[1.0, 0.0], [0.0, 0.0]]), "positive definite"),
    (np.ones((2, 3)), "square"),
])
def test_invalid_hessian(E, message):
    with pytest.raises(ValueError, match=message):
        hildreth(E, np.zeros(2), np.eye(2), np.ones(2))


def test_shape_and_parameter_errors():
    with pytest.raises(ValueError, match="'F'"):
        hildreth(np.eye(2), np.zeros(3), np.eye(2), np.ones(2))
    with pytest.raises(ValueError, match="'M'"):
        hildreth(np.eye(2), np.zeros(2), np.eye(3), np.ones(3))
    with pytest.raises(ValueError, match="'gamma'"):
        hildreth(np.eye(2), np.zeros(2), np.eye(2), np.ones(3))
    with pytest.raises(ValueError, match="NaN"):
        hildreth(np.eye(2), np.array([np.nan, 0.0]), np.eye(2), np.ones(2))
    with pytest.raises(ValueError, match="max_iter"):
        hildreth(np.eye(2), np.zeros(2), np.eye(2), np.ones(2), max_iter=0)
    with pytest.raises(ValueError, match="tol"):
        hildreth(np.eye(2), np.zeros(2), np.eye(2), np.ones(2), tol=-1.0)


# --- compiled iteration against the Python reference -------------------------------------------

from hypothesis import given, settings, strategies as st  # noqa: E402


@settings(max_examples=60, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), n=st.integers(1, 6), n_con=st.integers(1, 10),
       feasible=st.booleans(), max_iter=st.sampled_from([3, 50, 500]))
def test_compiled_hildreth_equals_the_python_iteration(seed, n, n_con, feasible, max_iter):
    rng = np.random.default_rng(seed)
    E, F, M, gamma = random_qp(rng, n, n_con)
    if not feasible:      # two opposite half-spaces that cannot both hold: Mx <= g, −Mx <= −g − 1
        M = np.vstack([M, -M[:1]])
        gamma = np.concatenate([gamma, [-gamma[0] - 1.0]])
    fast = hildreth(E, F, M, gamma, max_iter=max_iter)
    ref = hildreth(E, F, M, gamma, max_iter=max_iter, compiled=False)
    np.testing.assert_allclose(fast.x, ref.x, rtol=0, atol=1e-12 * max(1.0, np.abs(ref.x).max()))
    np.testing.assert_allclose(fast.lambda_, ref.lambda_, rtol=0,
                               atol=1e-12 * max(1.0, np.abs(ref.lambda_).max()))
    assert (fast.converged, fast.n_iter, fast.message) == (ref.converged, ref.n_iter, ref.message)
    np.testing.assert_array_equal(fast.active, ref.active)
    if not feasible:
        assert not fast.converged


def test_compiled_hildreth_reports_a_zero_row_and_no_constraints():
    E, F = np.eye(2), np.array([1.0, 0.0])
    for M, gamma in ((np.zeros((1, 2)), np.array([-1.0])), (np.zeros((0, 2)), np.zeros(0))):
        fast, ref = hildreth(E, F, M, gamma), hildreth(E, F, M, gamma, compiled=False)
        assert (fast.converged, fast.message) == (ref.converged, ref.message)
        np.testing.assert_array_equal(fast.x, ref.x)
