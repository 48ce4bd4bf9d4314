"""Time per re-identification of every lfc.ident identifier.

One re-identification is one ``update`` with a 10-sample chunk (1 s at the 0.1-s sampling
of Sec. 4.5) on a sliding 30-s window (300 samples) of 3-area data, as the adaptive IMC
does every second. The batch identifiers (LeastSquares, PredictionErrorSS) refit on the
window (``window=300``); the recursive ones use a forgetting factor with the same memory,
λ = 1 - 1/300. The baseline is LeastSquares, measured in the same run; the table gives the
median time and the ratio to it. PredictionErrorSS is also timed as it was before the exact
Jacobian (commit ``PREVIOUS``, forward differences) and ExtremeLearningMachine as it was
before its leaner update, both loaded from git history (:func:`previous_identifier`).

Run: ``.venv/bin/python benchmarks/bench_ident.py`` (takes a few seconds).
"""

import subprocess
import sys
import time
import types
from pathlib import Path

import numpy as np

from lfc.ident import (
    ExtremeLearningMachine,
    KalmanIdentifier,
    LeastSquares,
    PredictionErrorSS,
    RecursiveLeastSquares,
)

ROOT = Path(__file__).resolve().parents[1]
PREVIOUS = "89678c3"  # main before the exact Jacobian (issue 9, item 4)
DT = 0.1  # s
WINDOW = 300  # 30 s
CHUNK = 10  # 1 s
N_UPDATES = 40
SEED = 0


def three_area_data(n, seed=SEED):
    """Frequency deviations of a coupled, stable 3-area first-order model driven by ΔP."""
    rng = np.random.default_rng(seed)
    A = np.array([[0.90, 0.05, 0.02], [0.03, 0.80, 0.04], [0.01, 0.05, 0.60]])
    B = np.array([[0.10, 0.02, 0.00], [0.01, 0.20, 0.03], [0.00, 0.02, 0.30]])
    u = 0.1 * rng.standard_normal((n, 3))
    y = np.zeros((n, 3))
    for k in range(n - 1):
        y[k + 1] = A @ y[k] + B @ u[k] + 1e-3 * rng.standard_normal(3)
    return u, y


def previous_identifier(module_name, class_name):
    """Identifier ``class_name`` of ``lfc/ident/<module_name>.py`` at commit PREVIOUS (before
    the exact PEM Jacobian and the leaner ELM update), loaded from git history as
    ``lfc.ident._previous_<module_name>``: the named baseline of the current implementation."""
    path = f"lfc/ident/{module_name}.py"
    source = subprocess.run(["git", "-C", str(ROOT), "show", f"{PREVIOUS}:{path}"],
                            check=True, capture_output=True, text=True).stdout
    # numba caches only functions of files on disk; compile in memory (before any timing).
    source = source.replace("@njit(cache=True)", "@njit")
    module = types.ModuleType(f"lfc.ident._previous_{module_name}")
    module.__package__ = "lfc.ident"
    sys.modules[module.__name__] = module
    exec(compile(source, f"{PREVIOUS}:{path}", "exec"), module.__dict__)
    return getattr(module, class_name)


def time_updates(make, u, y):
    model = make().fit(u[:WINDOW], y[:WINDOW])
    times = []
    for i in range(N_UPDATES):
        lo = WINDOW + i * CHUNK
        t0 = time.perf_counter()
        model.update(u[lo:lo + CHUNK], y[lo:lo + CHUNK])
        times.append(time.perf_counter() - t0)
    return np.median(times), model


def main():
    u, y = three_area_data(WINDOW + N_UPDATES * CHUNK)
    lam = 1.0 - 1.0 / WINDOW
    previous_pem = previous_identifier("pem", "PredictionErrorSS")
    previous_elm = previous_identifier("elm", "ExtremeLearningMachine")
    cases = [
        ("LeastSquares (baseline)", lambda: LeastSquares(window=WINDOW)),
        ("RecursiveLeastSquares", lambda: RecursiveLeastSquares(forgetting=lam)),
        ("KalmanIdentifier", lambda: KalmanIdentifier(forgetting=lam)),
        ("PredictionErrorSS", lambda: PredictionErrorSS(window=WINDOW)),
        ("PEM, previous (FD Jacobian)", lambda: previous_pem(window=WINDOW)),
        ("ExtremeLearningMachine", lambda: ExtremeLearningMachine(forgetting=lam)),
        ("ELM, previous", lambda: previous_elm(forgetting=lam)),
    ]
    print(f"re-identification: update with {CHUNK} samples, {WINDOW}-sample "
          f"({WINDOW * DT:.0f}-s) window, 3 areas, median of {N_UPDATES}")
    print(f"{'identifier':<26}{'time [ms]':>12}{'ratio vs LS':>14}{'frozen':>8}")
    baseline = None
    for name, make in cases:
        t, model = time_updates(make, u, y)
        baseline = t if baseline is None else baseline
        print(f"{name:<26}{1e3 * t:>12.3f}{t / baseline:>14.1f}{model.n_frozen_:>8d}")


if __name__ == "__main__":
    main()
