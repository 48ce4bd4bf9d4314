"""The simulator against python-control and exact discretisation."""

import control
import numpy as np
import pytest

import lfc
from lfc.control import Controller
from lfc.model import zoh
from lfc.sim import LinearPlant, SimulationDiverged

from conftest import random_system


def test_open_loop_step_matches_forced_response(three_area):
    dist = lfc.disturbance.step([0.6, 0.6, 0.6])
    trace = lfc.simulate(three_area, disturbance=dist, t_end=30.0, dt=0.01)
    ss = three_area.state_space()
    n = three_area.n_areas
    u = np.vstack([np.zeros((n, len(trace.t))), trace.dPL.T])
    # The load is a step held over each step, so the ZOH discretisation is exact; python-control
    # integrates the continuous system with its own (discretised) solver.
    resp = control.forced_response(ss, T=trace.t, U=u)
    y = resp.outputs
    np.testing.assert_allclose(trace.ace.T, y[:n], atol=1e-8)
    np.testing.assert_allclose(trace.df.T, y[n:2 * n], atol=1e-8)
    np.testing.assert_allclose(trace.dPtie.T, y[2 * n:3 * n], atol=1e-8)
    np.testing.assert_allclose(trace.dPm.T, y[3 * n:], atol=1e-8)


def test_random_system_random_loads_against_scipy_and_steady_state():
    rng = np.random.default_rng(7)
    system = random_system(rng, 4)
    load = rng.uniform(-0.2, 0.2, 4)
    trace = lfc.simulate(system, disturbance=lfc.disturbance.step(load), t_end=400.0, dt=0.05)
    ss = system.steady_state(load)
    np.testing.assert_allclose(trace.df[-1], ss["df"], atol=1e-6)
    np.testing.assert_allclose(trace.dPm[-1], ss["dPm"], atol=1e-6)
    np.testing.assert_allclose(trace.dPtie[-1], ss["dPtie"], atol=1e-6)


def test_zoh_matches_python_control_c2d(three_area):
    A, Bc, Bl, C = three_area.matrices()
    Ad, Bd = zoh(A, np.hstack([Bc, Bl]), 0.1)
    sysd = control.c2d(control.ss(A, np.hstack([Bc, Bl]), C, 0), 0.1, method="zoh")
    np.testing.assert_allclose(Ad, sysd.A, atol=1e-12)
    np.testing.assert_allclose(Bd, sysd.B, atol=1e-12)


class ConstantController(Controller):
    def __init__(self, value, n_areas=3, sample_time=0.1):
        super().__init__(n_areas, sample_time)
        self.value = np.full(n_areas, float(value))
        self.calls = []

    def _compute(self, t, m):
        self.calls.append(t)
        return self.value


def test_controller_runs_at_its_own_sample_time(three_area):
    ctrl = ConstantController(0.1, sample_time=0.5)
    trace = lfc.simulate(three_area, ctrl, t_end=2.0, dt=0.01)
    np.testing.assert_allclose(ctrl.calls, [0.0, 0.5, 1.0, 1.5, 2.0])
    assert len(ctrl.compute_times_) == 5
    np.testing.assert_array_equal(trace.u, 0.1)


def test_constant_control_equals_negative_load(three_area):
    # ΔPc enters the governor, ΔPL the swing equation; a ΔPc equal to the load cancels it
    # in steady state (frequency back to zero, all states at ΔPm = ΔPc).
    ctrl = ConstantController(0.2)
    trace = lfc.simulate(three_area, ctrl, lfc.disturbance.step([0.2] * 3), t_end=200.0)
    np.testing.assert_allclose(trace.df[-1], 0.0, atol=1e-6)
    np.testing.assert_allclose(trace.dPm[-1], 0.2, atol=1e-6)


def test_sample_time_not_multiple_of_dt(three_area):
    with pytest.raises(ValueError, match="not a multiple"):
        lfc.simulate(three_area, ConstantController(0.0, sample_time=0.015), t_end=1.0, dt=0.01)


def test_wrong_area_counts(three_area):
    with pytest.raises(ValueError, match="disturbance"):
        lfc.simulate(three_area, disturbance=lfc.disturbance.step([0.1, 0.1]), t_end=1.0)
    with pytest.raises(ValueError, match="controller"):
        lfc.simulate(three_area, ConstantController(0.0, n_areas=2), t_end=1.0)


class Unstable(Controller):
    def _compute(self, t, m):
        return 50.0 * m.df  # positive frequency feedback destabilises the loop


def test_divergence_is_reported_with_time_and_signal(three_area):
    with pytest.raises(SimulationDiverged, match=r"diverged at t = .* s: \w+ of area \d"):
        lfc.simulate(three_area, Unstable(3, 0.01), lfc.disturbance.step([0.1] * 3), t_end=600.0)


def test_generation_rate_constraint_bounds_ramp(three_area):
    limit = 0.1 / 60  # 10 %/min, a common thermal-unit GRC
    trace = lfc.simulate(three_area, disturbance=lfc.disturbance.step([0.1] * 3), t_end=20.0,
                         generation_rate_limit=limit)
    rate = np.diff(trace.dPm, axis=0) / 0.01
    assert np.max(np.abs(rate)) <= limit * (1 + 1e-9)
    free = lfc.simulate(three_area, disturbance=lfc.disturbance.step([0.1] * 3), t_end=20.0)
    assert np.max(np.abs(np.diff(free.dPm, axis=0) / 0.01)) > 10 * limit


def test_control_limits_clip_applied_control(three_area):
    trace = lfc.simulate(three_area, ConstantController(0.5), t_end=1.0, control_limits=(-0.1, 0.1))
    np.testing.assert_array_equal(trace.u, 0.1)
    with pytest.raises(ValueError, match="low <= high"):
        LinearPlant(three_area, control_limits=(0.1, -0.1))


def test_trace_metadata_and_window(three_area):
    dist = lfc.disturbance.noise(0.1, seed=3, n_areas=3)
    trace = lfc.simulate(three_area, disturbance=dist, t_end=5.0, metadata={"case": "x"})
    assert trace.metadata["seeds"] == [3] and trace.metadata["case"] == "x"
    assert trace.metadata["wall_time"] > 0
    part = trace.window(1.0, 2.0)
    assert part.t[0] == pytest.approx(1.0) and part.t[-1] < 2.0
    assert part.df.shape == (len(part.t), 3)
    rows = slice(100, 200)   # t in [1, 2) at dt = 0.01
    for name in ("df", "dPg", "dPm", "dPtie", "ace", "u", "dPL"):
        np.testing.assert_array_equal(part.signal(name), trace.signal(name)[rows])


@pytest.mark.parametrize("make", ["pi", "mpc"])
def test_no_windup_when_the_plant_limits_control(three_area, make):
    # The plant can give at most 0.3 pu of the 0.6 pu load: the controller saturates. Once the
    # load drops to 0.2 pu (within reach), an anti-windup controller recovers quickly; a wound-up
    # one would stay saturated for a long time.
    from lfc.control import MPC, PI
    ctrl = PI(three_area) if make == "pi" else MPC(three_area, sample_time=0.1,
                                                   prediction_horizon=20, control_horizon=3)
    load = lfc.disturbance.step([0.6] * 3) + lfc.disturbance.step([-0.4] * 3, t0=40.0)
    trace = lfc.simulate(three_area, ctrl, load, t_end=120.0, control_limits=(-0.3, 0.3))
    assert np.max(np.abs(trace.u)) <= 0.3 + 1e-12
    np.testing.assert_allclose(trace.u[-1], 0.2, atol=1e-3)
    np.testing.assert_allclose(trace.ace[-1], 0.0, atol=1e-3)


def test_plant_arguments_are_not_silently_ignored(three_area):
    plant = LinearPlant(three_area, 0.01)
    with pytest.raises(ValueError, match="'dt' parameter of simulate belongs to the plant"):
        lfc.simulate(None, None, None, t_end=1.0, dt=0.05, plant=plant)
    with pytest.raises(ValueError, match="control_limits"):
        lfc.simulate(None, None, None, t_end=1.0, plant=plant, control_limits=(-1, 1))
    assert lfc.simulate(None, None, None, t_end=1.0, plant=plant).metadata["dt"] == 0.01


# --- reliability: divergence at its step, non-finite sources named, refused sizes -------------


@pytest.mark.parametrize("path", ["compiled", "generic"])
def test_divergence_is_caught_at_the_step_it_happens(three_area, path):
    # Kp = 1e8 on the ACE: the governor output passes the 1e6 bound on the third step.
    # Independent reference: the same plant iterated by hand under u = Kp ACE.
    from lfc.control import PI
    pi = PI(three_area, proportional_gain=1e8)
    plant = LinearPlant(three_area, 0.01)
    Ad, Bc, Bl = plant.discrete_matrices()
    x, k, load = np.zeros(12), 0, np.full(3, 0.1)
    while np.max(np.abs(x)) <= 1e6:
        x = Ad @ x + Bc @ (1e8 * (plant.ace_matrix @ x)) + Bl @ load
        k += 1
    with pytest.raises(SimulationDiverged, match=rf"diverged at t = {k * 0.01:.4g} s: \w+ of area"):
        lfc.simulate(three_area, pi, lfc.disturbance.step([0.1] * 3), t_end=10.0, path=path)


class NaNLoad(lfc.disturbance.Disturbance):
    n_areas = 3

    def sample(self, t):
        out = np.zeros((len(t), 3))
        out[t >= 0.5, 1] = np.nan
        return out

    def describe(self):
        return "broken load"


@pytest.mark.parametrize("path", ["compiled", "generic"])
def test_non_finite_disturbance_is_named(three_area, path):
    from lfc.control import PI
    with pytest.raises(ValueError, match=r"disturbance 'broken load' returned a non-finite "
                                         r"load ΔPL = nan in area 2 at t = 0.5 s"):
        lfc.simulate(three_area, PI(three_area), NaNLoad(), t_end=2.0, path=path)


class NaNPlant(LinearPlant):
    """A plant whose output or measurement turns NaN at t >= 0.2 s."""

    def __init__(self, system, where):
        super().__init__(system, 0.01)
        self.where, self.k = where, 0

    def reset(self):
        super().reset()
        self.k = 0

    def advance(self, control, loads):
        out = super().advance(control, loads)
        self.k += len(loads)
        if self.where == "advance" and self.k >= 20:
            out = out.copy()
            out[-1, 1, 0] = np.nan
        return out

    def measure(self):
        m = super().measure()
        if self.where == "measure" and self.k >= 20:
            return m._replace(ace=np.array([0.0, np.inf, 0.0]))
        return m


@pytest.mark.filterwarnings("ignore:invalid value:RuntimeWarning")   # 0 * inf in the PI
def test_non_finite_plant_output_is_blamed_on_the_plant(three_area):
    from lfc.control import PI
    with pytest.raises(SimulationDiverged, match=r"plant \(.*\) returned a non-finite output "
                                                 r"at t = 0.2 s: dPm of area 1 is nan"):
        lfc.simulate(None, PI(three_area), None, t_end=1.0, plant=NaNPlant(three_area, "advance"))
    with pytest.raises(SimulationDiverged, match=r"plant \(.*\) measured a non-finite ace = inf "
                                                 r"in area 2 at t = 0.2 s"):
        lfc.simulate(None, PI(three_area), None, t_end=1.0, plant=NaNPlant(three_area, "measure"))


def test_non_finite_discretised_plant_is_refused(three_area):
    # Area parameters are bounded where they enter (damping 1e300 is refused by Area), so a
    # system whose continuous model is valid but explodes over one step is built by hand:
    # an unstable pole at 1e6 rad/s gives exp(1e4) = inf in the ZOH of a 0.01 s step.
    import copy

    class Exploding(type(three_area)):
        def matrices(self):
            A, Bc, Bl, C = super().matrices()
            A = A.copy()
            A[0, 0] = 1e6
            return A, Bc, Bl, C

    absurd = copy.copy(three_area)
    absurd.__class__ = Exploding
    with pytest.raises(ValueError, match="'system' parameter of LinearPlant gives a non-finite "
                                         "discretised plant"):
        LinearPlant(absurd, 0.01)


def test_trace_too_large_for_memory_is_refused_before_allocating(three_area):
    from lfc.sim.simulate import MAX_TRACE_BYTES, trace_bytes
    with pytest.raises(ValueError, match=r"'t_end' parameter of simulate asks for "
                                         r"100,000,000,001 samples.*MAX_TRACE_BYTES = 4 GiB"):
        lfc.simulate(three_area, None, None, t_end=1e9, dt=0.01)
    # the bound is the documented one, and the 300 s thesis run is far below it
    assert trace_bytes(30001, 3) < MAX_TRACE_BYTES == 4 * 2 ** 30


def test_interval_means_reach_only_a_controller_that_reads_them(three_area):
    """simulate computes the interval means only for a controller whose
    uses_interval_mean is True; the trace is the same either way."""
    from lfc.control.pi import PI

    class Seen(PI):
        def __init__(self, system, wants):
            super().__init__(system, sample_time=0.1)
            self.wants, self.got = wants, []

        @property
        def uses_interval_mean(self):
            return self.wants

        def _compute(self, t, m):
            self.got.append(m.interval_mean)
            return super()._compute(t, m)

    dist = lfc.disturbance.step([0.1] * 3)
    runs = {}
    for wants in (False, True):
        ctrl = Seen(three_area, wants)
        runs[wants] = lfc.simulate(three_area, ctrl, dist, t_end=2.0, path="generic")
        assert all((m is not None) == (wants and k > 0) for k, m in enumerate(ctrl.got))
    np.testing.assert_array_equal(runs[False].u, runs[True].u)
