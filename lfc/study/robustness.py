"""The robustness notebook (our extension, not in the thesis): every controller, designed on
the nominal Table 3.1 system, against a Monte Carlo draw of perturbed plants.

The library does the work (:func:`lfc.sim.perturbed_systems`, :func:`lfc.sim.simulate_batch`
through :func:`lfc.analysis.robustness.monte_carlo`); this module turns the validated
parameters (:class:`lfc.study.config.RobustnessParameters`) and the study files into the
runs, the summary table and the two distribution figures.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np

from ..analysis.robustness import ecdf, monte_carlo, summary_table
from ..model import load_system
from ..sim import disturbance, perturbed_systems
from .build import build_controller, build_imc
from .config import load_experiment, load_study

__all__ = ["FAST", "CONTROLLERS", "RobustnessStudy", "robustness_study", "run_controllers",
           "summary_rows", "wall_time_rows", "ecdf_figure", "violin_figure"]

#: Plants, IMC plants and run length [s] of fast mode (the test suite).
FAST = {"n_plants": 20, "n_imc": 2, "t_end": 10.0}
#: The controllers compared, in table order; the adaptive IMC runs on the first ``n_imc``.
CONTROLLERS = ("PI", "Laguerre MPC", "Adaptive IMC")
#: Study-file tables of the adaptive IMC of Sec. 4.5.2 (ELM identification, scenario 2).
IMC_CONTROLLER, IMC_IDENTIFIER = "mpc_elm", "elm"


@dataclass(frozen=True)
class RobustnessStudy:
    """What the robustness runs need, read and checked once.

    Attributes
    ----------
    system : PowerSystem
        The nominal design model (Table 3.1).
    experiment, study : ExperimentFile, StudyFile
        Chapter-3 (PI, Laguerre MPC) and chapter-4 (adaptive IMC) settings.
    n_plants, n_imc : int
        Plants of the draw, and the first of them that the adaptive IMC runs on.
    t_end, dt : float
        Run length and plant step [s].
    step_pu, spread, plant_seed, settling_band, imc_seed
        As the notebook parameters.
    """

    system: object
    experiment: object
    study: object
    n_plants: int
    n_imc: int
    t_end: float
    dt: float
    step_pu: float
    spread: float
    plant_seed: int
    settling_band: float
    imc_seed: int

    def describe(self) -> str:
        """One line: the system, the plant counts and the run length."""
        return (f"{self.system} | plants {self.n_plants} | IMC subset {self.n_imc} | "
                f"t_end {self.t_end:g}")

    def comment(self) -> str:
        """The summary table's comment line: the draw, the load and the settling band."""
        return (f"{self.n_plants} plants, 2H, D, Tg, Tt, R each x U[{1 - self.spread:g}, "
                f"{1 + self.spread:g}] per area, seed {self.plant_seed}; {self.step_pu:g} pu "
                f"step in every area, {self.t_end:g} s; ACE settling band "
                f"{self.settling_band:g} of the largest deviation")


def robustness_study(params) -> RobustnessStudy:
    """Read the files the parameters name; fast mode shortens the draw and the runs.

    Parameters
    ----------
    params : RobustnessParameters
        Validated by :func:`lfc.study.session.open_notebook`.

    Raises
    ------
    lfc.model.SystemFileError, ExperimentFileError
        A malformed system or study file (one line naming the file and the field), or a
        study file without the ``pi``/``laguerre`` or ``mpc_elm``/``elm`` tables.
    """
    system = load_system(params.system_file)
    experiment = load_experiment(params.experiment_file)
    study = load_study(params.study_file, n_areas=system.n_areas)
    for name in ("pi", "laguerre"):
        experiment.controller(name)
    study.controller(IMC_CONTROLLER)
    study.identifier(IMC_IDENTIFIER)
    sizes = FAST if params.fast else {"n_plants": params.n_plants, "n_imc": params.n_imc,
                                      "t_end": params.t_end}
    return RobustnessStudy(system, experiment, study, dt=experiment.simulation.dt,
                           step_pu=params.step_pu, spread=params.spread,
                           plant_seed=params.plant_seed, settling_band=params.settling_band,
                           imc_seed=params.imc_seed, **sizes)


def run_controllers(rs: RobustnessStudy) -> tuple[dict, dict]:
    """Draw the plants and run every controller of :data:`CONTROLLERS` on them (the PI and
    the Laguerre MPC on all, compiled; the adaptive IMC on the first ``n_imc``, plant by plant).

    Returns
    -------
    results : dict
        Controller name -> :class:`lfc.analysis.robustness.RobustnessResult`.
    wall : dict
        Controller name -> wall time of its :func:`monte_carlo` call [s] (machine-dependent).
    """
    plants = perturbed_systems(rs.system, rs.n_plants, rs.spread, seed=rs.plant_seed)
    load = disturbance.step([rs.step_pu] * rs.system.n_areas)
    controllers = {
        "PI": (build_controller(rs.system, rs.experiment, "pi"), rs.n_plants),
        "Laguerre MPC": (build_controller(rs.system, rs.experiment, "laguerre"), rs.n_plants),
        "Adaptive IMC": (build_imc(rs.study, rs.system, IMC_CONTROLLER, IMC_IDENTIFIER,
                                   scenario="adaptive", seed=rs.imc_seed), rs.n_imc),
    }
    results, wall = {}, {}
    for name, (controller, n) in controllers.items():
        start = time.perf_counter()
        results[name] = monte_carlo(plants[:n], controller, load, rs.t_end, rs.dt,
                                    settling_band=rs.settling_band)
        wall[name] = time.perf_counter() - start
    return results, wall


def summary_rows(results: dict, n_imc: int) -> tuple[list, list]:
    """The summary table (:func:`lfc.analysis.robustness.summary_table`): one row per
    controller on its plants, then the PI and the Laguerre MPC again on the IMC's subset
    (the same first ``n_imc`` plants), for a paired comparison."""
    table = {f"{name} ({r.n_plants} plants)": r for name, r in results.items()}
    table.update({f"{name} (first {n_imc} plants)": results[name].take(n_imc)
                  for name in ("PI", "Laguerre MPC")})
    return summary_table(table)


def wall_time_rows(results: dict, wall: dict, fast: bool) -> list:
    """Rows (controller, plants, path, wall time [s] rounded to 0.1 s, or "n/a (fast mode)"
    so that the fast-mode table is deterministic)."""
    return [[name, r.n_plants, r.path, "n/a (fast mode)" if fast else round(wall[name], 1)]
            for name, r in results.items()]


#: (field of RobustnessResult, axis label) of the two distributions.
_DISTRIBUTIONS = (("nadir", "frequency nadir max |Δf| [Hz]"),
                  ("settling_time", "ACE settling time [s]"))


def ecdf_figure(results: dict, n_plants: int, spread: float):
    """Empirical CDFs of the nadir and of the settling time (settled plants), one line per
    controller."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    for name, r in results.items():
        for ax, (field, _) in zip(axes, _DISTRIBUTIONS):
            x, F = ecdf(getattr(r, field))
            ax.step(x, F, where="post", label=f"{name} ({r.n_plants} plants)")
    axes[0].set_xlabel(_DISTRIBUTIONS[0][1])
    axes[1].set_xlabel(_DISTRIBUTIONS[1][1] + " (settled plants)")
    for ax in axes:
        ax.set_ylabel("fraction of plants")
        ax.grid(alpha=0.3)
    axes[0].legend(loc="lower right", fontsize=8)
    fig.suptitle(f"ECDF over {n_plants} plants perturbed ±{100 * spread:g} %")
    return fig


def violin_figure(results: dict):
    """Violin plots of the finite nadirs and settling times, with the count per controller."""
    fig, axes = plt.subplots(1, 2, figsize=(10, 3.8))
    names = list(results)
    for ax, (field, label) in zip(axes, _DISTRIBUTIONS):
        data = [getattr(results[n], field)[np.isfinite(getattr(results[n], field))]
                for n in names]
        ax.violinplot(data, showmedians=True)
        ax.set_xticks(range(1, len(names) + 1), [f"{n}\n({len(d)})" for n, d in zip(names, data)])
        ax.set_ylabel(label)
        ax.grid(alpha=0.3, axis="y")
    return fig
