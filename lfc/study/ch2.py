"""Chapter-2 tables (Secs. 2.2-2.3 and 3.4): the single-area generator-load model, the
swing equation of a machine on an infinite bus, the rotor small-signal model, the P-Q
circles of the static stability limit, and the inertia constants of Table 2.1.

Each function returns the rows of one table from the chapter-2 models of
:mod:`lfc.model.machine` (python-control responses), so the notebook only plots.
"""

from __future__ import annotations

import math
from pathlib import Path

import control
import numpy as np

from ..model import machine

__all__ = ["single_area_step", "swing_rows", "rotor_step", "circle_rows", "capability_rows",
           "table_2_1_rows", "h_values_used"]


def single_area_step(inertia_2h, damping, droop, governor_time_constant,
                     turbine_time_constant, load_step, t):
    """Step response of the single-area model (2.11)-(2.13) to ΔPL = ``load_step``.

    Returns
    -------
    response : control.TimeResponseData
    rows : list
        (quantity, value) of the steady state: analytic Δf_ss = −ΔPL/(D + 1/R) (2.14),
        simulated, ΔPL·dcgain, minimum Δf and β = D + 1/R.
    poles : ndarray
    """
    glm = machine.generator_load_model(inertia_2h, damping, droop, governor_time_constant,
                                       turbine_time_constant)
    u = np.vstack([np.full_like(t, load_step), np.zeros_like(t)])  # ΔPL step, ΔPc = 0
    resp = control.forced_response(glm, t, u)
    df_ss = machine.steady_state_frequency_deviation(load_step, damping, droop)
    gain = np.atleast_2d(control.dcgain(glm))
    rows = [
        ("analytic df_ss [Hz]", df_ss),
        ("simulated df(t_end) [Hz]", float(resp.y[0, -1])),
        ("load_step * dcgain(dPL->df) [Hz]", float(load_step * gain[0, 0])),
        ("minimum df [Hz]", float(resp.y[0].min())),
        ("beta = D + 1/R [pu/Hz]", damping + 1.0 / droop),
    ]
    return resp, rows, control.poles(glm)


def swing_rows(h_values, synchronising_power, f0) -> list:
    """(H, ω_n, f_n, period) of the linearised swing equation for each inertia H [s]."""
    rows = []
    for h in h_values:
        wn = machine.swing_natural_frequency(h, synchronising_power, f0)
        rows.append((h, wn, wn / (2 * math.pi), 2 * math.pi / wn))
    return rows


def rotor_step(synchronising_power, damping_coefficient, inertia_m, omega0, t, step):
    """The rotor model (2.20)-(2.21) with and without damping, stepped by ΔTm = ``step``.

    Returns
    -------
    damped, undamped : control.TimeResponseData
    rows : list
        (quantity, value): K1, KD, M, ω_n = √(ω0 K1/M), ζ = KD/(2√(M ω0 K1)), the pole and
        the DC gain.
    """
    rotor = machine.excitation_small_signal_model(synchronising_power, damping_coefficient,
                                                  inertia_m, omega0)
    undamped = machine.excitation_small_signal_model(synchronising_power, 0.0, inertia_m,
                                                     omega0)
    u = np.full_like(t, step)
    wn = math.sqrt(omega0 * synchronising_power / inertia_m)
    zeta = damping_coefficient / (2.0 * math.sqrt(inertia_m * omega0 * synchronising_power))
    pole = control.poles(rotor)[0]
    rows = [("K1 [pu/rad]", synchronising_power), ("KD [pu]", damping_coefficient),
            ("M = 2H [s]", inertia_m), ("omega_n [rad/s]", wn), ("zeta [-]", zeta),
            ("pole real [1/s]", float(pole.real)), ("pole imag [rad/s]", float(abs(pole.imag))),
            ("dcgain [rad/pu]", float(control.dcgain(rotor)))]
    return (control.forced_response(rotor, t, u), control.forced_response(undamped, t, u),
            rows)


def circle_rows(circles: dict, limit) -> list:
    """(δ, P0, Q0, R0) of the constant-δ circles (2.30)-(2.33) and of the limit (2.34)."""
    rows = [(deg, c.p0, c.q0, c.radius) for deg, c in circles.items()]
    rows.append(("90 via (2.34)", limit.p0, limit.q0, limit.radius))
    return rows


def capability_rows(chart, limit, vt, xs) -> list:
    """(quantity, value) of the capability chart (Fig. 2.2) and its stability circle."""
    return [
        ("rated P [pu]", float(chart.rated_point[1])), ("rated Q [pu]", float(chart.rated_point[0])),
        ("E at rated point (field limit) [pu]", chart.e_max),
        ("field-limit radius E Vt/Xs [pu]", chart.e_max * vt / xs),
        ("prime-mover limit [pu]", chart.p_max),
        ("stability circle centre Q0 [pu]", limit.q0), ("stability circle radius [pu]", limit.radius),
        ("Q at P = 0 on the stability limit (-Vt^2/Xs) [pu]", limit.q0 - limit.radius),
    ]


def table_2_1_rows(table) -> list:
    """(unit, H_min, H_max) of Table 2.1 (:class:`lfc.study.published.PublishedTable`)."""
    rows = []
    for unit_type, poles, speed, h_min, h_max in table.cells:
        label = f"{unit_type}" + (f", {speed} rpm ({poles} poles)" if speed else "")
        rows.append((label, float(h_min), float(h_max)))
    return rows


def h_values_used(machine_file, inertia_h, table_3_1) -> list:
    """(source, H, reading) of the inertia constants used: the typical machine's H and the
    three readings of Table 3.1's 2H column (H, 2H/f0 at 50 Hz and at 60 Hz)."""
    used = [(f"typical machine ({Path(machine_file).name})", inertia_h, "as given")]
    i2h = table_3_1.header.index("two_H")
    for r in table_3_1.cells:
        two_h = float(r[i2h])
        used.append((f"Table 3.1 area {r[0]}: 2H = {two_h:g}", two_h / 2.0, "read as H [s]"))
        for f in (50.0, 60.0):
            used.append((f"Table 3.1 area {r[0]}: 2H/f0, f0 = {f:g} Hz", two_h * f / 2.0,
                         "read as 2H/f0"))
    return used
