"""lfc.study.runs and lfc.study.claims against hand-built data and known systems: the
identification data, a held-out fit of a known ARX model, seed runs, the IMC's update
history read by name, and claim verdicts."""

from pathlib import Path

import numpy as np
import pytest

from lfc.analysis.stats import Interval
from lfc.control import LaguerreMPC
from lfc.control.imc import IMC
from lfc.ident import LeastSquares
from lfc.analysis.model_error import identification_data
from lfc.sim import SIGNALS, Trace
from lfc.study.build import build_controller, controller_factory
from lfc.study.claims import Claim, claim_verdict, published_support, required_cells
from lfc.study.config import load_study
from lfc.study.runs import (Comparison, ModelUpdate, SeedRuns, accepted_fraction,
                            held_out_fit, internal_model_diagonals,
                            model_updates, representative_seed, run_case, run_seeds)

REPO = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def study():
    return load_study(REPO / "data/experiments/ch4.toml", n_areas=3)


def _arx_trace(seed, n=600, dt=0.01):
    """A trace whose 0.1-s samples follow a known first-order ARX model exactly."""
    rng = np.random.default_rng(seed)
    A = np.diag([0.9, 0.8, 0.7])
    B = np.diag([0.5, 0.4, 0.3])
    k = 10
    m = n // k
    p = rng.uniform(-1, 1, (m, 3))
    y = np.zeros((m, 3))
    for i in range(m - 1):
        y[i + 1] = A @ y[i] + B @ p[i]
    sig = {name: np.zeros((n, 3)) for name in SIGNALS}
    sig["df"] = np.repeat(y, k, axis=0)
    sig["dPtie"] = rng.normal(size=(n, 3))
    sig["dPm"] = np.repeat(p, k, axis=0) + sig["dPtie"]
    return Trace(np.arange(n) * dt, **sig, metadata={"dt": dt}), A, B


def test_identification_data_samples_net_power():
    trace, _, _ = _arx_trace(0)
    u, y = identification_data(trace, 0.1, measurement="sample")
    assert u.shape == (60, 4) and y.shape == (60, 3)
    np.testing.assert_allclose(u[:, :3], trace.dPm[::10] - trace.dPtie[::10])
    np.testing.assert_array_equal(u[:, 3], 1.0)
    u2, _ = identification_data(trace, 0.1, measurement="sample", intercept=False)
    assert u2.shape == (60, 3)
    with pytest.raises(ValueError, match="sample_time"):
        identification_data(trace, 0.015)


def test_held_out_fit_recovers_known_arx():
    train, A, B = _arx_trace(1)
    validate, _, _ = _arx_trace(2)
    # the ARX holds at the sampling instants: the sampled measurement recovers it exactly
    res = held_out_fit(LeastSquares(), train, validate, 0.1, intercept=False,
                       measurement="sample")
    np.testing.assert_allclose(res.identifier.A_, A, atol=1e-9)
    np.testing.assert_allclose(res.identifier.B_, B, atol=1e-9)
    np.testing.assert_allclose(res.predict, 100.0, atol=1e-6)
    np.testing.assert_allclose(res.simulate, 100.0, atol=1e-6)
    assert res.spectral_radius == pytest.approx(0.9) and res.samples == 60


def test_run_seeds_equals_run_case(study, three_area):
    out = run_seeds(study, three_area, "pem_I",
                    lambda s: build_controller(three_area, study, "mpc_pem"), [3, 4],
                    t_end=2.0, keep_trace=4)
    direct = run_case(study, three_area, "pem_I", build_controller(three_area, study, "mpc_pem"),
                      seed=4, t_end=2.0)
    assert isinstance(out, SeedRuns) and out.seeds == [3, 4]
    np.testing.assert_array_equal(out.trace.df, direct.df)
    assert len(out.metrics) == 2 and out.metrics[0]["iae"].shape == (3,)
    assert out.metrics[0]["iae"][0] != out.metrics[1]["iae"][0]  # seeds differ
    x = out.per_run("iae")
    assert representative_seed(out, "iae") == out.seeds[int(np.argmin(np.abs(x - np.median(x))))]


def test_controller_factory(study, three_area):
    plain = controller_factory(study, three_area, "mpc_pem")(3)
    imc = controller_factory(study, three_area, "mpc_pem", "ls", scenario="static")(3)
    assert type(plain) is LaguerreMPC and isinstance(imc, IMC) and imc.intercept
    with pytest.raises(ValueError, match="identifiers.nope"):
        controller_factory(study, three_area, "mpc_pem", "nope", scenario="static")


def test_model_updates_by_name_and_diagonals(study, three_area):
    # A short adaptive run: every update is a ModelUpdate read by name, and the accepted ones
    # are the not-frozen ones; the diagonals come from the flat A, B of the trace.
    imc = controller_factory(study, three_area, "mpc_pem", "ls", scenario="static")(0)
    trace = run_case(study, three_area, "pem_I", imc, seed=0, t_end=8.0)
    updates = model_updates(imc)
    assert updates and all(isinstance(u, ModelUpdate) for u in updates)
    assert [u.t for u in updates] == [e.t for e in imc.model_updates_]
    assert accepted_fraction(imc) == sum(not u.frozen for u in updates) / len(updates)
    assert accepted_fraction(imc) > 0      # a valid configuration adapts
    t, a, b = internal_model_diagonals(trace.extras["model/parameters"], 3)
    last = updates[-1].parameters
    np.testing.assert_array_equal(a[-1], np.diag(last[:9].reshape(3, 3)))
    np.testing.assert_array_equal(b[-1], np.diag(last[9:].reshape(3, 3)))
    with pytest.raises(ValueError, match="2-area"):
        internal_model_diagonals(trace.extras["model/parameters"], 2)


def _cmp(metric, area, low, high, case=None):
    iv = Interval((low + high) / 2, low, high, 20)
    return Comparison(metric, area, iv, iv, iv, case)


def test_claim_verdict_all_most_some():
    comps = [_cmp("x", 0, -2, -1), _cmp("x", 1, -1, 0.5), _cmp("x", 2, -3, -0.1)]
    cells = [("x", 0), ("x", 1), ("x", 2)]
    assert claim_verdict(comps, cells, -1) == ("not confirmed", 2, 3)
    assert claim_verdict(comps, cells, -1, at_least="most") == ("confirmed", 2, 3)
    assert claim_verdict(comps, cells, +1, at_least="some") == ("not confirmed", 0, 3)
    assert claim_verdict(comps, cells, -1, at_least=2) == ("confirmed", 2, 3)
    assert [required_cells(q, 9) for q in ("all", "most", "some", 4)] == [9, 5, 1, 4]
    with pytest.raises(ValueError, match="no comparison"):
        claim_verdict(comps, [("y", 0)], -1)
    with pytest.raises(ValueError, match="quantifier"):
        required_cells("many", 3)


def test_published_support_counts_printed_signs():
    claim = Claim("smaller", "Table 4.1", (("I", "df_overshoot", 0), ("I", "df_overshoot", 1)), -1)
    table = {("overshoot", "1", "MPC", "I"): 0.2, ("overshoot", "1", "IMC-MPC", "I"): 0.1,
             ("overshoot", "2", "MPC", "I"): 0.2, ("overshoot", "2", "IMC-MPC", "I"): 0.3}
    assert published_support(claim, {"df": table}) == "1/2"
