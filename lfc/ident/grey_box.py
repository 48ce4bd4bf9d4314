"""Grey-box identification of the interconnected areas in their physical parameters.

The model is the N-area system of :mod:`lfc.model.system`, eqs. (3.10)-(3.17), from the
supplementary control ΔPc (and an unmeasured constant load) to the frequency deviations Δf,
discretised exactly (ZOH, eqs. 4.2-4.3) at the controller's sample time:

    x[k+1] = Ad(θ) x[k] + Bc,d(θ) ΔPc[k] + Bl,d(θ) L w[k],    Δf[k] = C x[k],

four states per area ``[ΔPg, ΔPm, Δf, ΔPtie]``. The free parameters θ are chosen per-area
parameters (by default all five, 2H, D, R, Tg, Tt; the tie-line coefficients stay nominal),
estimated as log(p / p_nominal) so that they stay positive and unit-free. ``w`` are the
extra input columns beyond the N control inputs (the IMC's constant regressor): each gets
an unknown per-area load L, so a constant unmeasured load step is part of the model.

Estimation: prediction error, V(θ) = Σ_k ||Δf[k] − Δf̂[k|k−1]||² (eq. 4.38), by
Levenberg-Marquardt (``scipy.optimize.least_squares``), with the one-step predictor

    x̂[k+1] = Ad x̂[k] + Bc,d ΔPc[k] + Bl,d L w[k] + K (Δf[k] − C x̂[k]).

``noise_model="load"`` (default): the unmeasured load is white noise held over each sample,
entering through Bl,d, so K is the steady-state Kalman gain of Q = Bl,d Bl,d^T and a
negligible measurement noise R = ``measurement_noise_ratio`` I (the load noise of case I is
exactly of this form; a prediction-error fit with the true noise model stays consistent in
closed loop, where the output-error fit is biased). K is computed at the estimate at the
start of every fit or update and held during its iterations (a relaxation: at a fixed point
K = K(θ)). ``noise_model="none"``: K = 0, output error (the free-run model; right for
noise-free data). The predictor output is linear in the initial state x0 and the loads L,
so for every θ they are eliminated by linear least squares (variable projection, Golub and
Pereyra 1973): only θ is iterated.

Excitation (identifiability) is judged on the data the fit uses by the condition number of
the column-equilibrated Jacobian ∂Δf̂/∂θ at the estimate, the sensitivity matrix whose rank
decides whether the physical parameters are identifiable from these samples
(:func:`~lfc.ident.base.equilibrated_condition`); ``parameter_std_`` are the asymptotic
standard errors σ̂ sqrt(diag (J^T J)^-1). How well the parameters *can* be known from some
data, by any unbiased estimator, is :meth:`GreyBoxAreaModel.cramer_rao_bound` (the inverse
Fisher information of the prediction errors at a given θ).

Cost: a residual evaluation is one matrix exponential (the ZOH), the predictor recursion
over the samples in compiled code (numba, cached on disk) and one linear least-squares
solve; the Jacobian is by forward differences (scipy). The physical matrices of (3.12) are
products of powers of the area parameters, so in θ they are M0 ∘ exp(E θ); that structure is
read off the system once (and checked against it) instead of building a validated system
per evaluation.
"""

from __future__ import annotations

import control
import numpy as np
import scipy.linalg
from numba import njit
from scipy.optimize import least_squares

from ..model.discretise import zoh
from ..model.system import PowerSystem, frequency_output_matrix
from ..sim.simulate import one_blas_thread
from .base import Identifier, _check_int, _check_real, equilibrated_condition

__all__ = ["GreyBoxAreaModel", "AREA_PARAMETERS", "NOISE_MODELS"]

#: Noise models of the one-step predictor.
NOISE_MODELS = ("load", "none")

#: Per-area physical parameters the grey-box model can identify (fields of lfc.model.Area).
AREA_PARAMETERS = ("inertia_2h", "damping", "droop", "governor_time_constant",
                   "turbine_time_constant")


@njit(cache=True, nogil=True)
def _product_into(left, right, out):
    """out = left @ right for small matrices (compiled; no BLAS call per sample)."""
    for i in range(left.shape[0]):
        for c in range(right.shape[1]):
            acc = 0.0
            for j in range(left.shape[1]):
                acc += left[i, j] * right[j, c]
            out[i, c] = acc


@njit(cache=True, nogil=True)
def _predictor_responses(F, drive, Bl, w, rows):
    """Δf responses of the one-step predictor x̂[k+1] = F x̂[k] + drive[k] (compiled).

    Returns out (N, len(rows), n_cols), n_cols = n_x + n n_extra + 1, the rows ``rows``
    (the Δf states) of the predictor's responses at k = 0 .. N-1: column c < n_x to the
    unit initial state e_c (C F^k e_c, propagated as the row block C F^k); column
    n_x + a n_extra + e to a unit load of area a on extra input column e (forcing
    w[k, e] Bl[:, a]); the last column the forced response to ΔPc and the innovation
    feedback (``drive = Bc,d ΔPc + K Δf``), from x̂[0] = 0.
    """
    n_steps, n_x = drive.shape
    n = Bl.shape[1]
    n_out = rows.size
    n_extra = w.shape[1]
    n_forced = n * n_extra + 1
    Z = np.zeros((n_out, n_x))                     # C F^k
    for r in range(n_out):
        Z[r, rows[r]] = 1.0
    Zn = np.empty((n_out, n_x))
    X = np.zeros((n_x, n_forced))                  # load and forced state responses
    Xn = np.empty((n_x, n_forced))
    out = np.empty((n_steps, n_out, n_x + n_forced))
    for k in range(n_steps):
        for r in range(n_out):
            for c in range(n_x):
                out[k, r, c] = Z[r, c]
            for c in range(n_forced):
                out[k, r, n_x + c] = X[rows[r], c]
        _product_into(Z, F, Zn)
        _product_into(F, X, Xn)
        for i in range(n_x):
            Xn[i, n_forced - 1] += drive[k, i]
            for a in range(n):
                for e in range(n_extra):
                    Xn[i, a * n_extra + e] += w[k, e] * Bl[i, a]
        X, Xn = Xn, X
        Z, Zn = Zn, Z
    return out


class GreyBoxAreaModel(Identifier):
    """Interconnected-area model from ΔPc to Δf in the physical parameters (3.10)-(3.17).

    See the module docstring for the model, the output-error criterion and the variable
    projection of the initial state and the unmeasured load.

    Parameters
    ----------
    system : lfc.model.PowerSystem
        The nominal system: structure, tie lines and starting values of the parameters.
    sample_time : float > 0
        Sample time [s] of the data (the controller's, 0.1 s in Sec. 4.5).
    parameters : sequence of str, default all of :data:`AREA_PARAMETERS`
        The per-area parameters to identify; the others stay nominal. All five make the
        model able to represent a change of any area parameter, Tg included (case III).
    window : int or None, default None
        Samples :meth:`update` refits on (``None``: all).
    max_nfev : int, default 30
        Function evaluations of the optimiser in :meth:`fit`.
    max_nfev_update : int, default 4
        Function evaluations per :meth:`update`, warm-started from the previous estimate.
    max_condition : float, default 1e8
        Largest condition number of the equilibrated sensitivity matrix accepted; above it
        the physical parameters are not identifiable from the data: ``fit`` raises and
        ``update`` freezes.
    noise_model : {"load", "none"}, default "load"
        The predictor's noise model (module docstring).
    parameter_range : float > 1, default 3.0
        Every parameter is kept within a factor ``parameter_range`` of its nominal value
        (bounded trust-region least squares): the physical prior of a grey-box model. It
        keeps noise-dominated data from driving a parameter to a degenerate value (0 or
        inf), where the sensitivities vanish and the model stops being physical.
    measurement_noise_ratio : float > 0, default 1e-6
        R / (load-noise variance) of the Kalman gain: the Δf measurement is taken as far
        more accurate than the load is predictable.

    Attributes
    ----------
    parameters_ : dict of str to ndarray (n_areas,)
        Identified value of every area parameter (the fixed ones at their nominal value).
    parameter_std_ : dict of str to ndarray (n_areas,)
        Asymptotic standard error of every identified parameter.
    load_ : ndarray (n_areas, n_extra)
        Identified load per extra input column [pu] (ΔPL = load_ @ w). Together with
        ``x0_`` it is unique only up to the conserved mode Σ ΔPtie of the interconnection
        (a constant tie-line offset in the initial state acts on Δf like a load); the
        least-squares solution of smallest norm is returned. The ΔPc map is unique.
    x0_ : ndarray (4 n_areas,)
        Initial state of the last fitted window.
    A_, B_, C_, D_ : ndarray
        Discrete model; B_ maps [ΔPc, w] (the load columns are Bl,d L).
    loss_, excitation_, frozen_, freeze_reason_, n_updates_, n_frozen_ : see
        :class:`~lfc.ident.base.Identifier`.
    """

    def __init__(self, *, system, sample_time, parameters=AREA_PARAMETERS, window=None,
                 max_nfev=30, max_nfev_update=4, max_condition=1e8, noise_model="load",
                 parameter_range=3.0, measurement_noise_ratio=1e-6):
        self.system = system
        self.sample_time = sample_time
        self.parameters = parameters
        self.window = window
        self.max_nfev = max_nfev
        self.max_nfev_update = max_nfev_update
        self.max_condition = max_condition
        self.noise_model = noise_model
        self.parameter_range = parameter_range
        self.measurement_noise_ratio = measurement_noise_ratio
        self._structure_cache = None       # (key, structure) of _monomial_structure
        self._validate_params()

    # ------------------------------------------------------------------ parameters
    def _validate_params(self):
        owner = self._name()
        if not isinstance(self.system, PowerSystem):
            raise TypeError(f"The 'system' parameter of {owner} must be an lfc.PowerSystem. "
                            f"Got {type(self.system).__name__} instead.")
        _check_real(owner, "sample_time", self.sample_time, 0.0, low_open=True)
        names = tuple(self.parameters) if not isinstance(self.parameters, str) else ()
        if not names or any(p not in AREA_PARAMETERS for p in names) \
                or len(set(names)) != len(names):
            raise ValueError(f"The 'parameters' parameter of {owner} must be distinct names "
                             f"from {AREA_PARAMETERS}. Got {self.parameters!r} instead.")
        _check_int(owner, "window", self.window, 2, allow_none=True)
        _check_int(owner, "max_nfev", self.max_nfev, 1)
        _check_int(owner, "max_nfev_update", self.max_nfev_update, 1)
        self._check_max_condition()
        if self.noise_model not in NOISE_MODELS:
            raise ValueError(f"The 'noise_model' parameter of {owner} must be one of "
                             f"{NOISE_MODELS}. Got {self.noise_model!r} instead.")
        _check_real(owner, "parameter_range", self.parameter_range, 1.0, low_open=True)
        _check_real(owner, "measurement_noise_ratio", self.measurement_noise_ratio, 0.0,
                    low_open=True)

    def _validate_params_shapes(self):
        n = self.system.n_areas
        if self.n_outputs_ != n or self.n_inputs_ < n:
            raise ValueError(
                f"The 'u' and 'y' parameters of {self._name()} must have at least {n} input "
                f"columns (ΔPc, then constant load regressors) and {n} output columns (Δf). "
                f"Got {self.n_inputs_} and {self.n_outputs_} instead.")

    def _min_steps(self, n_inputs, n_outputs):
        # x0 (4 n), the loads (n per extra column) and θ must be fewer than the residuals.
        n = self.system.n_areas
        n_linear = 4 * n + n * max(n_inputs - n, 0)
        n_theta = len(tuple(self.parameters)) * n
        return -(-(n_linear + n_theta) // max(n_outputs, 1)) + 1

    # ------------------------------------------------------------------ model
    def _values(self, theta):
        """Area parameters {name: (n_areas,)} for θ = log(p / p_nominal)."""
        n = self.system.n_areas
        out = {}
        for j, name in enumerate(self.parameters):
            out[name] = self.system.parameter(name) * np.exp(theta[j * n:(j + 1) * n])
        return out

    def _physical_matrices(self, theta):
        """[A | Bc | Bl] (4n, 6n) of (3.12) for θ, built by the system (exact reference)."""
        values = self._values(theta)
        system = self.system.with_areas(**{k: list(v) for k, v in values.items()})
        return np.hstack(system.matrices()[:3])

    def _monomial_structure(self):
        """``(M0, E)`` with [A | Bc | Bl](θ) = M0 ∘ exp(Σ_j θ_j E_j), or None.

        Every entry of (3.10)-(3.17) is a product of powers of the area parameters (e.g.
        −1/(R Tg), −D/(2H)), so in θ = log(p / p_nominal) it is M0 exp(E θ) with integer
        exponents. E_j is read off the system at θ = e_j; the structure is checked against
        the system at a second point and None is returned if it does not reproduce it
        (then every evaluation builds the system). Computed once per system and parameter
        set: building the validated system costs more than the rest of a residual.
        """
        key = (self.system, tuple(self.parameters))
        cached = self._structure_cache
        if cached is not None and cached[0][0] is key[0] and cached[0][1] == key[1]:
            return cached[1]
        n_theta = len(key[1]) * self.system.n_areas
        M0 = self._physical_matrices(np.zeros(n_theta))
        nonzero = M0 != 0.0
        E = np.zeros((n_theta,) + M0.shape)
        for j in range(n_theta):
            Mj = self._physical_matrices(np.eye(n_theta)[j])
            E[j][nonzero] = np.log(np.abs(Mj[nonzero] / M0[nonzero]))
        E = np.round(E, 9)
        probe = 0.3 * np.cos(np.arange(n_theta) + 1.0)        # a generic point
        exact = self._physical_matrices(probe)
        structure = (M0, E)
        if not np.allclose(M0 * np.exp(np.tensordot(probe, E, axes=1)), exact,
                           rtol=1e-12, atol=0.0):
            structure = None
        self._structure_cache = (key, structure)
        return structure

    def _discrete(self, theta):
        """(Ad, Bc,d, Bl,d, C) of the system with the parameters θ, exact ZOH (4.2)-(4.3)."""
        structure = self._monomial_structure()
        if structure is None:
            M = self._physical_matrices(theta)
        else:
            M0, E = structure
            M = M0 * np.exp(np.tensordot(theta, E, axes=1))
        n = self.system.n_areas
        Ad, Bd = zoh(M[:, :4 * n], M[:, 4 * n:], float(self.sample_time))
        return Ad, Bd[:, :n], Bd[:, n:], frequency_output_matrix(n)

    def _gain(self, theta, matrices=None):
        """Predictor gain K at θ: steady-state Kalman gain of the load noise, or 0
        (``matrices``: ``_discrete(theta)`` if already at hand)."""
        n = self.system.n_areas
        if self.noise_model == "none":
            return np.zeros((4 * n, n))
        Ad, _, Bl, C = self._discrete(theta) if matrices is None else matrices
        # Q + 1e-12 I: the marginal tie-sum mode is not excited by the load (stabilisability).
        Q = Bl @ Bl.T + 1e-12 * np.eye(4 * n)
        R = float(self.measurement_noise_ratio) * np.eye(n)
        try:
            P = scipy.linalg.solve_discrete_are(Ad.T, C.T, Q, R)
        except (np.linalg.LinAlgError, ValueError):
            return np.zeros((4 * n, n))   # no stabilising solution: output error at this θ
        return Ad @ P @ C.T @ np.linalg.inv(C @ P @ C.T + R)

    def _responses(self, theta, u, y, K, matrices=None):
        """Forced response to ΔPc and the basis responses to x0 and the loads.

        Returns ``(y_forced (N, n), basis (N n, n_linear))``: the predictor output is
        y_forced + basis @ [x0; vec(L)] (vec row-major over (area, extra column)).
        ``matrices``: ``_discrete(theta)`` if already at hand.
        """
        Ad, Bc, Bl, C = self._discrete(theta) if matrices is None else matrices
        n = self.system.n_areas
        uc, w = u[:, :n], u[:, n:]
        drive = uc @ Bc.T + y @ K.T                      # ΔPc and innovation forcing
        rows = 4 * np.arange(n) + 2                      # C selects the Δf states
        out = _predictor_responses(np.ascontiguousarray(Ad - K @ C),
                                   np.ascontiguousarray(drive), np.ascontiguousarray(Bl),
                                   np.ascontiguousarray(w, dtype=float), rows)
        N, n_cols = u.shape[0], out.shape[2]
        y_forced = out[:, :, -1]
        basis = out[:, :, :-1].reshape(N * n, n_cols - 1)
        return y_forced, basis

    def _projected(self, theta, u, y, K, matrices=None):
        """Residual after eliminating x0 and L by linear least squares, and the solution."""
        y_forced, basis = self._responses(theta, u, y, K, matrices)
        target = (y - y_forced).reshape(-1)
        # Equilibrate the columns: x0 and L have very different scales.
        scale = np.linalg.norm(basis, axis=0)
        scale = np.where(scale > 0, scale, 1.0)
        coef, *_ = np.linalg.lstsq(basis / scale, target, rcond=None)
        coef = coef / scale
        return target - basis @ coef, coef

    def _optimise(self, theta0, u, y, max_nfev, K=None):
        """Bounded Levenberg-Marquardt from θ0 with K held (``K``: the gain at θ0 if known)."""
        K = self._gain(theta0) if K is None else K

        def fun(th):
            return self._projected(th, u, y, K)[0]

        bound = np.log(float(self.parameter_range))
        res = least_squares(fun, np.clip(theta0, -bound, bound), method="trf",
                            bounds=(-bound, bound), max_nfev=max_nfev, x_scale=1.0)
        theta = res.x if np.all(np.isfinite(res.x)) else theta0
        r0 = fun(theta0)
        if np.sum(res.fun ** 2) > np.sum(r0 ** 2):        # never worse than the start
            return theta0, r0, None, K
        return theta, res.fun, res.jac, K

    def _store(self, theta, u, y, residual, jac, K):
        n = self.system.n_areas
        matrices = self._discrete(theta)
        _, coef = self._projected(theta, u, y, K, matrices)
        self.K_ = self._gain(theta, matrices)
        Ad, Bc, Bl, C = matrices
        n_extra = u.shape[1] - n
        self.theta_ = theta.copy()
        self.x0_ = coef[:4 * n].copy()
        self.load_ = coef[4 * n:].reshape(n, n_extra) if n_extra else np.zeros((n, 0))
        self.A_ = Ad
        self.B_ = np.hstack([Bc, Bl @ self.load_]) if n_extra else Bc
        self.C_ = C
        self.D_ = np.zeros((n, u.shape[1]))
        self.loss_ = float(np.mean(residual ** 2))
        values = self._values(theta)
        self.parameters_ = {name: (values[name] if name in values
                                   else self.system.parameter(name)) for name in AREA_PARAMETERS}
        std = {name: np.zeros(n) for name in AREA_PARAMETERS}
        if jac is not None:
            dof = max(residual.size - theta.size - coef.size, 1)
            sigma2 = float(residual @ residual) / dof
            with np.errstate(all="ignore"):
                cov = sigma2 * np.linalg.pinv(jac.T @ jac)
            sd = np.sqrt(np.abs(np.diag(cov)))
            for j, name in enumerate(self.parameters):
                std[name] = values[name] * sd[j * n:(j + 1) * n]   # d p = p d log p
        self.parameter_std_ = std

    def _jacobian(self, theta, u, y, K):
        """Forward-difference sensitivity of the projected residual to θ."""
        r0 = self._projected(theta, u, y, K)[0]
        h = 1e-6
        J = np.empty((r0.size, theta.size))
        for j in range(theta.size):
            th = theta.copy()
            th[j] += h
            J[:, j] = (self._projected(th, u, y, K)[0] - r0) / h
        return J

    # ------------------------------------------------------------------ fit / update
    def _fit(self, u, y):
        # One BLAS thread: the matrices are a few dozen rows, where threads only contend.
        with one_blas_thread():
            self._fit_batch(u, y)

    def _fit_batch(self, u, y):
        theta = np.zeros(len(tuple(self.parameters)) * self.system.n_areas)
        jac = None
        for _ in range(2):     # relaxation: K at the start of each round
            theta, residual, jac_round, K = self._optimise(theta, u, y, int(self.max_nfev))
            jac = jac_round if jac_round is not None else jac
        if jac is None:
            jac = self._jacobian(theta, u, y, K)
        cond = equilibrated_condition(jac)
        if cond > self.max_condition:
            self._raise_poor(cond)
        self._store(theta, u, y, residual, jac, K)
        self.excitation_ = cond
        self._u_buf, self._y_buf = self._trim(u, y)

    def _update(self, u_new, y_new):
        with one_blas_thread():
            return self._update_window(u_new, y_new)

    def _update_window(self, u_new, y_new):
        self._u_buf, self._y_buf = self._trim(
            np.vstack([self._u_buf, u_new]), np.vstack([self._y_buf, y_new]))
        u, y = self._u_buf, self._y_buf
        theta, residual, jac, K = self._optimise(self.theta_, u, y, int(self.max_nfev_update),
                                                 self.K_)     # K_ is the gain at theta_
        if jac is None:
            jac = self._jacobian(theta, u, y, K)
        cond = equilibrated_condition(jac)   # identifiability on the data the fit uses
        if cond > self.max_condition:
            return self._freeze(cond, self._poor_reason(
                cond, f"the parameter sensitivities of the {len(u)} samples the fit uses"))
        self._store(theta, u, y, residual, jac, K)
        return self._adapted(cond)

    # ------------------------------------------------------------------ information
    def cramer_rao_bound(self, u, y, theta=None):
        """Cramér-Rao bound of the log-parameters θ = log(p / p_nominal) from these data.

        The asymptotic covariance of any unbiased estimator of θ (Ljung 1999, Sec. 9.3):
        the inverse Fisher information of the prediction errors ε[k](θ) of the predictor
        (module docstring) with Gaussian innovations of covariance Λ,

            M(θ) = Σ_k ψ_k^T Λ^-1 ψ_k,    ψ_k = ∂ε[k] / ∂θ,    Cov θ̂ >= M^-1,

        evaluated at ``theta`` with the gain K(θ) of the noise model (so ψ includes its
        dependence on θ) and after the variable projection of x0 and the loads (which
        makes M the information left once those nuisance parameters are estimated too). ψ is
        a central difference (step 1e-5); Λ is the sample covariance of ε at ``theta``.
        It is the bound of the model set when the noise model is the true one (the load
        noise of ``noise_model="load"``, white and held over each sample) and the
        innovations are Gaussian. For other innovations (e.g. the uniform load noise of
        Sec. 4.5) M^-1 is the asymptotic covariance of the Λ^-1-weighted quadratic
        prediction-error estimate with the true predictor (Ljung 1999, Theorem 9.1). The
        fit of this class minimises the unweighted Σ ||ε||², whose asymptotic covariance
        is the sandwich (Σ ψ^T ψ)^-1 (Σ ψ^T Λ ψ)(Σ ψ^T ψ)^-1 >= M^-1: the bound is a lower
        bound on what this fit achieves, and a run length at which the bound reaches a
        given accuracy is a lower bound on the length the fit needs.

        Parameters
        ----------
        u : array_like (n_steps, n_inputs)
            As :meth:`fit` (ΔPc, then the constant load regressors).
        y : array_like (n_steps, n_outputs)
        theta : array_like (n_parameters,) or None
            The point, in the order of :attr:`theta_` (parameter-major, then area);
            ``None``: θ = 0, the parameters of ``system`` (e.g. the true plant).

        Returns
        -------
        ndarray (n_parameters, n_parameters)
            The bound on the covariance of θ̂ (std of θ_j ≈ relative std of p_j).

        Raises
        ------
        ValueError
            Bad data or ``theta``; the prediction errors have a singular covariance
            (noise-free data); or the Fisher information is singular (a parameter has no
            effect on the predictions of these data: not identifiable at any length).
        """
        owner = f"{self._name()}.cramer_rao_bound"
        self._validate_params()
        u, y = self._check_data(u, y, min_steps=1)
        n = self.system.n_areas
        n_theta = len(tuple(self.parameters)) * n
        if y.shape[1] != n or u.shape[1] < n:
            raise ValueError(f"The 'u' and 'y' parameters of {owner} must have at least {n} "
                             f"input and {n} output columns. Got {u.shape[1]} and "
                             f"{y.shape[1]} instead.")
        if u.shape[0] < self._min_steps(u.shape[1], y.shape[1]):
            raise ValueError(f"The 'y' parameter of {owner} must have at least "
                             f"{self._min_steps(u.shape[1], y.shape[1])} samples. Got "
                             f"{u.shape[0]} instead.")
        theta = np.zeros(n_theta) if theta is None else np.asarray(theta, dtype=float)
        if theta.shape != (n_theta,) or not np.all(np.isfinite(theta)):
            raise ValueError(f"The 'theta' parameter of {owner} must be {n_theta} finite "
                             f"log-parameters. Got shape {theta.shape} instead.")
        with one_blas_thread():
            def residual(th):
                matrices = self._discrete(th)
                return self._projected(th, u, y, self._gain(th, matrices), matrices)[0]

            e = residual(theta).reshape(-1, n)
            h = 1e-5
            psi = np.empty((e.shape[0], n, n_theta))
            for j in range(n_theta):
                step = np.zeros(n_theta)
                step[j] = h
                psi[:, :, j] = ((residual(theta + step) - residual(theta - step))
                                / (2 * h)).reshape(-1, n)
            lam = e.T @ e / e.shape[0]
            scale = max(float(np.mean(y ** 2)), np.finfo(float).tiny)
            lam_eig = np.linalg.eigvalsh(lam)
            if not np.all(np.isfinite(lam_eig)) or lam_eig[0] <= 1e-20 * scale:
                raise ValueError(f"{owner}: the prediction errors at 'theta' have a singular "
                                 f"covariance (smallest eigenvalue {lam_eig[0]:.1e}): the data "
                                 f"carry no innovation noise, so there is no bound to compute.")
            white = np.linalg.cholesky(lam)                 # Λ = L L^T, whiten by L^-1
            psi_w = np.linalg.solve(white, psi.transpose(1, 0, 2).reshape(n, -1))
            psi_w = psi_w.reshape(n, e.shape[0], n_theta).transpose(1, 0, 2).reshape(-1, n_theta)
            information = psi_w.T @ psi_w
            eig = np.linalg.eigvalsh(information)
        if not np.all(np.isfinite(eig)) or eig[0] <= 1e-12 * eig[-1]:
            raise ValueError(f"{owner}: the Fisher information of these data is singular "
                             f"(eigenvalue ratio {eig[0] / eig[-1]:.1e}): a parameter has no "
                             f"effect on the predictions and no run length identifies it.")
        return np.linalg.inv(information)

    # ------------------------------------------------------------------ predictor API
    def predict(self, u, y):
        """One-step-ahead predictions ŷ[k+1|k] of the predictor (module docstring), run
        from the initial state (and loads) that best explain these data.

        Row ``k`` predicts ``y[k+1]`` from the data up to sample k; compare
        ``predict(u, y)[:-1]`` with ``y[1:]`` as for the other identifiers.

        Parameters
        ----------
        u : array_like (n_steps, n_inputs)
        y : array_like (n_steps, n_outputs)

        Returns
        -------
        ndarray (n_steps, n_outputs)
        """
        self._check_fitted()
        u, y = self._check_data(u, y, min_steps=2, fitted_shapes=True)
        # Append one sample so that the last row's prediction (of the sample after the
        # data) is produced too; its own residual is discarded.
        u_ext = np.vstack([u, u[-1:]])
        y_ext = np.vstack([y, y[-1:]])
        _, coef = self._projected(self.theta_, u, y, self.K_)
        y_forced, basis = self._responses(self.theta_, u_ext, y_ext, self.K_)
        fitted = y_forced + (basis @ coef).reshape(y_ext.shape)
        return fitted[1:]

    def simulate(self, u, y0):
        """Free-run simulation with the identified loads from x[0] = C^+ y0 (or the state).

        Parameters
        ----------
        u : array_like (n_steps, n_inputs)
        y0 : array_like (n_outputs,) or (4 n_areas,)

        Returns
        -------
        ndarray (n_steps, n_outputs)
        """
        self._check_fitted()
        u, y0 = self._check_sim(u, y0, n_init=self.A_.shape[0])
        x = y0.copy() if y0.size == self.A_.shape[0] else np.linalg.pinv(self.C_) @ y0
        out = np.empty((u.shape[0], self.n_outputs_))
        out[0] = self.C_ @ x
        for k in range(u.shape[0] - 1):
            x = self.A_ @ x + self.B_ @ u[k]
            out[k + 1] = self.C_ @ x
        return out

    def to_state_space(self, dt, *, y0=None, u0=None):
        """The identified discrete model (linear: the operating point is ignored).

        Raises ``ValueError`` when ``dt`` differs from ``sample_time`` (the model is
        discretised at that sample time).
        """
        self._check_fitted()
        dt = _check_real(self._name(), "dt", dt, 0.0, low_open=True)
        if abs(dt - float(self.sample_time)) > 1e-12:
            raise ValueError(f"The 'dt' parameter of {self._name()}.to_state_space must equal "
                             f"sample_time={float(self.sample_time):g}. Got {dt!r} instead.")
        return control.ss(self.A_, self.B_, self.C_, self.D_, dt)
