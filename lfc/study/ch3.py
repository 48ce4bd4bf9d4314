"""Chapter-3 analysis helpers: controllability, the Table 3.2-3.5 columns, 0.005 pu crossings.

Everything the chapter-3 notebook computes beyond plotting lives here, each function with
the exact definition it uses:

Controllability (Sec. 3.5, "the rank of each area's state matrix is 4 ... therefore fully
controllable")
    :func:`controllability_rank` is the Kalman rank of [B, AB, ..., A^(n-1)B] (computed on
    the orthonormalised Krylov sequence, which is numerically robust), and
    :func:`uncontrollable_modes` the PBH test: eigenvalues λ of A with
    rank [A − λI, B] < n. Note rank(A) says nothing about controllability.
Table 3.2/3.4 columns (:func:`peak_properties`, :func:`step_timing`, :func:`regulation_timing`)
    F_A = setpoint (50 Hz), F_B = first peak of the deviation, F_C = next same-sign peak
    (:func:`lfc.metrics.peaks`), POR = 1 + F_B/F_A (the worked example of Sec. 3.5a; eq.
    (3.31) prints F_B/F_A) and DR = F_C/F_B, eq. (3.32).
Table 3.3/3.5 columns (:func:`capability`)
    σ = sample standard deviation (ddof = 1) over the whole run; Cp = (USL − LSL)/(6σ)
    and the thesis's apparent Cp = 2/(6σ) (worked example "Cp = 2/(6(0.1775))").
0.005 pu crossings (Sec. 3.5c, :func:`threshold_crossings`)
    A crossing is a sample k with q[k] > threshold and q[k−1] <= threshold (q before the
    first sample is taken as 0), counted per area and per disturbance period.
"""

from __future__ import annotations

import numpy as np
from ..analysis import metrics
from ..analysis.controllability import controllability_rank, uncontrollable_modes

__all__ = [
    "peak_properties", "step_timing",
    "regulation_timing", "capability", "crossing_quantity", "threshold_crossings",
    "CROSSING_DEFINITIONS",
]

#: Readings of "the deviation of ΔPm crossed 0.005 pu" (Sec. 3.5c); see crossing_quantity.
CROSSING_DEFINITIONS = ("overshoot", "abs_deviation", "abs_level")


def peak_properties(t, y, reference=0.0, setpoint: float = 50.0) -> dict:
    """Columns F_A, F_B, F_C, POR, DR of Tables 3.2-3.5 for each area.

    F_B and F_C are the first peak and the next same-sign peak of e = y − reference
    (definition of :func:`lfc.metrics.peaks`), POR = 1 + F_B/F_A with F_A = ``setpoint``
    (Sec. 3.5a worked example; eq. (3.31) prints F_B/F_A) and DR = F_C/F_B (eq. 3.32).

    Parameters
    ----------
    t : array_like (n_steps,)
    y : array_like (n_steps, n_areas)
    reference : float or array_like (n_steps, n_areas)
        Value the deviation is taken from (0 for Δf; ΔPL for the ΔPm fluctuation).
    setpoint : float
        F_A [Hz], the nominal frequency.

    Returns
    -------
    dict of ndarray (n_areas,)
        ``F_A, F_B, F_C, t_B, t_C, POR, DR``.
    """
    y = np.asarray(y, dtype=float)
    if y.ndim != 2:
        raise ValueError(f"The 'y' parameter of peak_properties must be (n_steps, n_areas). "
                         f"Got shape {y.shape} instead.")
    e = y - np.broadcast_to(np.asarray(reference, dtype=float), y.shape)
    pk = metrics.peaks(t, e)
    fb = np.array([p.first for p in pk])
    fc = np.array([p.second for p in pk])
    return {
        "F_A": np.full(y.shape[1], float(setpoint)),
        "F_B": fb, "F_C": fc,
        "t_B": np.array([p.t_first for p in pk]), "t_C": np.array([p.t_second for p in pk]),
        "POR": np.asarray(metrics.peak_overshoot_ratio(fb, setpoint)),   # 1 + F_B/F_A
        "DR": np.asarray(metrics.decay_ratio(fb, fc)),                   # (3.32)
    }


def step_timing(t, y, final, band: float = 0.02) -> dict:
    """Tr, Tp, Ts of a step response y: 0 → ``final`` (MATLAB ``stepinfo`` definitions).

    Used for ΔPm, which under integral control goes from 0 to ΔPL. Definitions of
    :mod:`lfc.metrics`: Tr from 10 % to 90 % of the change, Tp the time of max |y − y0|,
    Ts the last time |y − final| exceeds ``band``·|final − y0|.

    Parameters
    ----------
    t : array_like (n_steps,)
    y : array_like (n_steps, n_areas)
    final : array_like (n_areas,)
        Final value of each column (ΔPL per area).

    Returns
    -------
    dict of ndarray (n_areas,): ``Tr, Tp, Ts``.
    """
    y = np.asarray(y, dtype=float)
    final = np.broadcast_to(np.asarray(final, dtype=float), (y.shape[1],))
    tr, tp, ts = [], [], []
    for j in range(y.shape[1]):
        tr.append(metrics.rise_time(t, y[:, j], final=final[j]))
        tp.append(metrics.peak_time(t, y[:, j]))
        ts.append(metrics.settling_time(t, y[:, j], final=final[j], band=band))
    return {"Tr": np.array(tr), "Tp": np.array(tp), "Ts": np.array(ts)}


def regulation_timing(t, y, band: float = 0.02) -> dict:
    """Tr, Tp, Ts of a regulation response that leaves 0 and returns to 0 (e.g. Δf).

    Tp is the time of the first peak (:func:`lfc.metrics.peaks`); Tr is the time from
    10 % to 90 % of that first peak on the way to it; Ts is the last time |y| exceeds
    ``band`` times the largest |y| (:func:`lfc.metrics.settling_time` with final 0).

    Returns
    -------
    dict of ndarray (n_areas,): ``Tr, Tp, Ts``.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    pk = metrics.peaks(t, y)
    tr, tp, ts = [], [], []
    for j, p in enumerate(pk):
        k_peak = int(np.searchsorted(t, p.t_first))
        seg = p.sign * y[: k_peak + 1, j]
        t_lo = t[np.flatnonzero(seg >= 0.1 * p.first)[0]]
        t_hi = t[np.flatnonzero(seg >= 0.9 * p.first)[0]]
        tr.append(float(t_hi - t_lo))
        tp.append(float(p.t_first - t[0]))
        ts.append(metrics.settling_time(t, y[:, j], final=0.0, band=band))
    return {"Tr": np.array(tr), "Tp": np.array(tp), "Ts": np.array(ts)}


def capability(y, usl: float = 0.5, lsl: float = -0.5, thesis_numerator: float = 2.0) -> dict:
    """σ and process capability of each column (Tables 3.3 and 3.5).

    Cp = (USL − LSL)/(6σ) (:func:`lfc.metrics.process_capability`), and the value the
    thesis prints, Cp_thesis = ``thesis_numerator``/(6σ) (worked example
    "Cp = 2/(6(0.1775)) = 1.8779", which is not (USL − LSL)/(6σ) for USL/LSL = ±0.5).

    Returns
    -------
    dict of ndarray (n_areas,): ``sigma, Cp, Cp_thesis``.
    """
    sigma = np.atleast_1d(metrics.standard_deviation(y))
    cp = np.atleast_1d(metrics.process_capability(y, usl, lsl))
    return {"sigma": sigma, "Cp": cp, "Cp_thesis": thesis_numerator / (6.0 * sigma)}


def crossing_quantity(dPm, dPL, definition: str = "overshoot") -> np.ndarray:
    """The quantity q compared with 0.005 pu in the Sec. 3.5c crossing claim.

    With e = ΔPm − ΔPL (the prime mover's deviation from the load it must meet under
    integral control) and Δ the load change of the area at the start of the current
    period (ΔPL now minus ΔPL just before the change):

    ``"overshoot"``
        q = sign(Δ)·e, with Δ the area's most recent load change (the excursion past the
        new load level, in the direction of the change: the part the controller is
        responsible for, not the gap the step itself opens); the sign is kept until the
        area's load changes again, so in later periods only excursions in that direction
        count. q = |e| before the area's first load change.
    ``"abs_deviation"``
        q = |e|; every load change larger than the threshold crosses at once.
    ``"abs_level"``
        q = |ΔPm|, the plotted signal itself against a ±0.005 pu line.

    Parameters
    ----------
    dPm, dPL : array_like (n_steps, n_areas)
    definition : {"overshoot", "abs_deviation", "abs_level"}

    Returns
    -------
    ndarray (n_steps, n_areas)
    """
    if definition not in CROSSING_DEFINITIONS:
        raise ValueError(f"The 'definition' parameter of crossing_quantity must be one of "
                         f"{list(CROSSING_DEFINITIONS)}. Got {definition!r} instead.")
    dPm = np.asarray(dPm, dtype=float)
    dPL = np.asarray(dPL, dtype=float)
    if dPm.shape != dPL.shape or dPm.ndim != 2:
        raise ValueError(f"The 'dPm' and 'dPL' parameters of crossing_quantity must have the "
                         f"same (n_steps, n_areas) shape. Got {dPm.shape} and {dPL.shape}.")
    if definition == "abs_level":
        return np.abs(dPm)
    e = dPm - dPL
    if definition == "abs_deviation":
        return np.abs(e)
    # sign of the most recent load change of each area, held until the next change
    prev = np.vstack([np.zeros((1, dPL.shape[1])), dPL[:-1]])
    change = np.where(np.abs(dPL - prev) > 0, np.sign(dPL - prev), np.nan)
    held = np.empty_like(change)
    last = np.zeros(dPL.shape[1])
    for k in range(len(change)):
        last = np.where(np.isnan(change[k]), last, change[k])
        held[k] = last
    return np.where(held != 0, held * e, np.abs(e))


def threshold_crossings(t, q, period: float, n_periods: int, threshold: float = 0.005,
                        t0: float = 0.0) -> np.ndarray:
    """Number of upward crossings of ``threshold`` by q, per period and area.

    A crossing is a sample k with q[k] > threshold and q[k−1] <= threshold (q[−1] = 0); it
    belongs to period p when t0 + p·period <= t[k] < t0 + (p + 1)·period.

    Parameters
    ----------
    t : array_like (n_steps,)
    q : array_like (n_steps, n_areas)
        E.g. from :func:`crossing_quantity`.
    period : float
        Disturbance period [s] (60 s for Table 3.6).
    n_periods : int
    threshold : float
        0.005 pu in Sec. 3.5c.

    Returns
    -------
    ndarray of int (n_periods, n_areas)
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[0] != len(t):
        raise ValueError(f"The 'q' parameter of threshold_crossings must be (len(t), n_areas)."
                         f" Got shape {q.shape} instead.")
    if not period > 0:
        raise ValueError(f"The 'period' parameter of threshold_crossings must be > 0. "
                         f"Got {period!r} instead.")
    above = q > threshold
    before = np.vstack([np.zeros((1, q.shape[1]), dtype=bool), above[:-1]])
    up = above & ~before
    index = np.floor((t - t0) / period + 1e-9).astype(int)
    out = np.zeros((int(n_periods), q.shape[1]), dtype=int)
    for p in range(int(n_periods)):
        out[p] = up[index == p].sum(axis=0)
    return out
