"""Tests for lfc.machine against references outside the implementation.

References: python-control 0.10 (dcgain, poles, forced_response, transfer-function
algebra of the block diagram, Fig. 3.6), numpy eigenvalues and polynomial roots, closed-form
time responses, the power-flow equations (2.22)-(2.25) and complex phasor circuit algebra.
"""

from __future__ import annotations

import math
from pathlib import Path

import control
import numpy as np
import pytest

from lfc.model.machine import (
    CapabilityChart,
    PQCircle,
    SynchronousMachine,
    excitation_small_signal_model,
    generator_load_model,
    linearised_swing_model,
    load_machine,
    operating_point,
    pq_capability_points,
    pq_circle,
    static_stability_limit,
    steady_state_frequency_deviation,
    swing_natural_frequency,
    swing_roots,
    synchronising_coefficient,
)

ROOT = Path(__file__).resolve().parents[1]
TYPICAL = ROOT / "data" / "machines" / "typical_machine.toml"

# Table 3.1 of the thesis: (2H, D, R, Tg, Tt) of areas 1-3
TABLE_3_1 = [
    (0.1667, 0.015, 3.00, 0.08, 0.40),
    (0.2017, 0.016, 2.73, 0.06, 0.44),
    (0.1247, 0.015, 2.82, 0.07, 0.30),
]


# ------------------------------------------------------------- generator-load (2.11-2.14)


@pytest.mark.parametrize("params", TABLE_3_1)
def test_dcgain_matches_analytic_steady_state(params):
    two_h, d, r, tg, tt = params
    gain = np.atleast_2d(control.dcgain(generator_load_model(*params)))
    beta = d + 1.0 / r  # frequency bias of Table 3.1
    assert gain.shape == (1, 2)
    np.testing.assert_allclose(gain[0, 0], -1.0 / beta, rtol=1e-10)
    np.testing.assert_allclose(gain[0, 1], +1.0 / beta, rtol=1e-10)
    np.testing.assert_allclose(
        steady_state_frequency_deviation(0.01, d, r), -0.01 / beta, rtol=1e-12
    )


@pytest.mark.parametrize("params", TABLE_3_1)
def test_model_equals_block_diagram_transfer_functions(params):
    # Fig. 3.6 built independently from (3.5)-(3.9) as transfer functions
    two_h, d, r, tg, tt = params
    g_load = control.tf([1.0], [two_h, d])
    g_gov = control.tf([1.0], [tg, 1.0])
    g_tur = control.tf([1.0], [tt, 1.0])
    pl_to_f = -control.feedback(g_load, g_tur * g_gov / r)
    pc_to_f = control.feedback(g_gov * g_tur * g_load, 1.0 / r)
    sys = generator_load_model(*params)
    for w in (0.01, 0.3, 1.0, 3.0, 20.0):
        h = np.atleast_2d(sys(1j * w))
        np.testing.assert_allclose(h[0, 0], complex(pl_to_f(1j * w)), rtol=1e-10)
        np.testing.assert_allclose(h[0, 1], complex(pc_to_f(1j * w)), rtol=1e-10)


@pytest.mark.parametrize("params", TABLE_3_1)
def test_poles_are_roots_of_characteristic_polynomial(params):
    two_h, d, r, tg, tt = params
    # (2H s + D)(Tg s + 1)(Tt s + 1) + 1/R = 0
    poly = np.polymul(np.polymul([two_h, d], [tg, 1.0]), [tt, 1.0])
    poly[-1] += 1.0 / r
    expected = np.sort_complex(np.roots(poly))
    np.testing.assert_allclose(
        np.sort_complex(control.poles(generator_load_model(*params))), expected, rtol=1e-9
    )


def test_forced_response_settles_at_analytic_steady_state():
    two_h, d, r, tg, tt = TABLE_3_1[0]
    sys = generator_load_model(*TABLE_3_1[0])
    t = np.linspace(0.0, 40.0, 4001)
    u = np.vstack([np.full_like(t, 0.01), np.zeros_like(t)])  # ΔPL = 0.01 pu, ΔPc = 0
    resp = control.forced_response(sys, t, u)
    df_ss = steady_state_frequency_deviation(0.01, d, r)
    df = resp.y[0]
    assert df[0] == 0.0
    np.testing.assert_allclose(df[-1], df_ss, rtol=1e-8)
    # governor and turbine both settle at -Δf/R: primary control picks up the load
    np.testing.assert_allclose(resp.states[:2, -1], -df_ss / r, rtol=1e-8)
    assert df.min() < df_ss  # the underdamped poles overshoot


def test_printed_eq_2_14_input_matrix_contradicts_eqs_2_11_to_2_13():
    # the B of (2.14) as printed gives a load step that raises nothing in the swing row and
    # a control action that lowers the frequency; (2.11)-(2.13) give the opposite
    two_h, d, r, tg, tt = TABLE_3_1[0]
    model = generator_load_model(*TABLE_3_1[0])
    b_printed = np.array([[-1.0 / two_h, 0.0], [0.0, -1.0 / tg], [0.0, 0.0]])
    printed = control.ss(model.A, b_printed, model.C, model.D)
    g_printed = np.atleast_2d(control.dcgain(printed))
    beta = d + 1.0 / r
    assert not np.isclose(g_printed[0, 0], -1.0 / beta, rtol=1e-3)
    assert g_printed[0, 1] < 0.0 < 1.0 / beta
    np.testing.assert_array_equal(model.B[:, 0], [0.0, 0.0, -1.0 / two_h])
    np.testing.assert_array_equal(model.B[:, 1], [1.0 / tg, 0.0, 0.0])


# --------------------------------------------------------------- swing (3.26)-(3.30)

SWING_CASES = [
    (2.0, 0.5, 50.0),
    (5.0, 1.2, 50.0),
    (10.0, 2.0, 60.0),
    (4.0, -0.3, 50.0),
]


@pytest.mark.parametrize("h, ps, f0", SWING_CASES)
def test_swing_roots_equal_numeric_eigenvalues(h, ps, f0):
    sys = linearised_swing_model(h, ps, f0)
    eig = np.sort_complex(np.linalg.eigvals(np.asarray(sys.A)).astype(complex))
    roots = np.sort_complex(swing_roots(h, ps, f0))
    np.testing.assert_allclose(roots, eig, atol=1e-12)
    np.testing.assert_allclose(np.sort_complex(control.poles(sys)), roots, atol=1e-12)
    if ps > 0:
        wn = swing_natural_frequency(h, ps, f0)
        np.testing.assert_allclose(wn, np.abs(eig.imag).max(), rtol=1e-12)
        np.testing.assert_allclose(eig.real, 0.0, atol=1e-12)  # undamped, (3.29)
    else:
        assert eig.real.max() > 0.0  # a right-half-plane root, (3.29)


def test_swing_step_response_is_undamped_cosine():
    h, ps, f0, dpm = 5.0, 1.2, 50.0, 0.05
    wn = swing_natural_frequency(h, ps, f0)
    t = np.linspace(0.0, 5.0, 5001)
    resp = control.forced_response(linearised_swing_model(h, ps, f0), t, np.full_like(t, dpm))
    expected = dpm / ps * (1.0 - np.cos(wn * t))  # solution of (3.28) with a ΔPm step
    np.testing.assert_allclose(resp.outputs, expected, atol=1e-9)


@pytest.mark.parametrize("ps", [0.0, -0.5])
def test_natural_frequency_rejects_unstable_synchronising_power(ps):
    with pytest.raises(ValueError, match=r"synchronising_power.*unstable.*|unstable"):
        swing_natural_frequency(5.0, ps)
    with pytest.raises(ValueError, match=r"\(3\.29\)"):
        swing_natural_frequency(5.0, ps)


# ---------------------------------------------------- small-signal rotor (2.15)-(2.21)


@pytest.mark.parametrize("k1, kd, m_", [(1.2, 10.0, 10.0), (0.8, 0.0, 7.0), (-0.4, 2.0, 8.0)])
def test_excitation_model_poles_and_gain(k1, kd, m_):
    omega0 = 377.0
    sys = excitation_small_signal_model(k1, kd, m_, omega0)
    # M s² + KD s + ω0 K1 = 0 from eliminating Δω in (2.18)-(2.19)
    expected = np.sort_complex(np.roots([m_, kd, omega0 * k1]).astype(complex))
    np.testing.assert_allclose(np.sort_complex(control.poles(sys)), expected, rtol=1e-10)
    np.testing.assert_allclose(control.dcgain(sys), 1.0 / k1, rtol=1e-10)


def test_undamped_rotor_model_equals_swing_equation():
    # (2.20) with KD = 0, M = 2H, ω0 = 2π f0 is the linearised swing equation (3.28)
    h, k1, f0 = 5.0, 1.3, 60.0
    sys = excitation_small_signal_model(k1, 0.0, 2.0 * h, 2.0 * math.pi * f0)
    np.testing.assert_allclose(
        np.sort_complex(control.poles(sys)), np.sort_complex(swing_roots(h, k1, f0)), atol=1e-12
    )


@pytest.mark.parametrize("delta0", [0.1, 0.7, 1.4, 2.0])
def test_synchronising_coefficient_is_slope_of_power_angle_curve(delta0):
    e, es, xt, step = 1.1, 1.0, 0.6, 1e-20
    # complex-step derivative of (2.15), exact to rounding
    slope = np.imag(e * es / xt * np.sin(delta0 + 1j * step)) / step
    np.testing.assert_allclose(synchronising_coefficient(e, es, xt, delta0), slope, rtol=1e-13)


# ---------------------------------------------------------------- P-Q chart (2.22)-(2.34)

CIRCUITS = [(1.0, 1.6, 0.4), (1.05, 2.0, 0.25), (0.95, 1.1, 0.8)]


def _power_flow(vt, xs, xe, delta, theta):
    """(2.22), (2.23) with E from (2.25); V from (2.24)."""
    xt = xs + xe
    e = vt * xt * np.sin(theta) / (xe * np.sin(delta))  # (2.25)
    p = e * vt * np.sin(delta - theta) / xs  # (2.22)
    q = (e * vt * np.cos(delta - theta) - vt**2) / xs  # (2.23)
    v = p * xe / (vt * np.sin(theta))  # (2.24), second form
    return e, v, p, q


@pytest.mark.parametrize("vt, xs, xe", CIRCUITS)
@pytest.mark.parametrize("delta_deg", [20.0, 45.0, 70.0, 90.0, 120.0])
def test_power_flow_points_lie_on_pq_circle(vt, xs, xe, delta_deg):
    delta = math.radians(delta_deg)
    theta = np.linspace(0.02, delta - 0.02, 200)  # E > 0 and P > 0
    e, v, p, q = _power_flow(vt, xs, xe, delta, theta)
    # (2.24) first form holds too, so the points are a consistent solution of Fig. 2.3
    np.testing.assert_allclose(e * v * np.sin(delta) / (xs + xe), p, rtol=1e-12)
    circle = pq_circle(vt, xs, xe, delta)
    dist = np.hypot(p - circle.p0, q - circle.q0)
    np.testing.assert_allclose(dist, circle.radius, rtol=0.0, atol=1e-9)


@pytest.mark.parametrize("vt, xs, xe", CIRCUITS)
def test_power_flow_equations_match_phasor_circuit(vt, xs, xe):
    delta = math.radians(55.0)
    theta = np.linspace(0.05, delta - 0.05, 50)
    e, v, p, q = _power_flow(vt, xs, xe, delta, theta)
    e_ph, vt_ph, v_ph = e * np.exp(1j * delta), vt * np.exp(1j * theta), v + 0j
    i_s = (e_ph - vt_ph) / (1j * xs)
    i_e = (vt_ph - v_ph) / (1j * xe)
    np.testing.assert_allclose(i_s, i_e, atol=1e-12)  # one current through Xs and Xe
    s_terminal = vt_ph * np.conj(i_s)
    np.testing.assert_allclose(s_terminal.real, p, atol=1e-12)
    np.testing.assert_allclose(s_terminal.imag, q, atol=1e-12)


@pytest.mark.parametrize("vt, xs, xe", CIRCUITS)
def test_static_stability_limit_is_the_90_degree_circle(vt, xs, xe):
    limit = static_stability_limit(vt, xs, xe)
    at_90 = pq_circle(vt, xs, xe, math.pi / 2.0)
    np.testing.assert_allclose(limit, at_90, atol=1e-12)
    # (2.30) right side with Xt = Xs + Xe equals the radius of (2.33)/(2.34)
    np.testing.assert_allclose(limit.radius, vt**2 * (xs + xe) / (2 * xs * xe), rtol=1e-14)
    np.testing.assert_allclose(limit.q0, vt**2 * (xs - xe) / (2 * xs * xe), rtol=1e-14)
    # passes through (0, -Vt²/Xs) and (0, Vt²/Xe), the P = 0 points of every δ circle
    np.testing.assert_allclose(limit.q0 - limit.radius, -(vt**2) / xs, rtol=1e-14)
    np.testing.assert_allclose(limit.q0 + limit.radius, vt**2 / xe, rtol=1e-14)


def test_printed_eq_2_28_right_side_is_wrong():
    vt, xs, xe, delta = 1.0, 1.6, 0.4, math.radians(45.0)
    theta = np.linspace(0.05, delta - 0.05, 20)
    _, _, p, _ = _power_flow(vt, xs, xe, delta, theta)
    k = vt**2 * (xs + xe) / (2 * xs * xe)
    lhs = p + k / math.tan(delta)
    np.testing.assert_allclose(lhs, k / math.sin(delta) * np.cos(delta - 2 * theta), atol=1e-12)
    printed_rhs = k / math.tan(delta) * np.cos(delta - 2 * theta)
    assert np.abs(lhs - printed_rhs).max() > 0.1


def test_operating_point_reproduces_terminal_power_and_angles():
    vt, xs, xe = 1.0, 1.6, 0.4
    for p, q in [(0.9, 0.4359), (0.5, -0.2), (0.2, 0.6)]:
        op = operating_point(p, q, vt, xs, xe)
        np.testing.assert_allclose(op.E * vt * math.sin(op.delta - op.theta) / xs, p, atol=1e-12)
        np.testing.assert_allclose(
            (op.E * vt * math.cos(op.delta - op.theta) - vt**2) / xs, q, atol=1e-12
        )
        np.testing.assert_allclose(op.E * op.V * math.sin(op.delta) / (xs + xe), p, atol=1e-12)
        np.testing.assert_allclose(op.current, math.hypot(p, q) / vt, rtol=1e-12)


def test_points_inside_stability_circle_have_load_angle_below_90_degrees():
    vt, xs, xe = 1.0, 1.6, 0.4
    limit = static_stability_limit(vt, xs, xe)
    rng = np.random.default_rng(7)
    q = rng.uniform(-0.6, 2.4, 400)
    p = rng.uniform(0.01, 1.5, 400)
    r = np.hypot(p - limit.p0, q - limit.q0)
    far = np.abs(r - limit.radius) > 1e-3
    for pi, qi, ri in zip(p[far], q[far], r[far]):
        delta = operating_point(pi, qi, vt, xs, xe).delta
        assert (delta < math.pi / 2) == (ri < limit.radius)


def test_capability_chart_limits():
    vt, xs, xe, margin = 1.0, 1.6, 0.4, 0.1
    chart = pq_capability_points(vt, xs, xe, 1.0, 0.9, None, margin, 300)
    assert isinstance(chart, CapabilityChart)
    a = vt**2 / xs
    q_r, p_r = chart.rated_point
    np.testing.assert_allclose([q_r, p_r], [math.sqrt(1 - 0.81), 0.9], rtol=1e-12)
    # field limit passes through the rated point: armature and field limits meet there
    np.testing.assert_allclose(math.hypot(p_r, q_r + a), chart.e_max * vt / xs, rtol=1e-12)
    np.testing.assert_allclose(np.hypot(*chart.armature.T), 1.0, rtol=1e-12)
    # theoretical limit: δ = 90° by phasor solution
    for q, p in chart.stability[10::40]:
        np.testing.assert_allclose(operating_point(p, q, vt, xs, xe).delta, math.pi / 2, atol=1e-9)
    # practical limit: margin below a δ = 90° point of the same excitation
    for q, p in chart.practical_stability[5::40]:
        r_exc = math.hypot(p, q + a)
        q_th = -a + math.sqrt(r_exc**2 - (p + margin) ** 2)
        np.testing.assert_allclose(
            operating_point(p + margin, q_th, vt, xs, xe).delta, math.pi / 2, atol=1e-9
        )
    # every boundary point respects every limit
    q, p = chart.boundary.T
    tol = 1e-9
    assert np.all(p >= -tol)
    assert np.all(p <= chart.p_max + tol)
    assert np.all(np.hypot(p, q) <= 1.0 + tol)
    assert np.all(np.hypot(p, q + a) <= chart.e_max * vt / xs + tol)
    limit = static_stability_limit(vt, xs, xe)
    assert np.all(np.hypot(p, q - limit.q0) <= limit.radius + tol)
    assert chart.boundary[:, 0].min() > -a  # the practical margin cuts off the corner


def test_load_typical_machine():
    machine = load_machine(TYPICAL)
    assert isinstance(machine, SynchronousMachine)
    assert (machine.synchronous_reactance, machine.external_reactance) == (1.6, 0.4)
    assert machine.terminal_voltage == 1.0 and machine.rated_power_factor == 0.9
    assert 2.5 <= machine.inertia_h <= 6.0  # Table 2.1, 3600 rpm thermal unit


def test_load_machine_rejects_bad_file(tmp_path):
    bad = tmp_path / "bad.toml"
    bad.write_text("[machine]\nterminal_voltage = 1.0\n")
    with pytest.raises(ValueError, match=r"bad\.toml: machine\.synchronous_reactance: missing field"):
        load_machine(bad)
    text = TYPICAL.read_text().replace("synchronous_reactance = 1.6", "synchronous_reactance = -1.6")
    neg = tmp_path / "neg.toml"
    neg.write_text(text)
    with pytest.raises(ValueError, match=r"neg\.toml: machine\.synchronous_reactance: must be "
                                         r">= 0\.0001, got -1\.6$"):
        load_machine(neg)


# ------------------------------------------------------------------------- validation

GOOD_GLM = dict(
    inertia_2h=0.1667, damping=0.015, droop=3.0, governor_time_constant=0.08,
    turbine_time_constant=0.4,
)


@pytest.mark.parametrize(
    "func, kwargs, exc, name",
    [
        (generator_load_model, {**GOOD_GLM, "inertia_2h": 0.0}, ValueError, "inertia_2h"),
        (generator_load_model, {**GOOD_GLM, "damping": -0.1}, ValueError, "damping"),
        (generator_load_model, {**GOOD_GLM, "droop": -3.0}, ValueError, "droop"),
        (generator_load_model, {**GOOD_GLM, "governor_time_constant": float("nan")},
         ValueError, "governor_time_constant"),
        (generator_load_model, {**GOOD_GLM, "turbine_time_constant": "0.4"}, TypeError,
         "turbine_time_constant"),
        (steady_state_frequency_deviation, dict(load_step=0.1, damping=0.0, droop=0.0),
         ValueError, "droop"),
        (swing_roots, dict(inertia_h=-5.0, synchronising_power=1.0), ValueError, "inertia_h"),
        (swing_natural_frequency, dict(inertia_h=5.0, synchronising_power=1.0, f0=0.0),
         ValueError, "f0"),
        (linearised_swing_model, dict(inertia_h=5.0, synchronising_power=True), TypeError,
         "synchronising_power"),
        (excitation_small_signal_model, dict(K1=1.0, KD=1.0, M=0.0), ValueError, "M"),
        (excitation_small_signal_model, dict(K1=1.0, KD=1.0, M=10.0, omega0=-377.0),
         ValueError, "omega0"),
        (synchronising_coefficient, dict(E_internal=1.0, E_s=1.0, X_T=0.0, delta0=0.5),
         ValueError, "X_T"),
        (pq_circle, dict(Vt=1.0, Xs=1.6, Xe=0.4, delta=0.0), ValueError, "delta"),
        (pq_circle, dict(Vt=1.0, Xs=1.6, Xe=0.4, delta=math.pi), ValueError, "delta"),
        (static_stability_limit, dict(Vt=1.0, Xs=1.6, Xe=-0.4), ValueError, "Xe"),
        (pq_capability_points, dict(Vt=1.0, Xs=1.6, Xe=0.4, rated_power_factor=1.1),
         ValueError, "rated_power_factor"),
        (pq_capability_points, dict(Vt=1.0, Xs=1.6, Xe=0.4, n_points=5), ValueError,
         "n_points"),
        (pq_capability_points, dict(Vt=1.0, Xs=1.6, Xe=0.4, stability_margin=-0.1),
         ValueError, "stability_margin"),
        (operating_point, dict(P=0.5, Q=0.1, Vt=0.0, Xs=1.6, Xe=0.4), ValueError, "Vt"),
    ],
)
def test_validation_errors_name_the_parameter(func, kwargs, exc, name):
    with pytest.raises(exc, match=f"'{name}' parameter of {func.__name__}") as info:
        func(**kwargs)
    assert "\n" not in str(info.value)


def test_pq_circle_returns_named_tuple():
    circle = pq_circle(1.0, 1.6, 0.4, math.radians(60.0))
    assert isinstance(circle, PQCircle)
    p0, q0, r0 = circle
    assert r0 > 0 and p0 < 0  # δ < 90°: centre left of the Q axis


def test_generator_load_model_is_the_area_block_of_a_single_area():
    """Chapter 2's model equals the multi-area model of one isolated area (no tie line)."""
    import lfc

    area = lfc.Area(**GOOD_GLM, bias=0.35)
    one = lfc.PowerSystem([area], [[0.0]])
    A, Bc, Bl, _ = one.matrices()
    glm = generator_load_model(**GOOD_GLM)
    np.testing.assert_array_equal(np.asarray(glm.A), A[:3, :3])
    np.testing.assert_array_equal(np.asarray(glm.B), np.column_stack([Bl[:3, 0], Bc[:3, 0]]))
