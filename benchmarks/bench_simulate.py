"""Benchmark: 300 s open-loop simulation at dt = 0.01 s (30,000 steps).

Baseline in the same run: python-control's ``forced_response`` on the same continuous
system and input. Also printed: the ratio against the thesis's CPU time for its 300 s
runs (≈ 32 s in MATLAB 2016a, Sec. 3.5c). Not a timed test: it prints, it does not assert.
"""

from __future__ import annotations

import statistics
import time
from pathlib import Path

import control
import numpy as np

import lfc

ROOT = Path(__file__).resolve().parents[1]
THESIS_300S_CPU = 32.7930  # s, PI sequence run, Sec. 3.5c


def best_of(func, repeat=5):
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        out = func()
        times.append(time.perf_counter() - start)
    return min(times), statistics.median(times), out


def main():
    system = lfc.load_system(ROOT / "data" / "systems" / "three_area.toml")
    table = np.array([[0.01, 0, -0.02, 0, -0.03], [0, 0.02, 0, 0, 0.03], [0, 0, 0, 0.02, 0]])
    dist = lfc.disturbance.sequence(table.T, 60.0)
    ours_best, ours_med, trace = best_of(lambda: lfc.simulate(system, None, dist, 300.0, 0.01))
    ss = system.state_space()
    u = np.vstack([np.zeros((3, len(trace.t))), trace.dPL.T])
    peer_best, peer_med, resp = best_of(lambda: control.forced_response(ss, T=trace.t, U=u))
    err = np.max(np.abs(resp.outputs[3:6] - trace.df.T))
    print("300 s open-loop, 30,000 steps (best of 5; median in brackets)")
    print(f"  lfc.simulate                 {ours_best * 1e3:8.1f} ms  ({ours_med * 1e3:.1f})")
    print(f"  control.forced_response      {peer_best * 1e3:8.1f} ms  ({peer_med * 1e3:.1f})  "
          f"[baseline; max |Δf| difference {err:.1e} Hz]")
    print(f"  ratio forced_response / lfc  {peer_best / ours_best:8.2f}x")
    print(f"  ratio thesis 32.79 s / lfc   {THESIS_300S_CPU / ours_best:8.0f}x")


if __name__ == "__main__":
    main()
