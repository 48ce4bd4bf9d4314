"""The interface shared by every online system identifier of the adaptive internal model.

The adaptive IMC-MPC of Sec. 4.3-4.5 re-identifies its internal model ``G`` (Fig. 4.2,
eqs. 4.29-4.31) every second of simulated time from the measured input/output data. Every
identifier in :mod:`lfc.ident` follows one scikit-learn style interface, :class:`Identifier`:

- ``__init__(*, ...)`` stores keyword parameters and validates them (a misconfigured
  identifier raises at construction; :meth:`fit` and :meth:`update` validate again, since
  attributes may be set afterwards);
- :meth:`fit` identifies from a batch, :meth:`update` continues online with new samples;
- :meth:`predict` (one step ahead), :meth:`simulate` (free run), :meth:`to_state_space`
  (discrete ``control.StateSpace`` for the MPC), :meth:`fit_percent` (MATLAB ``compare``).

Array convention: an input history ``u`` has shape ``(n_steps, n_inputs)`` and an output
history ``y`` has shape ``(n_steps, n_outputs)``; row ``k`` is sample ``k`` (time ``k dt``).
In the LFC model the outputs are the frequency deviations Δf_i and the inputs the power
deviations ΔP_i, one column per area (eq. 4.33).

Excitation monitoring
---------------------
Every identifier measures how informative the data its estimate actually rests on are, by
the condition number of the column-equilibrated regressor matrix (each column scaled to
unit norm, so the measure does not depend on the units or the amplitude of Δf and ΔP; an
all-zero column gives ``inf``):

- the batch identifiers (least squares, PEM) judge the rows of their whole (sliding)
  window, i.e. the data the refit uses;
- the recursive ones (RLS, Kalman, OS-ELM) judge their forgetting-weighted information
  matrix Σ λ^(n-k) φ_k φ_k^T (:func:`gram_condition`), i.e. the data the current estimate
  remembers.

Judging only the newest chunk (10 rows of a 0.1-s, 1-s update) says nothing about the fit:
ten rows of smooth closed-loop data are always nearly collinear (condition 1e10-1e16) while
the 30-s window the fit uses stays near 1e2. ``fit`` raises :class:`PoorExcitation` (a
``ValueError``) before estimating when the measure exceeds ``max_condition``; ``update``
instead *freezes*: it keeps the previous model, sets ``frozen_ = True``, records why in
``freeze_reason_`` and increments ``n_frozen_``. Parameters are validated when the
identifier is constructed, so a misconfigured identifier never reaches an online loop.
"""

from __future__ import annotations

import inspect
import math
import numbers
from numbers import Integral, Real

import control
import numpy as np

from .._validation import Interval, Options, validate_parameters

from .._errors import PoorExcitation

__all__ = ["Identifier", "NotFittedError", "PoorExcitation", "equilibrated_condition",
           "gram_condition", "nrmse_fit_percent"]


class NotFittedError(ValueError, AttributeError):
    """Raised when a method needing a fitted model is called before :meth:`Identifier.fit`."""




def equilibrated_condition(phi):
    """Condition number of a regressor matrix after scaling every column to unit norm.

    This is the excitation measure of every identifier (the regressor of eq. 4.37). Column
    equilibration makes it invariant to the units of each signal; an all-zero column means
    that signal was not excited at all and gives ``inf``.

    Parameters
    ----------
    phi : ndarray (n_rows, n_regressors)
        Regressor matrix, one regression row per sample.

    Returns
    -------
    float
        2-norm condition number in ``[1, inf]``; ``inf`` when ``n_rows < n_regressors``
        or a column is zero.
    """
    phi = np.asarray(phi, dtype=float)
    n_rows, n_cols = phi.shape
    if n_rows < n_cols:
        return np.inf
    # Scale by the largest entry of each column first: the norm of a column of 1e200 values
    # would overflow (and of 1e-200 values underflow) although the data are fine.
    peak = np.max(np.abs(phi), axis=0)
    if not np.all(peak > 0.0):
        return np.inf
    phi = phi / peak
    norms = np.linalg.norm(phi, axis=0)
    s = np.linalg.svd(phi / norms, compute_uv=False)
    if s[-1] <= 0.0:
        return np.inf
    return float(s[0] / s[-1])


def gram_condition(gram):
    """Condition number of the regressor whose Gram (information) matrix is ``gram``.

    For R = Φ^T Φ (or a forgetting-weighted Σ λ^(n-k) φ_k φ_k^T), sqrt(cond(D^-1/2 R D^-1/2))
    with D = diag(R) is the condition number of the column-equilibrated Φ, the same measure
    as :func:`equilibrated_condition` for the recursive identifiers.

    Parameters
    ----------
    gram : ndarray (n_regressors, n_regressors)
        Symmetric positive semi-definite information matrix.

    Returns
    -------
    float
        In ``[1, inf]``; ``inf`` when a diagonal entry is zero or R is singular.
    """
    gram = np.asarray(gram, dtype=float)
    d = np.diag(gram)
    if not np.all(d > 0.0) or not np.all(np.isfinite(gram)):
        return np.inf
    scale = 1.0 / np.sqrt(d)
    w = np.linalg.eigvalsh(gram * np.outer(scale, scale))
    if w[0] <= 0.0:
        return np.inf
    return float(np.sqrt(w[-1] / w[0]))


def nrmse_fit_percent(y, y_hat):
    """NRMSE fit in percent per output, as MATLAB ``compare``: 100 (1 - ||y - ŷ|| / ||y - ȳ||).

    Parameters
    ----------
    y, y_hat : ndarray (n_steps, n_outputs)
        Measured and model outputs, aligned row by row.

    Returns
    -------
    ndarray (n_outputs,)
        Fit in percent (100 is perfect, can be negative).
    """
    y = np.asarray(y, dtype=float)
    y_hat = np.asarray(y_hat, dtype=float)
    spread = np.linalg.norm(y - y.mean(axis=0), axis=0)
    if np.any(spread == 0.0):
        raise ValueError(
            "The 'y' parameter of fit_percent must vary in every output; the NRMSE fit is "
            "undefined for a constant output."
        )
    return 100.0 * (1.0 - np.linalg.norm(y - y_hat, axis=0) / spread)


def _fmt(x):
    """Compact number for messages: 1e+08 -> 1e8, 3.2e-05 -> 3.2e-5."""
    text = f"{float(x):.3g}"
    return text.replace("e+0", "e").replace("e+", "e").replace("e-0", "e-")


# ----------------------------------------------------------------------------- validation
def _closed(low_open: bool, high_open: bool) -> str:
    return {(False, False): "both", (False, True): "left", (True, False): "right",
            (True, True): "neither"}[(low_open, high_open)]


def _check_real(owner, name, value, low=None, high=None, *, low_open=False, high_open=False,
                allow_inf=False):
    """A real scalar parameter in [low, high] (ends open as asked), through the package's one
    constraint mechanism (:func:`lfc._validation.validate_parameters`); ``allow_inf`` also
    admits +inf (e.g. "no cap")."""
    constraints = [Interval(Real, low, high, closed=_closed(low_open, high_open))]
    if allow_inf:
        constraints.append(Options(float, {math.inf}))
    return float(validate_parameters({name: constraints}, {name: value}, owner)[name])


def _check_int(owner, name, value, low=None, *, allow_none=False):
    """An integer parameter >= ``low`` (``None`` allowed when ``allow_none``), through
    :func:`lfc._validation.validate_parameters`."""
    constraints = [Interval(Integral, low, None, closed="left")]
    if allow_none:
        constraints.append(None)
    return validate_parameters({name: constraints}, {name: value}, owner)[name]


def _as_2d(owner, name, a):
    """Convert a signal history to a finite float array (n_steps, n_signals)."""
    try:
        arr = np.asarray(a, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(
            f"The '{name}' parameter of {owner} must be a numeric array. Got {type(a).__name__}."
        ) from exc
    if arr.ndim == 1:
        arr = arr[:, None]  # one signal: (n_steps,) is read as (n_steps, 1)
    if arr.ndim != 2:
        raise ValueError(
            f"The '{name}' parameter of {owner} must be a 2-D array (n_steps, n_signals). "
            f"Got shape {arr.shape} instead."
        )
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"The '{name}' parameter of {owner} contains NaN or inf.")
    return arr


class _Same:
    """Equal only to a wrapper of the very same object; holding it keeps its ``id`` from
    being reused by another object."""

    __slots__ = ("obj",)

    def __init__(self, obj):
        self.obj = obj

    def __eq__(self, other):
        return isinstance(other, _Same) and other.obj is self.obj

    __hash__ = None


def _fingerprint(value):
    """A value's identity for :meth:`Identifier._param_state`: scalars (numpy ones too) and
    tuples by value with their type, arrays by contents, any other object by identity (an
    object changed in place keeps its identity: give the identifier a new one instead)."""
    if value is None or isinstance(value, (bool, int, float, str)):
        return (type(value).__name__, value)
    if isinstance(value, np.generic):
        return ("numpy", value.dtype.str, value.tobytes())
    if isinstance(value, (tuple, list)):
        return (type(value).__name__, tuple(_fingerprint(v) for v in value))
    if isinstance(value, np.ndarray):
        return ("ndarray", value.shape, value.dtype.str, value.tobytes())
    return ("object", _Same(value))


class Identifier:
    """Base class of the online system identifiers (scikit-learn style).

    Subclasses implement ``_fit``, ``_update`` and ``_regressor_rows`` and, unless they are
    first-order ARX models ``y[k+1] = A y[k] + B u[k]`` (eq. 4.33), also ``predict`` and
    ``simulate``.

    Fitted attributes (all identifiers)
    -----------------------------------
    A_, B_, C_, D_ : ndarray
        Discrete state-space matrices of the current model, x+ = A x + B u, y = C x + D u.
    n_outputs_, n_inputs_ : int
        Number of output and input columns seen in :meth:`fit`.
    excitation_ : float
        Last excitation measure: condition number of the equilibrated regressor
        (:func:`equilibrated_condition`) of the data of the last ``fit``/``update``.
    frozen_ : bool
        Whether the last :meth:`update` kept the previous model.
    freeze_reason_ : str or None
        Why the last :meth:`update` froze (``None`` when it adapted), e.g. ``"poor
        excitation: condition number 3e9 of the 300 rows the fit uses exceeds
        max_condition=1e8"``.
    n_updates_, n_frozen_ : int
        Number of :meth:`update` calls since :meth:`fit` that adapted / froze the model.
    loss_ : float
        Mean squared one-step prediction error (eq. 4.38 divided by the number of terms)
        of the current model on the data of the last fit/update.
    """

    #: Name of the excitation threshold parameter; every identifier has ``max_condition``.
    _excitation_param = "max_condition"

    # ------------------------------------------------------------------ sklearn plumbing
    @classmethod
    def _param_names(cls):
        sig = inspect.signature(cls.__init__)
        return [p.name for p in sig.parameters.values() if p.kind == p.KEYWORD_ONLY]

    def get_params(self):
        """Constructor parameters as a dict (scikit-learn ``get_params``)."""
        return {name: getattr(self, name) for name in self._param_names()}

    def _param_state(self) -> tuple:
        """The constructor parameters' current values, comparable with ``==``: an online
        :meth:`update` (every second in the IMC) re-validates them only when one changed."""
        return tuple((name, _fingerprint(getattr(self, name))) for name in self._param_names())

    def __repr__(self):
        args = ", ".join(f"{k}={v!r}" for k, v in self.get_params().items())
        return f"{type(self).__name__}({args})"

    # ------------------------------------------------------------------ helpers
    def _name(self):
        return type(self).__name__

    def _check_fitted(self):
        if not hasattr(self, "A_"):
            raise NotFittedError(
                f"This {self._name()} instance is not fitted yet; call fit(u, y) first."
            )

    def _check_data(self, u, y, *, min_steps, fitted_shapes=False):
        """Validate a (u, y) pair: 2-D, finite, same length, enough samples."""
        owner = self._name()
        u = _as_2d(owner, "u", u)
        y = _as_2d(owner, "y", y)
        if u.shape[0] != y.shape[0]:
            raise ValueError(
                f"The 'u' and 'y' parameters of {owner} must have the same number of rows "
                f"(samples). Got {u.shape[0]} and {y.shape[0]} instead."
            )
        if u.shape[0] < min_steps:
            raise ValueError(
                f"The 'y' parameter of {owner} must have at least {min_steps} samples. "
                f"Got {u.shape[0]} instead."
            )
        if fitted_shapes:
            if u.shape[1] != self.n_inputs_:
                raise ValueError(
                    f"The 'u' parameter of {owner} must have {self.n_inputs_} columns "
                    f"(n_inputs seen in fit). Got {u.shape[1]} instead."
                )
            if y.shape[1] != self.n_outputs_:
                raise ValueError(
                    f"The 'y' parameter of {owner} must have {self.n_outputs_} columns "
                    f"(n_outputs seen in fit). Got {y.shape[1]} instead."
                )
        return u, y

    def _check_max_condition(self):
        return _check_real(self._name(), "max_condition", self.max_condition, 1.0,
                           allow_inf=True)

    def _raise_poor(self, cond):
        raise PoorExcitation(
            f"data too poor to identify from: regressor condition number {_fmt(cond)} "
            f"exceeds max_condition={_fmt(self.max_condition)}"
        )

    def _poor_reason(self, cond, what):
        return (f"poor excitation: condition number {_fmt(cond)} of {what} exceeds "
                f"max_condition={_fmt(self.max_condition)}")

    def _reset_counters(self):
        self.n_updates_ = 0
        self.n_frozen_ = 0
        self.frozen_ = False
        self.freeze_reason_ = None

    def _freeze(self, cond, reason):
        """Keep the previous model and record that (and why) the update was refused."""
        self.excitation_ = float(cond)
        self.frozen_ = True
        self.freeze_reason_ = str(reason)
        self.n_frozen_ += 1
        return self

    def _adapted(self, cond):
        self.excitation_ = float(cond)
        self.frozen_ = False
        self.freeze_reason_ = None
        self.n_updates_ += 1
        return self

    def _check_outlier_threshold(self):
        return _check_real(self._name(), "outlier_threshold", self.outlier_threshold, 1.0,
                           allow_inf=True)

    def _start_residual_scale(self, errors):
        """Residual RMS per output of the first fit (errors in data-scaled units)."""
        rms = np.sqrt(np.mean(errors ** 2, axis=0))
        self._residual_rms = np.maximum(rms, 1e-12 * max(float(rms.max()), 1e-300))

    def _outlier_reason(self, errors, forgetting):
        """Gate an update on its a-priori one-step errors (data-scaled units).

        The chunk is an outlier when the RMS a-priori error of some output exceeds
        ``outlier_threshold`` times the running residual RMS of that output. The running
        RMS is forgetting-averaged with every chunk, accepted or not, so a lasting change of
        the plant raises it and is accepted after a few updates while a short burst is not.
        Returns the reason (a string) or ``None``.
        """
        rms = np.sqrt(np.mean(errors ** 2, axis=0))
        ratio = float(np.max(rms / self._residual_rms))
        w = float(forgetting) ** errors.shape[0]
        self._residual_rms = np.sqrt(w * self._residual_rms ** 2 + (1 - w) * rms ** 2)
        if ratio > float(self.outlier_threshold):
            return (f"outlier: a-priori prediction error {_fmt(ratio)} times the residual "
                    f"RMS exceeds outlier_threshold={_fmt(self.outlier_threshold)}")
        return None

    def min_samples(self, n_inputs, n_outputs):
        """Fewest samples :meth:`fit` accepts for data of these dimensions.

        One more than the number of regressors of the model (``n_outputs + n_inputs`` for
        the first-order model (4.33)); a window or a warm-up shorter than this can never
        be identified from.

        Parameters
        ----------
        n_inputs, n_outputs : int

        Returns
        -------
        int
        """
        return self._min_steps(int(n_inputs), int(n_outputs))

    def check_dimensions(self, n_inputs, n_outputs):
        """Refuse a configuration that cannot identify data of these dimensions.

        Raises ``ValueError`` naming the parameter when the identifier's ``window`` (if
        it has one) holds fewer samples than :meth:`min_samples`. Called by the adaptive
        IMC at construction, before any simulation.
        """
        window = getattr(self, "window", None)
        need = self.min_samples(n_inputs, n_outputs)
        if window is not None and window < need:
            raise ValueError(
                f"The 'window' parameter of {self._name()} must be at least {need} samples "
                f"(one more than the regressors of {n_inputs} inputs and {n_outputs} outputs)."
                f" Got {window!r} instead."
            )

    # ------------------------------------------------------------------ public API
    def fit(self, u, y):
        """Identify the model from a batch of data.

        Parameters
        ----------
        u : array_like (n_steps, n_inputs)
            Input history (power deviations ΔP_i for the LFC model, eq. 4.33).
        y : array_like (n_steps, n_outputs)
            Output history (frequency deviations Δf_i), row k measured at the same time as
            ``u[k]``.

        Returns
        -------
        self

        Raises
        ------
        ValueError
            Bad parameters or data, or data too poor to identify from (regressor condition
            number above ``max_condition``), checked before estimating.
        """
        self._validate_params()
        self._validated_state = self._param_state()
        u, y = self._check_data(u, y, min_steps=1)
        n_min = self._min_steps(u.shape[1], y.shape[1])
        if u.shape[0] < n_min:
            raise ValueError(
                f"The 'y' parameter of {self._name()}.fit must have at least {n_min} samples "
                f"(one more than the number of regressors). Got {u.shape[0]} instead."
            )
        self.n_inputs_ = u.shape[1]
        self.n_outputs_ = y.shape[1]
        self._validate_params_shapes()
        self._reset_counters()
        self._fit(u, y)
        return self

    def update(self, u_new, y_new):
        """Adapt the model online with new samples that continue the previous data.

        The first new sample is the successor of the last sample seen by :meth:`fit` or
        the previous :meth:`update` (the identifier keeps that last sample), so a 10-sample
        chunk yields 10 new regression rows. On an unfitted identifier the call is a
        :meth:`fit` on the chunk (the recursive identifiers start from their prior instead).

        If the new data are not informative (see the module docstring) the previous model
        is kept: ``frozen_`` is set and ``n_frozen_`` incremented; nothing is NaN.

        Parameters
        ----------
        u_new : array_like (n_new, n_inputs)
        y_new : array_like (n_new, n_outputs)

        Returns
        -------
        self
        """
        if not hasattr(self, "A_"):
            return self._update_unfitted(u_new, y_new)
        state = self._param_state()
        if state != getattr(self, "_validated_state", None):   # changed since validated
            self._validate_params()
            self._validated_state = state
        u_new, y_new = self._check_data(u_new, y_new, min_steps=1, fitted_shapes=True)
        self._update(u_new, y_new)
        return self

    def _trim(self, u, y):
        """The last ``window`` samples of (u, y), copied: the sliding window of the
        identifiers that have a ``window`` parameter (all data when it is None)."""
        window = getattr(self, "window", None)
        if window is not None and u.shape[0] > window:
            return u[-window:].copy(), y[-window:].copy()
        return u.copy(), y.copy()

    def _update_unfitted(self, u_new, y_new):
        return self.fit(u_new, y_new)

    def predict(self, u, y):
        """One-step-ahead predictions ŷ[k+1|k] of the first-order model (4.33).

        Row ``k`` of the result predicts ``y[k+1]`` from the data up to and including
        sample ``k``: ``ŷ[k+1|k] = A y[k] + B u[k]``. Compare ``predict(u, y)[:-1]`` with
        ``y[1:]``; the last row predicts the sample after the data.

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
        return y @ self.A_.T + u @ self.B_.T  # eq. (4.33), one row per k

    def simulate(self, u, y0):
        """Free-run (multi-step) simulation of the first-order model (4.33).

        Row 0 of the result is ``y0``; row ``k`` is the simulated output at sample ``k``,
        driven by ``u[0], ..., u[k-1]`` only (the last row of ``u`` is not used). It is
        aligned with a measured ``y`` whose ``y[0] = y0``.

        Parameters
        ----------
        u : array_like (n_steps, n_inputs)
        y0 : array_like (n_outputs,)
            Initial output (= state, since C = I).

        Returns
        -------
        ndarray (n_steps, n_outputs)
        """
        self._check_fitted()
        u, y0 = self._check_sim(u, y0)
        out = np.empty((u.shape[0], self.n_outputs_))
        out[0] = y0
        Bu = u @ self.B_.T
        for k in range(u.shape[0] - 1):
            out[k + 1] = self.A_ @ out[k] + Bu[k]  # eq. (4.32)-(4.33)
        return out

    def _check_sim(self, u, y0, n_init=None):
        owner = self._name()
        u = _as_2d(owner, "u", u)
        if u.shape[1] != self.n_inputs_:
            raise ValueError(
                f"The 'u' parameter of {owner} must have {self.n_inputs_} columns "
                f"(n_inputs seen in fit). Got {u.shape[1]} instead."
            )
        if u.shape[0] < 1:
            raise ValueError(f"The 'u' parameter of {owner} must have at least 1 sample.")
        y0 = np.asarray(y0, dtype=float).reshape(-1)
        allowed = {self.n_outputs_} if n_init is None else {self.n_outputs_, n_init}
        if y0.size not in allowed:
            raise ValueError(
                f"The 'y0' parameter of {owner} must have {' or '.join(map(str, sorted(allowed)))} "
                f"elements. Got {y0.size} instead."
            )
        if not np.all(np.isfinite(y0)):
            raise ValueError(f"The 'y0' parameter of {owner} contains NaN or inf.")
        return u, y0

    def fit_percent(self, u, y, mode="predict"):
        """NRMSE fit in percent, as MATLAB ``compare``: 100 (1 - ||y - ŷ|| / ||y - ȳ||).

        Parameters
        ----------
        u : array_like (n_steps, n_inputs)
        y : array_like (n_steps, n_outputs)
        mode : {"predict", "simulate"}
            ``"predict"``: ŷ are the one-step predictions ``predict(u, y)[:-1]`` compared
            with ``y[1:]``. ``"simulate"``: ŷ is ``simulate(u, y[0])`` compared with ``y``
            from sample 1 on (sample 0 is the initial condition).

        Returns
        -------
        ndarray (n_outputs,)
            Fit per output in percent.
        """
        self._check_fitted()
        if mode not in ("predict", "simulate"):
            raise ValueError(
                f"The 'mode' parameter of fit_percent must be 'predict' or 'simulate'. "
                f"Got {mode!r} instead."
            )
        u, y = self._check_data(u, y, min_steps=3, fitted_shapes=True)
        if mode == "predict":
            y_hat = self.predict(u, y)[:-1]
        else:
            y_hat = self.simulate(u, y[0])[1:]
        return nrmse_fit_percent(y[1:], y_hat)

    def to_state_space(self, dt, *, y0=None, u0=None):
        """Discrete state-space model x+ = A x + B u, y = C x + D u for the MPC.

        Parameters
        ----------
        dt : float
            Sample time [s] of the data the model was identified from (0.1 s in Sec. 4.5).
        y0, u0 : array_like, optional
            Operating point of the linearisation. Linear models are the same everywhere
            and ignore it; nonlinear ones (the ELM) linearise there.

        Returns
        -------
        control.StateSpace
            Discrete-time system with ``dt=dt`` built from ``A_, B_, C_, D_``.
        """
        self._check_fitted()
        dt = _check_real(self._name(), "dt", dt, 0.0, low_open=True)
        return control.ss(self.A_, self.B_, self.C_, self.D_, dt)

    # ------------------------------------------------------------------ hooks
    def _validate_params(self):  # pragma: no cover - overridden
        raise NotImplementedError

    def _validate_params_shapes(self):
        """Checks that need the data dimensions (overridden where needed)."""

    def _min_steps(self, n_inputs, n_outputs):
        """Fewest samples fit accepts: one more than the number of regressors."""
        return n_inputs + n_outputs + 1

    def _fit(self, u, y):  # pragma: no cover - overridden
        raise NotImplementedError

    def _update(self, u_new, y_new):  # pragma: no cover - overridden
        raise NotImplementedError


def _arx_regressor(u, y):
    """Regression rows φ_k = [y[k], u[k]] and targets y[k+1], k = 0..n-2 (eq. 4.37)."""
    return np.hstack([y[:-1], u[:-1]]), y[1:]
