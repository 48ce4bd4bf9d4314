"""The IMC loop as one LTI recurrence (lfc.analysis.imc_loop), checked against simulate."""

import control
import numpy as np
import pytest

import lfc
from lfc.analysis.imc_loop import imc_closed_loop, imc_loop_radius
from lfc.control.imc import IMC, nominal_internal_model
from lfc.control.laguerre import LaguerreMPC
from lfc.control.pi import PI

TS, DT = 0.1, 0.01
CASES = [("net_power", "sample", "sample"), ("net_power", "interval_mean", "interval_mean"),
         ("control", "sample", "control")]


def inner(system, kind):
    if kind == "pi":
        return PI(system, sample_time=TS)
    return LaguerreMPC(system, a=0.3, N=4, prediction_horizon=61, sample_time=TS,
                       output_weight=1.0, rate_weight=1.0)


def perturbed_model(system, model_input, seed):
    """A stable internal model, off the nominal one by up to ±30 % per entry."""
    model = nominal_internal_model(system, TS, model_input)
    rng = np.random.default_rng(seed)
    A = np.asarray(model.A) * (1 + 0.3 * rng.uniform(-1, 1, model.A.shape))
    radius = np.max(np.abs(np.linalg.eigvals(A)))
    if radius >= 0.999:
        A *= 0.999 / radius
    B = np.asarray(model.B) * (1 + 0.3 * rng.uniform(-1, 1, model.B.shape))
    return control.ss(A, B, model.C, model.D, TS)


@pytest.mark.parametrize("model_input,measurement,loop_input", CASES)
@pytest.mark.parametrize("kind", ["pi", "laguerre"])
def test_recurrence_reproduces_the_simulated_imc(three_area, model_input, measurement,
                                                 loop_input, kind):
    """Iterating z(k+1) = M z + N ΔPL gives simulate's plant state at every sample."""
    model = perturbed_model(three_area, model_input, seed=3)
    tau = 0.5
    imc = IMC(inner(three_area, kind), model, three_area.bias, model_input=model_input,
              measurement=measurement, filter_time_constant=tau)
    load = np.array([0.2, -0.1, 0.15])
    trace = lfc.simulate(three_area, imc, lfc.disturbance.step(list(load)), t_end=8.0,
                         path="generic")
    M, N, nx = imc_closed_loop(three_area, imc.controller, model,
                               filter_gain=1 - np.exp(-TS / tau), model_input=loop_input,
                               dt=DT)
    z = np.zeros(M.shape[0])
    states = np.stack([trace.dPg, trace.dPm, trace.df, trace.dPtie], axis=2)  # (n, N, 4)
    states = states.reshape(len(trace.t), -1)                                # area-major
    for k, row in enumerate(range(0, len(trace.t), 10)):
        np.testing.assert_allclose(z[:nx], states[row], atol=1e-11, rtol=0,
                                   err_msg=f"sample {k}")
        z = M @ z + N @ load


def test_unit_filter_leaves_the_inner_loop_whatever_the_model(three_area):
    """F = 1: the IMC loop's modes are the inner loop's and the model's own."""
    ctrl = inner(three_area, "laguerre")
    model = perturbed_model(three_area, "net_power", seed=5)
    radius = imc_loop_radius(three_area, ctrl, model, filter_gain=1.0,
                             model_input="interval_mean", dt=DT)
    inner_radius = lfc.analysis.closed_loop_radius(three_area, ctrl)
    model_radius = np.max(np.abs(np.linalg.eigvals(model.A)))
    assert radius == pytest.approx(max(inner_radius, model_radius), abs=1e-9)


def test_radius_above_one_means_the_simulated_imc_diverges(three_area):
    """A model whose IMC loop has radius > 1 makes the simulation grow, one < 1 does not."""
    ctrl = inner(three_area, "laguerre")
    nominal = nominal_internal_model(three_area, TS)
    # A stable model with five times the gain: (1 - F)(G_hat - G) closes an unstable loop.
    wrong = control.ss(nominal.A, 5 * np.asarray(nominal.B), nominal.C, nominal.D, TS)
    g = 1 - np.exp(-TS / 1.0)
    radii = {name: imc_loop_radius(three_area, ctrl, m, filter_gain=g,
                                   model_input="interval_mean", dt=DT)
             for name, m in (("nominal", nominal), ("wrong", wrong))}
    assert radii["nominal"] < 1 < radii["wrong"]
    for name, m in (("nominal", nominal), ("wrong", wrong)):
        imc = IMC(inner(three_area, "laguerre"), m, three_area.bias,
                  filter_time_constant=1.0)
        run = lambda: lfc.simulate(three_area, imc, lfc.disturbance.step([0.1] * 3),
                                   t_end=120.0)
        if radii[name] > 1:
            with pytest.raises(lfc.SimulationDiverged):
                run()
        else:
            assert np.max(np.abs(run().df[-100:])) < 1e-3


def test_bad_inputs_are_named(three_area):
    ctrl = inner(three_area, "pi")
    model = nominal_internal_model(three_area, TS)
    with pytest.raises(ValueError, match="'model_input' parameter of imc_closed_loop"):
        imc_closed_loop(three_area, ctrl, model, filter_gain=1.0, model_input="ace", dt=DT)
    with pytest.raises(ValueError, match="'filter_gain' parameter of imc_closed_loop"):
        imc_closed_loop(three_area, ctrl, model, filter_gain=0.0, model_input="sample", dt=DT)
    with pytest.raises(ValueError, match="not a multiple"):
        imc_closed_loop(three_area, ctrl, model, filter_gain=1.0, model_input="sample",
                        dt=0.03)


@pytest.mark.parametrize("tau", [0.2, 0.5, 1.0])
def test_a_physical_dPc_model_keeps_its_tie_invariant_and_is_accepted(three_area, tau):
    """The nominal ΔPc model carries its own Σ ΔPtie mode at 1: the loop then has two unit
    eigenvalues, both invariants, and the radius without them is below 1 (the simulated
    IMC settles)."""
    ctrl = inner(three_area, "laguerre")
    model = nominal_internal_model(three_area, TS, "control")
    g = 1 - np.exp(-TS / tau)
    M, _, _ = imc_closed_loop(three_area, ctrl, model, filter_gain=g, model_input="control",
                              dt=DT)
    assert np.sum(np.abs(np.linalg.eigvals(M) - 1) < 1e-8) == 2
    radius = imc_loop_radius(three_area, ctrl, model, filter_gain=g, model_input="control",
                             dt=DT)
    assert radius < 1 - 1e-6
    imc = IMC(inner(three_area, "laguerre"), model, three_area.bias, model_input="control",
              filter_time_constant=tau)
    trace = lfc.simulate(three_area, imc, lfc.disturbance.step([0.1] * 3), t_end=120.0)
    assert np.max(np.abs(trace.df[-100:])) < 1e-3
