"""Least-squares identification of the multi-area first-order model, eqs. (4.32)-(4.37).

The internal model of Sec. 4.4.1 is the first-order MIMO ARX model (4.33)

    y[k+1] = A y[k] + B u[k],    y = (Δf_1..Δf_N),  u = (ΔP_1..ΔP_N),

written as the linear regression y[k+1]^T = φ_k^T Θ with φ_k = [y[k]; u[k]] and
Θ = [A B]^T (eq. 4.37). :class:`LeastSquares` solves it in batch (4.34)-(4.36);
:class:`RecursiveLeastSquares` solves it recursively with a forgetting factor.

Array convention: ``u`` is (n_steps, n_inputs), ``y`` is (n_steps, n_outputs).
"""

from __future__ import annotations

import numpy as np

from .base import (Identifier, _arx_regressor, _check_int, _check_real, equilibrated_condition,
                   gram_condition)

__all__ = ["LeastSquares", "RecursiveLeastSquares"]


def _set_arx_matrices(est, theta):
    """Store Θ (n_regressors, n_outputs) as A_, B_ (C = I, D = 0), eq. (4.33)."""
    ny = est.n_outputs_
    est.theta_ = theta
    est.A_ = theta[:ny].T.copy()
    est.B_ = theta[ny:].T.copy()
    est.C_ = np.eye(ny)
    est.D_ = np.zeros((ny, est.n_inputs_))


def _mse(phi, target, theta):
    """Mean squared one-step prediction error (eq. 4.38 / number of terms); inf, without an
    overflow warning, for data whose squares exceed the float range (data of 1e200)."""
    with np.errstate(over="ignore"):
        return float(np.mean((target - phi @ theta) ** 2))


class LeastSquares(Identifier):
    """Batch least squares of the first-order MIMO model (4.33), eqs. (4.34)-(4.37).

    Minimises J(Θ) = ||Y - Φ Θ||² + ``regularisation`` ||Θ||² (4.34) with the regressor
    Φ of (4.37), rows φ_k = [y[k], u[k]] and targets y[k+1]. The normal equations (4.35)
    are not formed: Θ comes from ``numpy.linalg.lstsq`` (SVD) of Φ, augmented with
    sqrt(regularisation) I for ridge, which has the accuracy of a QR solve instead of
    squaring the condition number as (Φ^T Φ)^{-1} Φ^T Y (4.36) would.

    Online, :meth:`update` appends the new samples to the stored data (the last
    ``window`` samples when ``window`` is set: a sliding window) and refits.

    Parameters
    ----------
    regularisation : float, default 0.0
        Ridge weight (>= 0) on ||Θ||², in the units of Φ^T Φ.
    window : int or None, default None
        Number of most recent samples :meth:`update` refits on; ``None`` keeps all data.
        300 is a 30-s window at the 0.1-s sampling of Sec. 4.5.
    max_condition : float, default 1e8
        Largest condition number of the equilibrated regressor accepted (``inf`` never
        refuses). Above it ``fit`` raises and ``update`` freezes.

    Attributes
    ----------
    A_ : ndarray (n_outputs, n_outputs)
    B_ : ndarray (n_outputs, n_inputs)
    C_ : ndarray (n_outputs, n_outputs), identity (the states are the measured outputs)
    D_ : ndarray (n_outputs, n_inputs), zero
    theta_ : ndarray (n_outputs + n_inputs, n_outputs)
        Θ = [A B]^T of eq. (4.37).
    loss_, excitation_, frozen_, n_updates_, n_frozen_ : see :class:`~lfc.ident.base.Identifier`.
    """

    def __init__(self, *, regularisation=0.0, window=None, max_condition=1e8):
        self.regularisation = regularisation
        self.window = window
        self.max_condition = max_condition
        self._validate_params()

    def _validate_params(self):
        _check_real(self._name(), "regularisation", self.regularisation, 0.0)
        _check_int(self._name(), "window", self.window, 2, allow_none=True)
        self._check_max_condition()

    def _solve(self, phi, target):
        reg = float(self.regularisation)
        if reg > 0.0:
            n = phi.shape[1]
            phi = np.vstack([phi, np.sqrt(reg) * np.eye(n)])  # ridge as augmented rows
            target = np.vstack([target, np.zeros((n, target.shape[1]))])
        theta, *_ = np.linalg.lstsq(phi, target, rcond=None)  # eq. (4.36) via SVD
        return theta

    def _fit(self, u, y):
        phi, target = _arx_regressor(u, y)
        cond = equilibrated_condition(phi)
        if cond > self.max_condition:
            self._raise_poor(cond)
        _set_arx_matrices(self, self._solve(phi, target))
        self.loss_ = _mse(phi, target, self.theta_)
        self.excitation_ = cond
        self._u_buf, self._y_buf = self._trim(u, y)

    def _update(self, u_new, y_new):
        # Keep the window even when frozen: it always holds the latest data.
        self._u_buf, self._y_buf = self._trim(
            np.vstack([self._u_buf, u_new]), np.vstack([self._y_buf, y_new])
        )
        phi, target = _arx_regressor(self._u_buf, self._y_buf)
        cond = equilibrated_condition(phi)  # the rows the refit uses: the whole window
        if cond > self.max_condition:
            return self._freeze(cond, self._poor_reason(cond, f"the {len(phi)} rows the fit uses"))
        theta = self._solve(phi, target)
        if not np.all(np.isfinite(theta)):  # pragma: no cover - lstsq of finite data
            return self._freeze(np.inf, "numerical failure: non-finite least-squares solution")
        _set_arx_matrices(self, theta)
        self.loss_ = _mse(phi, target, theta)
        return self._adapted(cond)


def _cap_covariance(P, max_covariance):
    """Symmetrise P and clip its eigenvalues to ``max_covariance`` (anti-windup)."""
    P = 0.5 * (P + P.T)  # symmetrise: round-off makes P drift from symmetry
    # The largest eigenvalue is at most the trace, so the eigendecomposition is only
    # needed when the trace exceeds the cap.
    if np.trace(P) > max_covariance:
        w, V = np.linalg.eigh(P)
        if w[-1] > max_covariance:
            P = (V * np.minimum(w, max_covariance)) @ V.T
            P = 0.5 * (P + P.T)
    return P


def _column_scale(a):
    """Largest |entry| of every column, 1 where a column is zero: the data's own units."""
    peak = np.max(np.abs(a), axis=0)
    return np.where(peak > 0.0, peak, 1.0)


class _RecursiveARX(Identifier):
    """Shared machinery of the recursive identifiers of the first-order model (4.33).

    Scaled to the data: the recursion runs on φ̃ = φ / s_φ and ỹ = y / s_y, with s the
    largest |value| of each regressor and output column in the first data seen (fit, or
    the first update of an unfitted identifier). The prior P0 = p0 I, the covariance cap and
    the excitation measure then refer to data of unit amplitude, so the estimate of data
    ×1e-4 or ×1e4 is the same model after rescaling (without it p0 = 1e6 is a weak prior for
    unit data but a strong one for data of 1e-4). ``theta_`` is in the data's units;
    ``P_`` is the covariance of the scaled parameters diag(s_φ) Θ diag(1/s_y).

    Excitation: the forgetting-weighted information matrix of the scaled regressors,
    R = Σ λ^(n-k) φ̃_k φ̃_k^T, is judged by :func:`~lfc.ident.base.gram_condition`.
    """

    def _validate_params(self):
        owner = self._name()
        _check_real(owner, "forgetting", self.forgetting, 0.0, 1.0, low_open=True)
        p0 = _check_real(owner, "p0", self.p0, 0.0, low_open=True)
        cap = _check_real(owner, "max_covariance", self.max_covariance, 0.0, low_open=True,
                          allow_inf=True)
        if p0 > cap:
            raise ValueError(
                f"The 'p0' parameter of {owner} must not exceed max_covariance="
                f"{cap:g}. Got {p0!r} instead."
            )
        self._check_max_condition()
        self._check_outlier_threshold()

    def _set_scales(self, u, y):
        self._phi_scale = np.concatenate([_column_scale(y), _column_scale(u)])
        self._y_scale = _column_scale(y)
        self._information = np.zeros((len(self._phi_scale), len(self._phi_scale)))

    def _set_scaled(self, theta_scaled):
        """Store the scaled parameters and the model in the data's units."""
        self._theta_scaled = theta_scaled
        _set_arx_matrices(self, theta_scaled / self._phi_scale[:, None] * self._y_scale)

    def _update_unfitted(self, u_new, y_new):
        # A recursive identifier starts from its prior (Θ = 0, P = p0 I); the first sample
        # of the chunk only provides the regressor of the second.
        self._validate_params()
        u_new, y_new = self._check_data(u_new, y_new, min_steps=2)
        self.n_inputs_, self.n_outputs_ = u_new.shape[1], y_new.shape[1]
        self._reset_counters()
        self._set_scales(u_new, y_new)
        self._init_prior()
        self.loss_ = 0.0
        self.excitation_ = np.inf
        self._last_u, self._last_y = u_new[0].copy(), y_new[0].copy()
        self._update(u_new[1:], y_new[1:], judge=False)
        phi, target = _arx_regressor(u_new, y_new)
        self._start_residual_scale(target / self._y_scale
                                   - phi / self._phi_scale @ self._theta_scaled)
        return self

    def _weighted_information(self, phi_scaled):
        lam = float(self.forgetting)
        n = phi_scaled.shape[0]
        weights = lam ** np.arange(n - 1, -1, -1)
        return lam ** n * self._information + (phi_scaled.T * weights) @ phi_scaled

    def _fit(self, u, y):
        phi, target = _arx_regressor(u, y)
        cond = equilibrated_condition(phi)
        if cond > self.max_condition:
            self._raise_poor(cond)
        self._set_scales(u, y)
        self._init_prior()
        phi_s, target_s = phi / self._phi_scale, target / self._y_scale
        self._process(phi_s, target_s)
        self._information = self._weighted_information(phi_s)
        self._start_residual_scale(target_s - phi_s @ self._theta_scaled)
        self.loss_ = _mse(phi, target, self.theta_)
        self.excitation_ = cond
        self._last_u, self._last_y = u[-1].copy(), y[-1].copy()

    def _update(self, u_new, y_new, judge=True):
        # Regression rows continue from the last stored sample.
        u_all = np.vstack([self._last_u, u_new])
        y_all = np.vstack([self._last_y, y_new])
        self._last_u, self._last_y = u_new[-1].copy(), y_new[-1].copy()
        phi, target = _arx_regressor(u_all, y_all)
        phi_s, target_s = phi / self._phi_scale, target / self._y_scale
        information = self._weighted_information(phi_s)
        cond = gram_condition(information)
        if judge and cond > self.max_condition:
            return self._freeze(cond, self._poor_reason(
                cond, "the forgetting-weighted information matrix"))
        if judge:
            outlier = self._outlier_reason(target_s - phi_s @ self._theta_scaled,
                                           self.forgetting)
            if outlier is not None:
                return self._freeze(cond, outlier)
        saved = self._save_state()
        self._process(phi_s, target_s)
        if not (np.all(np.isfinite(self.theta_)) and np.all(np.isfinite(self.P_))):
            self._restore_state(saved)  # numerical divergence: keep the previous model
            return self._freeze(np.inf, "numerical failure: non-finite recursive estimate")
        self._information = information
        self.loss_ = _mse(phi, target, self.theta_)
        return self._adapted(cond)

    def _init_prior(self):  # pragma: no cover - overridden
        raise NotImplementedError

    def _process(self, phi, target):  # pragma: no cover - overridden
        raise NotImplementedError

    def _save_state(self):
        return self._theta_scaled.copy(), self.P_.copy()

    def _restore_state(self, saved):
        theta, P = saved
        self.P_ = P
        self._set_scaled(theta)


class RecursiveLeastSquares(_RecursiveARX):
    """Recursive least squares with forgetting of the first-order model (4.33).

    Same regressor φ_k = [y[k], u[k]] and parameters Θ = [A B]^T as :class:`LeastSquares`
    (4.37). Per regression row, with e = y[k+1] - Θ^T φ_k (all outputs share φ and P):

        K = P φ / (λ + φ^T P φ)
        Θ ← Θ + K e^T
        P ← (P - K φ^T P) / λ,   symmetrised, eigenvalues clipped to ``max_covariance``

    starting from Θ = 0, P = p0 I. With λ = 1 and large p0 it minimises
    Σ ||y[k+1] - Θ^T φ_k||² + ||Θ||²/p0, i.e. the batch solution (4.36) up to O(1/p0);
    with λ < 1 row k is weighted λ^(n-k) (memory ≈ 1/(1 - λ) samples). The eigenvalue
    clip bounds covariance windup when the data stop exciting some direction.

    :meth:`fit` restarts from the prior and runs the recursion over the batch;
    :meth:`update` continues it.

    Parameters
    ----------
    forgetting : float in (0, 1], default 0.99
        Forgetting factor λ. 0.99: memory of ~100 samples (10 s at 0.1 s), long against
        the ~0.5-s primary frequency response, short enough to track a parameter change.
    p0 : float > 0, default 1e6
        Initial covariance P0 = p0 I (vague prior).
    max_covariance : float > 0, default 1e8
        Cap on the eigenvalues of P (``inf``: no cap). Must be >= p0.
    max_condition : float, default 1e8
        Excitation threshold, see :class:`~lfc.ident.base.Identifier`.
    outlier_threshold : float >= 1, default 10.0
        An update whose RMS a-priori error exceeds this many running residual RMS (in some
        output) is refused as an outlier burst (``inf``: never). 10: a chunk of Gaussian
        residuals exceeds 10 σ with probability far below 1e-20; a lasting plant change
        raises the running RMS and is accepted within a few updates.

    Attributes
    ----------
    A_, B_, C_, D_, theta_ : as :class:`LeastSquares`.
    P_ : ndarray (n_regressors, n_regressors)
        Covariance (scaled inverse information matrix) of the data-scaled Θ (see
        ``_RecursiveARX``: P0 = p0 I refers to data of unit amplitude).
    """

    def __init__(self, *, forgetting=0.99, p0=1e6, max_covariance=1e8, max_condition=1e8,
                 outlier_threshold=10.0):
        self.forgetting = forgetting
        self.p0 = p0
        self.max_covariance = max_covariance
        self.max_condition = max_condition
        self.outlier_threshold = outlier_threshold
        self._validate_params()

    def _init_prior(self):
        n_reg = self.n_outputs_ + self.n_inputs_
        self.P_ = float(self.p0) * np.eye(n_reg)  # P0 = p0 I (scaled parameters)
        self._set_scaled(np.zeros((n_reg, self.n_outputs_)))

    def _process(self, phi, target):
        lam = float(self.forgetting)
        cap = float(self.max_covariance)
        theta = self._theta_scaled.copy()
        P = self.P_
        for phi_k, y_k in zip(phi, target):
            e = y_k - phi_k @ theta  # a priori prediction error
            P_phi = P @ phi_k
            K = P_phi / (lam + phi_k @ P_phi)  # K = P φ / (λ + φ' P φ)
            theta += np.outer(K, e)  # Θ ← Θ + K e'
            P = _cap_covariance((P - np.outer(K, P_phi)) / lam, cap)  # P ← (P - K φ' P)/λ
        self.P_ = P
        self._set_scaled(theta)
