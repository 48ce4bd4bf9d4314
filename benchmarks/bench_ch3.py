"""Benchmark of the chapter-3 sequence case (Sec. 3.5c, Table 3.6): PI and Laguerre MPC.

300 s, loads changing every 60 s (Table 3.6), plant step dt = 0.01 s. Prints:

- wall time of ``lfc.simulate`` (best of ``REPEATS``) and the speed-up against the CPU times
  quoted in the thesis (PI 32.7930 s, MPC 31.8222 s; MATLAB, machine not stated);
- the share of the wall time spent inside the controller (the rest is the simulation loop);
- median and worst per-step compute time of the MPC, unconstrained and with the rate and
  amplitude bounds of ``ch3.toml [controllers.laguerre_constrained]`` (split into steps with
  and without an active QP);
- a peer in the same run: the PI closed loop simulated by python-control's
  ``input_output_response``, (a) with the continuous PI (solve_ivp, rtol 1e-8) and (b) as the
  same sampled-data system (discrete plant + discrete PI interconnected by
  ``control.interconnect``), with the largest ACE difference and our time / peer time.

Run: ``.venv/bin/python benchmarks/bench_ch3.py``. A plain script, not a timed test.
"""

from __future__ import annotations

import time
from pathlib import Path

import control
import numpy as np

import lfc
from lfc.study.build import build_controller
from lfc.study.config import load_experiment
from lfc.model import zoh

ROOT = Path(__file__).resolve().parents[1]
REPEATS = 5
THESIS_CPU = {"PI": 32.7930, "MPC": 31.8222}     # Sec. 3.5c, data/published/cpu_times.csv
TABLE_3_6 = np.array([[0.01, 0, -0.02, 0, -0.03],  # areas x periods
                      [0, 0.02, 0, 0, 0.03],
                      [0, 0, 0, 0.02, 0]])


def best_run(system, make_controller, disturbance, t_end, dt):
    best, trace, ctrl = np.inf, None, None
    for _ in range(REPEATS):
        c = make_controller()
        start = time.perf_counter()
        # The generic loop calls the controller at every sample, as the thesis's simulation
        # does; bench_compiled.py times the compiled path.
        tr = lfc.simulate(system, c, disturbance, t_end=t_end, dt=dt, path="generic")
        wall = time.perf_counter() - start
        if wall < best:
            best, trace, ctrl = wall, tr, c
    return best, trace, ctrl


def us(x):
    return f"{1e6 * x:8.1f} us"


def sequence_case():
    """The 300 s Table 3.6 sequence case of ch3.toml: system, experiment, dt, t_end, load."""
    system = lfc.load_system(ROOT / "data" / "systems" / "three_area.toml")
    exp = load_experiment(ROOT / "data" / "experiments" / "ch3.toml")
    dist = lfc.disturbance.sequence(TABLE_3_6.T, exp.simulation.sequence_period)
    return system, exp, exp.simulation.dt, exp.simulation.t_end_sequence, dist


def main():
    system, exp, dt, t_end, dist = sequence_case()
    n = system.n_areas

    print(f"Sequence case (Table 3.6), t_end = {t_end:g} s, dt = {dt:g} s, best of {REPEATS}, "
          f"generic loop")
    print(f"{'controller':<44}{'wall [s]':>10}{'thesis [s]':>12}{'speed-up':>10}"
          f"{'in ctrl':>9}")
    results = {}
    for label, name, thesis in (("PI", "pi", "PI"), ("Laguerre MPC", "laguerre", "MPC"),
                                ("classical MPC", "mpc", "MPC"),
                                ("Laguerre MPC, rate+amplitude bounds",
                                 "laguerre_constrained", "MPC")):
        wall, trace, ctrl = best_run(system, lambda: build_controller(system, exp, name),
                                     dist, t_end, dt)
        results[name] = (wall, trace, ctrl)
        share = np.sum(ctrl.compute_times_) / wall
        print(f"{label:<44}{wall:>10.3f}{THESIS_CPU[thesis]:>12.4f}"
              f"{THESIS_CPU[thesis] / wall:>9.0f}x{100 * share:>8.0f}%")
    print("targets: >= 100x (PI), >= 50x (MPC)")

    print("\nPer-step MPC compute time (controller sample 0.1 s, 3 areas per step)")
    for label, name in (("unconstrained", "laguerre"), ("constrained", "laguerre_constrained")):
        _, _, ctrl = results[name]
        times = np.array(ctrl.compute_times_)
        print(f"  {label:<14} all steps      median {us(np.median(times))}   "
              f"worst {us(times.max())}   ({len(times)} steps)")
        if name == "laguerre_constrained":
            active = np.array(ctrl.qp_active_)
            for lab, sel in (("QP active", active), ("QP inactive", ~active)):
                if sel.any():
                    print(f"  {'':<14} {lab:<14} median {us(np.median(times[sel]))}   "
                          f"worst {us(times[sel].max())}   ({sel.sum()} steps)")
            print(f"  {'':<14} QP failures: {ctrl.qp_failures_}")
            u = results[name][1].u[::10]
            du = np.diff(np.vstack([np.zeros(n), u]), axis=0)
            print(f"  {'':<14} max |Δu| = {np.abs(du).max():.3g} pu (bound "
                  f"{ctrl.constraints.du_max:g}), max |u| = {np.abs(u).max():.3g} pu")

    # -- peer: python-control ---------------------------------------------------------------
    print("\nPeer: PI closed loop in python-control (input_output_response)")
    wall_pi, trace_pi, pi = results["pi"]
    A, Bc, Bl, C = system.matrices()
    Ki, Kp = np.diag(pi.integral_gain), np.diag(pi.proportional_gain)
    plant = control.ss(A, np.hstack([Bc, Bl]), C[:n], 0, name="plant",
                       inputs=[f"dPc{i}" for i in range(n)] + [f"dPL{i}" for i in range(n)],
                       outputs=[f"ace{i}" for i in range(n)])
    pi_c = control.ss(np.zeros((n, n)), np.eye(n), Ki, Kp, name="pi",
                      inputs=[f"ace{i}" for i in range(n)],
                      outputs=[f"dPc{i}" for i in range(n)])
    loop_c = control.interconnect([plant, pi_c], inplist=[f"dPL{i}" for i in range(n)],
                                  outlist=[f"ace{i}" for i in range(n)])
    Ad, Bd = zoh(A, np.hstack([Bc, Bl]), dt)
    plant_d = control.ss(Ad, Bd, C[:n], 0, dt, name="plant_d", inputs=plant.input_labels,
                         outputs=plant.output_labels)
    # I(k+1) = I(k) + Ts ACE(k), u(k) = Ki I(k) + Kp ACE(k): the PI of lfc.control.PI
    pi_d = control.ss(np.eye(n), pi.sample_time * np.eye(n), Ki, Kp, dt, name="pi_d",
                      inputs=pi_c.input_labels, outputs=pi_c.output_labels)
    loop_d = control.interconnect([plant_d, pi_d], inplist=[f"dPL{i}" for i in range(n)],
                                  outlist=[f"ace{i}" for i in range(n)])
    for label, loop, kwargs in (
            ("continuous PI, solve_ivp RK45 rtol 1e-8", loop_c,
             dict(solve_ivp_kwargs=dict(rtol=1e-8, atol=1e-10))),
            ("sampled-data (discrete plant + PI)", loop_d, {})):
        best = np.inf
        for _ in range(max(1, REPEATS // 2)):
            start = time.perf_counter()
            resp = control.input_output_response(loop, trace_pi.t, trace_pi.dPL.T, **kwargs)
            best = min(best, time.perf_counter() - start)
        diff = np.abs(np.asarray(resp.outputs).T - trace_pi.ace).max()
        print(f"  {label:<42} peer {best:7.3f} s   ours {wall_pi:6.3f} s   "
              f"ours/peer {wall_pi / best:5.2f}   max |ΔACE| {diff:.2e} pu")
    print("  (the continuous peer differs by the O(Ts) sampling error of the 0.01 s PI; "
          "halving Ts halves it)")
    share = np.sum(pi.compute_times_) / wall_pi
    print(f"\nPI run: {100 * share:.0f}% of the wall time inside the controller, "
          f"{100 * (1 - share):.0f}% in the simulation loop")


if __name__ == "__main__":
    main()
