"""Chapter-2 background models of a synchronous generator (and the Sec. 3.4 swing example).

Four small, independent pieces of the thesis' Chapter 2, each a function of named physical
parameters:

* the single-area generator-load frequency model, eqs. (2.11)-(2.14), with its analytic
  steady state;
* the linearised swing equation of a machine on an infinite bus, eqs. (3.26)-(3.30);
* the small-signal rotor model with synchronising and damping torque, eqs. (2.15)-(2.21);
* the P-Q operating chart of a round-rotor machine behind a reactance, eqs. (2.22)-(2.34),
  with a typical capability chart (Fig. 2.2) and the static stability limit (Fig. 2.4).

Where the printed thesis disagrees with its own derivation, the code follows the
derivation; the differences are listed in ``/work/notes/errata_ch2.md`` and repeated in
the docstrings below.

Units: per unit on the machine (or area) base, time in seconds, angles in radians,
frequency deviation ``Δf`` in Hz for the generator-load model (as Table 3.1's units imply).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from numbers import Integral, Real
from pathlib import Path
from typing import NamedTuple

import control
import numpy as np

from .._validation import (Interval, InvalidParameterError, read_toml, validate_file,
                           validate_parameters, validate_params)
from .system import PARAMETER_RANGES, _area_block

__all__ = [
    "generator_load_model",
    "steady_state_frequency_deviation",
    "swing_natural_frequency",
    "swing_roots",
    "linearised_swing_model",
    "excitation_small_signal_model",
    "synchronising_coefficient",
    "PQCircle",
    "pq_circle",
    "static_stability_limit",
    "OperatingPoint",
    "operating_point",
    "CapabilityChart",
    "pq_capability_points",
    "SynchronousMachine",
    "load_machine",
]


# --------------------------------------------------------------------------- validation
#
# Ranges on the principle of lfc.model.system.PARAMETER_RANGES: a per-unit quantity more
# than four decades from 1 pu, an inertia outside [1e-4, 1e4] s or a frequency outside
# [1, 1e4] Hz is a unit or typing error, refused with one line naming the parameter.

_REAL = Interval(Real, None, None, closed="neither")              # any finite real
_PU = Interval(Real, 1e-4, 1e4, closed="both")                    # voltages, reactances [pu]
_PU_OR_ZERO = Interval(Real, 0, 1e4, closed="both")
_INERTIA = Interval(Real, 1e-4, 1e4, closed="both")               # H, M = 2H [s]
_FREQUENCY = Interval(Real, 1, 1e4, closed="both")                # f0 [Hz]
_SPEED = Interval(Real, 2 * math.pi, 2 * math.pi * 1e4, closed="both")   # ω0 [rad/s]
_POWER_FACTOR = Interval(Real, 0, 1, closed="right")


# ------------------------------------------------------------- generator-load model (2.3.1)


@validate_params({f: [PARAMETER_RANGES[f]] for f in (
    "inertia_2h", "damping", "droop", "governor_time_constant", "turbine_time_constant")})
def generator_load_model(
    inertia_2h: float,
    damping: float,
    droop: float,
    governor_time_constant: float,
    turbine_time_constant: float,
) -> control.StateSpace:
    """Single-area generator-load frequency model, eqs. (2.11)-(2.13).

    States ``x = [ΔPg, ΔPm, Δf]``, inputs ``u = [ΔPL, ΔPc]``, output ``y = Δf``::

        s ΔPg = (1/Tg) ΔPc - (1/(R Tg)) Δf - (1/Tg) ΔPg      (2.13, the governor)
        s ΔPm = (1/Tt) ΔPg - (1/Tt) ΔPm                      (2.12, the turbine)
        s Δf  = (1/2H) ΔPm - (1/2H) ΔPL - (D/2H) Δf          (2.11, generator-load)

    The A matrix equals the printed (2.14). The B matrix does *not*: the printed (2.14)
    puts ``-1/2H`` in the ΔPg row and ``-1/Tg`` in the ΔPm row, whereas (2.11)-(2.13) put
    ``-1/2H`` (from ΔPL) in the Δf row and ``+1/Tg`` (from ΔPc) in the ΔPg row. This function
    implements the equations; (3.14)-(3.17) of the multi-area model agree with it. The
    thesis also labels (2.12) "governor" and (2.13) "turbine"; it is the other way round.

    Parameters
    ----------
    inertia_2h : float
        2H, the inertia coefficient multiplying ``s Δf`` in (2.11) [pu s] (Table 3.1 column
        "2H"), in [1e-4, 1e4].
    damping : float
        Load damping D [pu/Hz], in [0, 1e4].
    droop : float
        Speed droop R [Hz/pu], in [1e-4, 1e4].
    governor_time_constant : float
        Tg [s], in [1e-4, 1e4].
    turbine_time_constant : float
        Tt [s], in [1e-4, 1e4].

    The ranges are those of :class:`lfc.model.system.Area`, and the matrices come from the
    same area block as the multi-area model (:func:`lfc.model.system._area_block`).

    Returns
    -------
    control.StateSpace
        Continuous-time system with 3 states, inputs ``["dPL", "dPc"]`` and output
        ``["df"]``; ``D = 0``.
    """
    A, b_control, b_load = _area_block(float(inertia_2h), float(damping), float(droop),
                                       float(governor_time_constant),
                                       float(turbine_time_constant))    # (2.11)-(2.13)
    # ΔPL enters the swing row (2.11) and ΔPc the governor (2.13); the printed (2.14) has
    # them in rows 1 and 2.
    B = np.column_stack([b_load, b_control])
    C = np.array([[0.0, 0.0, 1.0]])
    D = np.zeros((1, 2))
    return control.ss(
        A,
        B,
        C,
        D,
        states=["dPg", "dPm", "df"],
        inputs=["dPL", "dPc"],
        outputs=["df"],
        name="generator_load",
    )


@validate_params({"load_step": [_REAL], "damping": [PARAMETER_RANGES["damping"]],
                  "droop": [PARAMETER_RANGES["droop"]]})
def steady_state_frequency_deviation(load_step: float, damping: float, droop: float) -> float:
    """Steady-state frequency deviation of the single-area model after a load step.

    Setting ``s = 0`` in (2.11)-(2.13) with ``ΔPc = 0`` gives ``ΔPg = ΔPm = -Δf/R`` and::

        Δf_ss = -ΔPL / (D + 1/R)

    the one-area case of (3.22) (``β = D + 1/R``, the frequency bias of Table 3.1).

    Parameters
    ----------
    load_step : float
        Step in the non-frequency-sensitive load ΔPL [pu]; any sign.
    damping : float
        Load damping D [pu/Hz], in [0, 1e4].
    droop : float
        Speed droop R [Hz/pu], in [1e-4, 1e4].

    Returns
    -------
    float
        Δf_ss [Hz].
    """
    dpl, d, r = float(load_step), float(damping), float(droop)
    return -dpl / (d + 1.0 / r)  # s = 0 in (2.11)-(2.13)


# ---------------------------------------------------------- swing equation (3.26)-(3.30)


@validate_params({"inertia_h": [_INERTIA], "synchronising_power": [_REAL],
                  "f0": [_FREQUENCY]})
def swing_natural_frequency(
    inertia_h: float, synchronising_power: float, f0: float = 50.0
) -> float:
    """Undamped natural frequency of a machine on an infinite bus, eq. (3.30).

    ``ω_n = sqrt(π f0 P_s / H)``, the imaginary part of the roots (3.29) of the linearised
    swing equation (3.28) when ``P_s > 0``.

    Parameters
    ----------
    inertia_h : float
        Inertia constant H [s] (MJ/MVA), in [1e-4, 1e4].
    synchronising_power : float
        Synchronising power coefficient ``P_s = P_max cos δ0`` [pu/rad]; must be > 0.
    f0 : float, default 50.0
        Nominal frequency [Hz], in [1, 1e4].

    Returns
    -------
    float
        ω_n [rad/s].

    Raises
    ------
    ValueError
        If ``synchronising_power <= 0``: then (3.29) has a root in the closed right
        half-plane, the machine is unstable and no oscillation frequency exists.
    """
    h, ps, f = float(inertia_h), float(synchronising_power), float(f0)
    if ps <= 0.0:
        raise InvalidParameterError(
            "The 'synchronising_power' parameter of swing_natural_frequency must be > 0. "
            f"Got {ps!r} instead: with P_s <= 0 eq. (3.29) has a root in the closed right "
            "half-plane, so the system is unstable and has no natural frequency."
        )
    return math.sqrt(math.pi * f * ps / h)  # (3.30)


@validate_params({"inertia_h": [_INERTIA], "synchronising_power": [_REAL],
                  "f0": [_FREQUENCY]})
def swing_roots(inertia_h: float, synchronising_power: float, f0: float = 50.0) -> np.ndarray:
    """Roots of the linearised swing equation, eq. (3.29): ``s² = -π f0 P_s / H``.

    Parameters
    ----------
    inertia_h : float
        Inertia constant H [s], in [1e-4, 1e4].
    synchronising_power : float
        Synchronising power coefficient P_s [pu/rad]; any sign (P_s < 0 gives one root in
        the right half-plane).
    f0 : float, default 50.0
        Nominal frequency [Hz], in [1, 1e4].

    Returns
    -------
    ndarray of complex, shape (2,)
        ``[+sqrt(-π f0 P_s / H), -sqrt(-π f0 P_s / H)]`` [1/s]: ``±j ω_n`` for P_s > 0,
        ``±σ`` (real) for P_s < 0.
    """
    h, ps, f = float(inertia_h), float(synchronising_power), float(f0)
    root = np.sqrt(complex(-math.pi * f * ps / h))  # (3.29)
    return np.array([root, -root])


@validate_params({"inertia_h": [_INERTIA], "synchronising_power": [_REAL],
                  "f0": [_FREQUENCY]})
def linearised_swing_model(
    inertia_h: float, synchronising_power: float, f0: float = 50.0
) -> control.StateSpace:
    """State-space form of the linearised swing equation, eq. (3.28).

    ``(H / π f0) d²Δδ/dt² + P_s Δδ = ΔPm``. The thesis writes (3.28) with a zero right-hand
    side (free response); the mechanical-power step ΔPm that Sec. 3.4 discusses is kept here
    as the input so that the response to a power change can be simulated. With ``ΔPm = 0``
    this is exactly (3.28).

    States ``x = [Δδ, dΔδ/dt]`` [rad, rad/s], input ``ΔPm`` [pu], output ``Δδ`` [rad]::

        A = [[0, 1], [-π f0 P_s / H, 0]],   B = [[0], [π f0 / H]],   C = [[1, 0]]

    Its eigenvalues are the roots (3.29).

    Parameters
    ----------
    inertia_h : float
        Inertia constant H [s], in [1e-4, 1e4].
    synchronising_power : float
        P_s [pu/rad]; any sign.
    f0 : float, default 50.0
        Nominal frequency [Hz], in [1, 1e4].

    Returns
    -------
    control.StateSpace
    """
    h, ps, f = float(inertia_h), float(synchronising_power), float(f0)
    gain = math.pi * f / h  # inverse of the H/(π f0) in (3.28)
    A = np.array([[0.0, 1.0], [-gain * ps, 0.0]])  # (3.28)
    B = np.array([[0.0], [gain]])
    C = np.array([[1.0, 0.0]])
    return control.ss(
        A,
        B,
        C,
        np.zeros((1, 1)),
        states=["ddelta", "ddelta_dot"],
        inputs=["dPm"],
        outputs=["ddelta"],
        name="linearised_swing",
    )


# ------------------------------------------------- small-signal rotor model (2.15)-(2.21)


@validate_params({"E_internal": [_PU], "E_s": [_PU], "X_T": [_PU], "delta0": [_REAL]})
def synchronising_coefficient(
    E_internal: float, E_s: float, X_T: float, delta0: float
) -> float:
    """Synchronising torque coefficient K1 of eq. (2.16).

    ``K1 = dTe/dδ at δ0 = (E' E_s / X_T) cos δ0``, the slope of the power-angle curve
    (2.15). It is the same quantity as the ``P_s`` of Sec. 3.4.

    Parameters
    ----------
    E_internal : float
        Internal (transient) EMF E' [pu], in [1e-4, 1e4].
    E_s : float
        Infinite-bus voltage [pu], in [1e-4, 1e4].
    X_T : float
        Total reactance between the two EMFs [pu], in [1e-4, 1e4].
    delta0 : float
        Operating load angle δ0 [rad].

    Returns
    -------
    float
        K1 [pu torque/rad].
    """
    e, es, xt, d0 = float(E_internal), float(E_s), float(X_T), float(delta0)
    return e * es / xt * math.cos(d0)  # (2.16)


@validate_params({"K1": [_REAL], "KD": [_REAL], "M": [_INERTIA], "omega0": [_SPEED]})
def excitation_small_signal_model(
    K1: float, KD: float, M: float, omega0: float = 377.0
) -> control.StateSpace:
    """Small-signal rotor model with synchronising and damping torque, eqs. (2.17)-(2.21).

    States ``x = [Δδ, Δω]`` [rad, pu], input ``ΔTm`` [pu], output ``y = Δδ``::

        s Δδ = ω0 Δω                                   (2.19)
        s Δω = (ΔTm - K1 Δδ - KD Δω) / M               (2.18) with (2.17)

    which is (2.20)-(2.21). (The thesis calls it the "simplified excitation model"; it has
    no field or AVR dynamics: excitation enters only through E' in K1.)

    Parameters
    ----------
    K1 : float
        Synchronising torque coefficient [pu/rad], eq. (2.16); any sign (K1 < 0 is
        unstable).
    KD : float
        Damping torque coefficient [pu torque / pu speed], eq. (2.17); any sign.
    M : float
        Inertia coefficient M = 2H [s], in [1e-4, 1e4].
    omega0 : float, default 377.0
        Base rotor electrical speed [rad/s], in [2π, 2π·1e4]. The thesis' 377 rad/s is 2π·60, a 60 Hz
        base, although the rest of the thesis uses f0 = 50 Hz (314.16 rad/s).

    Returns
    -------
    control.StateSpace
    """
    k1, kd, m, w0 = float(K1), float(KD), float(M), float(omega0)
    A = np.array([[0.0, w0], [-k1 / m, -kd / m]])  # (2.20)
    B = np.array([[0.0], [1.0 / m]])  # (2.20)
    C = np.array([[1.0, 0.0]])  # (2.21)
    return control.ss(
        A,
        B,
        C,
        np.zeros((1, 1)),
        states=["ddelta", "domega"],
        inputs=["dTm"],
        outputs=["ddelta"],
        name="rotor_small_signal",
    )


# --------------------------------------------------------------- P-Q chart (2.22)-(2.34)


class PQCircle(NamedTuple):
    """A circle in the (P, Q) plane: centre ``(p0, q0)`` and ``radius`` [pu]."""

    p0: float
    q0: float
    radius: float


_REACTANCES = {"Vt": [_PU], "Xs": [_PU], "Xe": [_PU]}


@validate_params({**_REACTANCES,
                  "delta": [Interval(Real, 0, math.pi, closed="neither")]})   # sin δ > 0
def pq_circle(Vt: float, Xs: float, Xe: float, delta: float) -> PQCircle:
    """Locus of terminal (P, Q) at constant load angle δ, eqs. (2.30)-(2.33).

    For a machine behind ``Xs`` connected through ``Xe`` to an infinite bus (Fig. 2.3), at
    fixed terminal voltage ``Vt`` and fixed angle δ between E and the bus voltage, the
    terminal output (2.22)-(2.23) traces, as the terminal angle θ varies::

        [P - P0]² + [Q - Q0]² = R0²                                         (2.30)
        P0 = -Vt² Xt / (2 Xs Xe tan δ)                                      (2.31)
        Q0 = (Vt²/2)(1/Xe - 1/Xs) = Vt² (Xs - Xe) / (2 Xs Xe)               (2.32)
        R0 = (Vt² / (2 sin δ))(1/Xs + 1/Xe) = Vt² Xt / (2 Xs Xe sin δ)      (2.33)

    with ``Xt = Xs + Xe``. (2.30)-(2.33) are correct; the printed (2.28) is not: its right
    side has ``tan δ`` where ``sin δ`` belongs (see errata).

    Parameters
    ----------
    Vt : float
        Terminal voltage magnitude [pu], in [1e-4, 1e4].
    Xs : float
        Machine (synchronous) reactance [pu], in [1e-4, 1e4].
    Xe : float
        External reactance to the infinite bus [pu], in [1e-4, 1e4].
    delta : float
        Load angle δ [rad], in (0, π).

    Returns
    -------
    PQCircle
        ``(p0, q0, radius)`` [pu].
    """
    vt, xs, xe, d = float(Vt), float(Xs), float(Xe), float(delta)
    xt = xs + xe
    p0 = -(vt**2) * xt / (2.0 * xs * xe * math.tan(d))  # (2.31)
    q0 = vt**2 / 2.0 * (1.0 / xe - 1.0 / xs)  # (2.32)
    r0 = vt**2 / (2.0 * math.sin(d)) * (1.0 / xs + 1.0 / xe)  # (2.33)
    return PQCircle(p0, q0, r0)


@validate_params(_REACTANCES)
def static_stability_limit(Vt: float, Xs: float, Xe: float) -> PQCircle:
    """Theoretical steady-state stability limit circle, eq. (2.34).

    The δ = 90° member of the family (2.30)-(2.33)::

        P² + [Q - (Vt²/2)(1/Xe - 1/Xs)]² = [(Vt²/2)(1/Xs + 1/Xe)]²          (2.34)

    Operating points inside the circle (with P > 0) have δ < 90°. The circle passes through
    ``(0, -Vt²/Xs)`` and ``(0, Vt²/Xe)``.

    Parameters
    ----------
    Vt : float
        Terminal voltage magnitude [pu], in [1e-4, 1e4].
    Xs : float
        Machine (synchronous) reactance [pu], in [1e-4, 1e4].
    Xe : float
        External reactance [pu], in [1e-4, 1e4].

    Returns
    -------
    PQCircle
        ``(0.0, q0, radius)`` [pu].
    """
    vt, xs, xe = float(Vt), float(Xs), float(Xe)
    q0 = vt**2 / 2.0 * (1.0 / xe - 1.0 / xs)  # (2.34), centre
    radius = vt**2 / 2.0 * (1.0 / xs + 1.0 / xe)  # (2.34), radius
    return PQCircle(0.0, q0, radius)


class OperatingPoint(NamedTuple):
    """Phasor solution of Fig. 2.3 for a given terminal output (angles relative to the bus).

    Attributes
    ----------
    E : float
        Internal EMF magnitude [pu].
    V : float
        Infinite-bus voltage magnitude [pu].
    delta : float
        Angle of E relative to the bus voltage [rad] (the δ of (2.24)).
    theta : float
        Angle of Vt relative to the bus voltage [rad] (the θ of (2.22)-(2.25)).
    current : float
        Armature current magnitude [pu].
    """

    E: float
    V: float
    delta: float
    theta: float
    current: float


@validate_params({"P": [_REAL], "Q": [_REAL], **_REACTANCES})
def operating_point(P: float, Q: float, Vt: float, Xs: float, Xe: float) -> OperatingPoint:
    """Solve the circuit of Fig. 2.3 for a terminal output (P, Q) at voltage Vt.

    With the terminal phasor as temporary reference, ``I = (P - jQ)/Vt``,
    ``E = Vt + j Xs I`` and ``V = Vt - j Xe I``; the angles are then referred to V. The
    result satisfies (2.22)-(2.25).

    Parameters
    ----------
    P : float
        Active power delivered at the terminal [pu].
    Q : float
        Reactive power delivered at the terminal [pu] (> 0 over-excited).
    Vt : float
        Terminal voltage magnitude [pu], in [1e-4, 1e4].
    Xs : float
        Machine reactance [pu], in [1e-4, 1e4].
    Xe : float
        External reactance [pu], in [1e-4, 1e4].

    Returns
    -------
    OperatingPoint
    """
    p, q, vt, xs, xe = float(P), float(Q), float(Vt), float(Xs), float(Xe)
    current = complex(p, -q) / vt  # I = conj(S / Vt) with Vt on the real axis
    e = vt + 1j * xs * current
    v = vt - 1j * xe * current
    if abs(v) == 0.0:
        raise InvalidParameterError(
            f"The 'Q' parameter of operating_point drives the infinite-bus voltage to zero "
            f"(Q = Vt²/Xe). Got {q!r} instead."
        )
    ref = np.angle(v)
    return OperatingPoint(
        E=float(abs(e)),
        V=float(abs(v)),
        delta=float(np.angle(e) - ref),
        theta=float(-ref),
        current=float(abs(current)),
    )


@dataclass(frozen=True)
class CapabilityChart:
    """Curves of a typical capability (P-Q operating) chart, Fig. 2.2, and its limits.

    Every curve is an ndarray of shape (n, 2) with columns ``(Q, P)`` [pu]: Q on the
    horizontal axis, P on the vertical, as the chart is drawn. Only the ``P >= 0`` halves
    are returned.

    Attributes
    ----------
    armature : ndarray (n, 2)
        Armature-current limit ``P² + Q² = (Vt I_rated)²``.
    field : ndarray (n, 2)
        Field-current limit ``P² + (Q + Vt²/Xs)² = (E_max Vt / Xs)²``.
    prime_mover : ndarray (2, 2)
        Prime-mover limit ``P = P_max``.
    stability : ndarray (n, 2)
        Theoretical static stability limit (2.34), from ``(0, -Vt²/Xs)`` up.
    practical_stability : ndarray (n, 2)
        Practical (under-excitation) limit: ``stability_margin`` below the theoretical
        limit at the same excitation.
    boundary : ndarray (n, 2)
        Closed outline of the permitted region (all limits together).
    rated_point : ndarray (2,)
        ``(Q_rated, P_rated)``.
    e_max : float
        EMF at the rated point [pu], which sets the field limit.
    p_max : float
        Prime-mover limit [pu].
    """

    armature: np.ndarray
    field: np.ndarray
    prime_mover: np.ndarray
    stability: np.ndarray
    practical_stability: np.ndarray
    boundary: np.ndarray
    rated_point: np.ndarray
    e_max: float
    p_max: float


def _circle_p(q, q_centre, radius):
    """Upper half (P >= 0) of a circle centred on the Q axis; NaN outside its Q range."""
    with np.errstate(invalid="ignore"):
        return np.sqrt(radius**2 - (q - q_centre) ** 2)


def _practical_curve(vt, xs, xe, margin, n=20000):
    """Exact points (Q, P) of the practical stability limit (Weedy's construction).

    On each excitation circle (centre (0, -Vt²/Xs), radius r = E Vt / Xs) take the point
    where it meets the theoretical limit (2.34) and move ``margin`` down in P along the
    same circle. Returned sorted by Q.
    """
    a = vt**2 / xs
    lim = static_stability_limit(vt, xs, xe)
    r_exc = np.linspace(0.0, 3.0 * lim.radius, n)
    # subtracting the circle equations leaves a line in Q, because a + Q0 = R0
    q_lim = ((r_exc**2 - lim.radius**2) / lim.radius - a + lim.q0) / 2.0
    p_lim = np.sqrt(np.clip(r_exc**2 - (q_lim + a) ** 2, 0.0, None))
    p_prac = p_lim - margin
    ok = p_prac >= 0.0
    q_prac = -a + np.sqrt(r_exc[ok] ** 2 - p_prac[ok] ** 2)  # same excitation circle
    order = np.argsort(q_prac)
    return q_prac[order], p_prac[ok][order]


def _practical_limit_p(q, vt, xs, xe, margin, left=np.nan):
    """P of the practical stability limit at each Q (interpolated on a dense exact curve).

    ``left`` is returned for Q below the curve's start at P = 0 (no permitted P there).
    """
    q_prac, p_prac = _practical_curve(vt, xs, xe, margin)
    return np.interp(q, q_prac, p_prac, left=left, right=np.nan)


@validate_params({**_REACTANCES, "rated_apparent_power": [_PU],
                  "rated_power_factor": [_POWER_FACTOR], "prime_mover_limit": [_PU, None],
                  "stability_margin": [_PU_OR_ZERO],
                  "n_points": [Interval(Integral, 10, 10**6, closed="both")]})
def pq_capability_points(
    Vt: float,
    Xs: float,
    Xe: float,
    rated_apparent_power: float = 1.0,
    rated_power_factor: float = 0.9,
    prime_mover_limit: float | None = None,
    stability_margin: float = 0.1,
    n_points: int = 400,
) -> CapabilityChart:
    """Arrays for a typical capability chart of a round-rotor machine, Fig. 2.2.

    Limits (Fig. 2.2 after [20]; the thesis gives no formulas, so these are the textbook
    constructions): armature current (circle about the origin, radius ``S_rated``), field
    current (circle about ``(0, -Vt²/Xs)`` through the rated point, radius
    ``E_max Vt / Xs`` from (2.22)-(2.23)), prime mover (``P = P_max``), and the
    under-excitation side given by the static stability limit (2.34) and a practical limit
    ``stability_margin`` below it at constant excitation.

    Parameters
    ----------
    Vt : float
        Terminal voltage [pu], in [1e-4, 1e4].
    Xs : float
        Synchronous reactance [pu], in [1e-4, 1e4].
    Xe : float
        External reactance [pu], in [1e-4, 1e4].
    rated_apparent_power : float, default 1.0
        Rated MVA [pu], in [1e-4, 1e4] (armature limit at ``Vt``: ``Vt · I_rated``, with ``I_rated``
        the current at rated MVA and ``Vt``).
    rated_power_factor : float, default 0.9
        Rated (lagging) power factor, in (0, 1].
    prime_mover_limit : float or None, default None
        Turbine limit [pu], in [1e-4, 1e4]; None means the rated MW, ``S_rated · pf``.
    stability_margin : float, default 0.1
        Practical margin below the theoretical stability limit [pu], in [0, 1e4].
    n_points : int, default 400
        Points per curve, in [10, 1e6].

    Returns
    -------
    CapabilityChart
    """
    vt, xs, xe = float(Vt), float(Xs), float(Xe)
    s_rated, pf = float(rated_apparent_power), float(rated_power_factor)
    p_rated = s_rated * pf
    q_rated = s_rated * math.sqrt(1.0 - pf**2)
    p_max = p_rated if prime_mover_limit is None else float(prime_mover_limit)
    margin = float(stability_margin)
    n_points = int(n_points)

    a = vt**2 / xs  # centre offset of the excitation circles, from (2.23)
    e_max = operating_point(p_rated, q_rated, vt, xs, xe).E
    r_field = e_max * vt / xs
    lim = static_stability_limit(vt, xs, xe)

    phi = np.linspace(0.0, math.pi, n_points)
    armature = np.column_stack([s_rated * np.cos(phi), s_rated * np.sin(phi)])
    phi_f = np.linspace(0.0, math.pi / 2.0, n_points)  # angle seen from the centre (0, -a)
    field = np.column_stack([-a + r_field * np.cos(phi_f), r_field * np.sin(phi_f)])
    prime_mover = np.array([[-s_rated, p_max], [s_rated, p_max]])
    q_st = np.linspace(-a, lim.q0, n_points)  # from (0, -Vt²/Xs) to the top of (2.34)
    stability = np.column_stack([q_st, _circle_p(q_st, lim.q0, lim.radius)])
    q_pr, p_pr = _practical_curve(vt, xs, xe, margin)
    below_top = q_pr <= lim.q0
    q_pr, p_pr = q_pr[below_top], p_pr[below_top]
    pick = np.linspace(0, q_pr.size - 1, n_points).round().astype(int)
    practical = np.column_stack([q_pr[pick], p_pr[pick]])

    # Permitted region: 0 <= P <= every upper limit. Points inside (2.34) have δ < 90°,
    # so the stability side is an upper bound on P as well. Outside a limit circle's Q
    # range nothing is permitted (-inf); fmin skips the NaN right of the practical curve,
    # where it no longer binds.
    q_grid = np.linspace(-a, s_rated, 4 * n_points)
    upper = np.fmin.reduce(
        [
            np.nan_to_num(_circle_p(q_grid, 0.0, s_rated), nan=-np.inf),
            np.nan_to_num(_circle_p(q_grid, -a, r_field), nan=-np.inf),
            np.full_like(q_grid, p_max),
            np.nan_to_num(_circle_p(q_grid, lim.q0, lim.radius), nan=-np.inf),
            _practical_limit_p(q_grid, vt, xs, xe, margin, left=-np.inf),
        ]
    )
    inside = upper > 0.0
    q_in, p_in = q_grid[inside], upper[inside]
    boundary = np.vstack(
        [
            np.column_stack([q_in, p_in]),
            [[q_in[-1], 0.0], [q_in[0], 0.0], [q_in[0], p_in[0]]],
        ]
    )
    return CapabilityChart(
        armature=armature,
        field=field,
        prime_mover=prime_mover,
        stability=stability,
        practical_stability=practical,
        boundary=boundary,
        rated_point=np.array([q_rated, p_rated]),
        e_max=float(e_max),
        p_max=float(p_max),
    )


# --------------------------------------------------------------------------- machine data


@dataclass(frozen=True)
class SynchronousMachine:
    """Parameters of a machine on an infinite bus (data/machines/*.toml), per unit.

    Validated on creation; the ranges are those of :func:`load_machine`.

    Attributes
    ----------
    name : str
    terminal_voltage : float
        Vt [pu].
    synchronous_reactance : float
        Xs [pu].
    external_reactance : float
        Xe [pu].
    rated_apparent_power : float
        [pu].
    rated_power_factor : float
        [-], lagging.
    prime_mover_limit : float
        [pu].
    stability_margin : float
        [pu].
    inertia_h : float
        H [s].
    nominal_frequency : float
        f0 [Hz].
    damping_coefficient : float
        KD of (2.17) [pu torque / pu speed].
    """

    name: str
    terminal_voltage: float
    synchronous_reactance: float
    external_reactance: float
    rated_apparent_power: float
    rated_power_factor: float
    prime_mover_limit: float
    stability_margin: float
    inertia_h: float
    nominal_frequency: float
    damping_coefficient: float


    def __post_init__(self):
        values = validate_parameters(_MACHINE_CONSTRAINTS,
                                     {f: getattr(self, f) for f in _MACHINE_CONSTRAINTS},
                                     "SynchronousMachine")
        for field, value in values.items():
            object.__setattr__(self, field, value)


#: Ranges of the machine data (per unit on the machine base), enforced on files and in code.
_MACHINE_CONSTRAINTS = {
    "name": [str],
    "terminal_voltage": [_PU],
    "synchronous_reactance": [_PU],
    "external_reactance": [_PU],
    "rated_apparent_power": [_PU],
    "rated_power_factor": [_POWER_FACTOR],
    "prime_mover_limit": [_PU],
    "stability_margin": [_PU_OR_ZERO],
    "inertia_h": [_INERTIA],
    "nominal_frequency": [_FREQUENCY],
    "damping_coefficient": [_PU_OR_ZERO],
}


@functools.lru_cache(maxsize=1)
def _machine_file_schema():
    """pydantic model of a machine file, built from :data:`_MACHINE_CONSTRAINTS`."""
    from pydantic import BaseModel, ConfigDict, create_model

    fields = {f: (c[0].file_type(), ...) for f, c in _MACHINE_CONSTRAINTS.items() if f != "name"}
    strict = ConfigDict(extra="forbid", strict=True)
    table = create_model("MachineTable", __config__=strict, name=(str | None, None), **fields)

    class MachineFile(BaseModel):
        model_config = strict
        machine: table

    return MachineFile


def load_machine(path: str | Path) -> SynchronousMachine:
    """Read a ``[machine]`` table from a TOML file into :class:`SynchronousMachine`.

    Every field of :class:`SynchronousMachine` except ``name`` is required, as a TOML number
    in its range: voltages, reactances, rated power, prime-mover limit in [1e-4, 1e4] pu,
    power factor in (0, 1], stability margin and KD in [0, 1e4], H in [1e-4, 1e4] s, f0 in
    [1, 1e4] Hz. Unknown keys are refused.

    Parameters
    ----------
    path : str or Path
        E.g. ``data/machines/typical_machine.toml``.

    Returns
    -------
    SynchronousMachine

    Raises
    ------
    ParameterFileError
        One line naming the file and the field (``typical.toml: machine.inertia_h: must be
        <= 10000.0, got 1e+300``).
    """
    data, src = read_toml(path)
    spec = validate_file(_machine_file_schema(), data, src).machine
    values = spec.model_dump()
    values["name"] = values["name"] or Path(src).stem
    return SynchronousMachine(**values)
