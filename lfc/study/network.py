"""The network notebook (our extension, not in the thesis): the chapter-3 and chapter-4
controllers on a nonlinear ANDES network (IEEE 39-bus, three areas) and on its equivalent
three-area LFC model (3.10)-(3.17).

The library does the work (:class:`lfc.network.AndesPlant`, :func:`lfc.network.equivalent_system`,
:func:`lfc.sim.simulate`, :mod:`lfc.sim.renewables`); this module turns the validated
parameters (:class:`lfc.study.config.NetworkParameters`) and the study files into the runs,
the tables, the verdicts and the figures.
"""

from __future__ import annotations

from dataclasses import dataclass

import matplotlib.pyplot as plt
import numpy as np

from ..analysis import metrics
from ..model import load_system
from ..network import AndesPlant, load_grouping
from ..sim import LinearPlant, SimulationDiverged, disturbance, renewables, simulate
from .build import build_controller, build_imc
from .ch3 import capability, peak_properties, sequence_table
from .config import NotebookParameterError, load_experiment, load_study
from .published import read_published
from .session import _named

__all__ = ["FAST", "CASES", "PLANTS", "NetworkStudy", "network_study",
           "EQUIVALENT_HEADER", "TIES_HEADER", "EQUIVALENCE_HEADER", "METRICS_HEADER",
           "SUMMARY_HEADER", "RENEWABLE_HEADER", "VERDICT_HEADER",
           "equivalent_rows", "tie_rows", "dominant_eigenvalue", "equivalence_runs",
           "controller_makers", "case_controllers", "run_cases", "save_traces", "metric_rows",
           "summary_rows", "renewable_disturbance", "renewable_runs", "renewable_rows",
           "verdict_rows", "equivalence_figure", "step_figure", "renewable_figure"]

#: Run lengths of fast mode (the test suite) [s]: step and noise, sequence hold, renewable.
FAST = {"t_step": 3.0, "sequence_period": 1.0, "t_renewable": 3.0}
#: The cases of section 2, in table order.
CASES = ("step", "sequence", "noise")
#: The two plants every controller runs on, in table order.
PLANTS = ("network", "linear")
#: Steady-state window of the model comparison [s] (at most half the run).
EQUIVALENCE_TAIL = 5.0
#: |ACE| below which the PI is said to have returned it to zero [pu].
ACE_ZERO = 1e-3


@dataclass(frozen=True)
class NetworkStudy:
    """The network, its equivalent model and the study settings, read and checked once.

    Attributes
    ----------
    network : AndesPlant
    equivalent : PowerSystem
        The equivalent three-area model of the network (``network.equivalent``).
    linear : LinearPlant
        The equivalent model as a plant, at the network's step.
    names : list of str
        Area names of the grouping.
    experiment, study : ExperimentFile, StudyFile
        Chapter-3 (PI, Laguerre MPC) and chapter-4 (IMC) settings.
    params : NetworkParameters
    t_step, sequence_period, t_renewable : float
        Run lengths [s] (shortened in fast mode).
    rate_weights : list of float
        MPC and IMC rate weights run (only the last in fast mode: every network run re-loads
        the case, about 2 s).
    sequence_scale : float
        Σβ of the network over Σβ of Table 3.1: Table 3.6 times this gives the network the
        thesis system's uncontrolled frequency deviation.
    table_3_6 : ndarray (n_areas, 5)
        Table 3.6 as printed [pu].
    """

    network: object
    equivalent: object
    linear: object
    names: list
    experiment: object
    study: object
    params: object
    t_step: float
    sequence_period: float
    t_renewable: float
    rate_weights: list
    sequence_scale: float
    table_3_6: np.ndarray

    @property
    def n_areas(self) -> int:
        return self.network.n_areas

    @property
    def fast(self) -> bool:
        return self.params.fast


def network_study(params) -> NetworkStudy:
    """Read every file the parameters name (the study files first, then the ANDES case:
    load, grouping check, power flow).

    Parameters
    ----------
    params : NetworkParameters
        Validated by :func:`lfc.study.session.open_notebook`.

    Raises
    ------
    NotebookParameterError
        ``imc_controller`` or ``identifier`` not a table of the study file.
        ``thesis_system_file`` with another number of areas than the grouping.
    ExperimentFileError, lfc.model.SystemFileError, lfc.network.GroupingFileError
        A malformed file (one line naming the file and the field).
    """
    experiment = load_experiment(params.experiment_file)
    for name in ("pi", "laguerre"):
        experiment.controller(name)
    study = load_study(params.study_file)
    _named("network", "imc_controller", study.controller, params.imc_controller)
    _named("network", "identifier", study.identifier, params.identifier)
    thesis = load_system(params.thesis_system_file)
    table_3_6 = sequence_table(read_published(params.published_dir, "table_3_6.csv"),
                               thesis.n_areas)
    grouping = load_grouping(params.grouping_file)
    if thesis.n_areas != grouping.n_areas:
        raise NotebookParameterError(
            f"network parameter 'thesis_system_file' = {params.thesis_system_file!r}: "
            f"{thesis.n_areas} areas, the grouping file has {grouping.n_areas}")
    network = AndesPlant(grouping)     # loads the case, solves the power flow
    equivalent = network.equivalent
    runs = FAST if params.fast else {"t_step": params.t_step,
                                     "sequence_period": params.sequence_period,
                                     "t_renewable": params.t_renewable}
    weights = list(params.mpc_rate_weights)
    return NetworkStudy(network, equivalent, LinearPlant(equivalent, dt=network.dt),
                        list(network.grouping.area_names), experiment, study, params,
                        rate_weights=weights[-1:] if params.fast else weights,
                        sequence_scale=equivalent.natural_bias.sum() / thesis.natural_bias.sum(),
                        table_3_6=table_3_6, **runs)


# -- 1. equivalent model ----------------------------------------------------------------------

EQUIVALENT_HEADER = ["area", "2H [pu s/Hz]", "D [pu/Hz]", "R [Hz/pu]", "Tg [s]", "Tt [s]",
                     "beta [pu/Hz]"]
TIES_HEADER = ["area i", "area j", "T_ij [pu/rad]"]
#: ``_end``: mean over the last :data:`EQUIVALENCE_TAIL` s.
EQUIVALENCE_HEADER = ["step in", "area", "df_ss (3.22)", "df_end network", "df_end linear",
                      "df_min network", "df_min linear", "rms df difference",
                      "dPtie_end network", "dPtie_end linear"]


def equivalent_rows(ns: NetworkStudy) -> list:
    """One row per area: the aggregated 2H, D, R, Tg, Tt and the bias β of the equivalent."""
    eq = ns.equivalent
    return [[ns.names[i], a.inertia_2h, a.damping, a.droop, a.governor_time_constant,
             a.turbine_time_constant, eq.bias[i]] for i, a in enumerate(eq.areas)]


def tie_rows(ns: NetworkStudy) -> list:
    """One row per pair of areas: the synchronising coefficient T_ij of (3.10)."""
    T, n = ns.equivalent.tie_coefficients, ns.n_areas
    return [[ns.names[i], ns.names[j], T[i, j]] for i in range(n) for j in range(i + 1, n)]


def dominant_eigenvalue(ns: NetworkStudy) -> complex:
    """The eigenvalue of the equivalent model (no supplementary control) with the largest
    real part."""
    eig = np.linalg.eigvals(ns.equivalent.matrices()[0])
    return eig[np.argmax(eig.real)]


def equivalence_runs(ns: NetworkStudy) -> tuple[list, list, float]:
    """A step of ``equivalence_step_pu`` in one area at a time (the first and the last; the
    first only in fast mode), ΔPc = 0, on the network and on the equivalent.

    Returns
    -------
    rows : list
        :data:`EQUIVALENCE_HEADER` rows, per stepped area and area: the steady state (3.22),
        the end and minimum of Δf, the rms Δf difference and the end of ΔPtie.
    traces : list of (area, Trace, Trace)
        Stepped area, network trace, linear trace.
    t_end : float
        Run length [s].
    """
    n, step = ns.n_areas, ns.params.equivalence_step_pu
    t_end = 3.0 if ns.fast else 15.0
    tail = slice(-int(round(min(EQUIVALENCE_TAIL, t_end / 2) / ns.network.dt)), None)
    expected = -step / ns.equivalent.natural_bias.sum()
    rows, traces = [], []
    for area in ([0] if ns.fast else [0, n - 1]):
        amps = np.zeros(n)
        amps[area] = step
        load = disturbance.step(amps)
        net = simulate(None, None, load, t_end=t_end, plant=ns.network)
        lin = simulate(None, None, load, t_end=t_end, plant=ns.linear)
        traces.append((area, net, lin))
        rows += [[ns.names[area], ns.names[i], expected, net.df[tail, i].mean(),
                  lin.df[tail, i].mean(), net.df[:, i].min(), lin.df[:, i].min(),
                  np.sqrt(np.mean((net.df[:, i] - lin.df[:, i]) ** 2)),
                  net.dPtie[tail, i].mean(), lin.dPtie[tail, i].mean()] for i in range(n)]
    return rows, traces, t_end


# -- 2. controllers on the network -------------------------------------------------------------


def _rate_weight(rw: float) -> str:
    return f"r_w={rw:g}"


def _study_with_rate_weight(study, controller_name: str, rate_weight: float):
    """The study with ``[controllers.NAME].rate_weight`` replaced (validated by its schema)."""
    spec = study.controller(controller_name)
    spec = type(spec).model_validate({**spec.model_dump(exclude_unset=True),
                                      "rate_weight": rate_weight})
    return study.model_copy(update={"controllers": {**study.controllers, controller_name: spec}})


def controller_makers(ns: NetworkStudy) -> dict:
    """Controller name -> callable returning a fresh controller designed on the equivalent:
    the PI (ch3.toml gains, ``pi_sample_time``), then per rate weight the Laguerre MPC
    (ch3.toml) and the IMC (ch4.toml ``imc_controller`` with that rate weight,
    ``identifier``, ``imc_scenario``)."""
    p, eq = ns.params, ns.equivalent
    makers = {"PI": lambda: build_controller(eq, ns.experiment, "pi",
                                             sample_time=p.pi_sample_time)}
    for rw in ns.rate_weights:
        study_rw = _study_with_rate_weight(ns.study, p.imc_controller, rw)
        makers[f"Laguerre MPC {_rate_weight(rw)}"] = \
            lambda rw=rw: build_controller(eq, ns.experiment, "laguerre", rate_weight=rw)
        makers[f"IMC {_rate_weight(rw)}"] = lambda study_rw=study_rw: build_imc(
            study_rw, eq, p.imc_controller, p.identifier, scenario=p.imc_scenario)
    return makers


def case_controllers(ns: NetworkStudy, makers: dict) -> dict:
    """Case -> controllers run: every controller on the step; the PI and the last rate
    weight's MPC and IMC on the sequence and the noise (only the step in fast mode)."""
    last = [f"Laguerre MPC {_rate_weight(ns.rate_weights[-1])}",
            f"IMC {_rate_weight(ns.rate_weights[-1])}"]
    cases = {"step": list(makers), "sequence": ["PI"] + last, "noise": ["PI"] + last}
    return {case: cases[case] for case in (CASES[:1] if ns.fast else CASES)}


def _disturbances(ns: NetworkStudy) -> tuple[dict, dict]:
    """Case -> (disturbance, run length [s])."""
    n, p = ns.n_areas, ns.params
    step = lambda: disturbance.step([p.step_pu] * n)
    return ({"step": step(),
             "sequence": disturbance.sequence(ns.sequence_scale * ns.table_3_6.T,
                                              ns.sequence_period),
             "noise": step() + disturbance.noise(p.noise_pu, seed=p.noise_seed, n_areas=n)},
            {"step": ns.t_step, "sequence": 5 * ns.sequence_period, "noise": ns.t_step})


def run_cases(ns: NetworkStudy, makers: dict, cases: dict) -> tuple[dict, dict]:
    """Every (case, controller) of ``cases`` on both plants.

    Returns
    -------
    runs : dict
        (case, controller, plant) -> Trace, for the runs that completed.
    status : dict
        (case, controller, plant) -> "ok", or "diverged: <reason>" when the plant (ANDES)
        could not follow (:class:`lfc.sim.SimulationDiverged`).
    """
    loads, durations = _disturbances(ns)
    plants = {"network": ns.network, "linear": ns.linear}
    runs, status = {}, {}
    for case, names in cases.items():
        for name in names:
            for plant_name in PLANTS:
                key = (case, name, plant_name)
                try:
                    runs[key] = simulate(None, makers[name](), loads[case],
                                         t_end=durations[case], plant=plants[plant_name],
                                         metadata={"case": case})
                    status[key] = "ok"
                except SimulationDiverged as exc:
                    status[key] = "diverged: " + str(exc).split(" (")[0]
    return runs, status


def save_traces(runs: dict, trace_dir) -> None:
    """Rerun recordings of the network runs of the step and sequence cases."""
    for (case, name, plant_name), tr in runs.items():
        if plant_name == "network" and case != "noise":
            tag = name.replace(" ", "_").replace("=", "").lower()
            tr.to_rerun(trace_dir / f"{case}_{tag}_network.rrd")


METRICS_HEADER = ["case", "controller", "plant", "area", "F_B [Hz]", "sigma [Hz]", "Cp",
                  "IAE(ACE) [pu s]", "max|ACE| last 10% [pu]", "status"]
SUMMARY_HEADER = ["case", "controller", "plant", "mean F_B [Hz]", "mean sigma [Hz]",
                  "mean IAE(ACE) [pu s]", "max|ACE| last 10% [pu]", "status"]


def _last_tenth(trace) -> np.ndarray:
    """The ACE over the last 10 % of the run (at least two samples)."""
    return trace.ace[-max(2, len(trace.t) // 10):]


def metric_rows(ns: NetworkStudy, runs: dict, status: dict, cases: dict) -> list:
    """:data:`METRICS_HEADER` rows per case, controller, plant and area: the first peak F_B
    and σ, Cp of Δf (Tables 3.3/3.5 definitions, :mod:`lfc.study.ch3`), the IAE of the ACE
    and the largest |ACE| over the last 10 %; a diverged run has empty cells and its status."""
    n, f0 = ns.n_areas, ns.network.andes_system.config.freq
    rows = []
    for case, names in cases.items():
        for name in names:
            for plant_name in PLANTS:
                key = (case, name, plant_name)
                if key not in runs:
                    rows += [[case, name, plant_name, ns.names[i], "", "", "", "", "",
                              status[key]] for i in range(n)]
                    continue
                tr = runs[key]
                peak = peak_properties(tr.t, tr.df, setpoint=f0)
                cap = capability(tr.df)
                iae = metrics.iae(tr.t, tr.ace)
                tail = np.abs(_last_tenth(tr)).max(axis=0)
                rows += [[case, name, plant_name, ns.names[i], peak["F_B"][i], cap["sigma"][i],
                          cap["Cp"][i], iae[i], tail[i], "ok"] for i in range(n)]
    return rows


def summary_rows(rows: list, n_areas: int) -> list:
    """:data:`SUMMARY_HEADER` rows: per case, controller and plant, the means over the areas
    of F_B, σ and the IAE of :func:`metric_rows`, and the worst |ACE| over the last 10 %."""
    col = {name: METRICS_HEADER.index(name) for name in METRICS_HEADER}
    means = [col["F_B [Hz]"], col["sigma [Hz]"], col["IAE(ACE) [pu s]"]]
    out = []
    for k in range(0, len(rows), n_areas):
        block = rows[k:k + n_areas]
        ok = block[0][col["status"]] == "ok"
        values = [np.mean([r[c] for r in block]) if ok else "" for c in means]
        worst = max(r[col["max|ACE| last 10% [pu]"]] for r in block) if ok else ""
        out.append(block[0][:3] + values + [worst, block[0][col["status"]]])
    return out


# -- 3. renewables -----------------------------------------------------------------------------

RENEWABLE_HEADER = ["plant", "area", "max|df| [Hz]", "sigma df [Hz]", "IAE(ACE) [pu s]",
                    "max|dPL| [pu]"]


def renewable_disturbance(ns: NetworkStudy):
    """PV (``pv_capacity_pu``) in the first area and wind (``wind_capacity_pu``) in the last,
    seeded by ``renewable_seed`` and ``renewable_seed + 1``."""
    n, p = ns.n_areas, ns.params
    pv, wind = np.zeros(n), np.zeros(n)
    pv[0], wind[-1] = p.pv_capacity_pu, p.wind_capacity_pu
    return (renewables.photovoltaic(pv, seed=p.renewable_seed, n_areas=n)
            + renewables.wind(wind, seed=p.renewable_seed + 1, n_areas=n))


def renewable_runs(ns: NetworkStudy, makers: dict, load) -> dict:
    """Plant name -> Trace of the PI under the renewable disturbance ``load``."""
    plants = {"network": ns.network, "linear": ns.linear}
    return {name: simulate(None, makers["PI"](), load, t_end=ns.t_renewable, plant=plants[name],
                           metadata={"case": "renewable"}) for name in PLANTS}


def renewable_rows(ns: NetworkStudy, runs: dict) -> list:
    """:data:`RENEWABLE_HEADER` rows per plant and area: max |Δf|, σ of Δf, IAE of the ACE
    and max |ΔPL|."""
    return [[plant, ns.names[i], np.abs(tr.df[:, i]).max(), metrics.standard_deviation(tr.df[:, i]),
             metrics.iae(tr.t, tr.ace[:, i]), np.abs(tr.dPL[:, i]).max()]
            for plant, tr in runs.items() for i in range(ns.n_areas)]


# -- 4. verdicts -------------------------------------------------------------------------------

VERDICT_HEADER = ["conclusion", "MPC weight", "plant", "verdict"]


def _verdict(holds: bool) -> str:
    return "survives" if holds else "does not survive"


def verdict_rows(ns: NetworkStudy, runs: dict) -> list:
    """Each chapter-3/4 conclusion on the step case, linear equivalent then network: the PI
    returns every ACE to zero (max |ACE| over the last 10 % below :data:`ACE_ZERO`); the
    Laguerre MPC has smaller frequency peaks than the PI (max |Δf|, every area); the IMC-MPC
    has a smaller ACE IAE than the PI in every area. A diverged run fails the conclusion."""
    rows = []
    for plant in ("linear", "network"):
        pi = runs.get(("step", "PI", plant))
        zero = pi is not None and np.abs(_last_tenth(pi)).max() < ACE_ZERO
        rows.append(["ch3: PI drives every ACE to zero", "", plant, _verdict(zero)])
        for rw in ns.rate_weights:
            mpc = runs.get(("step", f"Laguerre MPC {_rate_weight(rw)}", plant))
            imc = runs.get(("step", f"IMC {_rate_weight(rw)}", plant))
            peaks = (pi is not None and mpc is not None
                     and bool(np.all(np.abs(mpc.df).max(0) < np.abs(pi.df).max(0))))
            better = (pi is not None and imc is not None
                      and bool(np.all(metrics.iae(imc.t, imc.ace) < metrics.iae(pi.t, pi.ace))))
            rows += [["ch3: Laguerre MPC has smaller frequency peaks than PI", f"r_w = {rw:g}",
                      plant, _verdict(peaks)],
                     ["ch4: IMC-MPC has a smaller ACE IAE than PI", f"r_w = {rw:g}", plant,
                      _verdict(better)]]
    return rows


# -- figures -----------------------------------------------------------------------------------


def _grid(axes) -> None:
    for ax in np.ravel(axes):
        ax.grid(alpha=0.3)


def equivalence_figure(ns: NetworkStudy, traces: list):
    """Δf and ΔPtie of every area, network (solid) and equivalent (dashed), one column per
    stepped area of :func:`equivalence_runs`."""
    fig, axes = plt.subplots(2, len(traces), figsize=(7.5 * len(traces) / 1.4, 5),
                             squeeze=False, sharex=True)
    for c, (area, net, lin) in enumerate(traces):
        for i in range(ns.n_areas):
            axes[0, c].plot(net.t, net.df[:, i], color=f"C{i}", lw=1.2, label=f"{ns.names[i]} network")
            axes[0, c].plot(lin.t, lin.df[:, i], color=f"C{i}", lw=1.0, ls="--",
                            label=f"{ns.names[i]} linear")
            axes[1, c].plot(net.t, net.dPtie[:, i], color=f"C{i}", lw=1.2)
            axes[1, c].plot(lin.t, lin.dPtie[:, i], color=f"C{i}", lw=1.0, ls="--")
        axes[0, c].set_title(f"{ns.params.equivalence_step_pu:g} pu step in {ns.names[area]}")
        axes[0, c].set_ylabel(r"$\Delta f$ [Hz]")
        axes[1, c].set_ylabel(r"$\Delta P_{tie}$ [pu]")
        axes[1, c].set_xlabel("t [s]")
        _grid(axes[:, c])
    axes[0, 0].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    return fig


def step_figure(ns: NetworkStudy, runs: dict, makers: dict):
    """Δf, ACE and ΔPc of the first area on the step case, every controller but the IMC
    (whose scenario-1 rows repeat the MPC's), network solid and equivalent dashed."""
    fig, axes = plt.subplots(3, 1, figsize=(7.5, 7), sharex=True)
    for c, name in enumerate(makers):
        if name.startswith("IMC"):
            continue
        for plant, ls in zip(PLANTS, ("-", "--")):
            tr = runs.get(("step", name, plant))
            if tr is not None:
                axes[0].plot(tr.t, tr.df[:, 0], color=f"C{c}", ls=ls, lw=1.1, label=f"{name}, {plant}")
                axes[1].plot(tr.t, tr.ace[:, 0], color=f"C{c}", ls=ls, lw=1.1)
                axes[2].plot(tr.t, tr.u[:, 0], color=f"C{c}", ls=ls, lw=1.1)
    first = ns.names[0]
    axes[0].set_ylabel(f"$\\Delta f$ {first} [Hz]")
    axes[1].set_ylabel(f"ACE {first} [pu]")
    axes[2].set_ylabel(f"$\\Delta P_c$ {first} [pu]")
    axes[2].set_xlabel("t [s]")
    axes[0].legend(fontsize=7, ncol=2)
    _grid(axes)
    axes[0].set_title(f"{ns.params.step_pu:g} pu step in every area (solid: network, dashed: "
                      "linear equivalent)")
    fig.tight_layout()
    return fig


def renewable_figure(ns: NetworkStudy, runs: dict):
    """ΔPL of the renewable disturbance, and Δf on the network (solid) and the equivalent
    (dashed), every area."""
    net, lin = runs["network"], runs["linear"]
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 4.5), sharex=True)
    for i in range(ns.n_areas):
        axes[0].plot(net.t, net.dPL[:, i], color=f"C{i}", lw=1, label=ns.names[i])
        axes[1].plot(net.t, net.df[:, i], color=f"C{i}", lw=1.1)
        axes[1].plot(lin.t, lin.df[:, i], color=f"C{i}", lw=1, ls="--")
    axes[0].set_ylabel(r"$\Delta P_L$ [pu]")
    axes[1].set_ylabel(r"$\Delta f$ [Hz]")
    axes[1].set_xlabel("t [s]")
    axes[0].legend(fontsize=7)
    _grid(axes)
    fig.tight_layout()
    return fig
