"""The compiled IMC loop (lfc.control.imc_compiled) against two independent references.

- The generic Python loop, ``simulate(..., path="generic")``, which calls ``IMC.step`` at
  every sample: same trace to <= 1e-12 on every signal (or, where an ill-conditioned
  identification amplifies rounding, within 10 times the generic path's own change under a
  one-ulp change of the load, see :func:`_close`), same adaptation decisions and the same
  trace extras, for the static and adaptive IMC with every identifier of chapter 4,
  both model inputs, both measurements, F = 1 and F != 1, the redesign of scenario 2, and
  control limits and generation-rate constraint.
- python-control: with a fixed internal model, the sampled ``"sample"``-measurement IMC-PI
  loop is one discrete LTI system (plant ZOH at Ts, model, filter, PI); its
  ``forced_response`` to a step load gives ΔPc and Δf at the controller samples.
"""

from pathlib import Path

import control
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import lfc
from lfc.control import Constraints, LaguerreMPC
from lfc.control.imc import IMC, nominal_internal_model
from lfc.control.pi import PI
from lfc.ident import LeastSquares
from lfc.model.discretise import zoh
from lfc.model.system import frequency_output_matrix
from lfc.sim.compiled import LinearLaw
from lfc.sim.disturbance_base import Disturbance
from lfc.study.build import build_imc
from lfc.study.config import load_study
from lfc.study.runs import case_disturbance, case_plant

ROOT = Path(__file__).resolve().parents[1]
SIGNALS = ("df", "dPg", "dPm", "dPtie", "ace", "u")
TS = 0.1


@pytest.fixture(scope="module")
def ch4():
    system = lfc.load_system(ROOT / "data" / "systems" / "three_area.toml")
    return system, load_study(ROOT / "data" / "experiments" / "ch4.toml",
                              n_areas=system.n_areas)


class OneUlp(Disturbance):
    """``base`` scaled by 1 + 2⁻⁵²: the same load perturbed at the rounding level."""

    def __init__(self, base):
        self.base, self.n_areas = base, base.n_areas

    def sample(self, t):
        return self.base.sample(t) * (1.0 + 2.0 ** -52)

    def describe(self):
        return self.base.describe()


def both_paths(make, system, dist, t_end, **plant_options):
    """(trace, imc) of the generic path, of the compiled path, and of the generic path
    under the load perturbed by one ulp (the reference's own sensitivity to rounding)."""
    out = []
    for path, load in (("generic", dist), ("compiled", dist), ("generic", OneUlp(dist))):
        imc = make()
        trace = lfc.simulate(system, imc, load, t_end=t_end, path=path, **plant_options)
        assert trace.metadata["path"] == path
        out.append((trace, imc))
    return out


def _close(actual, desired, perturbed, what):
    """|actual − desired| <= max(1e-12 (1 + |desired|), 10 |perturbed − desired|).

    The compiled plant step sums in another order than the generic one's BLAS products,
    so the two paths differ at the rounding level (1e-15 in the data). Where an
    identification is ill-conditioned (a 50-sample first fit, a Kalman or grey-box update)
    it amplifies any rounding-level change of its data: the generic path itself then moves
    by as much under a one-ulp change of the load (measured: compiled/perturbed ratio <= 3
    over the chapter-4 runs). Any real error (a sample or a row out of place) is >= 1e-6.
    """
    actual, desired, perturbed = (np.asarray(v, dtype=float) for v in
                                  (actual, desired, perturbed))
    assert actual.shape == desired.shape, what
    error = float(np.max(np.abs(actual - desired), initial=0.0))
    sensitivity = float(np.max(np.abs(perturbed - desired), initial=0.0)) \
        if perturbed.shape == desired.shape else np.inf
    bound = max(1e-12 * (1.0 + float(np.max(np.abs(desired), initial=0.0))),
                10.0 * sensitivity)
    assert error <= bound, f"{what}: compiled differs by {error:.3g} > {bound:.3g}"


def assert_same_run(generic, compiled, perturbed):
    (g, g_imc), (c, c_imc), (p, _) = generic, compiled, perturbed
    for name in SIGNALS:
        _close(getattr(c, name), getattr(g, name), getattr(p, name), name)
    assert [u.decision for u in c_imc.model_updates_] == \
        [u.decision for u in g_imc.model_updates_]
    assert [u.redesign for u in c_imc.model_updates_] == \
        [u.redesign for u in g_imc.model_updates_]
    assert [u.t for u in c_imc.model_updates_] == [u.t for u in g_imc.model_updates_]
    assert [t for t, _ in c_imc.models_] == [t for t, _ in g_imc.models_]
    assert c_imc.n_redesigns_ == g_imc.n_redesigns_
    assert set(c.extras) == set(g.extras)
    for key, series in g.extras.items():
        np.testing.assert_allclose(c.extras[key].t, series.t, rtol=0, atol=1e-12, err_msg=key)
        other = p.extras[key].values if key in p.extras else np.nan
        _close(c.extras[key].values, series.values, other, key)
    _close(c_imc.model.A, g_imc.model.A, perturbed[1].model.A, "model.A")


# (case, inner MPC, identifier, scenario, [imc] overrides): every identifier of chapter 4,
# both model inputs and measurements, F = 1 and F != 1, static and adaptive controller,
# bumpless (the file's default, with the IMC-loop check when F != 1) and plain switching.
CH4_RUNS = [
    ("pem_I", "mpc_pem", None, "static", {}),
    ("pem_I", "mpc_pem", None, "static",
     dict(filter_time_constant=0.5, measurement="sample", model_input="control")),
    ("pem_I", "mpc_pem", "ls", "adaptive", dict(filter_time_constant=0.5)),
    ("pem_I", "mpc_pem", "ls", "adaptive",
     dict(filter_time_constant=0.5, switching="plain", loop_check=False)),
    ("pem_II", "mpc_pem", "rls", "static", dict(measurement="sample")),
    ("pem_III", "mpc_pem", "pem", "adaptive", {}),
    ("pem_I", "mpc_pem", "pem", "static", dict(filter_time_constant=0.5)),
    ("elm_I", "mpc_elm", "elm", "adaptive", {}),
    ("pem_I", "mpc_pem", "kalman", "adaptive",
     dict(filter_time_constant=0.3, measurement="sample")),
    ("pem_III", "mpc_pem", "grey_box", "adaptive", dict(model_input="control")),
]


@pytest.mark.parametrize("case, mpc, ident, scenario, overrides", CH4_RUNS)
def test_compiled_imc_equals_the_generic_loop(ch4, case, mpc, ident, scenario, overrides):
    system, study = ch4
    spec = study.case(case)
    plant = case_plant(system, spec)
    dist = case_disturbance(study, spec, system.n_areas, 0)
    runs = both_paths(lambda: build_imc(study, system, mpc, ident, scenario=scenario,
                                        **overrides), plant, dist, t_end=10.0)
    assert_same_run(*runs)
    imc = runs[1][1]
    if ident is not None:
        assert len(imc.model_updates_) == 6
    if scenario == "adaptive" and ident != "elm":     # today every ELM model is unstable
        assert any(u.redesign is not None for u in imc.model_updates_)
    if case == "pem_III" and ident == "pem":
        assert imc.n_redesigns_ > 0                     # a redesign changed the inner law


@pytest.mark.parametrize("model_input", ["net_power", "control"])
@pytest.mark.parametrize("measurement", ["interval_mean", "sample"])
def test_limits_and_rate_constraint_with_an_adaptive_pi(three_area, model_input,
                                                        measurement):
    # Tight control limits saturate the PI (its conditional integration acts) and, with a
    # ΔPc-driven model, make the requested and the applied ΔPc differ at the updates.
    dist = lfc.disturbance.step([0.2, 0.1, 0.15]) + \
        lfc.disturbance.noise(0.05, seed=3, n_areas=3)

    def make():
        return IMC(PI(three_area, sample_time=TS),
                   nominal_internal_model(three_area, TS, model_input), three_area.bias,
                   model_input=model_input, measurement=measurement,
                   identifier=LeastSquares(window=100), warmup=3.0,
                   filter_time_constant=0.4)

    runs = both_paths(make, three_area, dist, t_end=8.0, control_limits=(-0.08, 0.08),
                      generation_rate_limit=0.5)
    assert_same_run(*runs)
    assert np.max(np.abs(runs[1][0].u)) == pytest.approx(0.08)     # the limit was active


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(tau=st.sampled_from([0.0, 0.2, 1.5]), model_input=st.sampled_from(["net_power",
                                                                          "control"]),
       measurement=st.sampled_from(["interval_mean", "sample"]),
       seed=st.integers(0, 2 ** 16), step=st.floats(-0.3, 0.3),
       update_period=st.sampled_from([0.5, 1.0]))
def test_compiled_equals_generic_property(tau, model_input, measurement, seed, step,
                                          update_period):
    system = lfc.load_system(ROOT / "data" / "systems" / "three_area.toml")
    dist = lfc.disturbance.step([step, -0.5 * step, 0.1]) + \
        lfc.disturbance.noise(0.05, seed=seed, n_areas=3)

    def make():
        return IMC(PI(system, sample_time=TS), nominal_internal_model(system, TS, model_input),
                   system.bias, model_input=model_input, measurement=measurement,
                   identifier=LeastSquares(window=60), warmup=2.0,
                   update_period=update_period, filter_time_constant=tau)

    assert_same_run(*both_paths(make, system, dist, t_end=6.0))


def imc_pi_closed_loop(system, model, bias, gain, pi, model_input):
    """The sampled IMC-PI loop with the ``"sample"`` measurement as one LTI system.

    State at sample j: plant x_j, internal-model state x̂_j (already advanced), filtered
    estimate F d̂_{j-1}, PI integral I_j; input the load ΔPL (held over the sample);
    outputs ΔPc_j and Δf_j. The plant is the ZOH of (3.12) at Ts; the rest is (4.29)-(4.31).
    """
    n = system.n_areas
    A, Bc, Bl, _ = system.matrices()
    Ad, Bd = zoh(A, np.hstack([Bc, Bl]), TS)
    Bcd, Bld = Bd[:, :n], Bd[:, n:]
    Am, Bm, Cm = (np.asarray(M) for M in (model.A, model.B, model.C))
    nx, nm = 4 * n, Am.shape[0]
    C_df = frequency_output_matrix(n)
    C_tie = np.zeros((n, nx))
    C_tie[np.arange(n), 4 * np.arange(n) + 3] = 1.0
    C_pm = np.zeros((n, nx))
    C_pm[np.arange(n), 4 * np.arange(n) + 1] = 1.0
    size = nx + nm + 2 * n
    X, XM, F, I = (slice(0, nx), slice(nx, nx + nm), slice(nx + nm, nx + nm + n),
                   slice(nx + nm + n, size))

    def rows(width):
        return np.zeros((width, size))
    y_model = rows(n)
    y_model[:, XM] = Cm
    d_hat = rows(n)
    d_hat[:, X] = C_df
    d_hat -= y_model
    filtered = rows(n)
    filtered[:, F] = np.eye(n)
    filtered += gain * (d_hat - filtered)                        # F d̂_j
    ace = rows(n)
    ace[:, X] = C_tie
    ace += np.diag(bias) @ (y_model + filtered)                   # ACE_seen (3.11)
    u = np.diag(pi.proportional_gain) @ ace
    u[:, I] += np.diag(pi.integral_gain)
    p = u if model_input == "control" else np.hstack(
        [C_pm - C_tie, np.zeros((n, size - nx))])
    Acl = np.zeros((size, size))
    Acl[X] = Ad @ np.eye(size)[X] + Bcd @ u
    Acl[XM] = Am @ np.eye(size)[XM] + Bm @ p
    Acl[F] = filtered
    Acl[I] = np.eye(size)[I] + TS * ace
    Bcl = np.zeros((size, n))
    Bcl[X] = Bld
    return control.ss(Acl, Bcl, np.vstack([u, np.hstack([C_df, np.zeros((n, size - nx))])]),
                      np.zeros((2 * n, n)), TS)


@pytest.mark.parametrize("model_input", ["net_power", "control"])
@pytest.mark.parametrize("tau", [0.0, 0.8])
def test_static_imc_pi_equals_the_python_control_closed_loop(three_area, model_input, tau):
    # A deliberately mismatched internal model (the plant's inertia changed), so that the
    # model and the filter both matter.
    model = nominal_internal_model(three_area.with_areas(inertia_2h=[0.25, 0.3, 0.2]), TS,
                                   model_input)
    pi = PI(three_area, sample_time=TS)
    imc = IMC(pi, model, three_area.bias, model_input=model_input, measurement="sample",
              filter_time_constant=tau)
    load = np.array([0.2, -0.1, 0.05])
    trace = lfc.simulate(three_area, imc, lfc.disturbance.step(load), t_end=20.0)
    assert trace.metadata["path"] == "compiled"
    loop = imc_pi_closed_loop(three_area, model, three_area.bias, imc._filter_gain(), pi,
                              model_input)
    n_samples = 201
    response = control.forced_response(loop, T=np.arange(n_samples) * TS,
                                       U=np.tile(load, (n_samples, 1)).T)
    samples = np.arange(n_samples) * 10
    np.testing.assert_allclose(trace.u[samples], response.outputs[:3].T, rtol=0, atol=1e-10)
    np.testing.assert_allclose(trace.df[samples], response.outputs[3:].T, rtol=0, atol=1e-10)
    assert np.max(np.abs(trace.u)) > 0.1


def test_fallbacks_to_the_generic_loop(three_area):
    model = nominal_internal_model(three_area, TS)
    dist = lfc.disturbance.step([0.1] * 3)
    # An inner controller whose law is not a LinearLaw: the constrained Laguerre MPC.
    constrained = LaguerreMPC(three_area, a=0.3, N=4, prediction_horizon=30, sample_time=TS,
                              constraints=Constraints(du_max=2e-3, du_min=-2e-3))
    assert not isinstance(constrained.linear_law(), LinearLaw)
    imc = IMC(constrained, model, three_area.bias)
    assert imc.linear_law() is None
    assert lfc.simulate(three_area, imc, dist, t_end=1.0).metadata["path"] == "generic"
    # An unconstrained one runs compiled.
    imc = IMC(LaguerreMPC(three_area, a=0.3, N=4, prediction_horizon=30, sample_time=TS),
              model, three_area.bias)
    assert lfc.simulate(three_area, imc, dist, t_end=1.0).metadata["path"] == "compiled"

    # A subclass that changes the law.
    class Shifted(IMC):
        def _compute(self, t, m):
            return super()._compute(t, m) + 0.01

    imc = Shifted(PI(three_area, sample_time=TS), model, three_area.bias)
    assert imc.linear_law() is None
    assert lfc.simulate(three_area, imc, dist, t_end=1.0).metadata["path"] == "generic"
    with pytest.raises(ValueError, match="'path' parameter of simulate is 'compiled'"):
        lfc.simulate(three_area, imc, dist, t_end=1.0, path="compiled")


def test_divergence_is_reported_like_the_generic_loop(three_area):
    # A PI with the wrong sign diverges; both paths stop with the same message.
    model = nominal_internal_model(three_area, TS)
    messages = []
    for path in ("generic", "compiled"):
        imc = IMC(PI(three_area, sample_time=TS, integral_gain=[3.0] * 3), model,
                  three_area.bias, filter_time_constant=0.5)
        with pytest.raises(lfc.sim.SimulationDiverged) as info:
            lfc.simulate(three_area, imc, lfc.disturbance.step([0.1] * 3), t_end=600.0,
                         path=path)
        messages.append(str(info.value))
    assert messages[0] == messages[1]
