"""Tests of the chapter-4 helpers added to lfc.cases (identification data, held-out fit,
seed runs, claim verdicts), against hand-built data and known systems."""

import numpy as np
import pytest

from lfc.study.cases import (Comparison, claim_verdict, held_out_fit, identification_data,
                       load_study, run_case, run_seeds)
from lfc.study.experiments import build_controller
from lfc.ident import LeastSquares
from lfc.analysis.stats import Interval
from lfc.model import load_system
from lfc.sim import SIGNALS, Trace

from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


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
    u, y = identification_data(trace, 0.1)
    assert u.shape == (60, 4) and y.shape == (60, 3)
    np.testing.assert_allclose(u[:, :3], trace.dPm[::10] - trace.dPtie[::10])
    np.testing.assert_array_equal(u[:, 3], 1.0)
    u2, _ = identification_data(trace, 0.1, intercept=False)
    assert u2.shape == (60, 3)
    with pytest.raises(ValueError, match="sample_time"):
        identification_data(trace, 0.015)


def test_held_out_fit_recovers_known_arx():
    train, A, B = _arx_trace(1)
    validate, _, _ = _arx_trace(2)
    res = held_out_fit(LeastSquares(), train, validate, 0.1, intercept=False)
    np.testing.assert_allclose(res["identifier"].A_, A, atol=1e-9)
    np.testing.assert_allclose(res["identifier"].B_, B, atol=1e-9)
    np.testing.assert_allclose(res["predict"], 100.0, atol=1e-6)
    np.testing.assert_allclose(res["simulate"], 100.0, atol=1e-6)


def test_run_seeds_equals_run_case():
    system = load_system(REPO / "data/systems/three_area.toml")
    study = load_study(REPO / "data/experiments/ch4.toml")
    spec = study["controllers"]["mpc_pem"]
    out = run_seeds(study, system, "pem_I", lambda s: build_controller(system, spec), [3, 4],
                    t_end=2.0, keep_trace=4)
    direct = run_case(study, system, "pem_I", build_controller(system, spec), seed=4, t_end=2.0)
    np.testing.assert_array_equal(out["trace"].df, direct.df)
    assert len(out["metrics"]) == 2 and out["metrics"][0]["iae"].shape == (3,)
    assert out["metrics"][0]["iae"][0] != out["metrics"][1]["iae"][0]  # seeds differ


def _cmp(metric, area, low, high):
    iv = Interval((low + high) / 2, low, high, 20)
    return Comparison(metric, area, iv, iv, iv)


def test_claim_verdict_all_and_most():
    comps = [_cmp("x", 0, -2, -1), _cmp("x", 1, -1, 0.5), _cmp("x", 2, -3, -0.1)]
    cells = [("x", 0), ("x", 1), ("x", 2)]
    assert claim_verdict(comps, cells, -1) == ("not confirmed", 2, 3)
    assert claim_verdict(comps, cells, -1, at_least=2) == ("confirmed", 2, 3)
    assert claim_verdict(comps, cells, +1) == ("not confirmed", 0, 3)
    with pytest.raises(ValueError, match="no comparison"):
        claim_verdict(comps, [("y", 0)], -1)


def test_seeds_intercept_and_controller_factory():
    from pathlib import Path

    import lfc
    from lfc.study import cases
    from lfc.control import LaguerreMPC
    from lfc.control.imc import IMC

    root = Path(__file__).resolve().parents[1]
    study = cases.load_study(root / "data" / "experiments" / "ch4.toml")
    system = lfc.load_system(root / "data" / "systems" / "three_area.toml")
    assert cases.case_seeds(study, "pem_I", range(5)) == [0, 1, 2, 3, 4]
    assert cases.case_seeds(study, "pem_III", range(5)) == [0]       # deterministic case
    assert cases.uses_intercept(study, "ls") and not cases.uses_intercept(study, "elm")
    plain = cases.controller_factory(study, system, "mpc_pem")(3)
    imc = cases.controller_factory(study, system, "mpc_pem", "ls", scenario="static")(3)
    assert type(plain) is LaguerreMPC and isinstance(imc, IMC) and imc.intercept
    assert not cases.build_imc(study, system, "mpc_elm", "elm").intercept
