"""Response metrics, each with an exact written definition.

All functions take a time vector ``t`` (n_steps,) and a signal ``y`` (n_steps,) or
(n_steps, n_areas); for 2-D input they return one value per column. Definitions:

Deviation and peaks
    The deviation is e(t) = y(t) − reference. A *peak* is a local extremum of e (a sample
    where the discrete slope changes sign) whose magnitude is at least ``min_fraction`` of
    max |e|, to ignore numerical ripple. The **first peak** is the first such extremum; the
    **second peak** is the next extremum of the *same sign* as the first (one period later
    for an oscillation). For e(t) = exp(−ζω t) sin(ω_d t) this makes the decay ratio
    exp(−2πζ/√(1−ζ²)).
POR, eq. (3.31)
    The thesis's worked form POR = 1 + F_B / F_A, with F_A the setpoint (50 Hz) and F_B the
    magnitude of the first-peak deviation; :func:`peak_overshoot_ratio` implements it. It
    equals "1st peak / setpoint" of (3.31) on the absolute scale for a peak above the
    setpoint; for a frequency dip it is 1 + |F_B| / F_A, as the thesis's tables use it.
DR, eq. (3.32)
    DR = 2nd peak / 1st peak (magnitudes); 0 when there is no second peak.
Step-response timing (as MATLAB ``stepinfo``)
    With initial value y0 = y[0] and final value y_f (default y[-1]): rise time is the time
    from the first crossing of y0 + 10 % (y_f − y0) to the first crossing of 90 %; peak time
    is the time of max |y − y0|; settling time is the time of the first sample after the
    last one with |y − y_f| > ``band`` · |y_f − y0| (relative to t[0]; 0 when no sample is
    outside the band, inf when the last sample is); overshoot is
    100 · max(0, max over t of s·(y − y_f)) / |y_f − y0| with s = sign(y_f − y0).
Peak deviation
    max |y − reference|, the "overshoot" of a regulation response whose set point is 0.
σ and Cp (Table 3.3)
    σ is the sample standard deviation (ddof = 1 by default, as MATLAB ``std``);
    Cp = (USL − LSL) / (6 σ).
Integral indices (Table 4.5)
    IAE = ∫|e| dt, ISE = ∫e² dt, ITAE = ∫(t − t0)|e| dt, by the trapezoidal rule, with t0 the
    start of the signal unless given.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.integrate import trapezoid

from numbers import Integral, Real

from .._validation import Array, Interval, require, validate_parameters

__all__ = [
    "Peaks", "peaks", "peak_overshoot_ratio", "decay_ratio", "peak_deviation",
    "rise_time", "peak_time", "settling_time", "overshoot", "step_info",
    "standard_deviation", "process_capability", "iae", "ise", "itae",
]


_REAL = Interval(Real, None, None, closed="neither")

#: The constraints of every metric's arguments (one table for the module): signals are
#: finite real arrays (n_steps,) or (n_steps, n_areas) with one row per sample of ``t``;
#: min_fraction in [0, 1), low in [0, 1) < high in (0, 1], band in (0, 1), ddof >= 0,
#: reference, setpoint (non-zero), final, usl > lsl and t0 (<= t[0]) finite. A metric whose
#: value overflows the float range is refused rather than returned as inf or NaN (except the
#: documented inf of a settling time never reached).
_parameter_constraints = {
    "t": [Array((None,))],
    "y": [Array((None,)), Array((None, None))],
    "e": [Array((None,)), Array((None, None))],
    "reference": [_REAL],
    "min_fraction": [Interval(Real, 0, 1, closed="left")],
    "setpoint": [_REAL],
    "final": [_REAL, None],
    "low": [Interval(Real, 0, 1, closed="left")],
    "high": [Interval(Real, 0, 1, closed="right")],
    "band": [Interval(Real, 0, 1, closed="neither")],
    "ddof": [Interval(Integral, 0, None, closed="left")],
    "usl": [_REAL],
    "lsl": [_REAL],
    "t0": [_REAL, None],
}


def _check(owner, **params):
    return validate_parameters(_parameter_constraints, params, owner)


def _columns(y, owner="metrics", name="y"):
    y = _check(owner, **{name: y})[name]
    return (y[:, None], True) if y.ndim == 1 else (y, False)


def _signal(t, y, owner, name="y"):
    """Validated (t, columns, flat): finite, t 1-D with one sample per row of y."""
    t = _check(owner, t=t)["t"]
    cols, flat = _columns(y, owner, name)
    require(cols.shape[0] == len(t) and len(t) >= 1, name, owner,
            f"an array with one row per sample of t ({len(t)} samples)", cols)
    return t, cols, flat


def _representable(out, name, owner, allow_inf=False):
    """Refuse a result that overflowed (|signal| near the float limit), naming the input.

    ``allow_inf``: ``inf`` is a documented result (a settling time never reached).
    """
    values = np.asarray([[o.first, o.second] if isinstance(o, Peaks) else o
                         for o in (out if isinstance(out, list) else [out])], dtype=float)
    ok = ~np.isnan(values) if allow_inf else np.isfinite(values)
    require(bool(np.all(ok)), name, owner,
            "a signal whose metric is representable in floating point",
            "values so large that the metric overflows")
    return out


def _per_column(func, t, y, owner="metrics", allow_inf=False, **kwargs):
    t, cols, flat = _signal(t, y, owner)
    with np.errstate(over="ignore", invalid="ignore"):
        out = [func(t, cols[:, j], **kwargs) for j in range(cols.shape[1])]
    _representable(out, "y", owner, allow_inf)
    return out[0] if flat else out


@dataclass(frozen=True)
class Peaks:
    """First and second peak of a deviation (magnitudes) and their times [s].

    ``second`` is 0 and ``t_second`` is NaN-free (equal to ``t_first``) when there is no
    second same-sign peak; ``sign`` is the sign of the first peak's deviation.
    """

    first: float
    second: float
    t_first: float
    t_second: float
    sign: float

    @property
    def decay_ratio(self) -> float:
        """DR = second / first, eq. (3.32)."""
        return decay_ratio(self.first, self.second)


def _extrema(e: np.ndarray) -> np.ndarray:
    # Slope signs with plateaus carried forward, so a flat top counts once.
    d = np.sign(np.diff(e))
    nz = np.flatnonzero(d)
    if len(nz) < 2:
        return np.array([], dtype=int)
    ds = d[nz]
    change = np.flatnonzero(ds[1:] != ds[:-1])
    return nz[change + 1]  # index of the sample where the new slope starts


def _peaks_1d(t, y, reference=0.0, min_fraction=1e-3):
    e = y - reference
    scale = np.max(np.abs(e))
    if scale == 0:
        return Peaks(0.0, 0.0, float(t[0]), float(t[0]), 0.0)
    idx = [i for i in _extrema(e) if abs(e[i]) >= min_fraction * scale]
    if not idx:
        i = int(np.argmax(np.abs(e)))
        return Peaks(float(abs(e[i])), 0.0, float(t[i]), float(t[i]), float(np.sign(e[i])))
    first = idx[0]
    sign = np.sign(e[first])
    later = [i for i in idx[1:] if np.sign(e[i]) == sign]
    if not later:
        return Peaks(float(abs(e[first])), 0.0, float(t[first]), float(t[first]), float(sign))
    second = later[0]
    return Peaks(float(abs(e[first])), float(abs(e[second])), float(t[first]),
                 float(t[second]), float(sign))


def peaks(t, y, reference: float = 0.0, min_fraction: float = 1e-3):
    """First and second same-sign peaks of y − reference; see the module definitions.

    Returns a :class:`Peaks` (or a list of them, one per column).
    """
    v = _check("peaks", reference=reference, min_fraction=min_fraction)
    return _per_column(_peaks_1d, t, y, "peaks", **v)


def peak_overshoot_ratio(first_peak, setpoint):
    """POR = 1 + first_peak / setpoint, eq. (3.31) in the thesis's worked form."""
    setpoint = _check("peak_overshoot_ratio", setpoint=setpoint)["setpoint"]
    require(setpoint != 0, "setpoint", "peak_overshoot_ratio", "non-zero", setpoint)
    first_peak = validate_parameters({"first_peak": [Array(scalar=True)]},
                                     {"first_peak": first_peak},
                                     "peak_overshoot_ratio")["first_peak"]
    out = 1.0 + first_peak / setpoint
    return float(out) if out.ndim == 0 else out


def decay_ratio(first_peak, second_peak):
    """DR = second_peak / first_peak, eq. (3.32); 0 where the first peak is 0."""
    peaks_ = {"first_peak": [Array(scalar=True, element=Interval(Real, 0, None, closed="left"))],
              "second_peak": [Array(scalar=True, element=Interval(Real, 0, None, closed="left"))]}
    v = validate_parameters(peaks_, {"first_peak": first_peak, "second_peak": second_peak},
                            "decay_ratio")
    first, second = v["first_peak"], v["second_peak"]
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(first > 0, second / np.where(first > 0, first, 1.0), 0.0)
    return float(out) if out.ndim == 0 else out


def peak_deviation(t, y, reference: float = 0.0):
    """max |y − reference| per column."""
    reference = _check("peak_deviation", reference=reference)["reference"]
    return _per_column(lambda t, y: float(np.max(np.abs(y - reference))), t, y,
                       "peak_deviation")


def _crossing_time(t, y, level, rising):
    hit = np.flatnonzero(y >= level) if rising else np.flatnonzero(y <= level)
    if len(hit) == 0:
        return np.nan
    k = hit[0]
    if k == 0:
        return float(t[0])
    # Linear interpolation between the bracketing samples.
    y0, y1 = y[k - 1], y[k]
    return float(t[k - 1] + (level - y0) / (y1 - y0) * (t[k] - t[k - 1]))


def _final(y, final):
    return float(y[-1]) if final is None else float(final)


def _rise_1d(t, y, final=None, low=0.1, high=0.9):
    y0, yf = float(y[0]), _final(y, final)
    span = yf - y0
    if span == 0:
        return 0.0
    rising = span > 0
    t_low = _crossing_time(t, y, y0 + low * span, rising)
    t_high = _crossing_time(t, y, y0 + high * span, rising)
    require(not (np.isnan(t_low) or np.isnan(t_high)), "y", "rise_time",
            "a step response that reaches the rise-time levels", y)
    return t_high - t_low


def rise_time(t, y, final=None, low: float = 0.1, high: float = 0.9):
    """Time from ``low`` to ``high`` fraction of the change y0 → y_final (stepinfo)."""
    v = _check("rise_time", final=final, low=low, high=high)
    require(v["low"] < v["high"], "low", "rise_time", f"< high = {v['high']!r}", low)
    return _per_column(_rise_1d, t, y, "rise_time", **v)


def peak_time(t, y):
    """Time (from t[0]) of the largest |y − y[0]|."""
    return _per_column(lambda t, y: float(t[np.argmax(np.abs(y - y[0]))] - t[0]), t, y,
                       "peak_time")


def _settling_1d(t, y, final=None, band=0.02):
    y0, yf = float(y[0]), _final(y, final)
    tol = band * abs(yf - y0) if yf != y0 else band * max(np.max(np.abs(y - yf)), 0.0)
    outside = np.flatnonzero(np.abs(y - yf) > tol)
    if len(outside) == 0:
        return 0.0
    k = outside[-1]
    if k + 1 >= len(t):
        return float("inf")
    return float(t[k + 1] - t[0])


def settling_time(t, y, final=None, band: float = 0.02):
    """Time (from t[0]) after which |y − y_final| stays within ``band``·|y_final − y0|.

    When y_final = y0 (a regulation response returning to zero) the band is relative to
    the largest deviation instead. ``inf`` if the signal is still outside at the end.
    """
    v = _check("settling_time", final=final, band=band)
    return _per_column(_settling_1d, t, y, "settling_time", allow_inf=True, **v)


def _overshoot_1d(t, y, final=None):
    y0, yf = float(y[0]), _final(y, final)
    span = yf - y0
    if span == 0:
        return 0.0
    s = np.sign(span)
    return float(100.0 * max(0.0, np.max(s * (y - yf))) / abs(span))


def overshoot(t, y, final=None):
    """Percentage overshoot beyond the final value of a step response (stepinfo)."""
    v = _check("overshoot", final=final)
    return _per_column(_overshoot_1d, t, y, "overshoot", **v)


def step_info(t, y, final=None, band: float = 0.02):
    """All step-response timings at once: dict of rise_time, peak_time, settling_time,
    overshoot [%], peak (max |y − y0|)."""
    return {
        "rise_time": rise_time(t, y, final),
        "peak_time": peak_time(t, y),
        "settling_time": settling_time(t, y, final, band),
        "overshoot": overshoot(t, y, final),
        "peak": _per_column(lambda t, y: float(np.max(np.abs(y - y[0]))), t, y, "step_info"),
    }


def _std(y, ddof, owner):
    ddof = _check(owner, ddof=ddof)["ddof"]
    cols, flat = _columns(y, owner)
    require(cols.shape[0] > ddof, "y", owner,
            f"a signal of more than ddof = {ddof} samples", cols)
    with np.errstate(over="ignore", invalid="ignore"):
        out = np.std(cols, axis=0, ddof=ddof)
    _representable(list(out), "y", owner)
    return float(out[0]) if flat else out


def standard_deviation(y, ddof: int = 1):
    """Sample standard deviation per column (ddof = 1 as MATLAB ``std``)."""
    return _std(y, ddof, "standard_deviation")


def process_capability(y, usl: float, lsl: float, ddof: int = 1):
    """Process capability Cp = (USL − LSL) / (6 σ), Table 3.3."""
    v = _check("process_capability", usl=usl, lsl=lsl)
    usl, lsl = v["usl"], v["lsl"]
    require(usl > lsl, "usl", "process_capability", f"> lsl = {lsl!r}", usl)
    sigma = np.asarray(_std(y, ddof, "process_capability"))
    require(not np.any(sigma == 0), "y", "process_capability",
            "a signal that is not constant (σ = 0 makes Cp unbounded)", y)
    with np.errstate(over="ignore"):
        out = (usl - lsl) / (6.0 * sigma)
    _representable(list(np.atleast_1d(out)), "y", "process_capability")
    return float(out) if out.ndim == 0 else out


def _integral(kind):
    def func(t, e, t0=None):
        t, cols, flat = _signal(t, e, kind, "e")
        t0 = _check(kind, t0=t0)["t0"]
        start = t[0] if t0 is None else t0
        require(start <= t[0], "t0", kind, f"<= the first sample t[0] = {t[0]:g}", t0)
        with np.errstate(over="ignore", invalid="ignore"):
            if kind == "iae":
                f = np.abs(cols)
            elif kind == "ise":
                f = cols ** 2
            else:
                f = (t - start)[:, None] * np.abs(cols)
            out = trapezoid(f, t, axis=0)
        _representable(list(out), "e", kind)
        return float(out[0]) if flat else out
    return func


iae = _integral("iae")
iae.__doc__ = "IAE = ∫|e| dt (trapezoidal), per column (Table 4.5)."
ise = _integral("ise")
ise.__doc__ = "ISE = ∫e² dt (trapezoidal), per column (Table 4.5)."
itae = _integral("itae")
itae.__doc__ = "ITAE = ∫(t − t0)|e| dt (trapezoidal), per column; t0 = t[0] unless given."
