"""Internal Model Control around any load-frequency controller, eqs. (4.29)-(4.31).

Structure (Fig. 4.2). The internal model G runs in parallel with the plant and predicts the
frequency deviations ŷ. Its input is a choice the thesis leaves open (``model_input``):

- ``"net_power"`` (default): the measured power input of each area's swing equation,
  ΔP = ΔPm − ΔPtie, so that G is the first-order model of eq. (4.32),
  Δf[k+1] = A Δf[k] + B ΔP[k], whose continuous form 2H sΔf = ΔP − D Δf (2.11) gives
  1/T = D/2H and K = 1/D. The text names "input power ΔP" and Δf as the model's input and
  output (Sec. 4.4.1); d̂ is then the effect of the unmeasured load.
- ``"control"``: the controller output u = ΔPc, the literal reading of Fig. 4.2 (the
  model is fed the same command as the plant); G must then also represent governor and
  turbine, and closed-loop data identify it poorly.

The difference d̂ = y − ŷ is the disturbance estimate fed back. The inner controller (the
MPC) acts on the model output corrected by the filtered estimate,

    Δf_seen = ŷ + F d̂,        ACE_seen = ΔPtie + β Δf_seen,

where F is a first-order IMC robustness filter with time constant ``filter_time_constant``
(F = 1 when it is 0). Two properties of Garcia and Morari (1982) follow and are tested:

- with F = 1 the inner controller sees exactly y, so the IMC loop equals the underlying
  loop whatever G is (the IMC is a reparametrisation of feedback);
- with an exact model (G = P) the closed-loop poles are those of the underlying loop
  (dual stability: a stable filter and a stabilising inner controller suffice), and the
  disturbance passes through F, whose unit DC gain gives zero offset.

The model therefore matters through F and, in the adaptive-controller scenario, through the
redesign of the inner controller from each identified model.

Adaptive mode: every ``update_period`` seconds (1 s in the thesis) the identifier is
updated with the samples since the last update (it keeps its own sliding window), and the
internal model is replaced by the identified one when the identifier did not freeze. The
two scenarios of the thesis:

1. static controller, adaptive internal model (``redesign=None``);
2. adaptive controller and model: ``redesign(controller, model)`` rebuilds the inner
   controller from each new model.

Measurement of the model input (``measurement``). The internal model is a zero-order-hold
model: over each controller sample it holds one input value. ΔPc is held by the plant, so
its sample is exact; the net power ΔP = ΔPm − ΔPtie moves inside the sample (by up to
0.1 pu in 0.1 s after a step), and its value at the start of the interval aliases that
motion into the model. ``"interval_mean"`` (default) uses the mean of ΔP over the sample
(:class:`lfc.sim.IntervalMean`), the value whose ZOH response matches the true one to
first order (the swing-equation kernel is nearly flat over 0.1 s); ``"sample"`` uses the
start-of-interval value. The output Δf is a state, sampled at the instants the model
predicts. The mean over [t_k, t_k+1] is known at t_k+1, so the parallel model and the
identifier use it one sample late, when it is complete.

Adaptation record: every re-identification appends a :class:`ModelUpdate` to
``model_updates_`` with its decision — ``"accepted"`` (the new model is deployed),
``"frozen"`` (the identifier kept its model: poor excitation of the data the fit uses,
outlier, numerical failure; the reason is recorded), ``"unstable"`` (the identified model
is unstable and was rejected) — and, in scenario 2, the redesign's outcome
(``"deployed"`` or ``"refused: <reason>"``, e.g. unsafe or non-physical).
:meth:`IMC.adaptation_counts` tallies them. Only :class:`lfc.ident.PoorExcitation` of the
identifier is treated as "freeze"; any other error is a bug or a misconfiguration and
propagates. A misconfigured identifier fails at construction (its own validation, and
:meth:`lfc.ident.Identifier.check_dimensions` against the IMC's data dimensions).

Simulation paths. Between two re-identifications the IMC law is linear and time-invariant.
With a :class:`~lfc.sim.compiled.LinearLaw` inner controller (PI, unconstrained MPC or
Laguerre MPC) and the exact linear plant, :func:`lfc.simulate` runs the loop compiled
(:class:`lfc.control.imc_compiled.IMCLaw`, ``Trace.metadata["path"] == "compiled"``),
returning to Python only at each re-identification, which runs the same code
(:meth:`IMC._reidentify`) as the generic loop; otherwise the generic loop calls
:meth:`IMC.step` at every sample.

Array convention: the model maps ΔP or ΔPc (n_areas,) to Δf (n_areas,) at the controller's
sample time.
"""

from __future__ import annotations

import time
from collections import Counter
from typing import Callable, NamedTuple

import control
import numpy as np

from .._validation import check_positive
from .._errors import PoorExcitation
from ..model.discretise import zoh
from ..model.system import area_control_error, frequency_output_matrix
from ..sim.compiled import LinearController, LinearLaw
from ..sim.trace import Series
from .base import Controller, Measurement
from .imc_compiled import IMCLaw, replay_state

__all__ = ["IMC", "ModelUpdate", "nominal_internal_model", "swing_parameters", "net_power",
           "filter_gain", "MODEL_INPUTS", "MEASUREMENTS", "SWITCHINGS"]


MODEL_INPUTS = ("net_power", "control")
#: How the internal model's input is measured over each controller sample.
MEASUREMENTS = ("interval_mean", "sample")
#: How the filtered disturbance estimate is carried over when the internal model changes.
SWITCHINGS = ("bumpless", "plain")
#: Prefix of the reason of a model refused by ``loop_check`` (counted as ``unsafe_loop``).
UNSAFE_LOOP = "unsafe IMC loop"


def filter_gain(filter_time_constant: float, sample_time: float) -> float:
    """Gain g of the IMC filter F = 1/(λ s + 1) discretised at ``sample_time``:
    d_F(k) = d_F(k−1) + g (d̂(k) − d_F(k−1)), g = 1 − exp(−Ts/λ); g = 1 (F = 1) for λ = 0."""
    if filter_time_constant == 0:
        return 1.0
    return 1.0 - float(np.exp(-sample_time / filter_time_constant))


class ModelUpdate(NamedTuple):
    """One re-identification of the adaptive IMC (the first four fields as before)."""

    t: float
    parameters: np.ndarray
    excitation: float
    frozen: bool
    decision: str             # "accepted", "frozen" or "unstable" (model or its IMC loop)
    reason: str | None        # why it was frozen / rejected
    redesign: str | None      # None, "deployed" or "refused: <reason>"


def nominal_internal_model(system, sample_time: float,
                           model_input: str = "net_power") -> control.StateSpace:
    """The internal model of ``system`` at ``sample_time`` built from its parameters.

    ``"net_power"``: the swing equation of every area, 2H sΔf = ΔP − D Δf (2.11), discretised
    exactly (ZOH): Δf[k+1] = a Δf[k] + b ΔP[k] with a = exp(−D Ts / 2H), b = (1 − a)/D
    (b = Ts/2H when D = 0), the nominal value of eq. (4.32)-(4.33) (diagonal A and B).

    ``"control"``: the whole interconnected system (3.12)-(3.17) from ΔPc to Δf with the load
    input dropped, discretised exactly; G = P for the nominal plant (cases I-II) and a
    mismatch when the plant is changed (case III).
    """
    n = system.n_areas
    if model_input == "net_power":
        m, d = system.parameter("inertia_2h"), system.parameter("damping")
        a = np.exp(-d * sample_time / m)
        b = np.where(d > 0, (1 - a) / np.where(d > 0, d, 1.0), sample_time / m)
        return control.ss(np.diag(a), np.diag(b), np.eye(n), np.zeros((n, n)), sample_time)
    if model_input != "control":
        raise ValueError(f"The 'model_input' parameter must be one of {MODEL_INPUTS}. "
                         f"Got {model_input!r} instead.")
    A, Bc, _, _ = system.matrices()
    Ad, Bd = zoh(A, Bc, sample_time)
    return control.ss(Ad, Bd, frequency_output_matrix(n), np.zeros((n, n)), sample_time)


def net_power(dPm, dPtie):
    """Power input of each area's swing equation without the unmeasured load, ΔP = ΔPm − ΔPtie
    (2.11), the input of the ``"net_power"`` internal model (4.32). Any matching shapes."""
    return np.asarray(dPm) - np.asarray(dPtie)


def swing_parameters(model: control.StateSpace, physical_only: bool = True):
    """Inertia 2H and damping D per area from a first-order ``net_power`` model (4.32).

    Inverts a = exp(−D Ts/2H), b = (1 − a)/D on the diagonal of A and B: D = (1 − a)/b and
    2H = −D Ts / ln a (2H = Ts/b when a = 1). Returns ``(inertia_2h, damping)`` arrays, or
    ``None`` when a diagonal is not physical (a ∉ (0, 1) or b <= 0), so that a caller keeps
    its previous design. With ``physical_only=False`` the inversion is also done for
    a >= 1 (then D <= 0: a non-physical estimate reported as such, not hidden); ``None``
    only when a <= 0 or b <= 0.
    """
    a = np.diag(np.asarray(model.A))[: model.noutputs]
    b = np.diag(np.asarray(model.B))[: model.noutputs]
    if model.nstates != model.noutputs or np.any(a <= 0) or np.any(b <= 0):
        return None
    if physical_only and np.any(a >= 1):
        return None
    damping = (1 - a) / b
    log_a = np.log(a)
    with np.errstate(divide="ignore", invalid="ignore"):
        inertia_2h = np.where(a == 1.0, model.dt / b, -damping * model.dt / log_a)
    return inertia_2h, damping


class IMC(Controller, LinearController):
    """Internal Model Control wrapper (4.29)-(4.31), optionally adaptive.

    Between two re-identifications the IMC law is linear and time-invariant; when the inner
    controller has a :class:`~lfc.sim.compiled.LinearLaw` (PI, unconstrained MPC or
    Laguerre MPC), :func:`lfc.simulate` runs the loop compiled (:meth:`linear_law`,
    :mod:`lfc.control.imc_compiled`) and returns to Python only to re-identify.

    Parameters
    ----------
    controller : Controller
        The inner controller (MPC, LaguerreMPC, PI ...).
    model : control.StateSpace
        Initial internal model, discrete at ``controller.sample_time``: inputs ΔP (or ΔPc,
        see ``model_input``) of every area, outputs Δf of every area (e.g.
        :func:`nominal_internal_model`).
    bias : array_like (n_areas,)
        Frequency bias β used to recompute the ACE the inner controller sees (3.11).
    model_input : {"net_power", "control"}, default "net_power"
        The internal model's input: ΔP = ΔPm − ΔPtie (eq. 4.32) or ΔPc (Fig. 4.2).
    identifier : lfc.ident.Identifier or None
        When given, the internal model is re-identified online (adaptive mode). Its window
        and the warm-up must hold at least ``identifier.min_samples`` samples.
    measurement : {"interval_mean", "sample"}, default "interval_mean"
        How the model input is measured over each sample (module docstring).
    intercept : bool, default True
        Identify with a constant extra input, y[k+1] = A y[k] + B ΔP[k] + c, and drop c from
        the internal model. A constant unmeasured load otherwise biases the regression
        (it needs ΔP ≠ 0 at Δf = 0, which only an integrating A can fit); with c the load
        step is absorbed and the remaining load noise is independent of the regressors.
    update_period : float, default 1.0
        Re-identification period [s] (every second in the thesis).
    warmup : float, default 5.0
        Seconds of data collected before the first identification.
    filter_time_constant : float, default 0.0
        IMC filter F = 1 / (λ s + 1), discretised at the sample time; 0 means F = 1.
    redesign : callable (controller, model) -> bool or str, optional
        Scenario 2: called after every accepted new model to rebuild the inner controller;
        returns True when the redesign was deployed, else the reason it was refused (a
        string; False means "unsafe").
    switching : {"bumpless", "plain"}, default "bumpless"
        How a new internal model takes over. Both replay the recent inputs through it to
        set its state (:meth:`_switch_model`). ``"bumpless"`` also re-references the
        filtered disturbance estimate, d_F ← d_F + ŷ_old − ŷ_new, so that the inner
        controller's input ŷ + d_F does not jump at the switch (bumpless transfer); with
        F = 1 the two are the same, since d_F is then d̂ at the next sample. ``"plain"``
        keeps d_F: with F ≠ 1 the difference of the two models' outputs enters the inner
        controller as a step, decaying only with λ.
    loop_check : callable (controller, model) -> str or None, optional
        Called for every identified model that passed the stability test: None accepts
        it, a string rejects it with that reason (e.g. the IMC loop it would close, with
        the current inner controller and filter, is unstable on the nominal plant:
        :func:`lfc.analysis.imc_loop.imc_loop_radius`). Counted as "unstable", and as
        ``"unsafe_loop"`` by :meth:`adaptation_counts` (the reason starts with
        :data:`UNSAFE_LOOP`, added when the callable's reason does not).

    Attributes
    ----------
    model_updates_ : list of ModelUpdate
        One entry per re-identification: (t, parameters, excitation, frozen, decision,
        reason, redesign).
    models_ : list of (t, control.StateSpace)
        The internal model in use from each time on (the initial one at t = 0).
    reidentification_times_ : list of float
        Wall time of each re-identification (identifier + redesign) [s].
    n_redesigns_ : int
        Redesigns deployed (scenario 2).
    """

    def __init__(self, controller: Controller, model: control.StateSpace, bias, *,
                 model_input: str = "net_power", identifier=None, intercept: bool = True,
                 update_period: float = 1.0, warmup: float = 5.0,
                 filter_time_constant: float = 0.0,
                 redesign: Callable[[Controller, control.StateSpace], bool | str] | None = None,
                 measurement: str = "interval_mean", switching: str = "bumpless",
                 loop_check: Callable[[Controller, control.StateSpace], str | None]
                 | None = None):
        if not isinstance(controller, Controller):
            raise TypeError("The 'controller' parameter of IMC must be an lfc Controller. "
                            f"Got {type(controller).__name__} instead.")
        super().__init__(controller.n_areas, controller.sample_time)
        self.controller = controller
        self.bias = np.asarray(bias, dtype=float).reshape(-1)
        if self.bias.shape != (self.n_areas,):
            raise ValueError(f"The 'bias' parameter of IMC must have {self.n_areas} entries. "
                             f"Got {self.bias.shape} instead.")
        if model_input not in MODEL_INPUTS:
            raise ValueError(f"The 'model_input' parameter of IMC must be one of {MODEL_INPUTS}. "
                             f"Got {model_input!r} instead.")
        self.model_input = model_input
        if measurement not in MEASUREMENTS:
            raise ValueError(f"The 'measurement' parameter of IMC must be one of {MEASUREMENTS}. "
                             f"Got {measurement!r} instead.")
        self.measurement = measurement
        if switching not in SWITCHINGS:
            raise ValueError(f"The 'switching' parameter of IMC must be one of {SWITCHINGS}. "
                             f"Got {switching!r} instead.")
        self.switching = switching
        if loop_check is not None and not callable(loop_check):
            raise TypeError("The 'loop_check' parameter of IMC must be callable or None. "
                            f"Got {type(loop_check).__name__} instead.")
        self.loop_check = loop_check
        self._check_model(model)
        self.initial_model = model
        self.identifier = identifier
        self.intercept = bool(intercept)
        self.update_period = check_positive(update_period, "update_period", "IMC")
        self.warmup = check_positive(warmup, "warmup", "IMC", allow_zero=True)
        if identifier is not None:
            n_inputs = self.n_areas + int(self.intercept)
            identifier.check_dimensions(n_inputs, self.n_areas)
            need = identifier.min_samples(n_inputs, self.n_areas)
            warm = int(round(self.warmup / self.sample_time)) + 1 - self._lag()
            if warm < need:
                raise ValueError(
                    f"The 'warmup' parameter of IMC must collect at least {need} samples for "
                    f"{type(identifier).__name__} ({n_inputs} inputs, {self.n_areas} outputs)."
                    f" Got {warmup!r} s = {warm} samples instead.")
        ratio = self.update_period / self.sample_time
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError("The 'update_period' parameter of IMC must be a multiple of the "
                             f"controller sample time {self.sample_time:g} s. "
                             f"Got {update_period!r} instead.")
        self._per_update = int(round(ratio))
        self.filter_time_constant = check_positive(filter_time_constant, "filter_time_constant",
                                                   "IMC", allow_zero=True)
        self.redesign = redesign
        self.reset()

    def _check_model(self, model):
        if not isinstance(model, control.StateSpace) or not control.isdtime(model, strict=True):
            raise TypeError("The internal model of IMC must be a discrete control.StateSpace.")
        self._check_model_size(model.ninputs, model.noutputs, model.dt)

    def _check_model_size(self, n_inputs: int, n_outputs: int, dt) -> None:
        if n_inputs != self.n_areas or n_outputs != self.n_areas:
            raise ValueError(f"The internal model of IMC must map {self.n_areas} inputs to "
                             f"{self.n_areas} outputs; got {n_inputs} -> {n_outputs}.")
        if dt is True or abs(dt - self.sample_time) > 1e-12:
            raise ValueError(f"The internal model's sample time {dt:g} s differs from the "
                             f"controller's {self.sample_time:g} s.")

    @property
    def uses_interval_mean(self) -> bool:
        return self._lag() == 1

    @property
    def seeds(self):
        return list(getattr(self.identifier, "seeds", [])) + list(self.controller.seeds)

    def first_update_time(self) -> float:
        """Time [s] of this IMC's first re-identification, from its configuration.

        Samples are taken at t = 0, Ts, 2 Ts, ...; the first re-identification comes once a
        full update period of samples is in hand and the warm-up has passed (construction
        guarantees that the warm-up holds the identifier's
        :meth:`~lfc.ident.Identifier.min_samples`). Before this time nothing an identifier
        learns can change the response.
        """
        if self.identifier is None:
            return float("inf")
        k = max(self._per_update - 1, int(np.ceil(self.warmup / self.sample_time - 1e-9)))
        return k * self.sample_time

    def _lag(self) -> int:
        """Samples by which the model input is late: the interval mean of ΔP over
        [t_k, t_k+1] is complete at t_k+1."""
        return int(self.measurement == "interval_mean" and self.model_input == "net_power")

    def describe(self) -> str:
        ident = type(self.identifier).__name__ if self.identifier is not None else "fixed model"
        mode = "adaptive controller" if self.redesign else "static controller"
        return (f"IMC[{self.controller.describe()}; model {self.model_input} -> df, {ident}; "
                f"{mode}; F time constant {self.filter_time_constant:g} s; {self.switching} "
                f"switching]")

    def reset(self) -> None:
        super().reset()
        self.controller.reset()
        self.model = self.initial_model
        self._x = np.zeros(self.model.nstates)
        self._d_filtered = np.zeros(self.n_areas)
        self._u_prev = np.zeros(self.n_areas)
        self._u_hist: list[np.ndarray] = []
        self._y_hist: list[np.ndarray] = []
        self._k = 0
        self._fitted = False
        self._pending = 0
        self.model_updates_: list[ModelUpdate] = []
        self.models_: list[tuple[float, control.StateSpace]] = [(0.0, self.initial_model)]
        self.reidentification_times_: list[float] = []
        self.model_fit_: list[tuple[float, np.ndarray]] = []
        self.n_redesigns_ = 0
        self._d_hat_log: list[tuple[float, np.ndarray]] = []
        # constant over a run: computed once, not at every sample
        self._gain = self._filter_gain()
        self._lag_samples = self._lag()

    # -- the IMC law ------------------------------------------------------------------------
    def _filter_gain(self) -> float:
        return filter_gain(self.filter_time_constant, self.sample_time)

    def _compute(self, t: float, m: Measurement) -> np.ndarray:
        A, B, C = self.model.A, self.model.B, self.model.C
        lag = self._lag_samples
        if lag and self._k > 0:
            if m.interval_mean is None:
                raise ValueError("IMC(measurement='interval_mean') needs the interval means of "
                                 "the measurement (lfc.sim.simulate provides them); got none "
                                 f"at t = {t:g} s.")
            mean_p = net_power(m.interval_mean.dPm, m.interval_mean.dPtie)
            self._u_prev = mean_p                          # ΔP over [t_k-1, t_k]: complete now
            if self.identifier is not None and self._u_hist:
                self._u_hist[-1] = mean_p.copy()
        # Parallel model, driven by the model input of the previous sample.
        if self._k > 0:
            self._x = A @ self._x + B @ self._u_prev
        y_model = C @ self._x
        d_hat = m.df - y_model                                        # d̂ = y − G u (Fig. 4.2)
        self._d_hat_log.append((t, d_hat))
        self._d_filtered = self._d_filtered + self._gain * (d_hat - self._d_filtered)   # F d̂
        df_seen = y_model + self._d_filtered
        seen = m._replace(df=df_seen, ace=area_control_error(m.dPtie, df_seen, self.bias))
        u = self.controller.step(t, seen)
        p = u if self.model_input == "control" else net_power(m.dPm, m.dPtie)
        if self.identifier is not None:
            self._u_hist.append(np.array(p, dtype=float))   # provisional until complete
            self._y_hist.append(m.df.copy())
            self._pending += 1
            if self._pending >= self._per_update and t + 1e-9 >= self.warmup:
                # with interval means the newest row's input is not complete yet and waits
                n_rows = len(self._u_hist) - lag
                self._reidentify(t, np.asarray(self._u_hist[:n_rows]),
                                 np.asarray(self._y_hist[:n_rows]))
                keep = self._history_kept()
                if self._fitted and len(self._u_hist) > keep:
                    del self._u_hist[:-keep], self._y_hist[:-keep]
        self._u_prev = np.array(p, dtype=float)
        self._k += 1
        return u

    def _history_kept(self) -> int:
        """Rows of identification data kept once the identifier is fitted: only the recent
        past is used after the first fit (replay, fit window)."""
        return max(self.replay_samples, self.fit_window) + 1 + self._lag_samples

    def linear_law(self) -> IMCLaw | None:
        """The compiled IMC loop (:class:`~lfc.control.imc_compiled.IMCLaw`) when the inner
        controller's law is a :class:`~lfc.sim.compiled.LinearLaw`, else None.

        Between re-identifications the law is the parallel model, the filter F and the inner
        linear law on Δf_seen = ŷ + F d̂ (4.29)-(4.31); the compiled loop returns to Python
        at each re-identification. None for a subclass that changes the law.
        """
        if type(self)._compute is not IMC._compute or type(self).applied is not IMC.applied:
            return None
        inner = self.controller
        if not isinstance(inner, LinearController) \
                or not isinstance(inner.linear_law(), LinearLaw):
            return None
        return IMCLaw(self)

    def _reidentify(self, t: float, u: np.ndarray, y: np.ndarray) -> None:
        """Re-identify at time ``t`` from the rows ``u`` (model inputs) and ``y`` (Δf) kept
        since the start or the last trim; the last ``self._pending`` rows are new.

        Rows pair y[k] with the u[k] applied after it, as the ARX regressor (4.37) expects.
        """
        lag = self._lag_samples
        regressors = np.hstack([u, np.ones((len(u), 1))]) if self.intercept else u
        ident = self.identifier
        start = time.perf_counter()
        reason = None
        redesign = None
        try:
            if not self._fitted:
                ident.fit(regressors, y)
                self._fitted = True
                frozen = False
            else:
                ident.update(regressors[-self._pending:], y[-self._pending:])
                frozen = bool(ident.frozen_)
                reason = ident.freeze_reason_
        except PoorExcitation as exc:
            # Data too poor to identify from (the identifier says so before estimating):
            # keep the current model and try again at the next update.
            frozen, reason = True, str(exc)
        self._pending = 0
        decision = "frozen" if frozen else "accepted"
        if not frozen:
            n = self.n_areas
            # Linearise at the nominal point, where the constant regressor (if any) is 1.
            u0 = np.r_[np.zeros(n), 1.0] if self.intercept else np.zeros(n)
            identified = ident.to_state_space(self.sample_time, y0=np.zeros(n), u0=u0)
            # the model without the constant input; built as a StateSpace only if deployed
            mats = (identified.A, identified.B[:, :n], identified.C, identified.D[:, :n])
            reason = self._rejection(*mats, identified.dt)
            if reason is None:
                new = control.ss(*mats, self.sample_time)
                if self.loop_check is not None:    # the IMC loop it would close
                    reason = self.loop_check(self.controller, new)
                    if reason is not None and not reason.startswith(UNSAFE_LOOP):
                        reason = f"{UNSAFE_LOOP}: {reason}"
            if reason is None:
                self._switch_model(new, u, y, lag)
                self.models_.append((float(t), new))
                if self.redesign is not None:
                    outcome = self.redesign(self.controller, new)
                    if outcome is True:
                        redesign = "deployed"
                        self.n_redesigns_ += 1
                    else:
                        redesign = "refused: " + (outcome if isinstance(outcome, str)
                                                  else "unsafe")
            else:
                frozen, decision = True, "unstable"
        self.reidentification_times_.append(time.perf_counter() - start)
        if self._fitted:
            self._record_fit(t, regressors, y)
        excitation = float(getattr(ident, "excitation_", np.inf)) if self._fitted else np.inf
        self.model_updates_.append(ModelUpdate(t, self._flat_params(), excitation, frozen,
                                               decision, reason, redesign))

    def adaptation_counts(self) -> dict:
        """How the re-identifications went: the counts the adaptation is judged by.

        Returns
        -------
        dict
            ``"updates"``, ``"accepted"``, ``"frozen"``, ``"unstable"`` (the model or
            the IMC loop it would close), ``"unsafe_loop"`` (of those, refused by the loop
            check), ``"redesign_deployed"``, ``"redesign_refused"`` (ints) and
            ``"frozen_reasons"``, ``"refused_reasons"`` (Counter of the reason's kind, the
            text before the first colon, e.g. "poor excitation", "unsafe").
        """
        ups = self.model_updates_
        refused = [u.redesign[len("refused: "):] for u in ups
                   if u.redesign is not None and u.redesign.startswith("refused")]
        return {
            "updates": len(ups),
            "accepted": sum(u.decision == "accepted" for u in ups),
            "frozen": sum(u.decision == "frozen" for u in ups),
            "unstable": sum(u.decision == "unstable" for u in ups),
            "unsafe_loop": sum(u.decision == "unstable"
                               and (u.reason or "").startswith(UNSAFE_LOOP) for u in ups),
            "redesign_deployed": sum(u.redesign == "deployed" for u in ups),
            "redesign_refused": len(refused),
            "frozen_reasons": Counter((u.reason or "unknown").split(":")[0] for u in ups
                                      if u.decision == "frozen"),
            "refused_reasons": Counter(r.split(":")[0] for r in refused),
        }

    #: Samples of the most recent data on which the model fit is reported.
    fit_window = 300

    def _record_fit(self, t, regressors, y) -> None:
        """One-step NRMSE fit [%] of the identifier's model on the recent data, per area."""
        w = slice(max(0, len(y) - self.fit_window), len(y))
        try:
            fit = self.identifier.fit_percent(regressors[w], y[w], mode="predict")
        except ValueError:   # constant output: the fit is undefined, record nothing
            return
        if np.all(np.isfinite(fit)):
            self.model_fit_.append((t, np.asarray(fit, dtype=float)))

    def _rejection(self, A, B, C, D, dt) -> str | None:
        """Why the identified model (A, B, C, D) at sample time ``dt`` cannot be the
        internal model, or None when it can."""
        try:
            if A.shape[0] != A.shape[1] or B.shape[0] != A.shape[0] \
                    or C.shape[1] != A.shape[0] or D.shape != (C.shape[0], B.shape[1]):
                raise ValueError(f"inconsistent matrices A {A.shape}, B {B.shape}, "
                                 f"C {C.shape}, D {D.shape}")
            self._check_model_size(B.shape[1], C.shape[0], dt)
        except ValueError as exc:
            return f"malformed: {exc}"
        if not all(np.all(np.isfinite(M)) for M in (A, B, C, D)):
            return "numerical failure: non-finite model"
        # An unstable internal model would make d̂ grow without bound (IMC needs a stable G).
        # A radius within 1e-9 of 1 is the marginal mode of the interconnected system
        # (Σ ΔPtie is conserved, eigenvalue 1 of the ZOH model), which no input excites.
        radius = float(np.max(np.abs(np.linalg.eigvals(A))))
        if radius > 1.0 + 1e-9:
            return f"unstable: spectral radius {radius:.6g} > 1"
        return None

    def applied(self, u: np.ndarray) -> None:
        """Forward the applied ΔPc to the inner controller (and to a ΔPc-driven model)."""
        self.controller.applied(u)
        if self.model_input == "control":
            self._u_prev = np.array(u, dtype=float)
            if self.identifier is not None and self._u_hist:
                self._u_hist[-1] = self._u_prev.copy()

    #: Samples replayed through a new model to initialise its state.
    replay_samples = 300

    def _switch_model(self, model, u, y, lag=0) -> None:
        # Re-run the new model over the recent inputs, from the state that matches the output
        # measured at the start of the replay, so its state is consistent with what it has
        # seen. Without lag the last row is the current sample, whose input has not been
        # applied yet; with lag (interval means) every row's input has been applied.
        start = max(0, len(u) - 1 - self.replay_samples)
        x = np.linalg.pinv(model.C) @ y[start]
        A, B = (np.ascontiguousarray(M, dtype=float) for M in (model.A, model.B))
        x = replay_state(A, B, x, np.ascontiguousarray(u[start:len(u) - 1 + lag]))
        if self.switching == "bumpless":
            # Both states are at the current sample: keep ŷ + d_F continuous.
            self._d_filtered = self._d_filtered + (self.model.C @ self._x - model.C @ x)
        self.model = model
        self._x = x

    def _flat_params(self) -> np.ndarray:
        return np.concatenate([np.ravel(self.model.A), np.ravel(self.model.B)])

    def extras(self) -> dict:
        """History for the trace: the disturbance estimate d̂ at every sample and, per
        re-identification, the model parameters, fit, excitation and frozen flag."""
        out = {}
        if self._d_hat_log:
            out["imc/disturbance_estimate"] = Series(
                [e[0] for e in self._d_hat_log], [e[1] for e in self._d_hat_log],
                [f"area{i + 1}" for i in range(self.n_areas)], "Hz")
        if not self.model_updates_:
            return out
        t = np.array([e[0] for e in self.model_updates_])
        sizes = {len(e[1]) for e in self.model_updates_}
        out["model/excitation"] = Series(t, [[min(e[2], 1e300)] for e in self.model_updates_],
                                         ["condition number"])
        out["model/frozen"] = Series(t, [[float(e[3])] for e in self.model_updates_], ["frozen"])
        # Cumulative counts of the decisions (adaptation_counts over time).
        kinds = ("accepted", "frozen", "unstable")
        counts = np.cumsum([[float(e.decision == k) for k in kinds]
                            + [float(e.redesign == "deployed"),
                               float(e.redesign is not None and e.redesign != "deployed")]
                            for e in self.model_updates_], axis=0)
        out["model/decisions"] = Series(t, counts, list(kinds) + ["redesign deployed",
                                                                  "redesign refused"])
        if self.model_fit_:
            out["model/fit"] = Series([f[0] for f in self.model_fit_],
                                      [f[1] for f in self.model_fit_],
                                      [f"area{i + 1}" for i in range(self.n_areas)], "%")
        if len(sizes) == 1:
            n = sizes.pop()
            if n <= 64:
                out["model/parameters"] = Series(
                    t, np.array([e[1] for e in self.model_updates_]),
                    [f"theta[{j}]" for j in range(n)])
        return out
