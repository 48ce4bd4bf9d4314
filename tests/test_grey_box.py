"""The grey-box ΔPc model on closed-loop case-I data: the data are exactly the model's,
its fast predictor equals the plain recursion, and what the run length buys, against the
true plant and against the Cramér-Rao bound.

Independent references: the simulator's trace (the true discrete plant with the true
load), the analytic variance a²/3 of the uniform load noise, the system's own matrices
built from the parameters, a plain numpy recursion and the step responses of the true
plant.
"""

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import lfc
from lfc.analysis.model_error import identification_data
from lfc.ident import AREA_PARAMETERS, GreyBoxAreaModel
from lfc.ident.grey_box import _predictor_responses
from lfc.model.discretise import zoh
from lfc.study import adaptation
from lfc.study.build import build_controller
from lfc.study.config import load_study
from lfc.study.runs import run_case

TS = 0.1
STUDY = load_study("data/experiments/ch4.toml")
SYSTEM = lfc.model.load_system("data/systems/three_area.toml")


@pytest.fixture(scope="module")
def case_i_run():
    """Case I (0.2 pu step + uniform noise of at most 0.1 pu), Laguerre MPC, 300 s."""
    return run_case(STUDY, SYSTEM, "pem_I", build_controller(SYSTEM, STUDY, "mpc_pem"),
                    seed=0, t_end=300.0)


# ----------------------------------------------------------------------------- the data
def test_case_i_data_are_the_discrete_model_driven_by_the_true_load(case_i_run):
    trace = case_i_run
    u, y = identification_data(trace, TS, model_input="control")
    k = int(round(TS / 0.01))
    # ΔPc and the load are held over each controller sample (no intra-sample motion) ...
    for signal in (trace.u, trace.dPL):
        blocks = signal[:3000].reshape(300, k, 3)
        assert np.max(np.abs(blocks - blocks[:, :1])) == 0.0
    # ... row k of u is the ΔPc held over [t_k, t_k+1), y the Δf sampled at t_k ...
    np.testing.assert_array_equal(u[:, :3], trace.u[::k])
    np.testing.assert_array_equal(u[:, 3], 1.0)
    np.testing.assert_array_equal(y, trace.df[::k])
    # ... so the ZOH model at 0.1 s with the true load reproduces the trace to round-off.
    gb = GreyBoxAreaModel(system=SYSTEM, sample_time=TS)
    Ad, Bc, Bl, C = gb._discrete(np.zeros(15))
    x = np.stack([trace.dPg, trace.dPm, trace.df, trace.dPtie], axis=2)[::k].reshape(-1, 12)
    load = trace.dPL[::k]
    np.testing.assert_allclose(x[1:], x[:-1] @ Ad.T + u[:-1, :3] @ Bc.T + load[:-1] @ Bl.T,
                               rtol=0, atol=1e-12)
    np.testing.assert_array_equal(x @ C.T, y)


def test_case_i_innovations_at_the_truth_are_the_load_noise(case_i_run):
    # At the true parameters the Kalman predictor's errors are the innovations C Bl,d w[k]:
    # white, with the covariance (a²/3) C Bl,d Bl,d^T C^T of the uniform noise on [-a, a].
    u, y = identification_data(case_i_run, TS, model_input="control")
    gb = GreyBoxAreaModel(system=SYSTEM, sample_time=TS)
    theta = np.zeros(15)
    Ad, Bc, Bl, C = gb._discrete(theta)
    e = gb._projected(theta, u, y, gb._gain(theta))[0].reshape(-1, 3)[20:]
    expected = 0.1 ** 2 / 3 * (C @ Bl) @ (C @ Bl).T
    lam = e.T @ e / len(e)
    np.testing.assert_allclose(np.diag(lam), np.diag(expected), rtol=0.08)
    assert np.max(np.abs(lam - expected)) < 0.08 * np.max(np.diag(expected))
    for i in range(3):
        lag1 = np.corrcoef(e[1:, i], e[:-1, i])[0, 1]
        assert abs(lag1) < 4 / np.sqrt(len(e))              # white


def test_case_i_criterion_at_the_truth_exceeds_the_minimum_only_by_noise(case_i_run):
    # V(θ0) − V(θ̂) is asymptotically a weighted χ² with 15 degrees of freedom (x0 and the
    # loads are projected out at both points), each weight at most the largest innovation
    # variance: a misaligned predictor or a wrong noise model would put the truth far
    # above the minimum.
    from scipy.stats import chi2
    u, y = identification_data(case_i_run, TS, model_input="control")
    gb = GreyBoxAreaModel(system=SYSTEM, sample_time=TS, max_nfev=40).fit(u, y)

    def criterion(theta):
        return gb._projected(theta, u, y, gb._gain(theta))[0]

    e0, e_hat = criterion(np.zeros(15)), criterion(gb.theta_)
    largest = np.max(np.mean(e_hat.reshape(-1, 3) ** 2, axis=0))
    excess = (e0 @ e0 - e_hat @ e_hat) / largest
    assert -chi2.ppf(0.999, 15) < excess < chi2.ppf(0.999, 15)
    # The same with ΔPc one sample late (the held input attributed to the next sample):
    late = np.vstack([u[:1], u[:-1]])
    late[:, 3] = 1.0
    e_late = gb._projected(np.zeros(15), late, y, gb._gain(np.zeros(15)))[0]
    assert (e_late @ e_late - e_hat @ e_hat) / largest > chi2.ppf(0.999, 15)


# ----------------------------------------------------------------------------- speed paths
@settings(max_examples=25, deadline=None)
@given(theta=st.lists(st.floats(-1.0, 1.0), min_size=15, max_size=15),
       names=st.lists(st.sampled_from(AREA_PARAMETERS), min_size=1, max_size=5, unique=True))
def test_fast_discrete_model_equals_the_one_built_by_the_system(theta, names):
    theta = np.array(theta)[:3 * len(names)]
    gb = GreyBoxAreaModel(system=SYSTEM, sample_time=TS, parameters=names)
    values = {name: list(SYSTEM.parameter(name) * np.exp(theta[3 * j:3 * j + 3]))
              for j, name in enumerate(names)}
    A, Bc, Bl, _ = SYSTEM.with_areas(**values).matrices()
    Ad, Bd = zoh(A, np.hstack([Bc, Bl]), TS)
    fast = gb._discrete(theta)
    for got, want in zip(fast, (Ad, Bd[:, :3], Bd[:, 3:])):
        np.testing.assert_allclose(got, want, rtol=1e-11, atol=1e-14)
    np.testing.assert_array_equal(fast[3], SYSTEM.matrices()[3][3:6])   # the Δf outputs


@settings(max_examples=20, deadline=None)
@given(seed=st.integers(0, 2 ** 32 - 1), n_extra=st.integers(0, 2))
def test_compiled_predictor_equals_the_plain_recursion(seed, n_extra):
    rng = np.random.default_rng(seed)
    n, n_x, N = 3, 12, 40
    F = rng.standard_normal((n_x, n_x))
    F *= 0.95 / np.max(np.abs(np.linalg.eigvals(F)))
    drive, Bl = rng.standard_normal((N, n_x)), rng.standard_normal((n_x, n))
    w = rng.standard_normal((N, n_extra))
    rows = 4 * np.arange(n) + 2
    # The recursion of the docstring, column by column, in numpy.
    X = np.zeros((n_x, n_x + n * n_extra + 1))
    X[:, :n_x] = np.eye(n_x)
    want = np.empty((N, n, X.shape[1]))
    for k in range(N):
        want[k] = X[rows]
        forcing = np.zeros_like(X)
        forcing[:, -1] = drive[k]
        for a in range(n):
            for e in range(n_extra):
                forcing[:, n_x + a * n_extra + e] = w[k, e] * Bl[:, a]
        X = F @ X + forcing
    got = _predictor_responses(F, drive, Bl, w, rows)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-12)


def test_slow_path_of_the_physical_matrices_gives_the_same_model():
    gb = GreyBoxAreaModel(system=SYSTEM, sample_time=TS)
    theta = 0.2 * np.sin(np.arange(15.0))
    fast = gb._discrete(theta)
    key = gb._structure_cache[0]
    gb._structure_cache = (key, None)          # as if the structure were not monomial
    for a, b in zip(fast, gb._discrete(theta)):
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-14)


# ----------------------------------------------------------------------------- run length
def test_case_i_error_falls_with_the_run_length_and_the_bound_tells_how_long():
    res = adaptation.grey_box_identifiability(STUDY, SYSTEM, "mpc_pem", "pem_I", "pem_III",
                                              [30.0, 300.0], 15.0, seeds=(0, 1, 2),
                                              bound_lengths=[1200.0])
    assert 0.01 < res.reference < 0.02                      # the case-III mismatch, ~1.5 %
    rows = {r[0]: r for r in res.rows}
    mean30, mean300 = float(rows["30"][5]), float(rows["300"][5])
    # The fitted model's error to the true plant (seed mean) falls with the run length ...
    assert mean300 < 0.7 * mean30
    # ... and so does the bound, as 1/sqrt(T) once the Fisher information grows linearly:
    b = res.bounds
    assert b[30.0] > b[300.0] > b[1200.0]
    assert 0.4 < b[1200.0] / b[300.0] < 0.65                # sqrt(300/1200) = 0.5
    # Neither is below the reference within these lengths: the bound needs far longer runs.
    assert mean300 > res.reference and b[1200.0] > res.reference
    assert res.longest == 1200.0
    assert res.needed_length == pytest.approx(1200.0 * (b[1200.0] / res.reference) ** 2)
    assert res.needed_length > 5000.0
    assert rows[res.rows[-1][0]][-1] == "bound"
    # The bounded fit is not worse than an unbiased estimator could be, within sampling.
    assert mean300 < 2.0 * b[300.0]
    # Which parameters limit it: D is the least identifiable (relative std > 20 %).
    bound_rows = {r[0]: r for r in adaptation.grey_box_parameter_bound_rows(res)}
    d_std = [float(v.rstrip(" %")) for v in bound_rows["damping"][1].split(",")]
    h_std = [float(v.rstrip(" %")) for v in bound_rows["inertia_2h"][1].split(",")]
    assert min(d_std) > 20.0 and max(h_std) < 10.0


# ----------------------------------------------------------------------------- bad inputs
def test_cramer_rao_bound_refuses_bad_inputs(case_i_run):
    u, y = identification_data(case_i_run, TS, model_input="control")
    gb = GreyBoxAreaModel(system=SYSTEM, sample_time=TS)
    with pytest.raises(ValueError, match="'theta' parameter of GreyBoxAreaModel.cramer_rao"):
        gb.cramer_rao_bound(u[:300], y[:300], theta=np.zeros(4))
    with pytest.raises(ValueError, match="'theta' parameter"):
        gb.cramer_rao_bound(u[:300], y[:300], theta=np.full(15, np.nan))
    with pytest.raises(ValueError, match="'u' and 'y' parameters of GreyBoxAreaModel"):
        gb.cramer_rao_bound(u[:300, :2], y[:300])
    with pytest.raises(ValueError, match="at least"):
        gb.cramer_rao_bound(u[:5], y[:5])
    with pytest.raises(ValueError, match="no innovation noise"):
        gb.cramer_rao_bound(np.zeros((300, 4)), np.zeros((300, 3)))
