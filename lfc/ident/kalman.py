"""Kalman-filter identification of the first-order model (4.33) with filterpy 2.0.

The parameters of y[k+1] = A y[k] + B u[k] (eq. 4.33) are the state of a Kalman filter:

    θ[k+1] = θ[k] + w[k],        w ~ N(0, Q)          (random walk, F = I)
    y[k+1] = H_k θ[k] + v[k],    v ~ N(0, R),  H_k = kron(I_ny, φ_k^T)

with φ_k = [y[k]; u[k]] (the regressor of eq. 4.37) and θ = vec of the rows of [A B]
(θ = [A B].reshape(-1): first the row of output 1, then output 2, ...). One filter handles
all outputs, so a full Q can couple the outputs' parameters.

Equivalence with forgetting-factor RLS
--------------------------------------
filterpy's fading memory predicts P⁻ = α² F P F^T + Q. With F = I, Q = 0 and α = 1/sqrt(λ),
P⁻ = P/λ, and the update gives K = P φ/(φ^T P φ + λ R) and P⁺ = (P - P φ φ^T P/(φ^T P φ + λR))/λ
per output block. That is RLS with forgetting λ (:class:`~lfc.ident.RecursiveLeastSquares`)
exactly when R = 1 and P0 is the same. More generally the filter is invariant under the joint
scaling (P, R, Q) → c (P, R, Q): R = r I with P0 = r p0 I (and max_covariance scaled by r)
gives the same θ as RLS with p0, and P_kf = r P_rls. P stays kron(I_ny, P_rls) because P0 is
block-diagonal and R = r I; a full R would break this (it is therefore a scalar here).
"""

from __future__ import annotations

import numpy as np
from filterpy.kalman import KalmanFilter

from .base import _check_real
from .least_squares import _cap_covariance, _RecursiveARX

__all__ = ["KalmanIdentifier"]


class KalmanIdentifier(_RecursiveARX):
    """Parameter-tracking Kalman filter for the first-order MIMO model (4.33).

    Built on ``filterpy.kalman.KalmanFilter``; see the module docstring for the model and
    the exact equivalence with :class:`~lfc.ident.RecursiveLeastSquares`. With the
    defaults (``process_noise=0``, ``measurement_variance=1``) it *is* forgetting-factor
    RLS; ``process_noise > 0`` (with ``forgetting=1``) is the random-walk tracking variant,
    whose covariance cannot vanish, so it keeps adapting at a steady rate.

    Parameters
    ----------
    forgetting : float in (0, 1], default 0.99
        λ, applied as filterpy's fading memory ``alpha = 1/sqrt(λ)``.
    process_noise : float >= 0, default 0.0
        Q = process_noise I, variance of the random walk of θ per sample.
    measurement_variance : float > 0, default 1.0
        R = measurement_variance I_ny. 1 is the RLS normalisation.
    p0 : float > 0, default 1e6
        P0 = p0 I.
    max_covariance : float > 0, default 1e8
        Cap on the eigenvalues of P after each update (anti-windup).
    max_condition : float, default 1e8
        Excitation threshold, see :class:`~lfc.ident.base.Identifier`.
    outlier_threshold : float >= 1, default 10.0
        Outlier gate, as :class:`~lfc.ident.RecursiveLeastSquares`.

    Attributes
    ----------
    filter_ : filterpy.kalman.KalmanFilter
        The filter; ``filter_.x`` (n_params, 1) is θ, ``filter_.P`` its covariance.
    A_, B_, C_, D_, theta_ : as :class:`~lfc.ident.LeastSquares`.
    P_ : ndarray (n_params, n_params)
        Covariance of θ (n_params = n_outputs (n_outputs + n_inputs)).
    """

    def __init__(self, *, forgetting=0.99, process_noise=0.0, measurement_variance=1.0,
                 p0=1e6, max_covariance=1e8, max_condition=1e8, outlier_threshold=10.0):
        self.forgetting = forgetting
        self.process_noise = process_noise
        self.measurement_variance = measurement_variance
        self.p0 = p0
        self.max_covariance = max_covariance
        self.max_condition = max_condition
        self.outlier_threshold = outlier_threshold
        self._validate_params()

    def _validate_params(self):
        super()._validate_params()
        _check_real(self._name(), "process_noise", self.process_noise, 0.0)
        _check_real(self._name(), "measurement_variance", self.measurement_variance, 0.0,
                    low_open=True)

    def _init_prior(self):
        ny, nu = self.n_outputs_, self.n_inputs_
        n_par = ny * (ny + nu)
        kf = KalmanFilter(dim_x=n_par, dim_z=ny)
        kf.x = np.zeros((n_par, 1))
        kf.P = float(self.p0) * np.eye(n_par)  # P0 = p0 I
        kf.F = np.eye(n_par)  # random walk θ[k+1] = θ[k] + w
        kf.Q = float(self.process_noise) * np.eye(n_par)
        kf.R = float(self.measurement_variance) * np.eye(ny)
        kf.alpha = 1.0 / np.sqrt(float(self.forgetting))  # P⁻ = P/λ: forgetting λ
        self.filter_ = kf
        self.P_ = kf.P
        self._set_scaled(np.zeros((ny + nu, ny)))

    def _process(self, phi, target):
        kf = self.filter_
        ny = self.n_outputs_
        eye_y = np.eye(ny)
        cap = float(self.max_covariance)
        for phi_k, y_k in zip(phi, target):
            kf.predict()  # θ⁻ = θ, P⁻ = α² P + Q
            H = np.kron(eye_y, phi_k[None, :])  # y[k+1] = kron(I, φ_k') θ
            kf.update(y_k.reshape(-1, 1), H=H)
            kf.P = _cap_covariance(kf.P, cap)  # symmetrise + anti-windup, as RLS
        self.P_ = kf.P
        # θ = rows of [A B] stacked, so the (ny, n_reg) reshape is [A B] and its
        # transpose is Θ of eq. (4.37).
        self._set_scaled(kf.x.reshape(ny, -1).T.copy())

    def _save_state(self):
        return self.filter_.x.copy(), self.filter_.P.copy()

    def _restore_state(self, saved):
        x, P = saved
        self.filter_.x, self.filter_.P = x, P
        self.P_ = P
        self._set_scaled(x.reshape(self.n_outputs_, -1).T.copy())
