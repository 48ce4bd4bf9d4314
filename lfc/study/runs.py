"""Cases and seeds of the chapter-4 studies: runs, their metrics and the adaptation history,
returned as dataclasses.

:func:`run_case` simulates one ``[cases.NAME]`` of a study file for one controller and seed;
:func:`run_seeds` repeats it over seeds (:class:`SeedRuns`); :func:`response_metrics` gives
the columns of Tables 4.1, 4.2, 4.4 and 4.5; :func:`compare` pairs two controllers seed by
seed (:class:`Comparison`); :func:`model_updates` reads an IMC's re-identification history by
name (:class:`ModelUpdate`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analysis.model_error import identification_data
from ..control.imc import ModelUpdate
from ..analysis import metrics
from ..analysis.stats import Interval, mean_interval, paired_difference, verdict
from ..sim import disturbance as ld
from ..sim.simulate import simulate

__all__ = ["case_plant", "case_disturbance", "run_case", "run_seeds", "SeedRuns",
           "response_metrics", "Comparison", "compare", "held_out_fit",
           "HeldOutFit", "ModelUpdate", "model_updates", "accepted_fraction",
           "internal_model_diagonals", "representative_seed", "spectral_radius"]


def case_plant(system, case):
    """The simulated plant of a case: ``system`` with the case's governor-time-constant change
    (case III) applied to the plant only; controllers and internal models stay nominal."""
    change = case.governor_time_constant_change
    if change is None:
        return system
    if len(change) != system.n_areas:
        raise ValueError(f"The 'governor_time_constant_change' of the case needs "
                         f"{system.n_areas} values (one per area). Got {len(change)}.")
    return system.with_areas(governor_time_constant=list(
        system.parameter("governor_time_constant") + np.asarray(change)))


def case_disturbance(study, case, n_areas: int, seed: int):
    """Load disturbance of a case: a step of ``case.step`` at ``step_time`` plus seeded
    noise of bound ``case.noise`` held for ``noise_hold_time``."""
    sim = study.simulation
    parts = []
    if case.step != 0:
        parts.append(ld.step([case.step] * n_areas, t0=sim.step_time))
    if case.noise > 0:
        parts.append(ld.noise(case.noise, seed=seed, n_areas=n_areas,
                              hold_time=sim.noise_hold_time,
                              distribution=sim.noise_distribution))
    if not parts:
        return ld.Zero(n_areas)
    out = parts[0]
    for p in parts[1:]:
        out = out + p
    return out


def run_case(study, system, case_name: str, controller, seed: int = 0,
             t_end: float | None = None):
    """Simulate case ``case_name`` with ``controller`` for one seed; returns the Trace."""
    case = study.case(case_name)
    plant = case_plant(system, case)
    dist = case_disturbance(study, case, system.n_areas, seed)
    sim = study.simulation
    return simulate(plant, controller, dist, t_end=t_end or sim.t_end, dt=sim.dt,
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
      (:func:`lfc.analysis.metrics.peaks`, peaks below 10 % of the largest ignored);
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
class SeedRuns:
    """One case run over seeds with a fresh controller per seed.

    Attributes
    ----------
    seeds : list of int
    metrics : list of dict
        :func:`response_metrics` per seed (the columns of Tables 4.1-4.5).
    wall_time : list of float
        Simulation wall time per seed [s] (machine-dependent).
    controllers : list of Controller
        The controllers after their run (adaptation history, re-identification times).
    trace : Trace or None
        The kept seed's trace (``keep_trace``).
    """

    seeds: list
    metrics: list = field(default_factory=list)
    wall_time: list = field(default_factory=list)
    controllers: list = field(default_factory=list)
    trace: object = None

    def per_run(self, metric: str) -> np.ndarray:
        """The area mean of ``metric`` for every seed, ndarray (n_seeds,)."""
        return np.array([m[metric].mean() for m in self.metrics])


def run_seeds(study, system, case_name: str, make_controller, seeds, *,
              t_end: float | None = None, keep_trace=None) -> SeedRuns:
    """Run case ``case_name`` for every seed with ``make_controller(seed)``.

    Parameters
    ----------
    make_controller : callable seed -> Controller
        E.g. :func:`lfc.study.build.controller_factory`.
    seeds : iterable of int
    t_end : float, optional
        Run length [s]; default the study's.
    keep_trace : int, optional
        A seed whose Trace is kept in :attr:`SeedRuns.trace`.
    """
    seeds = list(seeds)
    step = study.case(case_name).step
    out = SeedRuns(seeds=seeds)
    for seed in seeds:
        controller = make_controller(seed)
        trace = run_case(study, system, case_name, controller, seed=seed, t_end=t_end)
        out.metrics.append(response_metrics(trace, step))
        out.wall_time.append(float(trace.metadata.get("wall_time", np.nan)))
        out.controllers.append(controller)
        if keep_trace is not None and seed == keep_trace:
            out.trace = trace
    return out


def representative_seed(runs: SeedRuns, metric: str = "df_overshoot") -> int:
    """The seed whose area-mean ``metric`` is closest to the median over seeds (the run shown
    in the figures)."""
    x = runs.per_run(metric)
    return runs.seeds[int(np.argmin(np.abs(x - np.median(x))))]


@dataclass
class Comparison:
    """Paired comparison of two controllers on one metric and area over seeds."""

    metric: str
    area: int
    baseline: Interval
    candidate: Interval
    difference: Interval      # candidate − baseline, paired by seed
    case: str | None = None

    def verdict(self, claimed_sign: int) -> str:
        """:func:`lfc.analysis.stats.verdict` of the paired difference."""
        return verdict(self.difference, claimed_sign)


def compare(baseline_metrics: list, candidate_metrics: list, case: str | None = None) -> list:
    """Paired intervals for every metric and area (lists of :func:`response_metrics`, same
    seeds), as :class:`Comparison` entries labelled with ``case``."""
    if len(baseline_metrics) != len(candidate_metrics) or not baseline_metrics:
        raise ValueError("compare needs the same, non-zero number of runs on both sides")
    out = []
    for metric in baseline_metrics[0]:
        a = np.array([m[metric] for m in baseline_metrics])
        b = np.array([m[metric] for m in candidate_metrics])
        for area in range(a.shape[1]):
            out.append(Comparison(metric, area, mean_interval(a[:, area]),
                                  mean_interval(b[:, area]),
                                  paired_difference(b[:, area], a[:, area]), case))
    return out


def spectral_radius(identifier, sample_time: float) -> float:
    """Largest |eigenvalue| of the identifier's linearised model at ``sample_time``."""
    return float(np.max(np.abs(np.linalg.eigvals(identifier.to_state_space(sample_time).A))))


@dataclass
class HeldOutFit:
    """Identification on one run scored on another (MATLAB ``compare`` style).

    Attributes
    ----------
    predict, simulate : ndarray (n_areas,)
        One-step and simulation NRMSE fit [%] per area on the validation run.
    identifier : Identifier
        The fitted identifier.
    spectral_radius : float
        Of its linearised model (stable when < 1).
    samples : int
        Training samples used.
    """

    predict: np.ndarray
    simulate: np.ndarray
    identifier: object
    spectral_radius: float
    samples: int


def held_out_fit(identifier, train, validate, sample_time: float, *, window: int | None = None,
                 intercept: bool = True, measurement: str = "interval_mean") -> HeldOutFit:
    """Fit ``identifier`` on the last ``window`` samples (all when None) of the net-power
    identification data of ``train`` (:func:`lfc.analysis.model_error.identification_data`,
    measured as the IMC measures them: ``measurement``) and score it on ``validate`` with
    :meth:`lfc.ident.base.Identifier.fit_percent`."""
    u, y = identification_data(train, sample_time, measurement=measurement,
                               intercept=intercept)
    if window is not None:
        if int(window) < 2:
            raise ValueError(f"The 'window' parameter of held_out_fit must be >= 2. "
                             f"Got {window!r} instead.")
        u, y = u[-int(window):], y[-int(window):]
    identifier.fit(u, y)
    uv, yv = identification_data(validate, sample_time, measurement=measurement,
                                 intercept=intercept)
    return HeldOutFit(identifier.fit_percent(uv, yv, mode="predict"),
                      identifier.fit_percent(uv, yv, mode="simulate"), identifier,
                      spectral_radius(identifier, sample_time), len(u))


def model_updates(controller) -> list:
    """The re-identification history of an IMC: its
    :class:`lfc.control.imc.ModelUpdate` entries (time, parameters, excitation, frozen,
    decision, reason, redesign), read by name."""
    return list(controller.model_updates_)


def accepted_fraction(controller) -> float:
    """Fraction of an IMC's re-identifications that deployed a new model."""
    updates = model_updates(controller)
    return sum(not u.frozen for u in updates) / len(updates)


def internal_model_diagonals(series, n_areas: int):
    """diag(A) and diag(B) of the internal model over time from a trace's
    ``model/parameters`` series (A (n×n) then B (n×n), flattened row by row).

    Returns
    -------
    t : ndarray (n_updates,)
    a, b : ndarray (n_updates, n_areas)
    """
    values = np.asarray(series.values)
    n = int(n_areas)
    if values.shape[1] != 2 * n * n:
        raise ValueError(f"The 'series' parameter of internal_model_diagonals must hold the "
                         f"{2 * n * n} entries of A and B of an {n}-area model. Got "
                         f"{values.shape[1]}.")
    diag = np.arange(n) * (n + 1)
    return np.asarray(series.t), values[:, diag], values[:, n * n + diag]
