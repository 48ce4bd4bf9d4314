"""Chapter-4 tables (Sec. 4.5): our seed intervals beside the published numbers, the
adaptation history of the IMC runs, and the internal model it ends with."""

from __future__ import annotations

import numpy as np

from ..analysis.closed_loop import closed_loop_radius
from ..analysis.stats import claimed_direction, mean_interval, verdict
from .artefacts import format_interval as fmt_iv
from .build import build_controller, build_identifier
from .claims import Claim, claim_verdict
from ..sim.plant import SimulationDiverged
from .runs import (accepted_fraction, compare, held_out_fit, model_updates, run_case,
                   run_seeds)

__all__ = ["imc_table", "IMC_TABLE_HEADER", "paper_rows", "PAPER_HEADER", "adaptation_row",
           "model_parameter_rows", "comparison_lookup", "table_4_4_rows", "table_4_5_rows",
           "elm_cpu_rows", "model_size_rows", "elm_claims", "laguerre_stability",
           "TABLE_4_4_HEADER", "TABLE_4_5_HEADER", "CLAIM_HEADER", "filter_sensitivity",
           "cpu_rows", "SENSITIVITY_HEADER", "pem_claims", "switching_rows", "SWITCHING_HEADER"]

IMC_TABLE_HEADER = ["metric", "area", "case", "MPC published", "MPC ours", "IMC-MPC published",
                    "IMC static ours", "IMC adaptive ours", "claimed", "diff static",
                    "verdict static", "diff adaptive", "verdict adaptive"]
PAPER_HEADER = ["metric", "area", "case", "MPC pub.", "MPC", "IMC pub.", "IMC st.", "IMC ad.",
                "claimed", "IMC ad. − MPC [95% CI]", "verdict"]


def comparison_lookup(comparisons: dict) -> dict:
    """``{(case, metric, area, controller): Comparison}`` from
    ``{(case, controller): [Comparison, ...]}``."""
    return {(c.case, c.metric, c.area, kind): c for (_, kind), comps in comparisons.items()
            for c in comps}


def imc_table(published: dict, lookup: dict, signal: str, cases, n_areas: int,
              erratum=lambda metric, case: False) -> list:
    """Rows of Table 4.1 (``signal="df"``) or 4.2 (``"dPm"``): published MPC and IMC-MPC,
    our static and adaptive IMC-MPC, the claimed direction, the paired differences and
    their verdicts (:data:`IMC_TABLE_HEADER`).

    ``published`` is :meth:`~lfc.study.published.PublishedTable.lookup` of the table;
    ``erratum(metric, case)`` marks printed cells that cannot be a claim.
    """
    rows = []
    for metric in ("overshoot", "decay_ratio", "std"):
        for area in range(1, n_areas + 1):
            for label in cases:
                p_mpc = published[metric, str(area), "MPC", label]
                p_imc = published[metric, str(area), "IMC-MPC", label]
                claim, sign = claimed_direction(p_mpc, p_imc, erratum(metric, label))
                key = f"{signal}_{metric}"
                cs = lookup[label, key, area - 1, "IMC static"]
                ca = lookup[label, key, area - 1, "IMC adaptive"]
                vs = cs.verdict(sign) if sign else claim
                va = ca.verdict(sign) if sign else claim
                rows.append([metric, area, label, p_mpc, fmt_iv(cs.baseline), p_imc,
                             fmt_iv(cs.candidate), fmt_iv(ca.candidate), claim,
                             fmt_iv(cs.difference, ".5f"), vs, fmt_iv(ca.difference, ".5f"), va])
    return rows


def paper_rows(rows: list) -> list:
    """The compact version of :func:`imc_table` for the paper: our means only, and the
    adaptive difference with its interval (:data:`PAPER_HEADER`)."""
    return [[r[0], r[1], r[2], r[3], r[4].split(" [")[0], r[5], r[6].split(" [")[0],
             r[7].split(" [")[0], r[8], r[11], r[12]] for r in rows]


def adaptation_row(runs) -> list:
    """[runs, updates per run, accepted fraction, redesigns per run, redesigns per update]
    of the IMC controllers of a :class:`~lfc.study.runs.SeedRuns`."""
    ctrls = runs.controllers
    n_upd = np.array([len(model_updates(c)) for c in ctrls])
    accepted = np.array([accepted_fraction(c) for c in ctrls])
    red = np.array([c.n_redesigns_ for c in ctrls])
    return [len(ctrls), float(n_upd.mean()), float(accepted.mean()), float(red.mean()),
            float((red / n_upd).mean())]


def model_parameter_rows(nominal, final: np.ndarray) -> list:
    """[parameter, nominal, identified] of every entry of A and B (final: the flat
    ``model/parameters`` vector, A then B row by row)."""
    n = nominal.A.shape[0]
    return [[f"{name}[{i + 1},{j + 1}]", float(M[i, j]), float(final[o + n * i + j])]
            for name, M, o in (("A", nominal.A, 0), ("B", nominal.B, n * n))
            for i in range(n) for j in range(n)]


# -- Sec. 4.5.2: the ELM study ---------------------------------------------------------------

TABLE_4_4_HEADER = ["signal", "metric", "area", "case", "MPC published", "MPC ours",
                    "IMC published", "IMC ours", "claimed", "diff IMC - MPC", "verdict"]
TABLE_4_5_HEADER = ["case", "area", "index", "MPC published", "MPC ours", "IMC published",
                    "IMC ours", "claimed", "diff IMC - MPC", "verdict"]
CLAIM_HEADER = ["claim", "source", "evidence", "verdict"]


def _pair_row(prefix, pm, pi, c):
    claim, sign = claimed_direction(pm, pi)
    return [*prefix, pm, fmt_iv(c.baseline), pi, fmt_iv(c.candidate), claim,
            fmt_iv(c.difference, ".5f"), c.verdict(sign) if sign else claim]


def table_4_4_rows(published: dict, comparisons: dict, cases, n_areas: int) -> list:
    """Rows of Table 4.4 (:data:`TABLE_4_4_HEADER`): overshoot and σ of Δf and ΔPm,
    published beside ours. ``comparisons``: ``{(case, metric, area): Comparison}``."""
    rows = []
    for signal in ("df", "dPm"):
        for metric in ("overshoot", "std"):
            for area in range(1, n_areas + 1):
                for label in cases:
                    pm = published[signal, metric, str(area), "MPC", label]
                    pi = published[signal, metric, str(area), "Adaptive IMC", label]
                    rows.append(_pair_row((signal, metric, area, label), pm, pi,
                                          comparisons[label, f"{signal}_{metric}", area - 1]))
    return rows


def table_4_5_rows(published: dict, comparisons: dict, runs: dict, cases, n_areas: int) -> list:
    """Rows of Table 4.5 (:data:`TABLE_4_5_HEADER`): IAE, ISE, ITAE of Δf per area and for
    the area mean of each run ("avg"), published beside ours."""
    rows = []
    for label in cases:
        for area in [str(a) for a in range(1, n_areas + 1)] + ["avg"]:
            for j, name in enumerate(("IAE", "ISE", "ITAE")):
                pm = published[label, area, "MPC"][j]
                pi = published[label, area, "Adaptive IMC"][j]
                if area == "avg":
                    avg = lambda kind: [{"x": np.array([m[name.lower()].mean()])}  # noqa: E731
                                        for m in runs[label, kind].metrics]
                    c = compare(avg("MPC"), avg("Adaptive IMC"))[0]
                else:
                    c = comparisons[label, name.lower(), int(area) - 1]
                rows.append(_pair_row((label, area, name), pm, pi, c))
    return rows


def elm_cpu_rows(published, runs: dict, cases, fast: bool):
    """The CPU-time rows of Sec. 4.5.2 and the paired IMC/MPC wall-time ratio per case.

    ``published`` is the ``cpu_times.csv`` table. Returns ``(rows, {case: Interval})``.
    """
    cpu = {(r[1], r[2]): float(r[3]) for r in published.cells if r[0] == "4.5.2"}
    rows, ratio = [], {}
    for label in cases:
        w_mpc = np.array(runs[label, "MPC"].wall_time)
        w_imc = np.array(runs[label, "Adaptive IMC"].wall_time)
        ratio[label] = mean_interval(w_imc / w_mpc)
        theirs = cpu["Adaptive IMC", label] / cpu["MPC", label]
        ours = (["n/a (fast mode)"] * 3 if fast else
                [format(round(float(w_mpc.mean()), 2), ".2f"),
                 format(round(float(w_imc.mean()), 2), ".2f"),
                 format(round(ratio[label].mean, 2), ".2f")])
        rows.append([label, cpu["MPC", label], cpu["Adaptive IMC", label], theirs, *ours])
    return rows, ratio


def model_size_rows(study, identifier_name: str, sizes, windows: dict, validate,
                    sample_time: float) -> list:
    """Held-out fit and stability of the LS reference and of ELMs of ``sizes`` hidden
    neurons, trained on each of ``windows`` ({label: Trace}) and scored on ``validate``."""
    rows = []
    for wname, tr in windows.items():
        cands = [("LS (reference)", build_identifier(study, "ls"), True)]
        cands += [(f"ELM {h}", build_identifier(study, identifier_name, n_hidden=h), False)
                  for h in sizes]
        for name, ident, intercept in cands:
            res = held_out_fit(ident, tr, validate, sample_time, intercept=intercept,
                               measurement=study.imc.measurement)
            rows.append([name, wname, res.samples, float(res.predict.mean()),
                         float(res.simulate.mean()), res.spectral_radius,
                         res.spectral_radius < 1])
    return rows


def elm_claims(comparisons: list, runs: dict, ratio: dict, ref27, cpu_band, fast: bool,
               n_areas: int):
    """Verdicts of the Sec. 4.5.2 claims; returns ``(cpu_claim_row, claim_rows)``.

    ``ref27`` is the ``ref27_case1.csv`` table (overshoot of the adaptive model of [27]).
    """
    areas = range(n_areas)
    both = ("I", "II")
    claims = []
    v, k, m = claim_verdict(comparisons, [(c, f"{s}_overshoot", a) for s in ("df", "dPm")
                                          for c in both for a in areas], -1)
    claims.append(["smaller overshoot of frequency and mechanical power in all areas of both "
                   "cases", "Sec. 4.5.2, Table 4.4, Figs. 4.11-4.12", f"{k}/{m} cells confirmed", v])
    v, k, m = claim_verdict(comparisons, [(c, f"{s}_std", a) for s in ("df", "dPm")
                                          for c in both for a in areas], +1, at_least="some")
    claims.append(["slightly aggressive: higher σ in some areas", "Sec. 4.5.2, Table 4.4",
                   f"{k}/{m} cells confirmed", v])
    v1, k1, m1 = claim_verdict(comparisons, [(c, i, a) for i in ("iae", "itae") for c in both
                                             for a in areas], -1)
    v2, k2, m2 = claim_verdict(comparisons, [(c, "ise", a) for c in both for a in areas], +1)
    claims.append(["smaller IAE and ITAE but higher ISE", "Sec. 4.5.2, Table 4.5",
                   f"IAE/ITAE smaller {k1}/{m1}; ISE higher {k2}/{m2}",
                   "confirmed" if v1 == v2 == "confirmed" else "not confirmed"])
    lo, hi = cpu_band
    if fast:
        cpu_claim = ["about 4× the CPU time", "Sec. 4.5.2", "n/a (fast mode)", "not testable"]
    else:
        ok = all(lo <= ratio[c].low and ratio[c].high <= hi for c in both)
        cpu_claim = ["about 4× the CPU time", "Sec. 4.5.2 (thesis 4.32, 4.18)",
                     "; ".join(f"case {c}: {fmt_iv(ratio[c], '.2f')}" for c in both),
                     "confirmed" if ok else "not confirmed"]
    theirs = {int(r[0]) - 1: float(r[1]) for r in ref27.cells}
    ev, oks = [], []
    for s in ("dPm", "df"):
        ivs = [mean_interval([mm[f"{s}_overshoot"][a] - theirs[a]
                              for mm in runs["I", "Adaptive IMC"].metrics]) for a in areas]
        oks.append(all(verdict(iv, -1) == "confirmed" for iv in ivs))
        ev.append(f"{s}: ours - [27] " + ", ".join(fmt_iv(iv) for iv in ivs))
    ok = lambda b: "confirmed" if b else "not confirmed"  # noqa: E731
    claims.append(["smaller overshoot than the adaptive model of [27]",
                   "Sec. 4.5.2 (numbers = Table 4.2 MPC case I dPm)", "; ".join(ev),
                   f"{ok(oks[0])} (dPm); df: {ok(oks[1])}"])
    return cpu_claim, claims


def laguerre_stability(system, study, controller_name: str, poles=(0.1, 0.3)):
    """Nominal closed-loop spectral radius of the Laguerre MPC for each pole ``a`` and the
    claim "a = 0.1 is needed to ensure the MPC stability"; ``(rows, claim_rows)``."""
    rows = []
    for a in poles:
        radius = closed_loop_radius(system, build_controller(system, study, controller_name, a=a))
        rows.append([f"{a:.1f}", radius, "stable" if radius < 1 else "unstable"])
    verdict = "confirmed" if rows[1][2] == "unstable" else "not confirmed"
    claim = [["a = 0.1 is needed to ensure the MPC stability", "Sec. 4.5.2",
              f"nominal closed-loop spectral radius {rows[0][1]:.4f} (a 0.1), "
              f"{rows[1][1]:.4f} (a 0.3)", verdict]]
    return rows, claim


# -- Sec. 4.5.1: the PEM study ---------------------------------------------------------------

SENSITIVITY_HEADER = ["filter_time_constant", "controller", "metric", "area", "IMC ours",
                      "claimed", "diff IMC - MPC", "verdict"]


def filter_sensitivity(study, system, case: str, maker, baseline_metrics, seeds, taus,
                       published: dict, *, t_end=None, n_areas: int):
    """Case-I runs of the static and adaptive IMC-MPC for each IMC filter time constant
    λ (F = 1/(λ s + 1)), paired with the MPC runs ``baseline_metrics`` of the same seeds.

    ``maker(kind, **imc_overrides)`` is a controller factory; ``published`` maps a signal to
    the lookup of Table 4.1/4.2. Returns ``(rows, {(λ, kind, metric, area): Interval})``.
    """
    rows, diffs = [], {}
    for tau in taus:
        for kind in ("IMC static", "IMC adaptive"):
            res = run_seeds(study, system, case, maker(kind, filter_time_constant=tau), seeds,
                            t_end=t_end)
            comps = {(c.metric, c.area): c for c in compare(baseline_metrics, res.metrics)}
            for metric in ("df_overshoot", "df_std", "dPm_overshoot", "dPm_std"):
                signal, name = metric.split("_", 1)
                for a in range(n_areas):
                    p = published[signal]
                    claim, sign = claimed_direction(p[name, str(a + 1), "MPC", "I"],
                                                    p[name, str(a + 1), "IMC-MPC", "I"])
                    c = comps[metric, a]
                    rows.append([tau, kind, metric, a + 1, fmt_iv(c.candidate), claim,
                                 fmt_iv(c.difference, ".5f"),
                                 c.verdict(sign) if sign else claim])
                    diffs[tau, kind, metric, a] = c.difference
    return rows, diffs


SWITCHING_HEADER = ["filter_time_constant", "controller", "switching", "runs",
                    "diverged", "peak |df| [Hz] (mean [95% CI])", "rejected: unstable model",
                    "rejected: unsafe IMC loop", "accepted"]


def switching_rows(study, system, case: str, maker, seeds, taus, *, t_end=None) -> list:
    """How a model switch is carried out, per filter time constant λ: the ``"bumpless"``
    IMC that deploys only models with a stable IMC loop (the study's choice) against the
    ``"plain"`` one that keeps its filter state and deploys any stable model.

    ``maker(kind, **imc_overrides)`` is a controller factory (``kind``: "IMC static" or
    "IMC adaptive"). Each row: λ, controller, switching, runs, diverged runs, the peak
    |Δf| over the areas (mean over the runs that did not diverge), and the decisions on
    the identified models summed over the runs.
    """
    rows = []
    for tau in taus:
        for kind in ("IMC static", "IMC adaptive"):
            for switching, check in (("bumpless", True), ("plain", False)):
                make = maker(kind, filter_time_constant=tau, switching=switching,
                             loop_check=check)
                peaks, diverged, counts = [], 0, {"unstable": 0, "unsafe": 0, "accepted": 0}
                for seed in seeds:
                    controller = make(seed)
                    try:
                        trace = run_case(study, system, case, controller, seed=seed,
                                         t_end=t_end)
                        peaks.append(float(np.max(np.abs(trace.df))))
                    except SimulationDiverged:
                        diverged += 1
                    c = controller.adaptation_counts()
                    counts["unsafe"] += c["unsafe_loop"]
                    counts["unstable"] += c["unstable"] - c["unsafe_loop"]
                    counts["accepted"] += c["accepted"]
                peak = fmt_iv(mean_interval(peaks)) if peaks else "-"
                rows.append([tau, kind, switching, len(seeds), diverged, peak,
                             counts["unstable"], counts["unsafe"], counts["accepted"]])
    return rows


def cpu_rows(runs: dict, cases, controllers, fast: bool) -> list:
    """[case, controller, mean run wall time [s], mean re-identification time [ms]] (the
    plain MPC has no re-identification: "-")."""
    rows = []
    for label in cases:
        for kind in controllers:
            r = runs[label, kind]
            if fast:
                rows.append([label, kind, "n/a (fast mode)", "n/a (fast mode)"])
                continue
            reid = [] if kind == "MPC" else [t for c in r.controllers
                                             for t in c.reidentification_times_]
            rows.append([label, kind, round(float(np.mean(r.wall_time)), 2),
                         round(1e3 * float(np.mean(reid)), 1) if reid else "-"])
    return rows


def pem_claims(cases, n_areas: int) -> list:
    """The claims of Sec. 4.5.1d as data (:class:`lfc.study.claims.Claim`)."""
    areas = range(n_areas)
    return [
        Claim("For case I and II, IMC-MPC gives very good response in area 1 and 3",
              "Sec. 4.5.1d, Table 4.1 overshoot",
              tuple((c, "df_overshoot", a) for c in ("I", "II") for a in (0, 2)), -1),
        Claim("IMC-MPC is superior in all areas of case III",
              "Sec. 4.5.1d, Table 4.1 overshoot and std",
              tuple(("III", m, a) for m in ("df_overshoot", "df_std") for a in areas), -1),
        Claim("IMC-MPC has high decay ratio in most areas and cases",
              "Sec. 4.5.1d, Table 4.1 decay ratio",
              tuple((c, "df_decay_ratio", a) for c in cases for a in areas), +1, "most"),
        Claim("IMC-MPC has perfect (smaller) prime-mover overshoot in all areas and all cases",
              "Sec. 4.5.1d, Table 4.2 overshoot",
              tuple((c, "dPm_overshoot", a) for c in cases for a in areas), -1),
        Claim("IMC-MPC is more dynamic: higher σ and DR",
              "Sec. 4.5.1d, Table 4.2 std and decay ratio",
              tuple((c, m, a) for m in ("dPm_std", "dPm_decay_ratio") for c in cases
                    for a in areas), +1),
    ]
