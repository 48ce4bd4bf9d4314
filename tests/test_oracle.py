"""Oracle bounds: the oracle controllers against independent references (the nominal MPC,
the F = 1 identity of IMC, python-control's load response of the true plant) and the bound
logic against hand-computed cases."""

import control
import numpy as np
import pytest

from lfc.analysis.stats import paired_difference
from lfc.model import load_system
from lfc.study.build import build_controller
from lfc.study.config import ExperimentFileError, load_study
from lfc.study.runs import case_plant, run_case
from lfc.study.oracle import cell_bound, claim_bound, oracle_imc, oracle_mpc

from conftest import ROOT

STUDY = load_study(ROOT / "data/experiments/ch4.toml", n_areas=3)
SYSTEM = load_system(ROOT / "data/systems/three_area.toml")
T_END = 4.0


def _run(controller, case, seed=0):
    return run_case(STUDY, SYSTEM, case, controller, seed=seed, t_end=T_END)


def test_oracle_mpc_without_mismatch_is_the_nominal_mpc_exactly():
    nominal = _run(build_controller(SYSTEM, STUDY, "mpc_pem"), "pem_I", seed=3)
    oracle = _run(oracle_mpc(STUDY, SYSTEM, "pem_I", "mpc_pem"), "pem_I", seed=3)
    for name in ("df", "dPm", "u"):
        np.testing.assert_array_equal(oracle.signal(name), nominal.signal(name))


def test_oracle_mpc_with_mismatch_is_designed_on_the_true_governor():
    # The case-III plant written out from the thesis (Tg +0.01, -0.01, +0.01 s), not read
    # through the study's case_plant that the oracle itself uses.
    tg = SYSTEM.parameter("governor_time_constant") + np.array([0.01, -0.01, 0.01])
    true = SYSTEM.with_areas(governor_time_constant=list(tg))
    np.testing.assert_allclose(case_plant(SYSTEM, STUDY.case("pem_III"))
                               .parameter("governor_time_constant"), tg)
    oracle = oracle_mpc(STUDY, SYSTEM, "pem_III", "mpc_pem")
    nominal = build_controller(SYSTEM, STUDY, "mpc_pem")
    # the gains differ from the nominal design and equal a design made on the true system
    direct = build_controller(true, STUDY, "mpc_pem")
    assert any(not np.allclose(a, b) for a, b in zip(oracle.gains_, nominal.gains_))
    for a, b in zip(oracle.gains_, direct.gains_):
        np.testing.assert_array_equal(a, b)


def test_oracle_imc_with_unit_filter_is_the_mpc():
    mpc = _run(build_controller(SYSTEM, STUDY, "mpc_pem"), "pem_III")
    imc = _run(oracle_imc(STUDY, SYSTEM, "pem_III", "mpc_pem", 0.0), "pem_III")
    np.testing.assert_allclose(imc.df, mpc.df, atol=1e-13, rtol=0)
    np.testing.assert_allclose(imc.u, mpc.u, atol=1e-13, rtol=0)


def test_oracle_imc_disturbance_estimate_is_the_true_load_response():
    """With the true plant as internal model, d̂ = y − ŷ is the response of Δf to the load
    alone; python-control's forced response of the true plant to the 0.2 pu step is the
    independent reference."""
    imc = oracle_imc(STUDY, SYSTEM, "pem_III", "mpc_pem", 0.5)
    trace = _run(imc, "pem_III")
    estimate = imc.extras()["imc/disturbance_estimate"]
    t = np.asarray(estimate.t)
    true = case_plant(SYSTEM, STUDY.case("pem_III"))
    n = true.n_areas
    sys_full = true.state_space()
    load = sys_full[n:2 * n, n:2 * n]            # ΔPL -> Δf (outputs: ACE, Δf, ...)
    response = control.forced_response(load, T=t, U=np.full((n, len(t)), 0.2)).outputs
    np.testing.assert_allclose(np.asarray(estimate.values), response.T, atol=1e-9)
    assert trace.df.shape[1] == n


def test_oracle_rejects_unknown_names_with_one_line():
    with pytest.raises(ExperimentFileError, match=r"ch4.toml: cases.no_such_case: no such case"):
        oracle_mpc(STUDY, SYSTEM, "no_such_case", "mpc_pem")
    with pytest.raises(ExperimentFileError, match=r"ch4.toml: controllers.nope: no such "):
        oracle_mpc(STUDY, SYSTEM, "pem_III", "nope")
    with pytest.raises(ExperimentFileError, match=r"ch4.toml: controllers.nope: no such "):
        oracle_imc(STUDY, SYSTEM, "pem_III", "nope", 0.0)


# -- the bound logic -------------------------------------------------------------------------

def test_cell_bound_against_hand_computed_improvements():
    base = [1.0, 1.0, 1.0]
    oracles = {"a": [0.9, 0.9, 0.9], "b": [1.05, 1.05, 1.05]}
    # the best oracle lowers the metric by 10 %: a published 20 % drop exceeds it ...
    big = cell_bound(base, oracles, published_mpc=1.0, published_imc=0.8, sign=-1, rounding=0)
    assert big.oracle == "a" and big.exceeds
    assert big.oracle_improvement == pytest.approx(0.1)
    assert big.published_improvement == pytest.approx(0.2)
    # ... a published 5 % drop does not
    assert not cell_bound(base, oracles, 1.0, 0.95, -1, rounding=0).exceeds
    # for an increase the other oracle is the best (+5 %)
    up = cell_bound(base, oracles, 1.0, 1.04, +1, rounding=0)
    assert up.oracle == "b" and not up.exceeds
    assert cell_bound(base, oracles, 1.0, 1.06, +1, rounding=0).exceeds


def test_cell_bound_uses_the_optimistic_end_of_the_paired_interval():
    rng = np.random.default_rng(1)
    base = rng.normal(1.0, 0.1, 20)
    oracle = base - 0.01 + rng.normal(0, 0.01, 20)
    b = cell_bound(base, {"o": oracle}, 1.0, 0.98, -1, rounding=0)
    diff = paired_difference(oracle, base)
    assert b.oracle_improvement == pytest.approx(-diff.low / abs(base.mean()))


def test_rounding_allowance_never_makes_a_claim_look_refuted():
    base = [0.5, 0.5]
    same = {"mpc itself": [0.5, 0.5]}              # the oracle can always do nothing
    # a published change of one unit in the 4th decimal is within rounding
    assert not cell_bound(base, same, 0.5000, 0.4999, -1, rounding=1e-4).exceeds
    assert cell_bound(base, same, 0.5000, 0.4990, -1, rounding=1e-4).exceeds


def test_cell_bound_refuses_undefined_metrics():
    with pytest.raises(ValueError, match="baseline metric is not finite"):
        cell_bound([1.0, np.nan], {"o": [1.0, 1.0]}, 1.0, 0.9, -1)
    with pytest.raises(ValueError, match="oracle 'o' has a non-finite"):
        cell_bound([1.0, 1.0], {"o": [1.0, np.inf]}, 1.0, 0.9, -1)
    with pytest.raises(ValueError, match="'sign' parameter"):
        cell_bound([1.0], {"o": [1.0]}, 1.0, 0.9, 0)


def test_claim_bound_counts_cells_against_what_the_claim_needs():
    within = cell_bound([1.0], {"o": [0.9]}, 1.0, 0.95, -1, rounding=0)
    beyond = cell_bound([1.0], {"o": [0.9]}, 1.0, 0.5, -1, rounding=0)
    assert claim_bound([within, within, beyond])[0] == "refuted by the oracle bound"
    assert claim_bound([within, within, beyond], at_least=2)[0] == "within the bound"
    assert claim_bound([within, beyond, beyond], at_least=2) == ("refuted by the oracle bound", 2, 3)
