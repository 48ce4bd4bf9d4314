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

from .._validation import check_in_range, check_real

__all__ = [
    "Peaks", "peaks", "peak_overshoot_ratio", "decay_ratio", "peak_deviation",
    "rise_time", "peak_time", "settling_time", "overshoot", "step_info",
    "standard_deviation", "process_capability", "iae", "ise", "itae",
]


def _columns(y):
    y = np.asarray(y, dtype=float)
    if y.ndim == 1:
        return y[:, None], True
    if y.ndim == 2:
        return y, False
    raise ValueError(f"signal must be 1-D or 2-D (n_steps, n_areas); got shape {y.shape}")


def _per_column(func, t, y, **kwargs):
    t = np.asarray(t, dtype=float).reshape(-1)
    cols, flat = _columns(y)
    if cols.shape[0] != len(t):
        raise ValueError(f"t has {len(t)} samples but the signal has {cols.shape[0]}")
    if not np.all(np.isfinite(cols)):
        raise ValueError("signal contains NaN or inf")
    out = [func(t, cols[:, j], **kwargs) for j in range(cols.shape[1])]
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
    check_in_range(min_fraction, "min_fraction", 0.0, 1.0, "peaks", closed="left")
    check_real(reference, "reference", "peaks")
    return _per_column(_peaks_1d, t, y, reference=reference, min_fraction=min_fraction)


def peak_overshoot_ratio(first_peak, setpoint):
    """POR = 1 + first_peak / setpoint, eq. (3.31) in the thesis's worked form."""
    setpoint = float(setpoint)
    if setpoint == 0:
        raise ValueError("The 'setpoint' parameter of peak_overshoot_ratio must be non-zero.")
    return 1.0 + np.asarray(first_peak, dtype=float) / setpoint


def decay_ratio(first_peak, second_peak):
    """DR = second_peak / first_peak, eq. (3.32); 0 where the first peak is 0."""
    first = np.asarray(first_peak, dtype=float)
    second = np.asarray(second_peak, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.where(first > 0, second / np.where(first > 0, first, 1.0), 0.0)
    return float(out) if out.ndim == 0 else out


def peak_deviation(t, y, reference: float = 0.0):
    """max |y − reference| per column."""
    return _per_column(lambda t, y: float(np.max(np.abs(y - reference))), t, y)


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
    if np.isnan(t_low) or np.isnan(t_high):
        raise ValueError("signal never reaches the rise-time levels; is it a step response?")
    return t_high - t_low


def rise_time(t, y, final=None, low: float = 0.1, high: float = 0.9):
    """Time from ``low`` to ``high`` fraction of the change y0 → y_final (stepinfo)."""
    if not 0.0 <= low < high <= 1.0:
        raise ValueError(f"The 'low' and 'high' parameters of rise_time must satisfy "
                         f"0 <= low < high <= 1. Got {low!r}, {high!r} instead.")
    return _per_column(_rise_1d, t, y, final=final, low=low, high=high)


def peak_time(t, y):
    """Time (from t[0]) of the largest |y − y[0]|."""
    return _per_column(lambda t, y: float(t[np.argmax(np.abs(y - y[0]))] - t[0]), t, y)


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
    check_in_range(band, "band", 0.0, 1.0, "settling_time", closed="neither")
    return _per_column(_settling_1d, t, y, final=final, band=band)


def _overshoot_1d(t, y, final=None):
    y0, yf = float(y[0]), _final(y, final)
    span = yf - y0
    if span == 0:
        return 0.0
    s = np.sign(span)
    return float(100.0 * max(0.0, np.max(s * (y - yf))) / abs(span))


def overshoot(t, y, final=None):
    """Percentage overshoot beyond the final value of a step response (stepinfo)."""
    return _per_column(_overshoot_1d, t, y, final=final)


def step_info(t, y, final=None, band: float = 0.02):
    """All step-response timings at once: dict of rise_time, peak_time, settling_time,
    overshoot [%], peak (max |y − y0|)."""
    return {
        "rise_time": rise_time(t, y, final),
        "peak_time": peak_time(t, y),
        "settling_time": settling_time(t, y, final, band),
        "overshoot": overshoot(t, y, final),
        "peak": _per_column(lambda t, y: float(np.max(np.abs(y - y[0]))), t, y),
    }


def standard_deviation(y, ddof: int = 1):
    """Sample standard deviation per column (ddof = 1 as MATLAB ``std``)."""
    cols, flat = _columns(y)
    if not np.all(np.isfinite(cols)):
        raise ValueError("signal contains NaN or inf")
    if cols.shape[0] <= ddof:
        raise ValueError(f"need more than {ddof} samples for a standard deviation")
    out = np.std(cols, axis=0, ddof=ddof)
    return float(out[0]) if flat else out


def process_capability(y, usl: float, lsl: float, ddof: int = 1):
    """Process capability Cp = (USL − LSL) / (6 σ), Table 3.3."""
    if not usl > lsl:
        raise ValueError(f"USL must exceed LSL; got USL = {usl}, LSL = {lsl}")
    sigma = np.asarray(standard_deviation(y, ddof))
    if np.any(sigma == 0):
        raise ValueError("σ = 0: Cp is unbounded for a constant signal")
    out = (usl - lsl) / (6.0 * sigma)
    return float(out) if out.ndim == 0 else out


def _integral(kind):
    def func(t, e, t0=None):
        t = np.asarray(t, dtype=float).reshape(-1)
        cols, flat = _columns(e)
        if cols.shape[0] != len(t):
            raise ValueError(f"t has {len(t)} samples but the signal has {cols.shape[0]}")
        if not (np.all(np.isfinite(cols)) and np.all(np.isfinite(t))):
            raise ValueError("signal contains NaN or inf")
        start = t[0] if t0 is None else check_real(t0, "t0", kind)
        if start > t[0]:
            raise ValueError(f"The 't0' parameter of {kind} must not be after the first "
                             f"sample t[0] = {t[0]:g}. Got {start!r} instead.")
        if kind == "iae":
            f = np.abs(cols)
        elif kind == "ise":
            f = cols ** 2
        else:
            f = (t - start)[:, None] * np.abs(cols)
        out = trapezoid(f, t, axis=0)
        return float(out[0]) if flat else out
    return func


iae = _integral("iae")
iae.__doc__ = "IAE = ∫|e| dt (trapezoidal), per column (Table 4.5)."
ise = _integral("ise")
ise.__doc__ = "ISE = ∫e² dt (trapezoidal), per column (Table 4.5)."
itae = _integral("itae")
itae.__doc__ = "ITAE = ∫(t − t0)|e| dt (trapezoidal), per column; t0 = t[0] unless given."
