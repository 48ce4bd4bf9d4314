"""Benchmark of the compiled closed loop, the compiled Hildreth QP and the batch dimension.

The 300 s Table 3.6 sequence at dt = 0.01 s (30,000 plant steps), the controllers of
``data/experiments/ch3.toml``. Every ratio is against a baseline measured in the same run:

- the thesis's CPU time for its 300 s runs (PI 32.79 s, MPC 31.82 s, Sec. 3.5c);
- the generic path (``lfc.simulate(..., path="generic")``, the Python loop);
- python-control's ``forced_response`` of the same closed loop (the discrete closed-loop
  matrix (4.21) of ``lfc.analysis.closed_loop`` with the load as input);
- the fused-loop floor: a minimal numba recurrence z(k+1) = A_cl z(k) + B_cl ΔPL(k) of the
  same closed loop, no limits, no checks, no Python around it; for the MPC (Ts = 0.1 s) it
  is lifted to the controller's sample time, so it makes 10 times fewer steps than the
  simulation (which also records the state between samples);
- for the constrained MPC, the generic loop with the compiled and with the Python Hildreth
  iteration (``qp_compiled = False``);
- for the batch of N_BATCH perturbed plants (``simulate_batch``, one batched compiled
  call): the per-scenario loop it replaced (one ``lfc.simulate`` per plant, measured on
  N_LOOP plants and extrapolated), the thesis's PI time x N and the generic loop x N.

Also printed: the numba compile cost (a fresh process with an empty cache) against the
cached start. Run: ``.venv/bin/python benchmarks/bench_compiled.py``. Not a timed test.
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time

import control
import numba
import numpy as np

import lfc
from lfc.analysis.closed_loop import closed_loop_matrix
from lfc.model import zoh
from lfc.study.build import build_controller

from bench_ch3 import REPEATS, ROOT, THESIS_CPU, sequence_case  # same baselines as bench_ch3

N_BATCH = 1000
#: Scenarios of the per-scenario loop, the batch's baseline (extrapolated to N_BATCH).
N_LOOP = 50


@numba.njit(cache=True)
def floor_loop(A_cl, B_cl, load, out):  # pragma: no cover - compiled
    """z(k+1) = A_cl z(k) + B_cl ΔPL(k): the least work the closed loop needs per step."""
    n = A_cl.shape[0]
    z = np.zeros(n)
    z_new = np.zeros(n)
    out[0] = z
    for k in range(load.shape[0] - 1):
        for i in range(n):
            s = 0.0
            for j in range(n):
                s += A_cl[i, j] * z[j]
            for j in range(load.shape[1]):
                s += B_cl[i, j] * load[k, j]
            z_new[i] = s
        z[:] = z_new
        out[k + 1] = z
    return out


def best(func, repeat=REPEATS):
    times, out = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        out = func()
        times.append(time.perf_counter() - start)
    return min(times), out


def ms(x):
    return f"{1e3 * x:9.2f} ms"


def row(label, ours, baselines):
    cells = "  ".join(f"{name} {value / ours:8.1f}x" for name, value in baselines.items())
    print(f"  {label:<34}{ms(ours)}   {cells}")


def closed_loop_peer(system, ctrl, trace):
    """(A_cl, B_cl, Ts, t, load) of the closed loop (4.21) lifted to the controller's sample
    time, driven by the load the simulation applied (held over each sample)."""
    Ts = ctrl.sample_time
    stride = int(round(Ts / trace.metadata["dt"]))
    A_cl = closed_loop_matrix(system, ctrl)
    A, _, Bl, _ = system.matrices()
    _, Bl_d = zoh(A, Bl, Ts)
    B_cl = np.vstack([Bl_d, np.zeros((A_cl.shape[0] - Bl_d.shape[0], Bl_d.shape[1]))])
    return A_cl, B_cl, Ts, trace.t[::stride], np.ascontiguousarray(trace.dPL[::stride])


def compile_cost(timeout: float = 600.0):
    """Seconds to import lfc and run short PI, constrained MPC and batch simulations: with
    an empty numba cache, then cached; or the reason it could not be measured (a string)."""
    code = ("import time; s = time.perf_counter(); import lfc; "
            "from lfc.control import PI, Constraints, LaguerreMPC; "
            "sy = lfc.load_system(%r); lfc.simulate(sy, PI(sy), None, 1.0); "
            "c = LaguerreMPC(sy, prediction_horizon=20, sample_time=0.1, "
            "constraints=Constraints(du_max=1e-3, du_min=-1e-3)); "
            "lfc.simulate(sy, c, lfc.disturbance.step([0.1] * 3), 1.0); "
            "lfc.simulate_batch([sy, sy], PI(sy), None, 1.0); "
            "print(time.perf_counter() - s)" % str(ROOT / "data" / "systems" / "three_area.toml"))
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    out = {}
    with tempfile.TemporaryDirectory() as cache:
        for label in ("empty numba cache", "cached"):
            try:
                res = subprocess.run([sys.executable, "-c", code],
                                     env={**env, "NUMBA_CACHE_DIR": cache},
                                     capture_output=True, text=True, timeout=timeout)
            except subprocess.TimeoutExpired:
                return f"the {label} run took more than {timeout:g} s"
            lines = res.stdout.strip().splitlines()
            if res.returncode != 0 or not lines:
                tail = (res.stderr.strip().splitlines() or ["no output"])[-1]
                return f"the {label} run failed (exit {res.returncode}): {tail}"
            out[label] = float(lines[-1])
    return out


def main():
    sys.stdout.reconfigure(line_buffering=True)     # each line as it is measured, also in a pipe
    system, exp, dt, t_end, dist = sequence_case()
    print(f"300 s Table 3.6 sequence, dt = {dt:g} s ({int(t_end / dt):,} steps), best of "
          f"{REPEATS}; numba {numba.__version__}")

    for label, name, thesis in (("PI", "pi", "PI"), ("Laguerre MPC", "laguerre", "MPC"),
                                ("classical MPC", "mpc", "MPC")):
        ctrl = build_controller(system, exp, name)
        lfc.simulate(system, ctrl, dist, t_end, dt)                       # warm the cache
        ours, trace = best(lambda: lfc.simulate(system, ctrl, dist, t_end, dt))
        generic, ref = best(lambda: lfc.simulate(system, ctrl, dist, t_end, dt,
                                                 path="generic"), repeat=2)
        A_cl, B_cl, Ts, t_c, load_c = closed_loop_peer(system, ctrl, trace)
        z = np.empty((len(t_c), A_cl.shape[0]))
        floor_loop(A_cl, B_cl, load_c, z)
        floor, z = best(lambda: floor_loop(A_cl, B_cl, load_c, z))
        sys_cl = control.ss(A_cl, B_cl, np.eye(A_cl.shape[0]), 0, Ts)
        peer, resp = best(lambda: control.forced_response(sys_cl, T=t_c, U=load_c.T), repeat=3)
        stride = int(round(Ts / dt))
        df = trace.df[::stride]
        err = max(np.abs(resp.states[2:12:4].T - df).max(), np.abs(z[:, 2:12:4] - df).max())
        err_generic = max(np.abs(trace.signal(s) - ref.signal(s)).max()
                          for s in ("df", "dPm", "dPtie", "u"))
        print(f"\n{label}: path {trace.metadata['path']}; |compiled - generic| "
              f"{err_generic:.1e}, |compiled - closed-loop peers| {err:.1e} at the samples")
        row("lfc.simulate (compiled)", ours,
            {"thesis": THESIS_CPU[thesis], "generic": generic, "forced_response": peer})
        row(f"fused-loop floor ({len(t_c) - 1:,} steps)", floor, {"of compiled": ours})
        print(f"  {'':<34}generic {ms(generic)}, forced_response {ms(peer)}, "
              f"thesis {THESIS_CPU[thesis]:.2f} s")

    print("\nConstrained Laguerre MPC (rate and amplitude bounds of ch3.toml)")
    ctrl = build_controller(system, exp, "laguerre_constrained")
    lfc.simulate(system, ctrl, dist, t_end, dt)
    ours, trace = best(lambda: lfc.simulate(system, ctrl, dist, t_end, dt), repeat=3)
    active = np.array(ctrl.qp_active_)
    generic, ref = best(lambda: lfc.simulate(system, ctrl, dist, t_end, dt, path="generic"),
                        repeat=2)
    times = np.array(ctrl.compute_times_)
    ctrl.qp_compiled = False
    python, _ = best(lambda: lfc.simulate(system, ctrl, dist, t_end, dt, path="generic"),
                     repeat=2)
    ctrl.qp_compiled = True
    err = max(np.abs(trace.signal(s) - ref.signal(s)).max() for s in ("df", "dPm", "u"))
    print(f"  path {trace.metadata['path']}; QP active in {active.sum()} of {len(active)} "
          f"samples; generic loop: median QP step {1e6 * np.median(times[active]):.0f} us; "
          f"|compiled - generic| {err:.1e}")
    row("lfc.simulate (compiled)", ours, {"thesis": THESIS_CPU["MPC"], "generic": generic,
                                          "generic, Python QP": python})

    print(f"\nBatch: {N_BATCH} perturbed plants (±20 %), PI, 300 s sequence, df and ace kept; "
          f"{numba.get_num_threads()} numba threads ({numba.threading_layer()} layer)")
    pi = build_controller(system, exp, "pi")
    plants = lfc.perturbed_systems(system, N_BATCH, 0.2, seed=0)
    lfc.simulate_batch(plants[:2], pi, dist, t_end, dt, signals=("df", "ace"))   # warm the cache
    wall, batch = best(lambda: lfc.simulate_batch(plants, pi, dist, t_end, dt,
                                                  signals=("df", "ace"),
                                                  on_divergence="record"), repeat=2)
    # The per-scenario loop simulate_batch ran before: one lfc.simulate per plant (each on
    # the compiled path) and a copy of the kept signals; on N_LOOP plants, extrapolated.
    def per_scenario():
        kept = {s: np.empty((N_LOOP, len(batch.t), system.n_areas)) for s in ("df", "ace")}
        for k in range(N_LOOP):
            trace = lfc.simulate(plants[k], pi, dist, t_end, dt)
            for s in kept:
                kept[s][k] = trace.signal(s)
        return kept
    loop, kept = best(per_scenario, repeat=2)
    loop *= N_BATCH / N_LOOP
    single, _ = best(lambda: lfc.simulate(plants[0], pi, dist, t_end, dt, path="generic"),
                     repeat=1)
    err = max(np.abs(kept[s] - batch.signal(s)[:N_LOOP]).max() for s in kept)
    print(f"  path {batch.metadata[0]['path']}; {N_BATCH} scenarios in {wall:.2f} s "
          f"({1e3 * wall / N_BATCH:.2f} ms each, {batch.diverged.sum()} diverged); "
          f"|batch - simulate| {err:.1e} on the first {N_LOOP}")
    print(f"  per-scenario loop {1e3 * loop / N_BATCH:.2f} ms each ({N_LOOP} measured, "
          f"{loop:.1f} s for all); generic loop {single:.2f} s each, "
          f"{N_BATCH * single:.0f} s for all (extrapolated)")
    row("simulate_batch", wall, {"per-scenario loop": loop,
                                 "thesis x N": N_BATCH * THESIS_CPU["PI"],
                                 "generic x N": N_BATCH * single})

    print("\nnumba compile cost (fresh process: import lfc, a 1 s PI, a 1 s constrained "
          "Laguerre MPC run and a 2-scenario batch)")
    cost = compile_cost()
    if isinstance(cost, str):
        print(f"  not measured: {cost}")
    else:
        print("  " + ", ".join(f"{k} {v:.2f} s" for k, v in cost.items())
              + f"; compile {cost['empty numba cache'] - cost['cached']:.2f} s")
    print("\ntargets: PI and unconstrained Laguerre <= 15 ms, constrained <= 60 ms, "
          f"{N_BATCH} batched PI <= 5 s")


if __name__ == "__main__":
    main()
