"""Batched scenarios: scenario k equals the single run, metrics vectorised over the batch,
perturbed plants from one seed, divergence recorded per scenario."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lfc
from lfc.analysis import metrics
from lfc.control import MPC, PI, Constraints, LaguerreMPC
from lfc.sim import SimulationDiverged, perturbed_systems, simulate_batch

SIGNALS = ("df", "dPg", "dPm", "dPtie", "ace", "u", "dPL")


@pytest.fixture(scope="module")
def system():
    from conftest import THREE_AREA
    return lfc.load_system(THREE_AREA)


def _loads(n):
    return [lfc.disturbance.step([0.1 + 0.05 * k, 0.2, -0.1]) +
            lfc.disturbance.noise(0.01, seed=k, n_areas=3) for k in range(n)]


def _controller(system, make):
    return {"pi": lambda: PI(system),
            "pi Kp": lambda: PI(system, proportional_gain=-0.2, integral_gain=-0.4),
            "laguerre": lambda: LaguerreMPC(system, a=0.3, N=4, prediction_horizon=30,
                                            sample_time=0.1),
            "mpc input": lambda: MPC(system, sample_time=0.1, prediction_horizon=20,
                                     control_horizon=3, augmentation="input"),
            "constrained": lambda: LaguerreMPC(system, a=0.3, N=4, prediction_horizon=30,
                                               sample_time=0.1,
                                               constraints=Constraints(du_max=2e-3, du_min=-2e-3)),
            "none": lambda: None}[make]()


#: The path each controller's scenarios take in the batch.
BATCH_PATH = {"pi": "compiled-batch", "pi Kp": "compiled-batch", "laguerre": "compiled-batch",
              "mpc input": "compiled-batch", "none": "compiled-batch", "constrained": "compiled"}


@pytest.mark.parametrize("options", ["GRC and limits", "plain"])
@pytest.mark.parametrize("make", list(BATCH_PATH))
def test_scenario_k_equals_the_single_run(system, make, options):
    plants = perturbed_systems(system, 3, 0.2, seed=11)
    loads = _loads(3)
    ctrl = _controller(system, make)
    kw = dict(t_end=8.0)
    if options != "plain":
        kw.update(control_limits=(-0.15, 0.15), generation_rate_limit=0.2)
    batch = simulate_batch(plants, ctrl, loads, **kw)
    assert batch.signal("df").shape == (3, 801, 3)
    for k in range(3):
        single = lfc.simulate(plants[k], ctrl, loads[k], **kw)
        generic = lfc.simulate(plants[k], ctrl, loads[k], path="generic", **kw)
        assert batch.metadata[k]["path"] == BATCH_PATH[make]
        assert single.metadata["path"] == "compiled"
        for s in SIGNALS:
            # the batched kernel runs the single run's arithmetic: equal to the last bit
            np.testing.assert_array_equal(batch.signal(s)[k], single.signal(s), err_msg=s)
            np.testing.assert_allclose(batch.signal(s)[k], generic.signal(s), rtol=0, atol=1e-12,
                                       err_msg=s)
        meta = {key: v for key, v in batch.metadata[k].items() if key not in ("wall_time", "path")}
        assert meta == {key: v for key, v in single.metadata.items()
                        if key not in ("wall_time", "path", "controller_compute_time")} | {
            "controller_compute_time": meta["controller_compute_time"]}
        np.testing.assert_array_equal(batch.scenario(k).df, batch.signal("df")[k])
    if options != "plain" and make != "none":    # the limits and the GRC were active
        assert np.isclose(np.abs(batch.signal("u")).max(), 0.15)
        assert np.isclose(np.abs(np.diff(batch.signal("dPm"), axis=1)).max(), 0.2 * 0.01)


def test_a_shared_load_and_a_shared_plant_equal_their_per_scenario_copies(system):
    # The batched path samples a shared disturbance once and discretises a shared system
    # once; chunking the scenarios (more than BATCH_CHUNK) must not change them either.
    from lfc.sim import batch as batch_module
    load = lfc.disturbance.step([0.1, 0.2, -0.1]) + lfc.disturbance.noise(0.01, seed=3, n_areas=3)
    pi = PI(system)
    n = 5
    shared = simulate_batch(system, pi, load, t_end=3.0, signals=("df", "u", "dPL"))
    copies = simulate_batch([system] * n, [PI(system) for _ in range(n)], [load] * n,
                            t_end=3.0, signals=("u", "dPL", "df"))
    old = batch_module.BATCH_CHUNK
    try:
        batch_module.BATCH_CHUNK = 2
        chunked = simulate_batch([system] * n, pi, [load] * n, t_end=3.0, signals=("df",))
    finally:
        batch_module.BATCH_CHUNK = old
    single = lfc.simulate(system, pi, load, t_end=3.0)
    assert list(copies.signals) == ["u", "dPL", "df"]
    for s in ("df", "u", "dPL"):
        np.testing.assert_array_equal(shared.signal(s)[0], single.signal(s))
        np.testing.assert_array_equal(copies.signal(s), np.repeat(shared.signal(s), n, axis=0))
    np.testing.assert_array_equal(chunked.signal("df"), copies.signal("df"))


def test_mixed_laws_run_each_scenario_on_its_own_path(system):
    ctrls = [PI(system), _controller(system, "laguerre"), None]
    load = lfc.disturbance.step([0.1, 0.2, -0.1])
    batch = simulate_batch(system, ctrls, load, t_end=3.0)
    assert [m["path"] for m in batch.metadata] == ["compiled"] * 3
    generic = simulate_batch(system, ctrls[:2], load, t_end=3.0, path="generic")
    assert [m["path"] for m in generic.metadata] == ["generic"] * 2
    for k in range(3):
        single = lfc.simulate(system, ctrls[k], load, t_end=3.0)
        np.testing.assert_array_equal(batch.signal("df")[k], single.df)
    for k in range(2):
        np.testing.assert_allclose(generic.signal("df")[k], batch.signal("df")[k], rtol=0,
                                   atol=1e-12)


def test_the_batch_does_not_depend_on_the_number_of_threads(system):
    import numba
    if numba.config.NUMBA_NUM_THREADS < 2:
        pytest.skip("needs numba with at least 2 threads")
    plants = perturbed_systems(system, 7, 0.3, seed=2)
    gains = [PI(system, proportional_gain=-0.1 * (k % 3), integral_gain=-0.3 - 0.05 * k)
             for k in range(7)]
    runs = {}
    before = numba.get_num_threads()
    try:
        for n in (1, 2, 3 if numba.config.NUMBA_NUM_THREADS >= 3 else 2):
            numba.set_num_threads(n)
            runs[n] = simulate_batch(plants, gains, _loads(7), t_end=4.0,
                                     generation_rate_limit=0.5, on_divergence="record")
    finally:
        numba.set_num_threads(before)
    assert {m["path"] for m in runs[1].metadata} == {"compiled-batch"}
    for n in runs:
        for s in SIGNALS:
            np.testing.assert_array_equal(runs[n].signal(s), runs[1].signal(s), err_msg=s)
        np.testing.assert_array_equal(runs[n].diverged, runs[1].diverged)


def test_metrics_are_vectorised_over_the_batch(system):
    batch = simulate_batch(system, PI(system), _loads(4), t_end=20.0, signals=("df", "ace"))
    nadir = batch.apply(metrics.peak_deviation, "df")
    settle = batch.apply(metrics.settling_time, "ace", final=0.0, band=0.05)
    assert nadir.shape == settle.shape == (4, 3)
    for k in range(4):
        np.testing.assert_array_equal(nadir[k], metrics.peak_deviation(batch.t, batch.signal("df")[k]))
        np.testing.assert_array_equal(
            settle[k], metrics.settling_time(batch.t, batch.signal("ace")[k], final=0.0, band=0.05))
    with pytest.raises(KeyError, match="'u' was not recorded"):
        batch.signal("u")


def test_perturbed_plants_are_seeded_and_within_the_spread(system):
    a = perturbed_systems(system, 50, 0.2, seed=3)
    b = perturbed_systems(system, 50, 0.2, seed=3)
    c = perturbed_systems(system, 50, 0.2, seed=4)
    for field in ("inertia_2h", "damping", "governor_time_constant", "turbine_time_constant",
                  "droop"):
        ratio = np.array([p.parameter(field) for p in a]) / system.parameter(field)
        assert np.all((ratio >= 0.8) & (ratio <= 1.2)) and ratio.std() > 0.05
        np.testing.assert_array_equal([p.parameter(field) for p in b],
                                      [p.parameter(field) for p in a])
        assert not np.array_equal([p.parameter(field) for p in c], [p.parameter(field) for p in a])
    np.testing.assert_array_equal(a[0].bias, system.bias)   # the operator's β is kept
    with pytest.raises(ValueError, match="'spread' parameter of perturbed_systems must be a float in \\(0, 1\\)"):
        perturbed_systems(system, 2, 1.5, seed=0)


@pytest.mark.parametrize("path", ["auto", "generic"])
def test_divergence_is_raised_or_recorded_per_scenario(system, path):
    gains = [PI(system), PI(system, proportional_gain=1e8), PI(system)]
    load = lfc.disturbance.step([0.1] * 3)
    with pytest.raises(SimulationDiverged, match="scenario 1: simulation diverged at t = 0.03 s"):
        simulate_batch(system, gains, load, t_end=2.0, path=path)
    batch = simulate_batch(system, gains, load, t_end=2.0, on_divergence="record", path=path)
    np.testing.assert_array_equal(batch.diverged, [False, True, False])
    ok = {"auto": "compiled-batch", "generic": "generic"}[path]
    assert [m["path"] for m in batch.metadata] == [ok, "diverged", ok]
    single = pytest.raises(SimulationDiverged, lfc.simulate, system, gains[1], load, t_end=2.0)
    assert batch.messages[1] == str(single.value)           # the single run's own message
    for s in SIGNALS:
        assert np.isnan(batch.signal(s)[1]).all() and np.isfinite(batch.signal(s)[[0, 2]]).all()
    nadir = batch.apply(metrics.peak_deviation, "df")
    assert np.isnan(nadir[1]).all() and np.isfinite(nadir[[0, 2]]).all()


def test_bad_batches_are_refused(system):
    with pytest.raises(ValueError, match="must be non-empty and of one length"):
        simulate_batch([system, system], [PI(system)] * 3, None, t_end=1.0)
    with pytest.raises(ValueError, match=r"'t_end' parameter of simulate_batch asks for .* "
                                         r"\(x 1000 scenario"):
        simulate_batch([system] * 1000, PI(system), None, t_end=1e6)
    with pytest.raises(ValueError, match="'signals' parameter of simulate_batch"):
        simulate_batch(system, PI(system), None, t_end=1.0, signals=("nadir",))
    with pytest.raises(ValueError, match="'path' parameter of simulate_batch must be one of"):
        simulate_batch(system, PI(system), None, t_end=1.0, path="fast")
    with pytest.raises(ValueError, match="'path' parameter of simulate_batch is 'compiled' but "
                                         "DoubledPI|'path' parameter of simulate_batch is "
                                         "'compiled' but .* has no compiled law"):
        simulate_batch([system] * 2, DoubledPI(system), None, t_end=1.0, path="compiled")


# --- Monte Carlo robustness on top of the batch -------------------------------------------------


def _pi_closed_loop_radius(system, pi):
    """Spectral radius of the PI loop built with python-control, independently of
    lfc.analysis: the plant (3.12) sampled by ``control.sample_system`` (ZOH), the PI
    ξ(k+1) = ξ(k) + Ts ACE, ΔPc = Kp ACE + Ki ξ on ACE_i = ΔPtie_i + β_i Δf_i (3.11), closed
    by ``control.feedback`` with positive sign. The tie-line invariant (an eigenvalue at 1
    whatever the controller) is dropped."""
    import control
    A, Bc, _, _ = system.matrices()
    n, Ts = system.n_areas, pi.sample_time
    plant = control.sample_system(control.ss(A, Bc, np.eye(4 * n), 0), Ts, method="zoh")
    C_ace = np.zeros((n, 4 * n))
    for i in range(n):
        C_ace[i, 4 * i + 3], C_ace[i, 4 * i + 2] = 1.0, system.bias[i]
    law = control.ss(np.eye(n), Ts * C_ace, np.diag(pi.integral_gain),
                     np.diag(pi.proportional_gain) @ C_ace, Ts)
    poles = control.feedback(plant, law, sign=1).poles()
    assert len(poles) == 5 * n
    nearest = int(np.argmin(np.abs(poles - 1.0)))
    assert abs(poles[nearest] - 1.0) < 1e-8
    return float(np.max(np.abs(np.delete(poles, nearest))))


def test_monte_carlo_against_single_runs_and_the_closed_loop_spectrum(system):
    from lfc.analysis.robustness import monte_carlo, summary_table
    plants = perturbed_systems(system, 6, 0.3, seed=5)
    load = lfc.disturbance.step([0.1] * 3)
    pi = PI(system)
    res = monte_carlo(plants, pi, load, t_end=10.0)
    assert res.path == "compiled" and res.n_plants == 6
    radius = np.array([_pi_closed_loop_radius(p, pi) for p in plants])
    np.testing.assert_allclose(res.radius, radius, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(res.unstable, radius > 1 + 1e-9)
    assert 0 < res.unstable.sum() < 6          # ±30 %: some plants are lost, not all
    for k, p in enumerate(plants):
        if res.unstable[k]:
            assert np.isnan(res.nadir[k])
            continue
        tr = lfc.simulate(p, pi, load, t_end=10.0)
        assert res.nadir[k] == np.max(metrics.peak_deviation(tr.t, tr.df))
        assert res.settling_time[k] == np.max(metrics.settling_time(tr.t, tr.ace, final=0.0))
    # a law with gains far past the margin is unstable on every plant: nothing to quantile
    hot = monte_carlo(plants[:2], PI(system, integral_gain=-3.0), load, t_end=2.0)
    assert hot.unstable.all()
    header, rows = summary_table({"hot": hot, "PI": res.take(3)})
    assert rows[0][header.index("nadir_median_Hz")] == "none" and rows[1][1] == 3


class DoubledPI(PI):
    def _compute(self, t, measurement):          # a changed law: not compiled
        return 2.0 * super()._compute(t, measurement)


def test_monte_carlo_of_a_controller_without_compiled_law_runs_the_generic_loop(system):
    from lfc.analysis.robustness import monte_carlo
    res = monte_carlo(perturbed_systems(system, 2, 0.2, seed=1), DoubledPI(system),
                      lfc.disturbance.step([0.1] * 3), t_end=3.0)
    assert res.path == "generic" and np.isnan(res.radius).all() and not res.unstable.any()
    # a constrained MPC runs compiled, but its law is not linear: no spectral radius
    cons = LaguerreMPC(system, a=0.3, N=4, prediction_horizon=20, sample_time=0.1,
                       constraints=Constraints(du_max=2e-3, du_min=-2e-3))
    res = monte_carlo(perturbed_systems(system, 2, 0.2, seed=1), cons,
                      lfc.disturbance.step([0.1] * 3), t_end=3.0)
    assert res.path == "compiled" and np.isnan(res.radius).all()


@settings(max_examples=12, deadline=None)
@given(seed=st.integers(0, 2 ** 16), n=st.integers(1, 5), chunk=st.integers(1, 4),
       kept=st.lists(st.sampled_from(SIGNALS), min_size=1, max_size=4, unique=True),
       per_scenario_loads=st.booleans(), grc=st.sampled_from([None, 0.3]))
def test_any_batch_equals_its_single_runs(system, seed, n, chunk, kept, per_scenario_loads,
                                          grc):
    # Whatever the plants, the chunking, the kept signals and the sharing of the load, the
    # batched path gives each scenario's single run to the last bit.
    from lfc.sim import batch as batch_module
    plants = perturbed_systems(system, n, 0.25, seed=seed)
    loads = _loads(n) if per_scenario_loads else _loads(1)[0]
    pi = PI(system, proportional_gain=-0.05)
    old, batch_module.BATCH_CHUNK = batch_module.BATCH_CHUNK, chunk
    try:
        batch = simulate_batch(plants, pi, loads, t_end=1.5, signals=kept,
                               generation_rate_limit=grc, on_divergence="record")
    finally:
        batch_module.BATCH_CHUNK = old
    assert list(batch.signals) == kept and not batch.diverged.any()
    for k in range(n):
        single = lfc.simulate(plants[k], pi, loads[k] if per_scenario_loads else loads,
                              t_end=1.5, generation_rate_limit=grc)
        assert batch.metadata[k]["path"] == "compiled-batch"
        for s in kept:
            np.testing.assert_array_equal(batch.signal(s)[k], single.signal(s), err_msg=s)
