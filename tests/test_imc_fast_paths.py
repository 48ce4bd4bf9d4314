"""The fast paths of the adaptive IMC-MPC reproduce the straightforward computations.

Two shortcuts serve the redesign of the adaptive IMC (issue 9): the MPC augments the models
``set_models`` has already checked without checking them again (``lfc.control.mpc._augment``),
and :func:`lfc.analysis.closed_loop.closed_loop_radius` memoises the ZOH plant it checks every
new design against. The reference is each computation done the long way — the checks of the
public :func:`lfc.control.mpc.augment_incremental`, the plant discretised on every call —
selected inside the test, so the comparison is always against today's arithmetic; the
shortcuts do the same floating-point operations, so the traces must agree to the bit (the
issue asks for <= 1e-12).
"""

from pathlib import Path

import numpy as np
import pytest

import lfc
from lfc.analysis import closed_loop
from lfc.control import mpc as mpc_module
from lfc._validation import state_space_matrices
from lfc.model.discretise import zoh
from lfc.study.build import build_imc
from lfc.study.config import load_study
from lfc.study.runs import run_case

ROOT = Path(__file__).resolve().parents[1]


def _uncached_plant(system, sample_time):
    A, Bc, _, C = system.matrices()
    return (*zoh(A, Bc, sample_time), C)


@pytest.fixture
def literal(monkeypatch):
    """Switch the two shortcuts off: validating augmentation, fresh ZOH."""
    unchecked = mpc_module._augment

    def validating(A, B, C, augmentation):
        # What the public augment_incremental does: check the matrices, then augment.
        return unchecked(*state_space_matrices("augment_incremental", A, B, C), augmentation)

    def apply():
        monkeypatch.setattr(mpc_module, "_augment", validating)
        monkeypatch.setattr(closed_loop, "_discrete_plant", _uncached_plant)
    return apply


# pem_III deploys a redesign (and a replay) at every update; in elm_I today every identified
# model is rejected as unstable, so it checks that the shortcuts leave that path alone.
@pytest.mark.parametrize("case, mpc, ident, redesigns", [("elm_I", "mpc_elm", "elm", False),
                                                         ("pem_III", "mpc_pem", "pem", True)])
def test_adaptive_imc_trace_equals_the_literal_computation(case, mpc, ident, redesigns,
                                                           literal):
    system = lfc.load_system(ROOT / "data" / "systems" / "three_area.toml")
    study = load_study(ROOT / "data" / "experiments" / "ch4.toml", n_areas=system.n_areas)
    fast_imc = build_imc(study, system, mpc, ident, scenario="adaptive")
    fast = run_case(study, system, case, fast_imc, t_end=20.0)
    literal()
    slow_imc = build_imc(study, system, mpc, ident, scenario="adaptive")
    slow = run_case(study, system, case, slow_imc, t_end=20.0)
    if redesigns:                                             # redesign and replay exercised
        assert fast_imc.n_redesigns_ > 0 and len(fast_imc.models_) > 1
    assert [u.decision for u in fast_imc.model_updates_] == \
        [u.decision for u in slow_imc.model_updates_]
    assert [u.redesign for u in fast_imc.model_updates_] == \
        [u.redesign for u in slow_imc.model_updates_]
    for name in ("df", "dPg", "dPm", "dPtie", "ace", "u"):
        np.testing.assert_array_equal(getattr(fast, name), getattr(slow, name), err_msg=name)
    for key in ("imc/disturbance_estimate", "model/parameters"):
        np.testing.assert_array_equal(fast.extras[key].values, slow.extras[key].values,
                                      err_msg=key)


def test_memoised_plant_follows_a_changed_system(three_area):
    # The cache is keyed on the matrices: a changed system gets its own discretisation.
    changed = three_area.with_areas(inertia_2h=[0.2, 0.3, 0.25])
    for system in (three_area, changed, three_area):
        Ad, Bd, C = closed_loop._discrete_plant(system, 0.1)
        ref_Ad, ref_Bd, ref_C = _uncached_plant(system, 0.1)
        np.testing.assert_array_equal(Ad, ref_Ad)
        np.testing.assert_array_equal(Bd, ref_Bd)
        np.testing.assert_array_equal(C, ref_C)
