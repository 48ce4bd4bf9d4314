"""Chapter-4 case studies: MPC against the adaptive IMC-MPC over seeds.

A study file (``data/experiments/ch4.toml``) holds the open choices: ``[simulation]``,
``[cases.NAME]`` (load step, noise bound, plant changes), ``[controllers.NAME]`` (as in
:mod:`lfc.study.experiments`), ``[imc]`` and ``[identifiers.NAME]``. :func:`load_study` validates it
before anything runs; :func:`run_case` simulates one case for one controller and seed;
:func:`response_metrics` computes the columns of Tables 4.1, 4.2, 4.4 and 4.5.
"""

from __future__ import annotations

import time
import tomllib
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..sim import disturbance as ld
from ..analysis import metrics
from ..analysis.closed_loop import closed_loop_radius
from ..analysis.model_error import identification_data as _identification_data
from ..control.imc import IMC, net_power, nominal_internal_model, swing_parameters
from ..control.mpc import discretise_area_models
from .experiments import (ExperimentFileError, _check_controller, _check_table, _INT1, _NONNEG,
                          _POS, build_controller)
from ..ident import (ExtremeLearningMachine, GreyBoxAreaModel, KalmanIdentifier, LeastSquares,
                    PredictionErrorSS, RecursiveLeastSquares)
from ..sim.simulate import simulate
from ..analysis.stats import mean_interval, paired_difference, verdict

__all__ = ["load_study", "build_identifier", "case_plant", "case_disturbance", "build_imc",
           "run_case", "response_metrics", "case_seeds", "uses_intercept", "controller_factory", "swing_redesign", "area_redesign", "closed_loop_radius", "compare", "Comparison",
           "IDENTIFIERS"]

IDENTIFIERS = {
    "least_squares": LeastSquares,
    "recursive_least_squares": RecursiveLeastSquares,
    "pem": PredictionErrorSS,
    "elm": ExtremeLearningMachine,
    "kalman": KalmanIdentifier,
    "grey_box": GreyBoxAreaModel,
}
_FLOAT_ANY = (lambda v: True, "any value")
_SIM = {
    "dt": ("float", _POS), "t_end": ("float", _POS), "seeds": ("int", _INT1),
    "first_seed": ("int", (lambda v: v >= 0, ">= 0")),
    "noise_distribution": ("choice:uniform,gaussian", None),
    "noise_hold_time": ("float", _POS), "step_time": ("float", _NONNEG),
}
_CASE = {
    "description": ("str", None), "step": ("float", _FLOAT_ANY), "noise": ("float", _NONNEG),
    "governor_time_constant_change": ("floats", _FLOAT_ANY),
}
_IMC = {
    "update_period": ("float", _POS), "window": ("float", _POS), "warmup": ("float", _NONNEG),
    "model_input": ("choice:net_power,control", None), "intercept": ("bool", None),
    "filter_time_constant": ("float", _NONNEG),
    "measurement": ("choice:interval_mean,sample", None),
}
_IDENT = {
    "least_squares": {"regularisation": ("float", _NONNEG), "window": ("int", _INT1)},
    "recursive_least_squares": {"forgetting": ("float", _POS), "p0": ("float", _POS)},
    "pem": {"n_states": ("int", _INT1), "window": ("int", _INT1), "max_nfev": ("int", _INT1),
            "max_nfev_update": ("int", _INT1)},
    "elm": {"n_hidden": ("int", _INT1), "regularisation": ("float", _POS),
            "forgetting": ("float", _POS), "seed": ("int", (lambda v: v >= 0, ">= 0"))},
    "kalman": {"forgetting": ("float", _POS), "process_noise": ("float", _NONNEG)},
    "grey_box": {"window": ("int", _INT1), "max_nfev": ("int", _INT1),
                 "max_nfev_update": ("int", _INT1)},
}


def load_study(path) -> dict:
    """Read and validate a chapter-4 study file; errors name the file and the field."""
    path = Path(path)
    src = str(path)
    try:
        with open(path, "rb") as fh:
            data = tomllib.load(fh)
    except FileNotFoundError:
        raise ExperimentFileError(f"{src}: file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise ExperimentFileError(f"{src}: not valid TOML: {exc}") from None
    allowed = {"simulation", "cases", "controllers", "imc", "identifiers"}
    for key in data:
        if key not in allowed:
            raise ExperimentFileError(f"{src}: {key}: unknown key {key!r}; expected one of "
                                      f"{sorted(allowed)}")
    for key in allowed:
        if key not in data:
            raise ExperimentFileError(f"{src}: {key}: missing table")
    simulation = _check_table(f"{src}: simulation", data["simulation"], _SIM)
    for key in ("dt", "t_end", "seeds"):
        if key not in simulation:
            raise ExperimentFileError(f"{src}: simulation.{key}: missing field")
    cases = {}
    for name, raw in data["cases"].items():
        case = _check_table(f"{src}: cases.{name}", raw, _CASE)
        change = case.get("governor_time_constant_change")
        if change is not None and not isinstance(change, list):
            raise ExperimentFileError(f"{src}: cases.{name}.governor_time_constant_change: "
                                      "must be a list, one value per area")
        cases[name] = {"step": 0.0, "noise": 0.0, "description": name, **case}
    controllers = {name: _check_controller(f"{src}: controllers.{name}", spec)
                   for name, spec in data["controllers"].items()}
    imc = _check_table(f"{src}: imc", data["imc"], _IMC)
    identifiers = {}
    for name, raw in data["identifiers"].items():
        where = f"{src}: identifiers.{name}"
        if not isinstance(raw, dict) or raw.get("kind") not in _IDENT:
            raise ExperimentFileError(f"{where}.kind: must be one of {sorted(_IDENT)}; "
                                      f"got {raw.get('kind') if isinstance(raw, dict) else raw!r}")
        params = _check_table(where, {k: v for k, v in raw.items() if k != "kind"},
                              _IDENT[raw["kind"]])
        if "forgetting" in params and not params["forgetting"] <= 1:
            raise ExperimentFileError(f"{where}.forgetting: must be in (0, 1]; "
                                      f"got {params['forgetting']}")
        identifiers[name] = {"kind": raw["kind"], **params}
    return {"path": src, "simulation": simulation, "cases": cases, "controllers": controllers,
            "imc": imc, "identifiers": identifiers}


def build_identifier(spec: dict, seed_offset: int = 0, *, system=None,
                     sample_time: float | None = None):
    """An unfitted identifier from one validated ``[identifiers.NAME]`` table.

    ``seed_offset`` shifts an ELM's seed so that each simulation seed draws its own network.
    The grey-box model (``kind = "grey_box"``) also needs the nominal ``system`` and the
    ``sample_time`` of its data.
    """
    params = {k: v for k, v in spec.items() if k != "kind"}
    if spec["kind"] == "elm":
        params["seed"] = params.get("seed", 0) + seed_offset
    if spec["kind"] == "grey_box":
        params.update(system=system, sample_time=sample_time)
    return IDENTIFIERS[spec["kind"]](**params)


def case_plant(system, case: dict):
    """The simulated plant of a case: ``system`` with the case's parameter changes (case III).

    The change is applied to the plant only; controllers and internal models keep using the
    nominal ``system``.
    """
    change = case.get("governor_time_constant_change")
    if change is None:
        return system
    if len(change) != system.n_areas:
        raise ValueError(f"governor_time_constant_change needs {system.n_areas} values; "
                         f"got {len(change)}")
    return system.with_areas(
        governor_time_constant=list(system.parameter("governor_time_constant") + np.asarray(change)))


def case_disturbance(study: dict, case: dict, n_areas: int, seed: int):
    """Load disturbance of a case: a step of ``case['step']`` plus seeded bounded noise."""
    sim = study["simulation"]
    parts = []
    if case["step"] != 0:
        parts.append(ld.step([case["step"]] * n_areas, t0=sim.get("step_time", 0.0)))
    if case["noise"] > 0:
        parts.append(ld.noise(case["noise"], seed=seed, n_areas=n_areas,
                              hold_time=sim.get("noise_hold_time", 0.1),
                              distribution=sim.get("noise_distribution", "uniform")))
    if not parts:
        return ld.Zero(n_areas)
    out = parts[0]
    for p in parts[1:]:
        out = out + p
    return out


def swing_redesign(system):
    """Scenario 2: rebuild the inner MPC from each identified first-order model.

    The identified diagonal (4.32) gives each area's inertia 2H and damping D
    (:func:`lfc.control.imc.swing_parameters`); the area models (3.14)-(3.17) are rebuilt with
    them (governor, turbine and ties nominal) and the MPC gains recomputed by ``set_models``.
    A non-physical identification keeps the current design.
    """
    def redesign(controller, model):
        params = swing_parameters(model)
        if params is None:
            return "non-physical: a diagonal of A outside (0, 1) or of B <= 0"
        inertia_2h, damping = params
        updated = system.with_areas(inertia_2h=list(inertia_2h), damping=list(damping))
        # Safety: never deploy a design that does not stabilise the nominal plant.
        return _deploy_if_stabilising(controller, updated, system, "nominal")
    return redesign


def _deploy_if_stabilising(controller, design_system, check_system, label):
    """Rebuild the MPC's area models from ``design_system``; keep the previous design (and
    return why) unless the new one stabilises ``check_system``."""
    previous = controller.models_
    controller.set_models(discretise_area_models(design_system, controller.sample_time))
    radius = closed_loop_radius(check_system, controller)
    if radius >= 1.0 - 1e-9:
        controller.set_models(previous)
        return f"unsafe: closed-loop radius {radius:.4g} on the {label} plant"
    return True


def area_redesign(system, identifier):
    """Scenario 2 for the grey-box model: rebuild the inner MPC from every area parameter
    the identifier estimated (2H, D, R, Tg, Tt, :class:`lfc.ident.GreyBoxAreaModel`).

    The design is deployed only when it stabilises the identified plant (the best knowledge
    of the plant at that time); otherwise the current design is kept.
    """
    def redesign(controller, model):
        values = identifier.parameters_
        updated = system.with_areas(**{k: list(v) for k, v in values.items()})
        return _deploy_if_stabilising(controller, updated, updated, "identified")
    return redesign


def case_seeds(study: dict, case_name: str, seeds) -> list:
    """The seeds to run a case with: all of them when it is noisy, one run when it is
    deterministic (no noise: every seed would give the same trace)."""
    seeds = list(seeds)
    return seeds if study["cases"][case_name]["noise"] > 0 else seeds[:1]


def uses_intercept(study: dict, identifier_name: str, default: bool = True) -> bool:
    """Whether the IMC identifies with a constant regressor for this identifier: not for the
    ELM, whose hidden biases already represent a constant load."""
    return default and study["identifiers"][identifier_name]["kind"] != "elm"


def controller_factory(study: dict, system, controller_name: str,
                       identifier_name: str | None = None, scenario: str | None = None,
                       **overrides):
    """A callable ``seed -> Controller`` for :func:`run_seeds`: the plain controller
    ``controller_name`` when ``scenario`` is None, else :func:`build_imc` around it."""
    if scenario is None:
        spec = study["controllers"][controller_name]
        return lambda seed: build_controller(system, spec)
    return lambda seed: build_imc(study, system, controller_name, identifier_name,
                                  scenario=scenario, seed=seed, **overrides)


def build_imc(study: dict, system, controller_name: str, identifier_name: str | None,
              *, scenario: str = "static", seed: int = 0, **overrides) -> IMC:
    """The IMC-MPC of the study around a fresh controller ``controller_name``.

    ``scenario`` is ``"static"`` (fixed MPC, adaptive internal model) or ``"adaptive"``
    (the MPC is redesigned from every accepted model, :func:`swing_redesign`).
    ``identifier_name=None`` keeps the nominal internal model fixed. ``overrides`` replace
    ``[imc]`` entries (e.g. ``filter_time_constant``).
    """
    if scenario not in ("static", "adaptive"):
        raise ValueError(f"The 'scenario' parameter must be 'static' or 'adaptive'. "
                         f"Got {scenario!r} instead.")
    options = {**study["imc"], **overrides}
    inner = build_controller(system, study["controllers"][controller_name])
    model_input = options.get("model_input", "net_power")
    model = nominal_internal_model(system, inner.sample_time, model_input)
    identifier = None
    if identifier_name is not None:
        identifier = build_identifier(study["identifiers"][identifier_name], seed_offset=seed,
                                      system=system, sample_time=inner.sample_time)
    intercept = options.get("intercept", True)
    if identifier_name is not None:
        intercept = uses_intercept(study, identifier_name, intercept)
    redesign = None
    if scenario == "adaptive":
        redesign = (area_redesign(system, identifier) if isinstance(identifier, GreyBoxAreaModel)
                    else swing_redesign(system))
    return IMC(inner, model, system.bias, model_input=model_input, identifier=identifier,
               intercept=intercept, update_period=options.get("update_period", 1.0),
               warmup=options.get("warmup", 5.0),
               filter_time_constant=options.get("filter_time_constant", 0.0),
               redesign=redesign, measurement=options.get("measurement", "interval_mean"))


def run_case(study: dict, system, case_name: str, controller, seed: int = 0,
             t_end: float | None = None):
    """Simulate one case with ``controller`` (a Controller) for one seed; returns the Trace."""
    case = study["cases"][case_name]
    plant = case_plant(system, case)
    dist = case_disturbance(study, case, system.n_areas, seed)
    sim = study["simulation"]
    return simulate(plant, controller, dist, t_end=t_end or sim["t_end"], dt=sim["dt"],
                    metadata={"case": case_name, "seed": seed})


def _overshoot_beyond(t, y, final):
    """Largest |y − final| after y first reaches ``final`` (whole signal when it starts there)."""
    y0 = y[0]
    if final == y0:
        return float(np.max(np.abs(y - final)))
    s = np.sign(final - y0)
    reached = np.flatnonzero(s * (y - final) >= 0)
    if len(reached) == 0:
        return 0.0
    return float(np.max(np.abs(y[reached[0]:] - final)))


def response_metrics(trace, step: float) -> dict:
    """Columns of Tables 4.1, 4.2, 4.4 and 4.5 for every area, as (n_areas,) arrays
    (decay ratio as eq. (3.32)).

    Definitions (the thesis gives none):

    - ``df_overshoot``: max |Δf| [Hz] (the set point is 0);
    - ``dPm_overshoot``: max |ΔPm − ΔPL_step| after ΔPm first reaches the area's load step
      (the whole run when there is no step) [pu];
    - ``*_decay_ratio``: second/first same-sign peak of the deviation from the set point
      (:func:`lfc.metrics.peaks`, peaks below 10 % of the largest ignored);
    - ``*_std``: sample standard deviation over the run;
    - ``iae``, ``ise``, ``itae``: of Δf over the run (Table 4.5's "error").
    """
    t = trace.t
    out = {}
    n = trace.n_areas
    out["df_overshoot"] = np.array(metrics.peak_deviation(t, trace.df))
    out["dPm_overshoot"] = np.array([_overshoot_beyond(t, trace.dPm[:, i], step)
                                     for i in range(n)])
    for name, ref in (("df", 0.0), ("dPm", step)):
        signal = trace.signal(name)
        pk = metrics.peaks(t, signal, reference=ref, min_fraction=0.1)
        out[f"{name}_decay_ratio"] = np.array([p.decay_ratio for p in pk])
        out[f"{name}_std"] = np.asarray(metrics.standard_deviation(signal))
    out["iae"] = np.asarray(metrics.iae(t, trace.df))
    out["ise"] = np.asarray(metrics.ise(t, trace.df))
    out["itae"] = np.asarray(metrics.itae(t, trace.df))
    return out


@dataclass
class Comparison:
    """Paired comparison of two controllers on one metric and area over seeds."""

    metric: str
    area: int
    baseline: object      # Interval
    candidate: object     # Interval
    difference: object    # Interval of candidate − baseline

    def verdict(self, claimed_sign: int) -> str:
        return verdict(self.difference, claimed_sign)


def compare(baseline_metrics: list[dict], candidate_metrics: list[dict]) -> list[Comparison]:
    """Paired intervals for every metric and area (lists of :func:`response_metrics`, same seeds)."""
    if len(baseline_metrics) != len(candidate_metrics) or not baseline_metrics:
        raise ValueError("compare needs the same, non-zero number of runs on both sides")
    out = []
    for metric in baseline_metrics[0]:
        a = np.array([m[metric] for m in baseline_metrics])
        b = np.array([m[metric] for m in candidate_metrics])
        for area in range(a.shape[1]):
            out.append(Comparison(metric, area, mean_interval(a[:, area]),
                                  mean_interval(b[:, area]),
                                  paired_difference(b[:, area], a[:, area])))
    return out


# -- additions for the chapter-4 notebooks (ch4_imc_pem, ch4_imc_elm, ch4_kalman_identifier) --

__all__ += ["identification_data", "held_out_fit", "run_seeds", "claim_verdict"]


def identification_data(trace, sample_time: float, *, intercept: bool = True):
    """The identification data an IMC (``model_input="net_power"``) collects from a run.

    Samples the trace at the controller's sample time: inputs ΔP = ΔPm − ΔPtie (the power
    input of the swing equation, eq. 4.32), outputs Δf, as in the regressor (4.37).

    Parameters
    ----------
    trace : lfc.sim.Trace
        A closed-loop run (plant step ``trace.metadata['dt']``).
    sample_time : float
        Controller sample time [s]; must be a multiple of the plant step.
    intercept : bool, default True
        Append a constant input column (the IMC's ``intercept``; not for the ELM).

    Returns
    -------
    u : ndarray (n_samples, n_areas [+ 1])
    y : ndarray (n_samples, n_areas)
    """
    return _identification_data(trace, sample_time, model_input="net_power",
                                measurement="sample", intercept=intercept)


def held_out_fit(identifier, train, validate, sample_time: float, *, window: int | None = None,
                 intercept: bool = True) -> dict:
    """Identify on one run and score on another (held-out) run, MATLAB ``compare`` style.

    ``identifier`` is fitted on the last ``window`` samples of :func:`identification_data`
    of ``train`` (all samples when None) and scored with
    :meth:`lfc.ident.base.Identifier.fit_percent` on ``validate``.

    Returns
    -------
    dict
        ``"predict"`` and ``"simulate"``: NRMSE fit [%] per area, ndarray (n_areas,);
        ``"identifier"``: the fitted identifier.
    """
    u, y = identification_data(train, sample_time, intercept=intercept)
    if window is not None:
        if int(window) < 2:
            raise ValueError(f"The 'window' parameter of held_out_fit must be >= 2. "
                             f"Got {window!r} instead.")
        u, y = u[-int(window):], y[-int(window):]
    identifier.fit(u, y)
    uv, yv = identification_data(validate, sample_time, intercept=intercept)
    return {"predict": identifier.fit_percent(uv, yv, mode="predict"),
            "simulate": identifier.fit_percent(uv, yv, mode="simulate"),
            "identifier": identifier}


def run_seeds(study: dict, system, case_name: str, make_controller, seeds, *,
              t_end: float | None = None, keep_trace=None):
    """Run one case for several seeds with a fresh controller per seed.

    Parameters
    ----------
    make_controller : callable seed -> Controller
        Builds a new controller for each seed (e.g. ``lambda s: build_imc(..., seed=s)``).
    seeds : iterable of int
    keep_trace : int or None
        A seed whose Trace is returned (for figures and recordings).

    Returns
    -------
    dict
        ``"metrics"``: list of :func:`response_metrics` per seed (the columns of Tables
        4.1-4.5); ``"wall_time"``: list of simulation wall times [s]; ``"controllers"``:
        the controllers after their run (adaptation history, re-identification times);
        ``"trace"``: the kept Trace or None.
    """
    step = study["cases"][case_name]["step"]
    out = {"metrics": [], "wall_time": [], "controllers": [], "trace": None}
    for seed in seeds:
        controller = make_controller(seed)
        trace = run_case(study, system, case_name, controller, seed=seed, t_end=t_end)
        out["metrics"].append(response_metrics(trace, step))
        out["wall_time"].append(float(trace.metadata.get("wall_time", np.nan)))
        out["controllers"].append(controller)
        if keep_trace is not None and seed == keep_trace:
            out["trace"] = trace
    return out


def claim_verdict(comparisons, cells, claimed_sign: int, *, at_least: int | None = None) -> tuple:
    """Verdict on a claim over several (metric, area) cells of paired comparisons.

    Parameters
    ----------
    comparisons : list of Comparison
        As returned by :func:`compare` (one case) or concatenated over cases; cells are
        looked up as ``(metric, area)`` or, when a comparison has a ``case`` attribute,
        ``(case, metric, area)``.
    cells : list of tuple
        The cells the claim covers.
    claimed_sign : {-1, +1}
        Claimed sign of candidate − baseline.
    at_least : int or None
        Number of cells that must be confirmed ("in most areas"); None means all.

    Returns
    -------
    (str, int, int)
        "confirmed" when at least ``at_least`` (default all) cells are confirmed by
        :func:`lfc.analysis.stats.verdict`, else "not confirmed"; confirmed count; number of cells.
    """
    lookup = {}
    for c in comparisons:
        key = (getattr(c, "case"), c.metric, c.area) if hasattr(c, "case") else (c.metric, c.area)
        lookup[key] = c
    missing = [cell for cell in cells if tuple(cell) not in lookup]
    if missing:
        raise ValueError(f"claim_verdict: no comparison for cells {missing}")
    n_ok = sum(lookup[tuple(cell)].verdict(claimed_sign) == "confirmed" for cell in cells)
    need = len(cells) if at_least is None else int(at_least)
    return ("confirmed" if n_ok >= need else "not confirmed"), n_ok, len(cells)
