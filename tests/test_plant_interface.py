"""A user-written plant behind the Plant interface: the template for other simulators.

The plant below integrates the same three-area equations with classical RK4 and adds a
governor dead-band, a nonlinearity the linear model cannot express. With the dead-band off it
must agree with the exact ZOH LinearPlant (an independent integration of the same ODE); the
unchanged controllers (PI, Laguerre MPC, IMC) must run against it.
"""

import numpy as np
import pytest

import lfc
from lfc.control import PI, LaguerreMPC, Measurement
from lfc.control.imc import IMC, nominal_internal_model
from lfc.sim import Plant


class RK4DeadbandPlant(Plant):
    """Three-area model (3.10)-(3.17) by RK4, with a governor dead-band on Δf [Hz]."""

    def __init__(self, system, dt=0.01, substeps=4, deadband=0.0):
        self.system, self.n_areas, self.dt = system, system.n_areas, dt
        self.A, self.Bc, self.Bl, _ = system.matrices()
        self.h, self.substeps, self.deadband = dt / substeps, substeps, deadband
        self.droop_column = -1.0 / (system.parameter("droop") * system.parameter("governor_time_constant"))
        self.reset()

    def reset(self):
        self.x = np.zeros(4 * self.n_areas)

    def _rhs(self, x, u, load):
        dx = self.A @ x + self.Bc @ u + self.Bl @ load
        if self.deadband > 0:
            df = x[2::4]
            # Replace the linear droop term by one acting only outside the dead-band.
            seen = np.sign(df) * np.maximum(np.abs(df) - self.deadband, 0.0)
            dx[0::4] += self.droop_column * (seen - df)
        return dx

    def measure(self):
        x = self.x
        df, dptie = x[2::4], x[3::4]
        return Measurement(df=df.copy(), dPtie=dptie.copy(), ace=self.area_control_error(df, dptie),
                           dPm=x[1::4].copy(), dPg=x[0::4].copy(),
                           neighbour_df=self.system.coupling(df))

    def area_control_error(self, df, dptie):
        return dptie + self.system.bias * df

    def advance(self, control, loads):
        out = np.empty((len(loads), 4, self.n_areas))
        h = self.h
        for k, load in enumerate(loads):
            x = self.x
            for _ in range(self.substeps):
                k1 = self._rhs(x, control, load)
                k2 = self._rhs(x + h / 2 * k1, control, load)
                k3 = self._rhs(x + h / 2 * k2, control, load)
                k4 = self._rhs(x + h * k3, control, load)
                x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
            self.x = x
            out[k] = x.reshape(self.n_areas, 4).T
        return out

    def describe(self):
        return f"RK4 three-area plant, dead-band {self.deadband:g} Hz"


def test_rk4_plant_agrees_with_exact_zoh_plant(three_area):
    load = lfc.disturbance.step([0.2] * 3) + lfc.disturbance.noise(0.05, seed=1, n_areas=3)
    ours = lfc.simulate(None, PI(three_area), load, t_end=20.0, plant=RK4DeadbandPlant(three_area))
    exact = lfc.simulate(three_area, PI(three_area), load, t_end=20.0)
    np.testing.assert_allclose(ours.df, exact.df, atol=1e-8)
    np.testing.assert_allclose(ours.dPtie, exact.dPtie, atol=1e-8)
    assert ours.metadata["plant"].startswith("RK4")


@pytest.mark.parametrize("make", ["pi", "laguerre", "imc"])
def test_unchanged_controllers_run_against_a_nonlinear_plant(three_area, make):
    if make == "pi":
        ctrl = PI(three_area)
    else:
        ctrl = LaguerreMPC(three_area, a=0.3, N=4, prediction_horizon=61, sample_time=0.1)
        if make == "imc":
            ctrl = IMC(ctrl, nominal_internal_model(three_area, 0.1), three_area.bias,
                       filter_time_constant=0.5)
    plant = RK4DeadbandPlant(three_area, substeps=2, deadband=0.005)
    t_end = 150.0 if make == "pi" else 80.0   # the dead-band slows the return
    load = lfc.disturbance.step([0.1] * 3)
    trace = lfc.simulate(None, ctrl, load, t_end=t_end, plant=plant)
    # The secondary control still brings frequency and generation back, up to the dead-band:
    # inside it the droop is silent, so Δf may wander within a few dead-bands.
    assert np.max(np.abs(trace.df[-1000:])) < 3 * plant.deadband
    np.testing.assert_allclose(trace.dPm[-1], 0.1, atol=5e-3)
    # The dead-band changes the transient: the plant really differs from the linear one.
    ctrl.reset()
    linear = lfc.simulate(three_area, ctrl, load, t_end=t_end)
    assert np.max(np.abs(trace.df - linear.df)) > 1e-4
