"""The adaptation of the chapter-4 IMC made visible (notebook ``ch4_adaptation``): what every
re-identification did, each deployed model's error to the true plant over time, the F = 1
equivalence, the timing of the peaks against the first possible update, and the
identifiability of the first-order net-power model (4.32) and of the grey-box ΔPc model on
case-I data.

Every function returns the rows of one table (header as a module constant) or one figure;
the notebook only writes and shows them.
"""

from __future__ import annotations

from dataclasses import dataclass

import control
import matplotlib.pyplot as plt
import numpy as np

from ..analysis.model_error import (identification_data, model_error_series, step_response_error,
                                    step_responses)
from ..analysis.stats import mean_interval
from ..control.imc import IMC, nominal_internal_model, swing_parameters
from ..ident import AREA_PARAMETERS, GreyBoxAreaModel, LeastSquares
from .artefacts import format_interval as fmt_iv
from .build import build_controller, build_imc
from .runs import case_plant, run_case

__all__ = ["AdaptationRun", "model_inputs", "true_models", "adaptation_runs",
           "adaptation_count_rows", "model_error_figure", "unit_filter_rows",
           "earliest_updates", "peak_timing_rows", "swing_parameter_rows",
           "grey_box_identifiability", "GreyBoxIdentifiability", "step_response_sensitivity",
           "bound_model_error", "grey_box_parameter_bound_rows", "ADAPTATION_HEADER",
           "UNIT_FILTER_HEADER", "PEAK_TIMING_HEADER", "SWING_PARAMETER_HEADER",
           "GREY_BOX_BOUND_HEADER", "grey_box_header"]

ADAPTATION_HEADER = ["case", "identifier", "scenario", "updates", "accepted", "frozen",
                     "frozen because", "unstable", "redesign deployed", "redesign refused",
                     "refused because", "nominal error", "first error", "last error"]
UNIT_FILTER_HEADER = ["internal model", "max |ΔPc(IMC) − ΔPc(MPC)| [pu]"]
PEAK_TIMING_HEADER = ["case", "area", "Δf peak [s]", "ΔPm overshoot [s]",
                      "first possible update [s]"]
SWING_PARAMETER_HEADER = ["ΔP measurement", "area", "true 2H", "2H [95 % CI]",
                          "median 2H error [%]", "true D", "D [95 % CI]", "CI covers D"]
#: Round-off is not a digit: errors below this are written as "< 1e-12".
ROUND_OFF = 1e-12
#: Samples of a run searched for the Δf peak (the first 2 s at the 0.01-s plant step).
PEAK_SEARCH_SAMPLES = 200


@dataclass
class AdaptationRun:
    """One IMC run of a case × identifier × scenario.

    Attributes
    ----------
    imc : IMC
        The controller after the run (its ``model_updates_``, ``models_``).
    trace : Trace
        With ``extras["model/error"]`` set to :attr:`errors`.
    errors : Series
        :func:`lfc.analysis.model_error.model_error_series` of ``imc.models_`` to the
        true plant.
    """

    imc: IMC
    trace: object
    errors: object


def model_inputs(study, identifier_names) -> dict:
    """The IMC model input of each identifier: ΔPc (``"control"``) for the grey-box model,
    the net power ΔP = ΔPm − ΔPtie (``"net_power"``, eq. 4.32) for the first-order ones."""
    return {name: "control" if study.identifier(name).kind == "grey_box" else "net_power"
            for name in identifier_names}


def true_models(study, system, case_names, sample_time: float) -> dict:
    """``{(case, model_input): control.StateSpace}``: the true plant's map of each case
    (:func:`lfc.study.runs.case_plant`) at ``sample_time``, from ΔP and from ΔPc."""
    return {(c, m): nominal_internal_model(case_plant(system, study.case(c)), sample_time, m)
            for c in case_names for m in ("net_power", "control")}


def adaptation_runs(study, system, controller_name: str, case_names, identifier_names,
                    scenarios, truth: dict, horizon: float, *, t_end=None) -> dict:
    """Run every case × identifier × scenario once (seed 0) and measure each deployed
    model's error to the true plant over ``horizon`` seconds.

    Returns
    -------
    dict
        ``{(case, identifier, scenario): AdaptationRun}`` in loop order.
    """
    inputs = model_inputs(study, identifier_names)
    runs = {}
    for case in case_names:
        for name in identifier_names:
            for scenario in scenarios:
                imc = build_imc(study, system, controller_name, name, scenario=scenario,
                                model_input=inputs[name])
                trace = run_case(study, system, case, imc, seed=0, t_end=t_end)
                errors = model_error_series(imc.models_, truth[case, inputs[name]], horizon)
                trace.extras["model/error"] = errors
                runs[case, name, scenario] = AdaptationRun(imc, trace, errors)
    return runs


def _small(x: float) -> str:
    return f"< {ROUND_OFF:g}" if x < ROUND_OFF else format(x, ".2e")


def _reasons(counter) -> str:
    return "; ".join(f"{k} ({v})" for k, v in sorted(counter.items())) or "-"


def adaptation_count_rows(runs: dict) -> list:
    """Rows of :data:`ADAPTATION_HEADER`: :meth:`lfc.control.IMC.adaptation_counts` of every
    run with the reasons, and the model error at t = 0 (nominal), at the first update and at
    the end. Redesign columns are "-" in the static scenario (no redesign is attempted)."""
    rows = []
    for (case, name, scenario), run in runs.items():
        c = run.imc.adaptation_counts()
        e = run.errors.values[:, 0]
        adaptive = scenario == "adaptive"
        rows.append([case, name, scenario, c["updates"], c["accepted"], c["frozen"],
                     _reasons(c["frozen_reasons"]), c["unstable"],
                     c["redesign_deployed"] if adaptive else "-",
                     c["redesign_refused"] if adaptive else "-",
                     _reasons(c["refused_reasons"]) if adaptive else "-",
                     format(e[0], ".4f"), _small(e[1]) if len(e) > 1 else "-", _small(e[-1])])
    return rows


def model_error_figure(runs: dict, system, truth: dict, case_names, identifier_names,
                       sample_time: float, horizon: float):
    """Each model's error to the true plant over time, one panel per case (log scale): a
    step at each accepted update, static solid, adaptive dashed, and the nominal ΔPc
    model's error as a dotted line."""
    fig, axes = plt.subplots(1, len(case_names), figsize=(5.5 * len(case_names), 3.8),
                             squeeze=False)
    for ax, case in zip(axes[0], case_names):
        for name in identifier_names:
            for scenario, style in (("static", "-"), ("adaptive", "--")):
                if (case, name, scenario) not in runs:
                    continue
                run = runs[case, name, scenario]
                s = run.errors
                t = np.r_[s.t, run.trace.t[-1]]
                ax.step(t, np.r_[s.values[:, 0], s.values[-1, 0]], where="post", ls=style,
                        lw=1, label=f"{name} ({scenario})")
        nominal = step_response_error(nominal_internal_model(system, sample_time, "control"),
                                      truth[case, "control"], horizon)
        ax.axhline(max(nominal, 1e-16), color="k", lw=0.6, ls=":", label="nominal ΔPc model")
        ax.set_yscale("log")
        ax.set_ylim(1e-15, 10)
        ax.set_xlabel("t [s]")
        ax.set_title(f"{case}: relative step-response error to the true plant")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("error (0 = exact)")
    axes[0, -1].legend(fontsize=6, ncol=2)
    fig.tight_layout()
    return fig


def unit_filter_rows(study, system, controller_name: str, case: str, identified, *,
                     t_end=None) -> list:
    """Rows of :data:`UNIT_FILTER_HEADER`: with ``filter_time_constant = 0`` (F = 1) the IMC
    is its inner controller for any internal model; the largest |ΔPc| difference from the
    plain MPC over a run for the nominal, a deliberately wrong (A = 0.5 I, B = 5 I) and the
    ``identified`` model (label, StateSpace)."""
    sample_time = study.controller(controller_name).sample_time
    plain = run_case(study, system, case, build_controller(system, study, controller_name),
                     seed=0, t_end=t_end)
    n = system.n_areas
    wrong = control.ss(0.5 * np.eye(n), 5 * np.eye(n), np.eye(n), np.zeros((n, n)), sample_time)
    candidates = {"nominal": nominal_internal_model(system, sample_time),
                  "A = 0.5 I, B = 5 I": wrong, identified[0]: identified[1]}
    rows = []
    for label, model in candidates.items():
        imc = IMC(build_controller(system, study, controller_name), model, system.bias,
                  filter_time_constant=0.0)
        trace = run_case(study, system, case, imc, seed=0, t_end=t_end)
        gap = float(np.max(np.abs(trace.u - plain.u)))
        rows.append([label, f"< {ROUND_OFF:g}" if gap < ROUND_OFF else format(gap, ".1e")])
    return rows


def earliest_updates(study, system, controller_name: str, identifier_names) -> dict:
    """``{identifier: s}``: :meth:`lfc.control.IMC.first_update_time` with the smallest
    warm-up (a multiple of the sample time below 10 s) the IMC accepts for the identifier."""
    sample_time = study.controller(controller_name).sample_time
    inputs = model_inputs(study, identifier_names)
    earliest = {}
    for name in identifier_names:
        for warmup in np.arange(0.0, 10.0, sample_time):
            try:
                imc = build_imc(study, system, controller_name, name, warmup=float(warmup),
                                model_input=inputs[name])
            except ValueError:  # warm-up too short for this identifier: refused at construction
                continue
            earliest[name] = imc.first_update_time()
            break
    return earliest


def peak_timing_rows(study, system, controller_name: str, case_names, earliest: dict, *,
                     t_end=None) -> list:
    """Rows of :data:`PEAK_TIMING_HEADER`: time of each area's Δf peak (within the first
    :data:`PEAK_SEARCH_SAMPLES` samples) and of its ΔPm overshoot (the first maximum of
    ΔPm − step after ΔPm reaches the step) under the plain MPC, beside the earliest
    re-identification any identifier allows."""
    rows = []
    first = format(min(earliest.values()), ".1f")
    for case in case_names:
        step = study.case(case).step
        trace = run_case(study, system, case, build_controller(system, study, controller_name),
                         seed=0, t_end=t_end)
        for i in range(system.n_areas):
            k_df = int(np.argmax(np.abs(trace.df[:PEAK_SEARCH_SAMPLES, i])))
            over = trace.dPm[:, i] - step
            reached = int(np.flatnonzero(over >= 0)[0])
            k_pm = reached + int(np.flatnonzero(np.diff(over[reached:]) < 0)[0])
            rows.append([case, i + 1, format(trace.t[k_df], ".2f"), format(trace.t[k_pm], ".2f"),
                         first])
    return rows


def swing_parameter_rows(study, system, controller_name: str, case: str, seeds, *,
                         t_end=None) -> list:
    """Rows of :data:`SWING_PARAMETER_HEADER`: least squares on the whole run of each seed
    (with intercept), inverted to 2H and D per area (:func:`lfc.control.imc.swing_parameters`,
    non-physical estimates kept), with interval-mean and start-of-interval ΔP; mean and 95 %
    t-interval over seeds, the median relative error of 2H and whether the interval covers
    the true D."""
    sample_time = study.controller(controller_name).sample_time
    n = system.n_areas
    true_2h, true_d = system.parameter("inertia_2h"), system.parameter("damping")
    est = {"interval_mean": [], "sample": []}
    for seed in seeds:
        trace = run_case(study, system, case, build_controller(system, study, controller_name),
                         seed=seed, t_end=t_end)
        for measurement in est:
            u, y = identification_data(trace, sample_time, measurement=measurement)
            ls = LeastSquares().fit(u, y)
            model = control.ss(ls.A_, ls.B_[:, :n], np.eye(n), np.zeros((n, n)), sample_time)
            est[measurement].append(swing_parameters(model, physical_only=False))
    rows = []
    for measurement, values in est.items():
        for i in range(n):
            h = mean_interval([v[0][i] for v in values])
            d = mean_interval([v[1][i] for v in values])
            med = float(np.median([v[0][i] for v in values]))
            rows.append([measurement, i + 1, format(true_2h[i], ".4f"), fmt_iv(h, ".4f"),
                         format(100 * (med / true_2h[i] - 1), "+.1f"), format(true_d[i], ".4f"),
                         fmt_iv(d, ".4f"), "yes" if d.low <= true_d[i] <= d.high else "no"])
    return rows


def grey_box_header(reference: float) -> list:
    """Header of :func:`grey_box_identifiability` (the last column names the reference)."""
    return ["run length [s]", "samples (3 outputs each)", "physical parameters",
            "with x0 and loads", "sensitivity condition", "error to true plant [seed mean]",
            "seed range", "Cramér-Rao error", f"below {reference:.4f}"]


#: Header of :func:`grey_box_parameter_bound_rows`.
GREY_BOX_BOUND_HEADER = ["parameter", "relative std (areas 1, 2, 3)",
                         "model error from it alone", "length for 10 % std [s]"]


def step_response_sensitivity(system, parameters, sample_time: float, horizon: float):
    """∂S/∂θ of the ΔPc -> Δf step responses S (:func:`~lfc.analysis.model_error.step_responses`
    over ``horizon``) to the log-parameters θ = log(p / p_system), in the order of
    :attr:`lfc.ident.GreyBoxAreaModel.theta_` (parameter-major, then area), by central
    differences (step 1e-5). Returns ``(G (S.size, n_θ), ||S||_F)``."""
    n_steps = max(int(round(horizon / sample_time)), 1)
    s0 = step_responses(nominal_internal_model(system, sample_time, "control"), n_steps)
    columns = []
    for name in parameters:
        for area in range(system.n_areas):
            diff = []
            for h in (1e-5, -1e-5):
                p = system.parameter(name)
                p[area] *= np.exp(h)
                model = nominal_internal_model(system.with_areas(**{name: list(p)}),
                                               sample_time, "control")
                diff.append(step_responses(model, n_steps))
            columns.append(((diff[0] - diff[1]) / 2e-5).ravel())
    return np.array(columns).T, float(np.linalg.norm(s0))


def bound_model_error(covariance, sensitivity, norm: float) -> float:
    """Root-mean-square relative step-response error of a model whose log-parameters have
    ``covariance`` (first order): sqrt(tr(G Σ G^T)) / ||S||, with (G, ||S||) from
    :func:`step_response_sensitivity`. With the Cramér-Rao bound as Σ, the smallest error an
    unbiased estimator can have on average."""
    return float(np.sqrt(np.trace(sensitivity @ covariance @ sensitivity.T)) / norm)


@dataclass
class GreyBoxIdentifiability:
    """The grey-box identifiability study on one case (:func:`grey_box_identifiability`).

    Attributes
    ----------
    reference : float
        The nominal model's error to the mismatch case's plant.
    rows : list
        Rows of :func:`grey_box_header`, one per run length, then the extrapolated length
        at which the bound reaches the reference.
    bounds : dict of float to float
        Cramér-Rao rms model error per run length [s] (seed 0).
    covariance : ndarray
        The Cramér-Rao bound of θ at the longest length.
    longest : float
        That length [s].
    sensitivity, norm : ndarray, float
        :func:`step_response_sensitivity` of the true plant.
    needed_length : float
        The run length at which the bound reaches the reference, extrapolated from the
        longest length by the 1/sqrt(T) law of the Fisher information (linear in T).
    """

    reference: float
    rows: list
    bounds: dict
    covariance: np.ndarray
    longest: float
    sensitivity: np.ndarray
    norm: float
    needed_length: float


def grey_box_identifiability(study, system, controller_name: str, case: str,
                             mismatch_case: str, lengths, horizon: float, *, seeds=(0,),
                             bound_lengths=(), max_nfev: int = 40) -> GreyBoxIdentifiability:
    """The grey-box ΔPc model fitted in one batch on the first T seconds (each of
    ``lengths``) of one long run of ``case`` per seed, scored against the true plant, and
    the Cramér-Rao bound (Gaussian innovations) on the same data (seed 0), also at the
    longer ``bound_lengths`` where no fit is made.

    The reference level is the nominal model's error to the plant of ``mismatch_case``: the
    accuracy an identified model needs to tell that mismatch apart. The bound
    (:meth:`lfc.ident.GreyBoxAreaModel.cramer_rao_bound` at the true parameters, mapped to
    the model error by :func:`bound_model_error`) says how long a run an unbiased
    estimator needs (for Gaussian innovations; for the uniform noise, a prediction-error
    estimate with the true predictor); the fitted model is bounded (a factor ``parameter_range`` around the
    nominal values), so it may lie below the bound while a parameter sits on its bound.

    Returns
    -------
    GreyBoxIdentifiability
    """
    sample_time = study.controller(controller_name).sample_time
    n = system.n_areas
    truth = true_models(study, system, [case, mismatch_case], sample_time)
    plant = case_plant(system, study.case(case))
    reference = step_response_error(nominal_internal_model(system, sample_time, "control"),
                                    truth[mismatch_case, "control"], horizon)
    seeds = list(seeds)
    lengths = sorted(float(x) for x in lengths)
    all_lengths = sorted(set(lengths) | {float(x) for x in bound_lengths})
    data = {}
    for seed in seeds:
        run = run_case(study, system, case, build_controller(system, study, controller_name),
                       seed=seed, t_end=max(all_lengths) if seed == seeds[0] else max(lengths))
        data[seed] = identification_data(run, sample_time, model_input="control")
    # The bound at the true plant: an identifier whose nominal system is the true one.
    at_truth = GreyBoxAreaModel(system=plant, sample_time=sample_time)
    sensitivity, norm = step_response_sensitivity(plant, AREA_PARAMETERS, sample_time, horizon)
    n_physical = len(AREA_PARAMETERS) * n                   # 2H, D, R, Tg, Tt per area
    n_nuisance = 4 * n + n                                  # initial state (4 per area), loads
    rows, bounds, covariance = [], {}, None
    for length in all_lengths:
        k = int(round(length / sample_time)) + 1
        u0, y0 = data[seeds[0]]
        covariance = at_truth.cramer_rao_bound(u0[:k], y0[:k])
        bounds[length] = bound_model_error(covariance, sensitivity, norm)
        errors, condition = [], "-"
        if length in lengths:
            for seed in seeds:
                u, y = data[seed]
                grey = GreyBoxAreaModel(system=system, sample_time=sample_time,
                                        max_nfev=max_nfev).fit(u[:k], y[:k])
                errors.append(step_response_error(grey.to_state_space(sample_time),
                                                  truth[case, "control"], horizon))
                if seed == seeds[0]:
                    condition = format(grey.excitation_, ".3g")
        mean = float(np.mean(errors)) if errors else None
        rows.append([format(length, ".0f"), k, n_physical, n_physical + n_nuisance, condition,
                     format(mean, ".4f") if errors else "-",
                     f"{min(errors):.4f}-{max(errors):.4f}" if errors else "-",
                     format(bounds[length], ".4f"),
                     ("yes" if mean < reference else "no") if errors else "-"])
    longest = all_lengths[-1]
    needed = longest * (bounds[longest] / reference) ** 2
    # The length at which the bound reaches the reference (extrapolated, no data): last row.
    rows.append([f"{needed:.3g} (extrapolated)", int(round(needed / sample_time)) + 1,
                 n_physical, n_physical + n_nuisance, "-", "-", "-", format(reference, ".4f"),
                 "bound"])
    return GreyBoxIdentifiability(reference, rows, bounds, covariance, longest, sensitivity,
                                  norm, needed)


def grey_box_parameter_bound_rows(result: GreyBoxIdentifiability) -> list:
    """Rows of :data:`GREY_BOX_BOUND_HEADER`: per physical parameter the Cramér-Rao relative
    std at the longest length of ``result`` in every area, the rms model error its own
    uncertainty causes (:func:`bound_model_error` of its diagonal block; the blocks are
    correlated, so they do not add up to the total), and the run length at which its
    largest relative std falls to 10 % (std ∝ 1/sqrt(T))."""
    n = result.covariance.shape[0] // len(AREA_PARAMETERS)
    G, norm, cov = result.sensitivity, result.norm, result.covariance
    rows = []
    for j, name in enumerate(AREA_PARAMETERS):
        block = slice(j * n, (j + 1) * n)
        std = np.sqrt(np.diag(cov)[block])
        alone = bound_model_error(cov[block, block], G[:, block], norm)
        rows.append([name, ", ".join(f"{100 * v:.1f} %" for v in std), format(alone, ".4f"),
                     format(result.longest * (np.max(std) / 0.10) ** 2, ".3g")])
    return rows
