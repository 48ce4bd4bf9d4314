"""Benchmark: adaptive IMC-MPC per case and identifier (Sec. 4.5).

Baselines measured in the same run: the plain Laguerre MPC on the same case and seed, and
the same IMC on the generic Python loop (``simulate(..., path="generic")``, the reference
of the compiled IMC loop of :mod:`lfc.control.imc_compiled`; column "generic", and
"gen/comp" the speed-up of the compiled path). Times include building the IMC (the inner
MPC's design), as a notebook pays it. The first compiled run of the process (numba
loading its on-disk cache, or compiling on a cold cache) is printed first. Also
printed: the ratio against the thesis's CPU times (MPC 1.5509 s, adaptive IMC 6.6927 s for
ELM case I, Intel i7 2.9 GHz, MATLAB 2016a, Sec. 4.5.2) and the time per re-identification.
Named baselines for PEM and ELM: the same IMC with the identifier as it was before the exact
PEM Jacobian (``bench_ident.previous_identifier``), printed as "... previous"; the
last column of its rows is the speed-up of the current implementation over it. Targets (issue
9): adaptive IMC-ELM 30-s case <= 20 ms, adaptive IMC-PEM <= 150 ms. Prints only.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

import lfc
from bench_ident import previous_identifier
from lfc.study.build import build_controller, build_imc
from lfc.study.config import load_study
from lfc.sim import simulate
from lfc.study.runs import case_disturbance, case_plant, run_case

ROOT = Path(__file__).resolve().parents[1]
THESIS_MPC, THESIS_IMC = 1.5509, 6.6927


def timed(func, repeat=3, setup=None):
    """Best wall time of ``func()`` (or ``func(setup())``, ``setup`` not timed) and its
    last result."""
    best, out = np.inf, None
    for _ in range(repeat):
        args = () if setup is None else (setup(),)
        start = time.perf_counter()
        out = func(*args)
        best = min(best, time.perf_counter() - start)
    return best, out


def run_on(study, system, case_name, controller, path):
    """:func:`lfc.study.runs.run_case` (seed 0) on the given simulation path."""
    case = study.case(case_name)
    return simulate(case_plant(system, case), controller,
                    case_disturbance(study, case, system.n_areas, 0),
                    t_end=study.simulation.t_end, dt=study.simulation.dt, path=path)


def main():
    system = lfc.load_system(ROOT / "data" / "systems" / "three_area.toml")
    study = load_study(ROOT / "data" / "experiments" / "ch4.toml", n_areas=system.n_areas)
    t_end = study.simulation.t_end
    previous_classes = {"pem": previous_identifier("pem", "PredictionErrorSS"),
                        "elm": previous_identifier("elm", "ExtremeLearningMachine")}
    start = time.perf_counter()
    first = run_on(study, system, "pem_I", build_imc(study, system, "mpc_pem", None), "auto")
    print(f"first compiled IMC run of the process (numba cache load or compile): "
          f"{time.perf_counter() - start:.3f} s, path {first.metadata['path']}")
    print(f"adaptive IMC-MPC, {t_end:g} s per run, best of 3 (seed 0)")
    print("total: build + simulate on the compiled path; simulate: the same without the "
          "build (the IMC's inner MPC design); generic: build + simulate on the generic loop")
    print(f"{'case':8s} {'controller':28s} {'total [s]':>10s} {'simulate':>9s} "
          f"{'generic [s]':>11s} {'gen/comp':>8s} {'per re-id [ms]':>15s} {'vs MPC':>8s} "
          f"{'thesis 6.69 s / ours':>21s}")
    for case, mpc_name, idents in (("pem_I", "mpc_pem", ("ls", "rls", "pem", "kalman")),
                                   ("pem_III", "mpc_pem", ("pem",)),
                                   ("elm_I", "mpc_elm", ("elm",))):
        base, _ = timed(lambda: run_case(study, system, case,
                                         build_controller(system, study, mpc_name)))
        print(f"{case:8s} {'MPC (baseline)':28s} {base:10.3f} {'':>9s} {'':>11s} {'':>8s} "
              f"{'':>15s} {1.0:8.2f} {THESIS_MPC / base:20.0f}x (vs 1.55 s)")
        fixed_generic, _ = timed(lambda: run_on(study, system, case,
                                                build_imc(study, system, mpc_name, None),
                                                "generic"))
        fixed, _ = timed(lambda: run_on(study, system, case,
                                        build_imc(study, system, mpc_name, None), "auto"))
        fixed_sim, _ = timed(lambda imc: run_on(study, system, case, imc, "auto"),
                             setup=lambda: build_imc(study, system, mpc_name, None))
        print(f"{case:8s} {'IMC fixed model':28s} {fixed:10.3f} {fixed_sim:9.3f} "
              f"{fixed_generic:11.3f} {fixed_generic / fixed:8.2f} {'':>15s} "
              f"{fixed / base:8.2f} {THESIS_IMC / fixed:20.0f}x")
        for ident in idents:
            variants = [(ident, scenario, False) for scenario in ("static", "adaptive")]
            if ident in previous_classes:
                variants.append((ident, "adaptive", True))
            exact_time = None
            for ident_, scenario, previous in variants:
                holder = {}

                def build():
                    imc = build_imc(study, system, mpc_name, ident_, scenario=scenario)
                    if previous:
                        imc.identifier = previous_classes[ident_](**imc.identifier.get_params())
                    holder["imc"] = imc
                    return imc

                def run(path="auto"):
                    return run_on(study, system, case, build(), path)

                generic, _ = timed(lambda: run("generic"))
                simulate_only, _ = timed(lambda imc: run_on(study, system, case, imc, "auto"),
                                         setup=build)
                total, trace = timed(run)
                assert trace.metadata["path"] == "compiled", trace.metadata["path"]
                per = 1e3 * float(np.mean(holder["imc"].reidentification_times_))
                label = f"IMC {ident_} {scenario}" + (" previous" if previous else "")
                ratio = (f"{total / exact_time:19.1f}x (vs current)" if previous
                         else f"{THESIS_IMC / total:20.0f}x")
                print(f"{case:8s} {label:28s} {total:10.3f} {simulate_only:9.3f} "
                      f"{generic:11.3f} {generic / total:8.2f} {per:15.2f} {total / base:8.2f} "
                      f"{ratio}")
                if scenario == "adaptive" and not previous:
                    exact_time = total


if __name__ == "__main__":
    main()
