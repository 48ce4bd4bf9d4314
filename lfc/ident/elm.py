"""Extreme learning machine model of the one-step map, eqs. (4.39)-(4.42).

The internal model is the nonlinear one-step map y[k+1] = f(y[k], u[k]), approximated by a
single-hidden-layer feed-forward network (SLFN) with Ñ hidden neurons (4.39):

    f(x) = Σ_i β'_i g(w_i · x̃ + b_i),   x̃ = (x - offset) / scale,   x = [y[k]; u[k]]

The input weights w_i and biases b_i are drawn once (uniform, seeded) and never
trained; only the output weights β' are solved, by the regularised least squares
β' = (H^T H + c I)^{-1} H^T T (the ridge form of β' = H^+ T, eq. 4.41) with the hidden-layer
output matrix H and targets T of (4.42). :meth:`update` is the online-sequential ELM
(OS-ELM, Liang et al. 2006) with a forgetting factor: block RLS on β' with the new rows of H.

Array convention: ``u`` is (n_steps, n_inputs), ``y`` is (n_steps, n_outputs).
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import cho_factor, cho_solve
from scipy.special import expit

from .base import (Identifier, _arx_regressor, _check_int, _check_real, equilibrated_condition,
                   gram_condition)
from .least_squares import _cap_covariance, _column_scale

__all__ = ["ExtremeLearningMachine"]

_ACTIVATIONS = ("tanh", "sigmoid")


def _scaled_mse(residual, scale):
    """Mean squared residual, inf (not an overflow warning) when it exceeds the float range."""
    with np.errstate(over="ignore"):
        return float(np.mean((residual / scale) ** 2 * scale ** 2))


class ExtremeLearningMachine(Identifier):
    """Extreme learning machine (SLFN with random hidden layer) of y[k+1] = f(y[k], u[k]).

    Implements (4.39)-(4.42); see the module docstring. The network inputs are the
    regressor [y[k], u[k]] of (4.37), centred and scaled with the mean and standard
    deviation of the :meth:`fit` data (stored, reused by :meth:`update`), the target is
    y[k+1].

    For the MPC the network is linearised (:meth:`linearise`, analytic Jacobian):
    :meth:`to_state_space` uses the operating point zero by default, i.e. the nominal point
    of the deviation variables Δf = 0, ΔP = 0 the LFC model is written in, and ``A_, B_``
    after each fit/update are that linearisation. The affine term the linear model drops,
    f(y0, u0) - A y0 - B u0, is stored in ``offset_`` (it is f(0, 0) at zero, which a well
    fitted model of deviation data keeps near zero).

    Parameters
    ----------
    n_hidden : int >= 1, default 100
        Number of hidden neurons Ñ. 100 random tanh features represent the linear
        3-area map to about the noise level on 600 samples (50 leave a loss ~3x larger)
        and stay well below the 300 samples of a 30-s window.
    activation : {"tanh", "sigmoid"}, default "tanh"
        Activation g of (4.39).
    weight_scale : float > 0 or None, default None
        Input weights are drawn uniform in [-s, s] (biases in [-1, 1]); ``None`` is
        s = 1/sqrt(n_outputs + n_inputs), which keeps the spread of w_i · x̃ independent
        of the number of inputs and the neurons in their mildly nonlinear range, so the
        nearly linear LFC dynamics are represented accurately while the nonlinearity
        remains available (s = 1 for 6 inputs makes the linear fit ~20x worse).
    regularisation : float > 0, default 1e-6
        Ridge weight c on ||β'||²; keeps the (often nearly collinear) hidden outputs
        solvable where a plain pseudo-inverse would amplify noise.
    forgetting : float in (0, 1], default 0.99
        Forgetting factor of the OS-ELM update (1: Liang et al.'s OS-ELM).
    max_covariance : float > 0, default 1e8
        Cap on the eigenvalues of the OS-ELM covariance P (anti-windup).
    seed : int, default 0
        Seed of the random input weights and biases (``np.random.default_rng(seed)``).
    max_condition : float, default 1e8
        Excitation threshold on the forgetting-weighted information of [y[k], u[k]], see
        :class:`~lfc.ident.base.Identifier`.
    outlier_threshold : float >= 1, default 10.0
        Outlier gate on the a-priori errors, as :class:`~lfc.ident.RecursiveLeastSquares`
        (a ×100 burst otherwise drives the network far from the plant).

    Attributes
    ----------
    input_weights_ : ndarray (n_outputs + n_inputs, n_hidden)
        w_i as columns.
    biases_ : ndarray (n_hidden,)
    beta_ : ndarray (n_hidden, n_outputs)
        Output weights β'.
    input_offset_, input_scale_ : ndarray (n_outputs + n_inputs,)
        Normalisation of the network inputs.
    P_ : ndarray (n_hidden, n_hidden)
        OS-ELM covariance (H^T H + c I)^{-1}, with forgetting.
    A_, B_ : ndarray
        Jacobians ∂f/∂y, ∂f/∂u at the last operating point (zero after fit/update).
    C_, D_ : ndarray
        Identity and zero (the states are the outputs).
    offset_ : ndarray (n_outputs,)
        Affine term of the last linearisation.
    """

    def __init__(self, *, n_hidden=100, activation="tanh", weight_scale=None,
                 regularisation=1e-6, forgetting=0.99, max_covariance=1e8, seed=0,
                 max_condition=1e8, outlier_threshold=10.0):
        self.n_hidden = n_hidden
        self.activation = activation
        self.weight_scale = weight_scale
        self.regularisation = regularisation
        self.forgetting = forgetting
        self.max_covariance = max_covariance
        self.seed = seed
        self.max_condition = max_condition
        self.outlier_threshold = outlier_threshold
        self._validate_params()

    def _validate_params(self):
        owner = self._name()
        _check_int(owner, "n_hidden", self.n_hidden, 1)
        if self.activation not in _ACTIVATIONS:
            raise ValueError(
                f"The 'activation' parameter of {owner} must be one of {_ACTIVATIONS}. "
                f"Got {self.activation!r} instead."
            )
        _check_real(owner, "regularisation", self.regularisation, 0.0, low_open=True)
        _check_real(owner, "forgetting", self.forgetting, 0.0, 1.0, low_open=True)
        _check_real(owner, "max_covariance", self.max_covariance, 0.0, low_open=True,
                    allow_inf=True)
        if self.weight_scale is not None:
            _check_real(owner, "weight_scale", self.weight_scale, 0.0, low_open=True)
        _check_int(owner, "seed", self.seed, 0)
        self._check_max_condition()
        self._check_outlier_threshold()

    # ------------------------------------------------------------------ network
    def _g(self, z):
        return np.tanh(z) if self.activation == "tanh" else expit(z)

    def _dg(self, h):
        """g'(z) from h = g(z)."""
        return 1.0 - h**2 if self.activation == "tanh" else h * (1.0 - h)

    def _hidden(self, x):
        """Hidden-layer output matrix H (n_rows, n_hidden), eq. (4.42)."""
        xn = (x - self.input_offset_) / self.input_scale_
        return self._g(xn @ self.input_weights_ + self.biases_)  # g(w_i x + b_i)

    def _forward(self, x):
        return self._hidden(x) @ self.beta_  # o_j = Σ β'_i g(w_i x_j + b_i), eq. (4.39)

    # ------------------------------------------------------------------ fit / update
    def _fit(self, u, y):
        x, target = _arx_regressor(u, y)
        cond = equilibrated_condition(x)
        if cond > self.max_condition:
            self._raise_poor(cond)
        rng = np.random.default_rng(self.seed)
        n_in = x.shape[1]
        s = 1.0 / np.sqrt(n_in) if self.weight_scale is None else float(self.weight_scale)
        self.input_weights_ = rng.uniform(-s, s, size=(n_in, self.n_hidden))
        self.biases_ = rng.uniform(-1.0, 1.0, size=self.n_hidden)
        peak = _column_scale(x)  # divide first: the moments of 1e200 data overflow
        self.input_offset_ = (x / peak).mean(axis=0) * peak
        scale = (x / peak).std(axis=0) * peak
        self.input_scale_ = np.where(scale > 0.0, scale, 1.0)  # a constant input stays put
        H = self._hidden(x)
        c = float(self.regularisation)
        M = H.T @ H + c * np.eye(self.n_hidden)
        factor = cho_factor(M)
        self.beta_ = cho_solve(factor, H.T @ target)  # β' = (H'H + cI)^{-1} H'T, eq. (4.41)
        self.P_ = cho_solve(factor, np.eye(self.n_hidden))
        self.P_ = _cap_covariance(self.P_, float(self.max_covariance))
        self._y_peak = _column_scale(target)
        self._start_residual_scale((target - H @ self.beta_) / self._y_peak)
        self.loss_ = _scaled_mse(target - H @ self.beta_, self._y_peak)
        self.excitation_ = cond
        self._last_u, self._last_y = u[-1].copy(), y[-1].copy()
        self._x_peak = peak
        self._information = self._weighted_information(x / self._x_peak, np.zeros((n_in, n_in)))
        self._set_linear()

    def _update(self, u_new, y_new):
        u_all = np.vstack([self._last_u, u_new])
        y_all = np.vstack([self._last_y, y_new])
        self._last_u, self._last_y = u_new[-1].copy(), y_new[-1].copy()
        x, target = _arx_regressor(u_all, y_all)
        # The data the estimate remembers: forgetting-weighted information of [y[k], u[k]].
        information = self._weighted_information(x / self._x_peak, self._information)
        cond = gram_condition(information)
        if cond > self.max_condition:
            return self._freeze(cond, self._poor_reason(
                cond, "the forgetting-weighted information matrix"))
        lam = float(self.forgetting)
        H = self._hidden(x)
        prior_error = target - H @ self.beta_  # a-priori errors of the new rows
        outlier = self._outlier_reason(prior_error / self._y_peak, lam)
        if outlier is not None:
            return self._freeze(cond, outlier)
        P = self.P_
        PHt = P @ H.T
        S = H @ PHt
        S.flat[:: S.shape[0] + 1] += lam  # λI + H P H'
        gain = np.linalg.solve(S, PHt.T).T  # P H' (λI + H P H')^{-1}
        P_new = (P - gain @ PHt.T) / lam  # P ← (P - P H'(λI + HPH')^{-1} H P)/λ
        P_new = _cap_covariance(P_new, float(self.max_covariance))
        beta = self.beta_ + P_new @ (H.T @ prior_error)  # OS-ELM step
        if not (np.all(np.isfinite(beta)) and np.all(np.isfinite(P_new))):
            # numerical trouble: keep the previous network
            return self._freeze(np.inf, "numerical failure: non-finite OS-ELM estimate")
        self.P_, self.beta_ = P_new, beta
        self._information = information
        self.loss_ = _scaled_mse(target - H @ beta, self._y_peak)
        self._set_linear()
        return self._adapted(cond)

    def _weighted_information(self, x_scaled, previous):
        lam = float(self.forgetting)
        n = x_scaled.shape[0]
        weights = lam ** np.arange(n - 1, -1, -1)
        return lam ** n * previous + (x_scaled.T * weights) @ x_scaled

    # ------------------------------------------------------------------ linearisation
    def linearise(self, y0, u0):
        """Jacobians A = ∂f/∂y and B = ∂f/∂u of the network at (y0, u0).

        Analytic derivative of (4.39): ∂f/∂x = β'^T diag(g'(z)) W^T diag(1/scale),
        z = W^T x̃ + b.

        Parameters
        ----------
        y0 : array_like (n_outputs,)
        u0 : array_like (n_inputs,)

        Returns
        -------
        A : ndarray (n_outputs, n_outputs)
        B : ndarray (n_outputs, n_inputs)
        """
        self._check_fitted()
        A, B, _ = self._linearisation(self._operating_point(y0, u0))
        return A, B

    def _operating_point(self, y0, u0):
        y0 = np.asarray(y0, dtype=float).reshape(-1)
        u0 = np.asarray(u0, dtype=float).reshape(-1)
        if y0.size != self.n_outputs_:
            raise ValueError(
                f"The 'y0' parameter of linearise must have {self.n_outputs_} elements. "
                f"Got {y0.size} instead."
            )
        if u0.size != self.n_inputs_:
            raise ValueError(
                f"The 'u0' parameter of linearise must have {self.n_inputs_} elements. "
                f"Got {u0.size} instead."
            )
        x = np.concatenate([y0, u0])
        if not np.all(np.isfinite(x)):
            raise ValueError("The operating point of linearise contains NaN or inf.")
        return x

    def _linearisation(self, x):
        """∂f/∂y, ∂f/∂u and f(x) of the network (4.39) at one checked point x = [y; u],
        from a single pass through the hidden layer."""
        h = self._hidden(x[None, :])[0]
        J = ((self.beta_.T * self._dg(h)) @ self.input_weights_.T) / self.input_scale_
        ny = self.n_outputs_
        return J[:, :ny].copy(), J[:, ny:].copy(), h @ self.beta_

    def _set_linear(self, y0=None, u0=None):
        y0 = np.zeros(self.n_outputs_) if y0 is None else y0
        u0 = np.zeros(self.n_inputs_) if u0 is None else u0
        A, B, f = self._linearisation(self._operating_point(y0, u0))
        self.A_, self.B_ = A, B
        self.C_ = np.eye(self.n_outputs_)
        self.D_ = np.zeros((self.n_outputs_, self.n_inputs_))
        self.offset_ = f - A @ y0 - B @ u0

    def to_state_space(self, dt, *, y0=None, u0=None):
        """Linearised discrete state space x+ = A x + B u, y = x at an operating point.

        Parameters
        ----------
        dt : float
            Sample time [s].
        y0 : array_like (n_outputs,) or None
            Operating-point output; ``None`` is zero (nominal deviation variables).
        u0 : array_like (n_inputs,) or None
            Operating-point input; ``None`` is zero.

        Returns
        -------
        control.StateSpace
            (A, B) = :meth:`linearise` (y0, u0), C = I, D = 0. ``A_, B_, offset_`` are set
            to this linearisation.
        """
        self._check_fitted()
        self._set_linear(None if y0 is None else np.asarray(y0, float).reshape(-1),
                         None if u0 is None else np.asarray(u0, float).reshape(-1))
        return super().to_state_space(dt)

    # ------------------------------------------------------------------ predictor API
    def predict(self, u, y):
        """One-step-ahead predictions: row ``k`` is f(y[k], u[k]) = ŷ[k+1|k].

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
        return self._forward(np.hstack([y, u]))

    def simulate(self, u, y0):
        """Free-run simulation y[k+1] = f(y[k], u[k]) from y[0] = y0.

        Row 0 is ``y0``; row ``k`` is driven by ``u[0..k-1]``.

        Parameters
        ----------
        u : array_like (n_steps, n_inputs)
        y0 : array_like (n_outputs,)

        Returns
        -------
        ndarray (n_steps, n_outputs)
        """
        self._check_fitted()
        u, y0 = self._check_sim(u, y0)
        out = np.empty((u.shape[0], self.n_outputs_))
        out[0] = y0
        for k in range(u.shape[0] - 1):
            out[k + 1] = self._forward(np.concatenate([out[k], u[k]])[None, :])[0]
        return out
