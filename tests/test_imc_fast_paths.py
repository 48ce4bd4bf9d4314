"""The shortcuts that serve the adaptive IMC, each against an independent reference.

- The compiled replay of a new internal model (``lfc.control.imc_compiled.replay_state``,
  used by ``IMC._switch_model``): python-control's ``forced_response`` of the same model.
- The nominal internal models (``nominal_internal_model``, built with the one ZOH of
  :mod:`lfc.model.discretise`): python-control's ``c2d`` and scipy's per-area ZOH of the
  swing equation (2.11).
- The memoised ZOH plant of :func:`lfc.analysis.closed_loop.closed_loop_radius`: scipy's
  ``cont2discrete``, also after the system changed.
- The unchecked augmentation the MPC redesign uses (``lfc.control.mpc._augment``): the
  augmented model driven by Δu must reproduce the original model driven by u = Σ Δu
  (python-control), in both forms (4.5)-(4.7).
- The whole adaptive IMC-MPC of chapter 4 on its compiled path: the generic Python loop
  (:mod:`tests.test_imc_compiled` covers every identifier; here the two study cases the
  benchmark times, for 20 s).
"""

from pathlib import Path

import control
import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from scipy.signal import cont2discrete

import lfc
from lfc.analysis import closed_loop
from lfc.control import mpc as mpc_module
from lfc.control.imc import nominal_internal_model
from lfc.control.imc_compiled import replay_state
from lfc.model.system import frequency_output_matrix
from lfc.study.build import build_imc
from lfc.study.config import load_study
from lfc.study.runs import case_disturbance, case_plant, run_case

ROOT = Path(__file__).resolve().parents[1]


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2 ** 16), n_states=st.integers(1, 6), n_inputs=st.integers(1, 4),
       n_rows=st.integers(0, 40))
def test_replay_equals_python_control_forced_response(seed, n_states, n_inputs, n_rows):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(n_states, n_states))
    A *= 0.95 / max(1e-12, np.max(np.abs(np.linalg.eigvals(A))))       # stable
    B = rng.normal(size=(n_states, n_inputs))
    x0 = rng.normal(size=n_states)
    u = rng.normal(size=(n_rows, n_inputs))
    x = replay_state(A, B, x0.copy(), u)
    if n_rows == 0:
        np.testing.assert_array_equal(x, x0)
        return
    model = control.ss(A, B, np.eye(n_states), np.zeros((n_states, n_inputs)), True)
    # forced_response returns x[0..n_rows-1]; one more row gives the state after the last u
    response = control.forced_response(model, U=np.vstack([u, np.zeros(n_inputs)]).T,
                                       X0=x0, return_x=True)
    np.testing.assert_allclose(x, response.states[:, -1], rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("dt", [0.1, 0.05])
def test_nominal_internal_models_against_python_control_and_scipy(three_area, dt):
    n = three_area.n_areas
    A, Bc, _, _ = three_area.matrices()
    ref = control.c2d(control.ss(A, Bc, frequency_output_matrix(n), np.zeros((n, n))), dt,
                      method="zoh")
    model = nominal_internal_model(three_area, dt, "control")
    for ours, theirs in zip((model.A, model.B, model.C, model.D),
                            (ref.A, ref.B, ref.C, ref.D)):
        np.testing.assert_allclose(ours, theirs, rtol=1e-12, atol=1e-14)
    assert model.dt == dt
    swing = nominal_internal_model(three_area, dt, "net_power")
    for i, (m, d) in enumerate(zip(three_area.parameter("inertia_2h"),
                                   three_area.parameter("damping"))):
        a, b, *_ = cont2discrete((np.array([[-d / m]]), np.array([[1 / m]]), np.eye(1),
                                  np.zeros((1, 1))), dt, method="zoh")
        np.testing.assert_allclose([swing.A[i, i], swing.B[i, i]], [a[0, 0], b[0, 0]],
                                   rtol=1e-12)


def test_frequency_output_matrix_selects_the_frequency_states(three_area):
    x = np.arange(12.0)
    C = frequency_output_matrix(3)
    np.testing.assert_array_equal(C @ x, x[2::4])
    with pytest.raises(ValueError, match="'n_areas' parameter of frequency_output_matrix"):
        frequency_output_matrix(0)


def test_memoised_plant_follows_a_changed_system(three_area):
    # The cache is keyed on the matrices: a changed system gets its own discretisation.
    changed = three_area.with_areas(inertia_2h=[0.2, 0.3, 0.25])
    for system in (three_area, changed, three_area):
        Ad, Bd, C = closed_loop._discrete_plant(system, 0.1)
        A, Bc, _, C_ref = system.matrices()
        ref_Ad, ref_Bd, *_ = cont2discrete((A, Bc, C_ref, np.zeros((C_ref.shape[0], 3))), 0.1,
                                           method="zoh")
        np.testing.assert_allclose(Ad, ref_Ad, rtol=1e-12, atol=1e-14)
        np.testing.assert_allclose(Bd, ref_Bd, rtol=1e-12, atol=1e-14)
        np.testing.assert_array_equal(C, C_ref)


@pytest.mark.parametrize("augmentation", ["velocity", "input"])
def test_unchecked_augmentation_reproduces_the_model(three_area, augmentation):
    A, Bc, _, _ = three_area.matrices()
    Ad, Bd = cont2discrete((A, Bc, np.eye(12), np.zeros((12, 3))), 0.1, method="zoh")[:2]
    C = frequency_output_matrix(3)
    A_aug, B_aug, C_aug = mpc_module._augment(Ad, Bd, C, augmentation)
    rng = np.random.default_rng(0)
    u = np.cumsum(rng.normal(size=(60, 3)), axis=0) * 0.01
    du = np.diff(np.vstack([np.zeros(3), u]), axis=0)      # Δu(k) = u(k) − u(k−1)
    plain = control.forced_response(control.ss(Ad, Bd, C, 0, 0.1), U=u.T)
    augmented = control.forced_response(control.ss(A_aug, B_aug, C_aug, 0, 0.1), U=du.T)
    # From rest both start with x = 0, u(−1) = 0 (Δx(0) = 0, y(0) = 0).
    np.testing.assert_allclose(augmented.outputs, plain.outputs, rtol=0, atol=1e-12)
    assert np.max(np.abs(plain.outputs)) > 1e-3


@pytest.mark.parametrize("case, mpc, ident", [("elm_I", "mpc_elm", "elm"),
                                              ("pem_III", "mpc_pem", "pem")])
def test_adaptive_imc_mpc_compiled_equals_generic(case, mpc, ident):
    system = lfc.load_system(ROOT / "data" / "systems" / "three_area.toml")
    study = load_study(ROOT / "data" / "experiments" / "ch4.toml", n_areas=system.n_areas)
    traces, imcs = {}, {}
    for path in ("generic", "compiled"):
        imcs[path] = build_imc(study, system, mpc, ident, scenario="adaptive")
        plant_case = study.case(case)
        traces[path] = lfc.simulate(case_plant(system, plant_case), imcs[path],
                                    case_disturbance(study, plant_case, 3, 0), t_end=20.0,
                                    dt=study.simulation.dt, path=path)
    assert traces["compiled"].metadata["path"] == "compiled"
    # run_case (what the notebooks and the benchmark call) takes the compiled path
    assert run_case(study, system, case, build_imc(study, system, mpc, ident,
                                                   scenario="adaptive"),
                    t_end=2.0).metadata["path"] == "compiled"
    fast, slow = imcs["compiled"], imcs["generic"]
    assert [u.decision for u in fast.model_updates_] == [u.decision for u in slow.model_updates_]
    assert [u.redesign for u in fast.model_updates_] == [u.redesign for u in slow.model_updates_]
    for name in ("df", "dPg", "dPm", "dPtie", "ace", "u"):
        np.testing.assert_allclose(getattr(traces["compiled"], name),
                                   getattr(traces["generic"], name), rtol=0, atol=1e-12,
                                   err_msg=name)
