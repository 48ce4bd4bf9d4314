"""The compiled closed loop against the generic Python loop (the reference) and the
closed-loop matrix of lfc.analysis; which controllers take which path."""

import numpy as np
import pytest

import lfc
from lfc.analysis.closed_loop import closed_loop_matrix
from lfc.control import MPC, PI, Constraints, Controller, LaguerreMPC
from lfc.sim import LinearPlant
from lfc.sim.compiled import LinearController, LinearLaw

SIGNALS = ("df", "dPg", "dPm", "dPtie", "ace", "u", "dPL")
LIMITS = (-0.3, 0.3)         # below the 0.6 pu load per area: the control saturates
GRC = 0.3                    # pu/s; the 0.6 pu step makes the ramp hit it


def _controllers(system):
    return {
        "PI": PI(system),
        "PI Kp": PI(system, proportional_gain=-0.2, integral_gain=-0.4),
        "MPC velocity": MPC(system, sample_time=0.1, prediction_horizon=20, control_horizon=3),
        "MPC input": MPC(system, sample_time=0.1, prediction_horizon=20, control_horizon=3,
                         augmentation="input"),
        "MPC centralised": MPC(system, sample_time=0.1, prediction_horizon=20,
                               control_horizon=3, decentralised=False),
        "LaguerreMPC": LaguerreMPC(system, a=0.3, N=4, prediction_horizon=61,
                                   sample_time=0.1),
    }


CONTROLLERS = ["PI", "PI Kp", "MPC velocity", "MPC input", "MPC centralised", "LaguerreMPC"]
OPTIONS = {"plain": {}, "limits": {"control_limits": LIMITS},
           "GRC": {"generation_rate_limit": GRC},
           "GRC and limits": {"generation_rate_limit": GRC, "control_limits": LIMITS}}


@pytest.fixture(scope="module")
def system():
    from conftest import THREE_AREA
    return lfc.load_system(THREE_AREA)


@pytest.fixture(scope="module")
def load():
    return (lfc.disturbance.step([0.6, 0.6, 0.6]) + lfc.disturbance.step([-0.4, -0.2, -0.5], t0=15.0)
            + lfc.disturbance.noise(0.02, seed=4, n_areas=3))


@pytest.mark.parametrize("option", OPTIONS)
@pytest.mark.parametrize("name", CONTROLLERS)
def test_compiled_equals_generic(system, load, name, option):
    ctrl = _controllers(system)[name]
    kw = OPTIONS[option]
    fast = lfc.simulate(system, ctrl, load, t_end=30.0, **kw)
    ref = lfc.simulate(system, ctrl, load, t_end=30.0, path="generic", **kw)
    assert fast.metadata["path"] == "compiled" and ref.metadata["path"] == "generic"
    for s in SIGNALS:
        np.testing.assert_allclose(fast.signal(s), ref.signal(s), rtol=0, atol=1e-12, err_msg=s)
    if "control_limits" in kw:     # the limits were really active, so the anti-windup ran
        assert np.isclose(np.abs(ref.u).max(), LIMITS[1])
    if "generation_rate_limit" in kw:
        assert np.isclose(np.abs(np.diff(ref.dPm, axis=0)).max(), GRC * 0.01)


def test_uncontrolled_system_is_compiled_and_exact(system, load):
    fast = lfc.simulate(system, None, load, t_end=10.0, control_limits=(-0.2, 0.2))
    ref = lfc.simulate(system, None, load, t_end=10.0, path="generic", control_limits=(-0.2, 0.2))
    assert fast.metadata["path"] == "compiled"
    np.testing.assert_array_equal(fast.u, 0.0)
    for s in SIGNALS:
        np.testing.assert_allclose(fast.signal(s), ref.signal(s), rtol=0, atol=1e-14)


def test_compiled_pi_follows_the_closed_loop_matrix(system):
    # Independent of both loops: iterate [x; ξ](k+1) = A_cl [x; ξ](k) + [Bl; 0] ΔPL, with
    # A_cl from lfc.analysis.closed_loop (4.21) and Bl from the ZOH plant.
    pi = PI(system, proportional_gain=-0.1)
    step = np.array([0.1, 0.2, 0.05])
    trace = lfc.simulate(system, pi, lfc.disturbance.step(step), t_end=5.0)
    A_cl = closed_loop_matrix(system, pi)
    _, _, Bl = LinearPlant(system, 0.01).discrete_matrices()
    z = np.zeros(A_cl.shape[0])
    forcing = np.concatenate([Bl @ step, np.zeros(3)])
    for _ in range(len(trace.t) - 1):
        z = A_cl @ z + forcing
    np.testing.assert_allclose(trace.df[-1], z[2:12:4], rtol=0, atol=1e-12)
    np.testing.assert_allclose(trace.dPm[-1], z[1:12:4], rtol=0, atol=1e-12)


class Constant(Controller):
    def _compute(self, t, m):
        return np.full(self.n_areas, 0.1)


class ObservedPI(PI):
    def _compute(self, t, measurement):          # a changed law must not be compiled
        return 2.0 * super()._compute(t, measurement)


def test_other_controllers_fall_back_to_the_generic_loop(system):
    for ctrl in (Constant(3, 0.1), ObservedPI(system)):
        trace = lfc.simulate(system, ctrl, lfc.disturbance.step([0.1] * 3), t_end=1.0)
        assert trace.metadata["path"] == "generic", ctrl.describe()
        assert len(ctrl.compute_times_) > 0
    assert ObservedPI(system).linear_law() is None
    with pytest.raises(ValueError, match="'path' parameter of simulate is 'compiled' but"):
        lfc.simulate(system, ObservedPI(system), None, t_end=1.0, path="compiled")
    with pytest.raises(ValueError, match="'path' parameter of simulate must be one of"):
        lfc.simulate(system, PI(system), None, t_end=1.0, path="fast")


@pytest.mark.filterwarnings("ignore:.*QP not solved:RuntimeWarning")   # the fallback is tested
@pytest.mark.parametrize("option", ["plain", "GRC and limits"])
@pytest.mark.parametrize("name", ["Laguerre", "MPC input", "Laguerre centralised"])
def test_compiled_constrained_mpc_equals_generic(system, load, name, option):
    # Rate and amplitude bounds that bind (the QP runs at many samples); the decentralised
    # Laguerre MPC also has a soft ACE bound, so the QP has slack variables.
    cons = Constraints(du_max=2e-3, du_min=-2e-3, u_max=0.25, u_min=-0.25)
    soft = Constraints(du_max=2e-3, du_min=-2e-3, y_max=0.05, y_min=-0.05, output_horizon=5)
    common = dict(sample_time=0.1, constraints=cons)
    ctrl = {"Laguerre": lambda: LaguerreMPC(system, a=0.3, N=4, prediction_horizon=30,
                                            sample_time=0.1, constraints=soft),
            "MPC input": lambda: MPC(system, prediction_horizon=20, control_horizon=3,
                                     augmentation="input", **common),
            "Laguerre centralised": lambda: LaguerreMPC(system, a=0.3, N=4, prediction_horizon=30,
                                                        decentralised=False, **common)}[name]()
    kw = OPTIONS[option]
    fast = lfc.simulate(system, ctrl, load, t_end=20.0, **kw)
    records = (list(ctrl.qp_active_), list(ctrl.slack_), ctrl.qp_failures_)
    ref = lfc.simulate(system, ctrl, load, t_end=20.0, path="generic", **kw)
    assert fast.metadata["path"] == "compiled" and ref.metadata["path"] == "generic"
    for s in SIGNALS:
        np.testing.assert_allclose(fast.signal(s), ref.signal(s), rtol=0, atol=1e-12, err_msg=s)
    assert records[0] == ctrl.qp_active_ and sum(records[0]) > 10      # the QP really ran
    np.testing.assert_allclose(records[1], ctrl.slack_, rtol=0, atol=1e-12)
    assert records[2] == ctrl.qp_failures_
    if name == "Laguerre":
        assert max(records[1]) > 0                        # the soft bound was violated
    assert sorted(fast.extras) == sorted(ref.extras) == ["mpc/qp_active", "mpc/slack"]


def test_a_plant_other_than_linear_plant_is_not_compiled(system):
    class Subclass(LinearPlant):
        pass

    trace = lfc.simulate(None, PI(system), None, t_end=1.0, plant=Subclass(system, 0.01))
    assert trace.metadata["path"] == "generic"


def test_compiled_run_reports_metadata(system):
    pi = PI(system)
    trace = lfc.simulate(system, pi, lfc.disturbance.step([0.1] * 3), t_end=2.0)
    assert trace.metadata["path"] == "compiled"
    assert np.isnan(trace.metadata["controller_compute_time"]) and pi.compute_times_ == []
    assert isinstance(pi, LinearController)


def test_linear_law_is_validated():
    with pytest.raises(ValueError, match="'kind' parameter of LinearLaw"):
        LinearLaw("lqr", integral_gain=np.zeros(2))
    with pytest.raises(ValueError, match="'state_gain' parameter of LinearLaw must have shape"):
        LinearLaw("incremental", output_gain=np.zeros((2, 2)), state_gain=np.zeros((2, 2)))
    with pytest.raises(ValueError, match="NaN or inf"):
        LinearLaw("pi", integral_gain=np.array([np.nan, 1.0]))


def test_batch_loop_flags_each_scenario_on_its_own(system):
    # Three scenarios of the PI (scenario 1 with a NaN gain, which LinearLaw refuses, so the
    # kernel is called directly; scenario 2 with a gain that diverges): each gets its own
    # status and step, the completed one equals fused_loop, the others are NaN.
    from lfc.sim.compiled import DIVERGED, NONFINITE_CONTROL, batch_loop, fused_loop
    Ad, Bc, Bl = LinearPlant(system, 0.01).discrete_matrices()
    n, S, n_steps = 3, 3, 200
    load = np.full((1, n_steps, n), 0.1)
    Kp = np.array([[0.0] * 3, [np.nan, 0.0, 0.0], [1e8] * 3])
    Ki = np.tile(PI(system).integral_gain, (S, 1))
    stack = lambda a: np.ascontiguousarray(np.broadcast_to(a, (S,) + a.shape))   # noqa: E731
    rows = np.array([2, 5, 0])                          # Δf, ΔPc, ΔPg
    dest = np.zeros((3, S, n_steps, n))
    status, step, last = np.zeros(S, np.int64), np.zeros(S, np.int64), np.zeros((S, 4, n))
    args = (stack(Ad), stack(Bc), stack(Bl), stack(system.bias), load, 1, True, Kp, Ki,
            np.full(S, 0.01), np.zeros((S, n, 4 * n)), np.zeros((S, n, n)), True,
            np.full((S, n), -np.inf), np.full((S, n), np.inf), -1.0, 1e6, rows)
    batch_loop(*args, 2, dest, status, step, last)
    np.testing.assert_array_equal(status, [0, NONFINITE_CONTROL, DIVERGED])
    assert step[0] == n_steps - 1 and step[1] == 0 and 0 < step[2] < 10
    assert not np.all(np.abs(last[2]) <= 1e6)                   # the diverged state
    out, U = np.empty((5, n_steps, n)), np.empty((n_steps, n))
    fused_loop(Ad, Bc, Bl, system.bias, load[0], 1, True, Kp[0], Ki[0], 0.01,
               np.zeros((n, 4 * n)), np.zeros((n, n)), True, np.full(n, -np.inf),
               np.full(n, np.inf), -1.0, 1e6, out, U)
    for r, src in enumerate((out[2], U, out[0])):
        np.testing.assert_array_equal(dest[r, 0], src)
    assert np.isnan(dest[:, 1:]).all()
