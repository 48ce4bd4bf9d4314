"""PowerSystem against the analytic steady state (3.18)-(3.25) and python-control."""

import math

import control
import numpy as np
import pytest

import lfc
from lfc.model import SystemFileError

from conftest import THREE_AREA, random_system


def test_table_3_1_loaded_verbatim(three_area):
    assert three_area.n_areas == 3
    np.testing.assert_array_equal(three_area.parameter("droop"), [3.00, 2.73, 2.82])
    np.testing.assert_array_equal(three_area.parameter("inertia_2h"), [0.1667, 0.2017, 0.1247])
    np.testing.assert_array_equal(three_area.bias, [0.3483, 0.3827, 0.3692])
    assert three_area.tie_coefficients[0, 2] == 0.25 and three_area.tie_coefficients[2, 1] == 0.12
    assert three_area.tie_line_scale == pytest.approx(2 * math.pi)


def test_published_bias_differs_from_d_plus_inverse_r(three_area):
    # Erratum: areas 2 and 3 of Table 3.1 print β ≠ D + 1/R.
    diff = three_area.bias - three_area.natural_bias
    assert abs(diff[0]) < 1e-4
    assert abs(diff[1] - 0.0004) < 1e-4 and abs(diff[2] + 0.0004) < 1e-4


@pytest.mark.parametrize("n_areas", [1, 2, 3, 5, 8])
def test_steady_state_random_systems_against_analytic(n_areas):
    rng = np.random.default_rng(n_areas)
    for _ in range(3):
        system = random_system(rng, n_areas)
        load = rng.uniform(-0.5, 0.5, n_areas)
        ss = system.state_space()
        # python-control's dcgain of the ΔPL inputs is independent of our formula. The
        # open-loop A has a zero eigenvalue (Σ ΔPtie is invariant), so solve the
        # equilibrium with the invariant Σ ΔPtie = 0 appended instead of inverting A.
        A, _, Bl, C = system.matrices()
        invariant = np.zeros(4 * n_areas)
        invariant[3::4] = 1.0
        x = np.linalg.lstsq(np.vstack([A, invariant]), np.concatenate([-Bl @ load, [0]]),
                            rcond=None)[0]
        y = C @ x
        expected = system.steady_state(load)
        df_formula = -load.sum() / (system.parameter("damping") + 1 / system.parameter("droop")).sum()
        np.testing.assert_allclose(expected["df"], df_formula, rtol=1e-12)
        np.testing.assert_allclose(y[n_areas:2 * n_areas], expected["df"], rtol=1e-9, atol=1e-12)
        np.testing.assert_allclose(y[2 * n_areas:3 * n_areas], expected["dPtie"], atol=1e-9)
        np.testing.assert_allclose(y[3 * n_areas:], expected["dPm"], rtol=1e-9)
        assert ss.nstates == 4 * n_areas


def test_two_area_formulas_3_22_3_23():
    # A load change in area 1 only: Δf = −ΔPL1/(β1 + β2), ΔP12 = −ΔPL1 β2/(β1 + β2).
    system = lfc.PowerSystem.from_areas(
        [dict(damping=0.01, inertia_2h=0.2, droop=2.5, governor_time_constant=0.08,
              turbine_time_constant=0.3),
         dict(damping=0.02, inertia_2h=0.15, droop=3.0, governor_time_constant=0.07,
              turbine_time_constant=0.4)],
        [[0, 0.2], [0.2, 0]], ace_bias="natural")
    b1, b2 = system.natural_bias
    ss = system.steady_state([0.1, 0.0])
    assert ss["df"][0] == pytest.approx(-0.1 / (b1 + b2))
    assert ss["dPtie"][0] == pytest.approx(-0.1 * b2 / (b1 + b2))
    assert ss["dPtie"][1] == pytest.approx(0.1 * b2 / (b1 + b2))


def test_no_controller_case_fig_3_11(three_area):
    # 0.6 pu in every area: the frequency settles near −1.6 Hz (Sec. 3.5).
    ss = three_area.steady_state([0.6, 0.6, 0.6])
    assert ss["df"][0] == pytest.approx(-1.8 / three_area.natural_bias.sum())
    assert -1.7 < ss["df"][0] < -1.6


def test_eigenvalues_match_python_control(three_area):
    ss = three_area.state_space()
    A, *_ = three_area.matrices()
    np.testing.assert_allclose(np.sort_complex(ss.poles()), np.sort_complex(np.linalg.eigvals(A)),
                               atol=1e-9)
    # One eigenvalue at 0 from the tie-line invariant; every other one is stable.
    eig = np.linalg.eigvals(A)
    assert np.sum(np.abs(eig) < 1e-9) == 1
    assert np.all(eig[np.abs(eig) >= 1e-9].real < 0)


def test_area_model_matches_full_system_block(three_area):
    A, Bc, Bl, _ = three_area.matrices()
    for i in range(3):
        m = three_area.area_model(i)
        block = slice(4 * i, 4 * i + 4)
        # Diagonal blocks coincide; the off-diagonal coupling is −2π T_ij in the tie row,
        # which the local model carries as the −2π·Δv input with Δv = Σ T_ij Δf_j.
        np.testing.assert_allclose(m.A, A[block, block])
        np.testing.assert_allclose(m.B[:, 0], Bc[block, i])
        np.testing.assert_allclose(m.B[:, 1], Bl[block, i])
        for j in range(3):
            if j != i:
                np.testing.assert_allclose(A[block, 4 * j + 2],
                                           m.B[:, 2] * three_area.tie_coefficients[i, j])


def test_tie_line_scale_changes_inter_area_modes(three_area):
    no_2pi = lfc.PowerSystem(three_area.areas, three_area.tie_coefficients, tie_line_scale=1.0)
    fast = np.max(np.abs(np.linalg.eigvals(three_area.matrices()[0]).imag))
    slow = np.max(np.abs(np.linalg.eigvals(no_2pi.matrices()[0]).imag))
    assert fast > 1.5 * slow


def test_controllability_rank(three_area):
    # Each area model (A_i, B_i) is controllable (rank 4); the interconnected system has
    # rank 4N − 1 from ΔPc because Σ ΔPtie is invariant.
    for i in range(3):
        m = three_area.area_model(i)
        assert np.linalg.matrix_rank(control.ctrb(m.A, m.B[:, :1])) == 4
    A, Bc, _, _ = three_area.matrices()
    assert np.linalg.matrix_rank(control.ctrb(A, Bc)) == 11


def _write(tmp_path, text):
    p = tmp_path / "sys.toml"
    p.write_text(text)
    return p


BASE = THREE_AREA.read_text()


@pytest.mark.parametrize("old,new,message", [
    ("droop = 3.00", "droop = -3.00", r"area\[0\]\.droop: must be >= 0.0001, got -3.0$"),
    ("droop = 3.00", "droop = 0.0", r"area\[0\]\.droop"),
    ("inertia_2h = 0.1667", "inertia_2h = 0", r"area\[0\]\.inertia_2h"),
    ("governor_time_constant = 0.08", "governor_time_constant = -0.08", r"governor_time_constant"),
    ("turbine_time_constant = 0.40", "turbine_time_constant = nan", r"turbine_time_constant.*finite"),
    ("turbine_time_constant = 0.40", "turbine_time_constant = inf", r"turbine_time_constant.*finite"),
    ("damping = 0.015\ninertia_2h = 0.1667", "inertia_2h = 0.1667", r"area\[0\]\.damping: missing"),
    ("bias = 0.3483", "bias = 0.3483\ncolour = 1", r"area\[0\]\.colour: unknown field"),
    ("[0.00, 0.20, 0.25],", "[0.00, 0.20, 0.26],", r"symmetric"),
    ("[0.00, 0.20, 0.25],", "[0.00, -0.20, 0.25],", r"tie_lines\.coefficients\[0\]\[1\]: must be >= 0"),
    ("[0.00, 0.20, 0.25],", "[0.10, 0.20, 0.25],", r"tied to itself"),
    ("[0.25, 0.12, 0.00],\n", "", r"square 3x3"),
    ('name = "three_area"', 'name = "three_area"\nfoo = 2', r": foo: unknown field"),
    ('ace_bias = "published"', 'ace_bias = "both"', r"ace_bias"),
])
def test_validation_errors_name_file_and_field(tmp_path, old, new, message):
    assert old in BASE
    path = _write(tmp_path, BASE.replace(old, new, 1))
    with pytest.raises(SystemFileError, match=message) as info:
        lfc.load_system(path)
    assert str(path) in str(info.value)
    assert "\n" not in str(info.value)


def test_missing_file_and_bad_toml(tmp_path):
    with pytest.raises(SystemFileError, match="file not found"):
        lfc.load_system(tmp_path / "nope.toml")
    with pytest.raises(SystemFileError, match="not valid TOML"):
        lfc.load_system(_write(tmp_path, "name = "))


def test_from_areas_equals_load_system(three_area):
    built = lfc.PowerSystem.from_areas([a.__dict__ for a in three_area.areas],
                                       three_area.tie_coefficients)
    for m1, m2 in zip(built.matrices(), three_area.matrices()):
        np.testing.assert_array_equal(m1, m2)


def test_with_areas_changes_plant_only(three_area):
    changed = three_area.with_areas(governor_time_constant=[0.09, 0.05, 0.08])
    np.testing.assert_allclose(changed.parameter("governor_time_constant"), [0.09, 0.05, 0.08])
    np.testing.assert_allclose(three_area.parameter("governor_time_constant"), [0.08, 0.06, 0.07])


def test_area_validated_on_creation():
    with pytest.raises(ValueError, match=r"The 'droop' parameter of Area must be a float in "
                                         r"\[0.0001, 10000\]\. Got 0.0 instead\."):
        lfc.Area(damping=0.01, inertia_2h=0.2, droop=0.0, governor_time_constant=0.1,
                 turbine_time_constant=0.3)


def test_area_control_error_is_the_one_definition(three_area):
    """(3.11) by hand against the function, the system method and the ACE row of C."""
    from lfc.model.system import area_control_error

    rng = np.random.default_rng(3)
    dptie, df = rng.normal(size=(5, 3)), rng.normal(size=(5, 3))
    by_hand = dptie + np.array([0.3483, 0.3827, 0.3692]) * df
    np.testing.assert_allclose(area_control_error(dptie, df, three_area.bias), by_hand)
    np.testing.assert_allclose(three_area.area_control_error(dptie, df), by_hand)
    x = rng.normal(size=12)
    _, _, _, C = three_area.matrices()
    np.testing.assert_allclose(C[:3] @ x, three_area.area_control_error(x[3::4], x[2::4]))


def test_area_block_matches_the_printed_equations(three_area):
    """The shared area block against (3.14)-(3.17) written out for area 2."""
    a = three_area.areas[1]
    tg, tt, m, d, r = (a.governor_time_constant, a.turbine_time_constant, a.inertia_2h,
                       a.damping, a.droop)
    A, _, _, _ = three_area.matrices()
    np.testing.assert_allclose(A[4:7, 4:8], [[-1 / tg, 0, -1 / (r * tg), 0],
                                             [1 / tt, -1 / tt, 0, 0],
                                             [0, 1 / m, -d / m, -1 / m]])
    local = three_area.area_model(1)
    np.testing.assert_allclose(np.asarray(local.A)[:3], A[4:7, 4:8])
