"""Prediction-error identification of an innovations-form state-space model, eq. (4.38).

The counterpart of MATLAB ``ssest`` (Sec. 4.4.2): the one-step predictor of the
innovations model

    x̂[k+1] = A x̂[k] + B u[k] + K e[k],   ŷ[k] = C x̂[k],   e[k] = y[k] - ŷ[k]

i.e. x̂[k+1] = (A - K C) x̂[k] + B u[k] + K y[k], is fitted by minimising the sum of squared
prediction errors V_N = Σ_k ||e[k]||² (4.38) by a compiled Levenberg-Marquardt iteration
(:func:`_levenberg_marquardt`) with the exact Jacobian of the errors (the sensitivity
recursion of the predictor, see :func:`_prediction_errors`). It finds the same minimum as
``scipy.optimize.least_squares(method="lm")`` (MINPACK) from the same start, to the
optimiser's tolerance (tested), at a fraction of the cost: each step solves the small
(n_par × n_par) damped normal equations by Cholesky, instead of MINPACK's pivoted QR of the
tall Jacobian.

Parameterisation (identifiable)
-------------------------------
``n_states = m n_outputs`` (a multiple of the number of outputs). C = [I 0 ... 0] and A is in
block observer-canonical form

    A = [[A_1, I, 0, ..., 0],          B = [B_1; ...; B_m],  K = [K_1; ...; K_m]
         [A_2, 0, I, ..., 0],
         ...
         [A_m, 0, 0, ..., 0]]

with free blocks A_i (ny x ny), B (n x nu), K (n x ny). For m = 1 (the default,
``n_states = n_outputs``) this is C = I with A, B, K full: the states are the measured
frequency deviations, as in the first-order model (4.33). The form is the observer
realisation of the MIMO ARMAX model with uniform observability indices m, so the
parameters are unique for a generic system (no similarity transform keeps this structure).

Initial guess
-------------
The least-squares ARX(m) estimate (eqs. 4.34-4.37 with m lags) with K = [A_1; ...; A_m].
This K makes A - K C a nilpotent shift, so the initial predictor *is* the ARX one-step
predictor (for m = 1 its loss equals :class:`~lfc.ident.LeastSquares`'s exactly) and it is
always stable. (K = 0 would instead give the output-error predictor, a free-run simulation,
whose loss is not the least-squares one.) The refinement is accepted only if A and A - K C
are stable and the loss did not increase; otherwise the initial guess is kept, so the PEM
loss is never worse than the initial guess's.
"""

from __future__ import annotations

import warnings

import numpy as np
from numba import njit

from .base import Identifier, _check_int, equilibrated_condition

__all__ = ["PredictionErrorSS"]

_BIG = 1e10  # residual used where an unstable trial predictor overflows
#: Termination tolerances of the Levenberg-Marquardt iteration, those of
#: ``scipy.optimize.least_squares`` (ftol = xtol = gtol = 1e-8).
_FTOL = _XTOL = _GTOL = 1e-8
#: Initial damping λ0 relative to the largest squared singular value of the column-scaled
#: Jacobian (Madsen, Nielsen & Tingleff 2004, τ = 1e-3 "if x0 is believed to be a good
#: approximation": the initial guess is the least-squares ARX fit or the previous model).
_TAU = 1e-3


def _arx_lag_regressor(u, y, m):
    """Rows φ_k = [y[k], ..., y[k-m+1], u[k], ..., u[k-m+1]], targets y[k+1], k = m-1..N-2."""
    n = y.shape[0]
    ys = [y[m - 1 - i: n - 1 - i] for i in range(m)]
    us = [u[m - 1 - i: n - 1 - i] for i in range(m)]
    return np.hstack(ys + us), y[m:]


@njit(cache=True)
def _prediction_errors(theta, u, y, x0, n_states, estimate_x0, with_jacobian, big):
    """One-step prediction errors of eq. (4.38) and, optionally, their exact Jacobian (compiled).

    θ is packed as ``PredictionErrorSS._pack``: the free columns A[:, :ny], B and K
    (row-major), then x̂[0] if ``estimate_x0`` (else x̂[0] = ``x0``). A is in block
    observer form (identity blocks above the diagonal) and C = [I 0]. The predictor
    x̂[k+1] = F x̂[k] + B u[k] + K y[k], F = A − K C, gives the errors
    e[k+1] = y[k+1] − C x̂[k+1], k = 0..N−2, returned flat as E ((N − 1) ny,).

    With ``with_jacobian`` also J ((N − 1) ny, n_par) = ∂e/∂θ, exact, by the sensitivity
    recursion of the predictor: S[k] = ∂x̂[k]/∂θ (n_states, n_par),

        S[k+1] = F S[k] + (∂A − ∂K C) x̂[k] + ∂B u[k] + ∂K y[k],   ∂e[k+1] = −C S[k+1],

    where ∂A_ij x̂ = x̂_j e_i, ∂B_ij u = u_j e_i and ∂K_ij (y − C x̂) = (y_j − x̂_j) e_i;
    S[0] is the identity on the x̂[0] block (zero without it). Entries that overflow (an
    unstable trial predictor) are set to ±``big`` (nan to +big), so the optimiser sees a
    huge cost instead of inf or nan.
    """
    n_steps, ny = y.shape
    nu = u.shape[1]
    n = n_states
    o_b = n * ny
    o_k = o_b + n * nu
    o_x = o_k + n * ny
    n_par = o_x + (n if estimate_x0 else 0)
    F = np.zeros((n, n))
    B = np.empty((n, nu))
    K = np.empty((n, ny))
    for i in range(n):
        for j in range(ny):
            K[i, j] = theta[o_k + i * ny + j]
            F[i, j] = theta[i * ny + j] - K[i, j]  # A - K C with C = [I 0]
        for j in range(nu):
            B[i, j] = theta[o_b + i * nu + j]
    for i in range(n - ny):  # identity super-diagonal blocks (observer form)
        F[i, i + ny] = 1.0
    x = np.empty(n)
    for i in range(n):
        x[i] = theta[o_x + i] if estimate_x0 else x0[i]
    n_jac = n_par if with_jacobian else 0
    E = np.empty((n_steps - 1) * ny)
    J = np.empty(((n_steps - 1) * ny, n_jac))
    x_next = np.empty(n)
    S = np.zeros((n, n_jac))
    S_next = np.empty((n, n_jac))
    if with_jacobian and estimate_x0:
        for i in range(n):
            S[i, o_x + i] = 1.0
    for k in range(n_steps - 1):
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += F[i, j] * x[j]
            for j in range(nu):
                acc += B[i, j] * u[k, j]
            for j in range(ny):
                acc += K[i, j] * y[k, j]
            x_next[i] = acc
        if with_jacobian:
            for i in range(n):
                for p in range(n_par):
                    S_next[i, p] = 0.0
                for j in range(n):  # S_next = F S, the inner loop along a contiguous row
                    f = F[i, j]
                    if f != 0.0:
                        for p in range(n_par):
                            S_next[i, p] += f * S[j, p]
                for j in range(ny):
                    S_next[i, i * ny + j] += x[j]
                    S_next[i, o_k + i * ny + j] += y[k, j] - x[j]
                for j in range(nu):
                    S_next[i, o_b + i * nu + j] += u[k, j]
            for i in range(ny):
                for p in range(n_par):
                    J[k * ny + i, p] = -S_next[i, p]
            S, S_next = S_next, S
        for i in range(ny):
            E[k * ny + i] = y[k + 1, i] - x_next[i]
        x, x_next = x_next, x
    for a in (E, J.reshape(-1)):
        in_range = True
        for i in range(a.size):  # branch-free scan (vectorised); nan compares False
            in_range &= (a[i] <= big) & (a[i] >= -big)
        if in_range:
            continue
        for i in range(a.size):
            if a[i] != a[i] or a[i] > big:  # nan, +inf or too large
                a[i] = big
            elif a[i] < -big:
                a[i] = -big
    return E, J


@njit(cache=True)
def _damped_step(G, g, lam, z):
    """Solve (G + λ I) z = −g in place by Cholesky (compiled); False if not positive definite.

    G (p, p) is the symmetric Gram matrix of the column-scaled Jacobian, g (p,) its gradient.
    """
    p = g.size
    L = np.zeros((p, p))
    for j in range(p):
        acc = G[j, j] + lam
        for k in range(j):
            acc -= L[j, k] * L[j, k]
        if not acc > 0.0:  # also nan
            return False
        L[j, j] = np.sqrt(acc)
        for i in range(j + 1, p):
            acc = G[i, j]
            for k in range(j):
                acc -= L[i, k] * L[j, k]
            L[i, j] = acc / L[j, j]
    for i in range(p):  # L w = −g
        acc = -g[i]
        for k in range(i):
            acc -= L[i, k] * z[k]
        z[i] = acc / L[i, i]
    for i in range(p - 1, -1, -1):  # Lᵀ z = w
        acc = z[i]
        for k in range(i + 1, p):
            acc -= L[k, i] * z[k]
        z[i] = acc / L[i, i]
    return True


@njit(cache=True)
def _levenberg_marquardt(theta0, u, y, x0, n_states, estimate_x0, big, max_nfev, ftol, xtol,
                         gtol, tau):
    """Minimise ½ Σ e[k]² of eq. (4.38) over θ by Levenberg-Marquardt (compiled).

    Each iterate θ has errors E and exact Jacobian J from :func:`_prediction_errors` (one
    pass, one function evaluation; after a failed step a trial's errors are computed first
    and its Jacobian only if it is accepted). With the column scaling D (the largest column norms of J
    seen so far, as MINPACK's ``lmder``), G = D⁻¹JᵀJD⁻¹ and g = D⁻¹JᵀE, the damped
    Gauss-Newton step in scaled variables z = D δ solves (G + λ I) z = −g (the minimiser of
    ||E + J δ||² + λ ||D δ||²), by Cholesky of the small p × p system; its predicted reduction
    of the cost is ½ (λ zᵀz − gᵀz). A step is accepted when the cost decreases; λ follows
    Nielsen's rule (Madsen, Nielsen & Tingleff 2004, Alg. 3.16): λ ← λ max(1/3, 1 − (2ρ − 1)³)
    on success (ρ = actual / predicted reduction), λ ← ν λ, ν ← 2ν on failure (also when
    G + λ I is numerically not positive definite). Stops as ``scipy.optimize.least_squares``:
    relative cost reduction, actual and predicted, <= ftol; scaled step
    <= xtol (xtol + ||D θ||); largest cosine between E and a column of J <= gtol; or
    ``max_nfev`` evaluations.

    Returns
    -------
    theta : ndarray (n_par,)
    cost : float
        ½ ||E(θ)||².
    nfev : int
    status : int
        0 max_nfev, 1 gtol, 2 ftol, 3 xtol, 4 zero cost.
    """
    theta = theta0.copy()
    E, J = _prediction_errors(theta, u, y, x0, n_states, estimate_x0, True, big)
    nfev = 1
    cost = 0.5 * np.dot(E, E)
    n_par = J.shape[1]
    D = np.zeros(n_par)
    z = np.empty(n_par)
    lam = -1.0
    nu = 2.0
    status = 0
    last_accepted = True
    while True:
        if cost == 0.0:
            status = 4
            break
        JtJ = J.T @ J
        Jte = J.T @ E
        e_norm = np.sqrt(2.0 * cost)
        g_max = 0.0
        for j in range(n_par):
            col = np.sqrt(JtJ[j, j])
            if col > 0.0:
                g_max = max(g_max, abs(Jte[j]) / (col * e_norm))
            D[j] = max(D[j], col)
            if D[j] == 0.0:
                D[j] = 1.0
        if g_max <= gtol:
            status = 1
            break
        if nfev >= max_nfev:
            break
        G = JtJ / np.outer(D, D)
        g = Jte / D
        if lam < 0.0:
            g_diag = 0.0
            for j in range(n_par):
                g_diag = max(g_diag, G[j, j])
            lam = tau * g_diag if g_diag > 0.0 else tau
        x_norm = np.sqrt(np.sum((D * theta) ** 2))
        done = False
        while True:
            if not _damped_step(G, g, lam, z):
                lam *= nu
                nu *= 2.0
                continue
            step = z / D
            predicted = 0.5 * (lam * np.dot(z, z) - np.dot(g, z))
            trial = theta + step
            # With the Jacobian in the same pass while steps succeed; after a failed step
            # the errors alone first (a failed trial's Jacobian is never used).
            E_new, J_new = _prediction_errors(trial, u, y, x0, n_states, estimate_x0,
                                              last_accepted, big)
            nfev += 1
            cost_new = 0.5 * np.dot(E_new, E_new)
            actual = cost - cost_new
            z_norm = np.sqrt(np.dot(z, z))
            last_accepted = actual > 0.0
            if last_accepted:
                rho = actual / predicted if predicted > 0.0 else 1.0
                old_cost = cost
                theta, E, cost = trial, E_new, cost_new
                lam *= max(1.0 / 3.0, 1.0 - (2.0 * rho - 1.0) ** 3)
                nu = 2.0
                if actual <= ftol * old_cost and predicted <= ftol * old_cost:
                    status = 2
                    done = True
                elif z_norm <= xtol * (xtol + x_norm):
                    status = 3
                    done = True
                elif J_new.shape[1] == n_par:
                    J = J_new
                else:  # accepted after a failure: its Jacobian now
                    E, J = _prediction_errors(theta, u, y, x0, n_states, estimate_x0, True, big)
                break
            lam *= nu
            nu *= 2.0
            if z_norm <= xtol * (xtol + x_norm):
                status = 3
                done = True
                break
            if nfev >= max_nfev:
                done = True
                break
        if done:
            break
    return theta, cost, nfev, status


@njit(cache=True)
def _predictor_outputs(F, Gw, x0, ny):
    """Rows C x̂[k+1], x̂[k+1] = F x̂[k] + Gw[k] from x̂[0] = x0, C = [I 0] (compiled).

    With F = A − K C and Gw[k] = B u[k] + K y[k] this is the one-step predictor of the
    innovations model (see :meth:`PredictionErrorSS.predict`).
    """
    n_steps, n = Gw.shape
    out = np.empty((n_steps, ny))
    x = x0.copy()
    x_next = np.empty(n)
    for k in range(n_steps):
        for i in range(n):
            acc = 0.0
            for j in range(n):
                acc += F[i, j] * x[j]
            x_next[i] = acc + Gw[k, i]
        x, x_next = x_next, x
        for i in range(ny):
            out[k, i] = x[i]
    return out


def _overflow_guard(y):
    """The ``big`` of :func:`_prediction_errors`, relative to the data so that data of 1e200
    are not clipped."""
    return _BIG * max(1.0, float(np.max(np.abs(y))))


def _spectral_radius(M):
    return float(np.max(np.abs(np.linalg.eigvals(M)))) if M.size else 0.0


class PredictionErrorSS(Identifier):
    """Innovations-form state-space model by prediction-error minimisation, eq. (4.38).

    See the module docstring for the predictor, the identifiable parameterisation and the
    initial guess. :meth:`update` appends the new samples to the stored data (sliding
    ``window`` if set), warm-starts from the previous model (or from the ARX estimate of
    the new window if that predicts better) and runs at most ``max_nfev_update``
    evaluations.

    Parameters
    ----------
    n_states : int or None, default None
        Model order n; ``None`` means n = n_outputs (C = I). Must be a multiple of
        n_outputs.
    estimate_initial_state : bool, default False
        Also estimate x̂[0]. Otherwise x̂[0] = C^+ y[0] = [y[0]; 0], which gives e[0] = 0.
    max_nfev : int, default 200
        Function evaluations (prediction-error passes; the exact Jacobian comes from the
        same pass, by the sensitivity recursion, and is not counted) of the optimiser in
        :meth:`fit`, as scipy's ``least_squares`` counts them.
    max_nfev_update : int, default 20
        Function evaluations per :meth:`update` (a bounded cost every second).
    window : int or None, default None
        Samples kept for :meth:`update` (``None``: all).
    max_condition : float, default 1e8
        Excitation threshold on the equilibrated ARX(m) regressor, see
        :class:`~lfc.ident.base.Identifier`.

    Attributes
    ----------
    A_ : ndarray (n_states, n_states)
    B_ : ndarray (n_states, n_inputs)
    C_ : ndarray (n_outputs, n_states), [I 0]
    D_ : ndarray (n_outputs, n_inputs), zero
    K_ : ndarray (n_states, n_outputs)
        Predictor (Kalman) gain of the innovations model; an MPC observer may use it.
    x0_ : ndarray (n_states,)
        Initial state of the last fitted data.
    loss_ : float
        Mean of e[k]², k = 1..N-1, over all outputs (V_N of eq. 4.38 / number of terms).
    initial_loss_ : float
        The same loss for the initial guess of the last fit/update.
    optimised_ : bool
        Whether the optimiser's result was accepted (else the initial guess was kept).
    nfev_ : int
        Function evaluations used by the last optimisation.
    """

    def __init__(self, *, n_states=None, estimate_initial_state=False, max_nfev=200,
                 max_nfev_update=20, window=None, max_condition=1e8):
        self.n_states = n_states
        self.estimate_initial_state = estimate_initial_state
        self.max_nfev = max_nfev
        self.max_nfev_update = max_nfev_update
        self.window = window
        self.max_condition = max_condition
        self._validate_params()

    # ------------------------------------------------------------------ parameters
    def _validate_params(self):
        owner = self._name()
        _check_int(owner, "n_states", self.n_states, 1, allow_none=True)
        if not isinstance(self.estimate_initial_state, (bool, np.bool_)):
            raise TypeError(
                f"The 'estimate_initial_state' parameter of {owner} must be a bool. "
                f"Got {self.estimate_initial_state!r} instead."
            )
        _check_int(owner, "max_nfev", self.max_nfev, 1)
        _check_int(owner, "max_nfev_update", self.max_nfev_update, 1)
        _check_int(owner, "window", self.window, 2, allow_none=True)
        self._check_max_condition()

    def _validate_params_shapes(self):
        ny = self.n_outputs_
        n = ny if self.n_states is None else self.n_states
        if n % ny != 0:
            raise ValueError(
                f"The 'n_states' parameter of PredictionErrorSS must be a multiple of "
                f"n_outputs={ny} (block observer-canonical form). Got {n} instead."
            )
        self.n_states_ = n
        self._m = n // ny

    def _min_steps(self, n_inputs, n_outputs):
        # ARX(m) needs m (n_outputs + n_inputs) regression rows after m - 1 lags.
        n = n_outputs if self.n_states is None else int(self.n_states)
        m = max(n // n_outputs, 1)
        return m * (n_outputs + n_inputs) + m

    def _pack(self, A, B, K, x0):
        ny = self.n_outputs_
        parts = [A[:, :ny].ravel(), B.ravel(), K.ravel()]
        if self.estimate_initial_state:
            parts.append(x0)
        return np.concatenate(parts)

    def _unpack_batch(self, thetas):
        """Parameter vectors (P, n_par) -> A (P,n,n), B (P,n,nu), K (P,n,ny), x0 (P,n) or None."""
        n, ny, nu = self.n_states_, self.n_outputs_, self.n_inputs_
        P = thetas.shape[0]
        i = 0
        Acol = thetas[:, i: i + n * ny].reshape(P, n, ny)
        i += n * ny
        B = thetas[:, i: i + n * nu].reshape(P, n, nu)
        i += n * nu
        K = thetas[:, i: i + n * ny].reshape(P, n, ny)
        i += n * ny
        x0 = thetas[:, i: i + n] if self.estimate_initial_state else None
        A = np.zeros((P, n, n))
        A[:, :, :ny] = Acol
        for j in range(self._m - 1):  # identity super-diagonal blocks (observer form)
            A[:, j * ny:(j + 1) * ny, (j + 1) * ny:(j + 2) * ny] = np.eye(ny)
        return A, B, K, x0

    def _C(self):
        C = np.zeros((self.n_outputs_, self.n_states_))
        C[:, : self.n_outputs_] = np.eye(self.n_outputs_)
        return C

    def _default_x0(self, y0):
        x0 = np.zeros(self.n_states_)
        x0[: self.n_outputs_] = y0  # C^+ y0 for C = [I 0]
        return x0

    # ------------------------------------------------------------------ predictor
    def _errors(self, theta, u, y, with_jacobian=False):
        """Prediction errors e[1..N-1] ((N-1) ny,) of θ and, optionally, their exact
        Jacobian ((N-1) ny, n_par), by :func:`_prediction_errors`."""
        E, J = _prediction_errors(theta, u, y, self._default_x0(y[0]), self.n_states_,
                                  self.estimate_initial_state, with_jacobian, _overflow_guard(y))
        return (E, J) if with_jacobian else E

    def _loss(self, theta, u, y):
        return float(np.mean(self._errors(theta, u, y) ** 2))

    def _arx_init(self, u, y):
        """ARX(m) least-squares estimate in observer form with K = [A_1; ...; A_m]."""
        m, ny, nu = self._m, self.n_outputs_, self.n_inputs_
        phi, target = _arx_lag_regressor(u, y, m)
        theta, *_ = np.linalg.lstsq(phi, target, rcond=None)  # eq. (4.36)
        Acol = np.vstack([theta[i * ny:(i + 1) * ny].T for i in range(m)])
        B = np.vstack([theta[m * ny + i * nu: m * ny + (i + 1) * nu].T for i in range(m)])
        n = self.n_states_
        A = np.zeros((n, n))
        A[:, :ny] = Acol
        for j in range(m - 1):
            A[j * ny:(j + 1) * ny, (j + 1) * ny:(j + 2) * ny] = np.eye(ny)
        return self._pack(A, B, Acol.copy(), self._default_x0(y[0]))

    def _stable(self, theta):
        A, _, K, _ = self._unpack_batch(theta[None, :])
        F = A[0] - K[0] @ self._C()
        return _spectral_radius(A[0]) < 1.0 and _spectral_radius(F) < 1.0

    def _jacobian(self, theta, u, y):
        """Exact Jacobian ∂e/∂θ ((N-1) ny, n_par) of the prediction errors (sensitivity
        recursion of :func:`_prediction_errors`)."""
        return self._errors(theta, u, y, with_jacobian=True)[1]

    def _optimise(self, theta0, u, y, max_nfev, loss0=None):
        """Refine θ0 by least squares on the stacked prediction errors (4.38); ``loss0`` is
        θ0's loss when the caller has it."""
        loss0 = self._loss(theta0, u, y) if loss0 is None else loss0
        theta1, cost, nfev, _ = _levenberg_marquardt(
            theta0, u, y, self._default_x0(y[0]), self.n_states_, self.estimate_initial_state,
            _overflow_guard(y), int(max_nfev), _FTOL, _XTOL, _GTOL, _TAU)
        self.nfev_ = int(nfev)
        finite = bool(np.all(np.isfinite(theta1)))
        loss1 = 2.0 * cost / ((y.shape[0] - 1) * self.n_outputs_) if finite else np.inf
        accepted = bool(np.isfinite(loss1) and loss1 <= loss0 and self._stable(theta1))
        with np.errstate(over="ignore"):
            self.initial_loss_ = float(loss0 * np.float64(self._y_unit) ** 2)  # data units
        self.optimised_ = accepted
        return (theta1, loss1) if accepted else (theta0, loss0)

    def _set_units(self, u, y):
        """One scale for all inputs and one for all outputs, from the fit data: the
        optimiser works on data of unit amplitude (its cost of 1e200 data would overflow)."""
        self._u_unit = float(np.max(np.abs(u))) or 1.0
        self._y_unit = float(np.max(np.abs(y))) or 1.0

    def _set_model(self, theta, loss, y0):
        """Store θ (of the unit-scaled data) and the model in the data's units."""
        A, B, K, x0 = self._unpack_batch(theta[None, :])
        ratio = self._y_unit / self._u_unit
        self.theta_ = theta.copy()
        self.A_, self.B_, self.K_ = A[0], B[0] * ratio, K[0]
        self.x0_ = (self._default_x0(y0 / self._y_unit) if x0 is None
                    else x0[0].copy()) * self._y_unit
        self.C_ = self._C()
        self.D_ = np.zeros((self.n_outputs_, self.n_inputs_))
        with np.errstate(over="ignore"):
            self.loss_ = float(loss * np.float64(self._y_unit) ** 2)
        self.stable_ = _spectral_radius(self.A_) < 1.0

    # ------------------------------------------------------------------ fit / update
    def _fit(self, u, y):
        phi, _ = _arx_lag_regressor(u, y, self._m)
        cond = equilibrated_condition(phi)
        if cond > self.max_condition:
            self._raise_poor(cond)
        self._set_units(u, y)
        us, ys = u / self._u_unit, y / self._y_unit
        theta, loss = self._optimise(self._arx_init(us, ys), us, ys, int(self.max_nfev))
        self._set_model(theta, loss, y[0])
        self.excitation_ = cond
        if not self.stable_:
            warnings.warn(
                "PredictionErrorSS identified an unstable A (spectral radius >= 1); the "
                "data may not come from a stable system.", RuntimeWarning, stacklevel=3,
            )
        self._u_buf, self._y_buf = self._trim(u, y)

    def _update(self, u_new, y_new):
        self._u_buf, self._y_buf = self._trim(
            np.vstack([self._u_buf, u_new]), np.vstack([self._y_buf, y_new])
        )
        u, y = self._u_buf, self._y_buf
        if u.shape[0] < self._min_steps(self.n_inputs_, self.n_outputs_):
            return self._freeze(np.inf, f"too few samples: {u.shape[0]} in the window")
        phi, _ = _arx_lag_regressor(u, y, self._m)
        cond = equilibrated_condition(phi)  # the rows the refit uses: the whole window
        if cond > self.max_condition:
            return self._freeze(cond, self._poor_reason(cond, f"the {len(phi)} rows the fit uses"))
        u, y = u / self._u_unit, y / self._y_unit
        warm = self.theta_.copy()
        if self.estimate_initial_state:
            warm[-self.n_states_:] = self._default_x0(y[0])  # x̂[0] of the new window
        arx = self._arx_init(u, y)
        loss_warm, loss_arx = self._loss(warm, u, y), self._loss(arx, u, y)
        theta0, loss0 = (warm, loss_warm) if loss_warm <= loss_arx else (arx, loss_arx)
        theta, loss = self._optimise(theta0, u, y, int(self.max_nfev_update), loss0)
        self._set_model(theta, loss, y[0] * self._y_unit)
        return self._adapted(cond)

    # ------------------------------------------------------------------ predictor API
    def predict(self, u, y):
        """One-step-ahead predictions ŷ[k+1|k] of the innovations predictor.

        Row ``k`` is ``C x̂[k+1]`` with x̂[k+1] = (A - K C) x̂[k] + B u[k] + K y[k] and
        x̂[0] = C^+ y[0] = [y[0]; 0]: it predicts ``y[k+1]`` from data up to sample k.
        Compare ``predict(u, y)[:-1]`` with ``y[1:]``.

        Parameters
        ----------
        u : array_like (n_steps, n_inputs)
        y : array_like (n_steps, n_outputs)

        Returns
        -------
        ndarray (n_steps, n_outputs)
        """
        self._check_fitted()
        u, y = self._check_data(u, y, min_steps=1, fitted_shapes=True)
        F = self.A_ - self.K_ @ self.C_
        Gw = u @ self.B_.T + y @ self.K_.T
        return _predictor_outputs(F, Gw, self._default_x0(y[0]), self.n_outputs_)

    def simulate(self, u, y0):
        """Free-run simulation x[k+1] = A x[k] + B u[k], y[k] = C x[k] (e = 0).

        Row 0 is C x[0]; row ``k`` is driven by ``u[0..k-1]``, aligned with a measured
        ``y`` whose first sample is ``y0``.

        Parameters
        ----------
        u : array_like (n_steps, n_inputs)
        y0 : array_like (n_outputs,) or (n_states,)
            Initial output (x[0] = C^+ y0 = [y0; 0]) or, with n_states elements, the
            initial state itself.

        Returns
        -------
        ndarray (n_steps, n_outputs)
        """
        self._check_fitted()
        u, y0 = self._check_sim(u, y0, n_init=self.n_states_)
        x = y0.copy() if y0.size == self.n_states_ else self._default_x0(y0)
        Bu = u @ self.B_.T
        out = np.empty((u.shape[0], self.n_outputs_))
        out[0] = self.C_ @ x
        for k in range(u.shape[0] - 1):
            x = self.A_ @ x + Bu[k]
            out[k + 1] = self.C_ @ x
        return out
