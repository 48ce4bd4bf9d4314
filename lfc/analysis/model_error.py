"""Error of an identified discrete model to the true plant's map, over a horizon.

An identified internal model is judged against something independent of the identifier: the
map of the true (possibly mismatched) plant, e.g. ΔPc -> Δf of the interconnected system or
ΔP -> Δf of each area's swing equation, discretised exactly at the same sample time. The
measure is the relative step-response error over a horizon,

    e = ||S_model − S_true||_F / ||S_true||_F,

where S[k, i, j] is the response of output i at sample k to a unit step on input j (all
input-output pairs, k = 1 .. horizon / Ts). It weighs the gains and the transients the
controller acts on, and it is 0 for the exact model.
"""

from __future__ import annotations

import control
import numpy as np

from ..sim.plant import interval_mean
from ..sim.trace import Series

__all__ = ["step_responses", "step_response_error", "model_error_series",
           "identification_data"]


def _check_discrete(model, name):
    if not isinstance(model, control.StateSpace) or not control.isdtime(model, strict=True):
        raise TypeError(f"The '{name}' parameter of step_response_error must be a discrete "
                        f"control.StateSpace. Got {type(model).__name__} instead.")


def step_responses(model: control.StateSpace, n_steps: int, n_inputs: int | None = None):
    """Step responses of a discrete model, S[k, i, j] = y_i[k] after a unit step on u_j.

    Parameters
    ----------
    model : control.StateSpace (discrete)
    n_steps : int
        Samples k = 1 .. n_steps (k = 0 is the direct feedthrough D).
    n_inputs : int or None
        Use only the first ``n_inputs`` inputs (e.g. ΔPc without the load columns).

    Returns
    -------
    ndarray (n_steps, n_outputs, n_inputs)
    """
    A, B, C, D = (np.asarray(m, dtype=float) for m in (model.A, model.B, model.C, model.D))
    m = B.shape[1] if n_inputs is None else int(n_inputs)
    B, D = B[:, :m], D[:, :m]
    X = np.zeros((A.shape[0], m))
    out = np.empty((n_steps, C.shape[0], m))
    for k in range(n_steps):
        X = A @ X + B            # x[k+1] = A x[k] + B·1
        out[k] = C @ X + D
    return out


def step_response_error(model: control.StateSpace, reference: control.StateSpace,
                        horizon: float = 15.0) -> float:
    """Relative step-response error of ``model`` to ``reference`` over ``horizon`` seconds.

    Parameters
    ----------
    model : control.StateSpace (discrete)
        The identified model; inputs beyond the reference's (e.g. load columns) are ignored.
    reference : control.StateSpace (discrete)
        The true plant's map at the same sample time.
    horizon : float > 0, default 15
        Seconds of step response compared (150 samples at 0.1 s): several periods of the
        inter-area modes and the primary-control settling.

    Returns
    -------
    float
        ||S_model − S_true||_F / ||S_true||_F (0 for the exact model).
    """
    _check_discrete(model, "model")
    _check_discrete(reference, "reference")
    if abs(model.dt - reference.dt) > 1e-12:
        raise ValueError("The 'model' parameter of step_response_error must have the sample "
                         f"time of the reference, {reference.dt:g} s. Got {model.dt:g} s.")
    if model.noutputs != reference.noutputs or model.ninputs < reference.ninputs:
        raise ValueError("The 'model' parameter of step_response_error must map at least the "
                         f"reference's {reference.ninputs} inputs to its {reference.noutputs} "
                         f"outputs. Got {model.ninputs} -> {model.noutputs}.")
    if not (isinstance(horizon, (int, float)) and np.isfinite(horizon) and horizon > 0):
        raise ValueError("The 'horizon' parameter of step_response_error must be a positive "
                         f"number of seconds. Got {horizon!r} instead.")
    n = max(int(round(horizon / reference.dt)), 1)
    s_true = step_responses(reference, n)
    s_model = step_responses(model, n, reference.ninputs)
    norm = np.linalg.norm(s_true)
    if norm == 0.0:
        raise ValueError("The 'reference' parameter of step_response_error has a zero step "
                         "response; the relative error is undefined.")
    err = np.linalg.norm(s_model - s_true) / norm
    if not np.isfinite(err):
        raise FloatingPointError("step_response_error: the model's step response overflows "
                                 f"within {horizon:g} s (unstable model).")
    return float(err)


def model_error_series(models, reference: control.StateSpace, horizon: float = 15.0) -> Series:
    """The error of a sequence of models to the true plant over time, as a trace Series.

    Parameters
    ----------
    models : iterable of (t, control.StateSpace)
        E.g. ``IMC.models_``: each model from the time it was deployed.
    reference : control.StateSpace
        The true plant's map.
    horizon : float
        As :func:`step_response_error`.

    Returns
    -------
    lfc.sim.Series
        ``t`` the deployment times, one channel "relative step-response error" (unit 1).
    """
    t, err = [], []
    for time_, model in models:
        t.append(float(time_))
        err.append([step_response_error(model, reference, horizon)])
    return Series(t, err, ["relative step-response error"], "1")


def identification_data(trace, sample_time: float, *, model_input: str = "net_power",
                        measurement: str = "interval_mean", intercept: bool = True):
    """The identification data of a run at the controller's sample time, as an IMC sees them.

    Inputs: the net power ΔP = ΔPm − ΔPtie of each area's swing equation (eq. 4.32) or the
    control ΔPc; outputs: Δf sampled at the controller instants. With
    ``measurement="interval_mean"`` row k's input is the mean of ΔP over
    [t_k, t_k+1] (:func:`lfc.sim.interval_mean`; the last sample, whose interval is not in
    the trace, is dropped), with ``"sample"`` its value at t_k (every sample). ΔPc is held
    over each sample, so its sample is exact.

    Parameters
    ----------
    trace : lfc.sim.Trace
    sample_time : float
        Controller sample time [s], a multiple of the plant step.
    model_input : {"net_power", "control"}
    measurement : {"interval_mean", "sample"}
    intercept : bool
        Append a constant input column.

    Returns
    -------
    u : ndarray (n_samples, n_areas [+ 1])
    y : ndarray (n_samples, n_areas)
    """
    dt = float(trace.metadata.get("dt", trace.t[1] - trace.t[0]))
    ratio = sample_time / dt
    if not sample_time > 0 or abs(ratio - round(ratio)) > 1e-9:
        raise ValueError("The 'sample_time' parameter of identification_data must be a positive "
                         f"multiple of the plant step {dt:g} s. Got {sample_time!r} instead.")
    if model_input not in ("net_power", "control"):
        raise ValueError("The 'model_input' parameter of identification_data must be "
                         f"'net_power' or 'control'. Got {model_input!r} instead.")
    if measurement not in ("interval_mean", "sample"):
        raise ValueError("The 'measurement' parameter of identification_data must be "
                         f"'interval_mean' or 'sample'. Got {measurement!r} instead.")
    k = int(round(ratio))
    signal = trace.u if model_input == "control" else trace.dPm - trace.dPtie
    if measurement == "sample" or model_input == "control":
        u, y = signal[::k].copy(), trace.df[::k].copy()
    else:
        n = (len(trace.t) - 1) // k                     # complete intervals only
        idx = np.arange(n)[:, None] * k + np.arange(k + 1)
        u = interval_mean(signal[idx].transpose(1, 0, 2))
        y = trace.df[:n * k:k].copy()
    if intercept:
        u = np.hstack([u, np.ones((len(u), 1))])
    return u, y
