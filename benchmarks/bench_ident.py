"""Time per re-identification of every lfc.ident identifier, and per inner-MPC redesign.

One re-identification is one ``update`` with a 10-sample chunk (1 s at the 0.1-s sampling
of Sec. 4.5) on a sliding 30-s window (300 samples) of 3-area data, as the adaptive IMC
does every second. The batch identifiers (LeastSquares, PredictionErrorSS) refit on the
window (``window=300``); the recursive ones use a forgetting factor with the same memory,
λ = 1 - 1/300. The baseline is LeastSquares, measured in the same run; the table gives the
median time and the ratio to it. Named baselines loaded from git history
(:func:`previous_module`) and timed in the same run: PredictionErrorSS before the exact
Jacobian (commit ``PREVIOUS``, forward differences) and before the compiled
Levenberg-Marquardt (commit ``BEFORE_COMPILED``, MINPACK with the exact Jacobian), and
ExtremeLearningMachine before its leaner update.

One redesign is what scenario 2 of the adaptive IMC does after an accepted model
(:func:`lfc.study.build.swing_redesign`): ``LaguerreMPC.set_models`` with the three area
models of the ch4 inner MPC (a = 0.3, N = 4, Np = 61) and ``closed_loop_radius`` on the
nominal plant; the whole redesign also rebuilds the system and discretises its areas. The
baseline is the same pair of calls of ``BEFORE_COMPILED``'s LaguerreMPC and
closed_loop_radius, in the same run.

Run: ``OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_ident.py`` (a few seconds;
``make bench`` sets the thread count: multi-threaded BLAS on small matrices is much slower
on a shared 2-core machine).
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
BEFORE_COMPILED = "73543b1"  # main before the compiled PEM optimiser and Laguerre redesign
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


def previous_module(path, commit=PREVIOUS, package="lfc.ident", replace=()):
    """Module ``path`` (e.g. ``lfc/ident/pem.py``) as it was at ``commit``, loaded from git
    history as ``<package>._previous_<name>_<commit>`` with its relative imports resolved in
    ``package``; ``replace`` holds (old, new) source substitutions (e.g. to import another
    previous module). The named baseline of the current implementation."""
    source = subprocess.run(["git", "-C", str(ROOT), "show", f"{commit}:{path}"],
                            check=True, capture_output=True, text=True).stdout
    # numba caches only functions of files on disk; compile in memory (before any timing).
    source = source.replace("@njit(cache=True)", "@njit")
    for old, new in replace:
        source = source.replace(old, new)
    name = f"{package}._previous_{Path(path).stem}_{commit}"
    module = types.ModuleType(name)
    module.__package__ = package
    sys.modules[name] = module
    exec(compile(source, f"{commit}:{path}", "exec"), module.__dict__)
    return module


def previous_identifier(module_name, class_name, commit=PREVIOUS):
    """Identifier ``class_name`` of ``lfc/ident/<module_name>.py`` at ``commit`` (default:
    before the exact PEM Jacobian and the leaner ELM update)."""
    return getattr(previous_module(f"lfc/ident/{module_name}.py", commit), class_name)


def previous_redesign():
    """(LaguerreMPC, closed_loop_radius) as they were at BEFORE_COMPILED."""
    mpc = previous_module("lfc/control/mpc.py", BEFORE_COMPILED, "lfc.control")
    laguerre = previous_module("lfc/control/laguerre.py", BEFORE_COMPILED, "lfc.control",
                               replace=[("from .mpc import", f"from .{mpc.__name__.split('.')[-1]} import")])
    closed_loop = previous_module("lfc/analysis/closed_loop.py", BEFORE_COMPILED, "lfc.analysis")
    return laguerre.LaguerreMPC, closed_loop.closed_loop_radius


def time_updates(make, u, y):
    model = make().fit(u[:WINDOW], y[:WINDOW])
    times = []
    for i in range(N_UPDATES):
        lo = WINDOW + i * CHUNK
        t0 = time.perf_counter()
        model.update(u[lo:lo + CHUNK], y[lo:lo + CHUNK])
        times.append(time.perf_counter() - t0)
    return np.median(times), model


def time_redesigns(controller_class, radius, system, models, repeat=N_UPDATES):
    """Median time of set_models + closed_loop_radius over ``repeat`` redesigns that
    alternate between two sets of area models, and the gains and radius of the last."""
    controller = controller_class(system, a=0.3, N=4, sample_time=DT, prediction_horizon=61)
    times = []
    for i in range(repeat):
        t0 = time.perf_counter()
        controller.set_models(models[i % 2])
        rho = radius(system, controller)
        times.append(time.perf_counter() - t0)
    return np.median(times), controller.gains_, rho


def redesign_table():
    from lfc.analysis.closed_loop import closed_loop_radius
    from lfc.control import LaguerreMPC
    from lfc.control.imc import nominal_internal_model
    from lfc.control.mpc import discretise_area_models
    from lfc.model import load_system
    from lfc.study.build import swing_redesign
    import control

    system = load_system(ROOT / "data" / "systems" / "three_area.toml")
    changed = system.with_areas(inertia_2h=list(system.parameter("inertia_2h") * 1.1),
                                damping=list(system.parameter("damping") * 0.9))
    models = [discretise_area_models(s, DT) for s in (system, changed)]
    previous_class, previous_radius = previous_redesign()
    t_prev, gains_prev, rho_prev = time_redesigns(previous_class, previous_radius, system, models)
    t_now, gains_now, rho_now = time_redesigns(LaguerreMPC, closed_loop_radius, system, models)
    gain_diff = max(float(np.max(np.abs(a - b))) for a, b in zip(gains_now, gains_prev))
    # the whole scenario-2 redesign from an identified first-order model (4.32)
    nominal = nominal_internal_model(system, DT, "net_power")
    A = nominal.A.copy()
    A[np.diag_indices(3)] *= 0.999
    identified = [nominal, control.ss(A, nominal.B, nominal.C, nominal.D, DT)]
    controller = LaguerreMPC(system, a=0.3, N=4, sample_time=DT, prediction_horizon=61)
    redesign = swing_redesign(system)
    whole = []
    for i in range(N_UPDATES):
        t0 = time.perf_counter()
        redesign(controller, identified[i % 2])
        whole.append(time.perf_counter() - t0)
    print(f"\nLaguerre MPC redesign (3 areas, a = 0.3, N = 4, Np = 61), median of {N_UPDATES}")
    print(f"{'redesign':<44}{'time [ms]':>12}{'ratio vs previous':>19}")
    print(f"{'set_models + radius, previous (' + BEFORE_COMPILED + ')':<44}"
          f"{1e3 * t_prev:>12.3f}{1.0:>19.2f}")
    print(f"{'set_models + radius':<44}{1e3 * t_now:>12.3f}{t_now / t_prev:>19.2f}")
    print(f"{'whole swing_redesign (with_areas, ZOH, ...)':<44}{1e3 * np.median(whole):>12.3f}"
          f"{np.median(whole) / t_prev:>19.2f}")
    print(f"largest gain difference to previous {gain_diff:.1e}, radius difference "
          f"{abs(rho_now - rho_prev):.1e}")


def main():
    u, y = three_area_data(WINDOW + N_UPDATES * CHUNK)
    lam = 1.0 - 1.0 / WINDOW
    previous_pem = previous_identifier("pem", "PredictionErrorSS")
    minpack_pem = previous_identifier("pem", "PredictionErrorSS", BEFORE_COMPILED)
    previous_elm = previous_identifier("elm", "ExtremeLearningMachine")
    cases = [
        ("LeastSquares (baseline)", lambda: LeastSquares(window=WINDOW)),
        ("RecursiveLeastSquares", lambda: RecursiveLeastSquares(forgetting=lam)),
        ("KalmanIdentifier", lambda: KalmanIdentifier(forgetting=lam)),
        ("PredictionErrorSS", lambda: PredictionErrorSS(window=WINDOW)),
        ("PEM, MINPACK (exact Jacobian)", lambda: minpack_pem(window=WINDOW)),
        ("PEM, previous (FD Jacobian)", lambda: previous_pem(window=WINDOW)),
        ("ExtremeLearningMachine", lambda: ExtremeLearningMachine(forgetting=lam)),
        ("ELM, previous", lambda: previous_elm(forgetting=lam)),
    ]
    print(f"re-identification: update with {CHUNK} samples, {WINDOW}-sample "
          f"({WINDOW * DT:.0f}-s) window, 3 areas, median of {N_UPDATES}")
    print(f"{'identifier':<30}{'time [ms]':>12}{'ratio vs LS':>14}{'frozen':>8}")
    baseline = None
    for name, make in cases:
        t, model = time_updates(make, u, y)
        baseline = t if baseline is None else baseline
        print(f"{name:<30}{1e3 * t:>12.3f}{t / baseline:>14.1f}{model.n_frozen_:>8d}")
    redesign_table()


if __name__ == "__main__":
    main()
