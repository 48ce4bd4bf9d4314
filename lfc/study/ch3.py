"""Chapter-3 analysis helpers: controllability, the Table 3.2-3.5 columns, 0.005 pu crossings.

Everything the chapter-3 notebook computes beyond plotting lives here, each function with
the exact definition it uses:

Controllability (Sec. 3.5, "the rank of each area's state matrix is 4 ... therefore fully
controllable")
    :func:`controllability_rank` is the Kalman rank of [B, AB, ..., A^(n-1)B] (computed on
    the orthonormalised Krylov sequence, which is numerically robust), and
    :func:`uncontrollable_modes` the PBH test: eigenvalues λ of A with
    rank [A − λI, B] < n. Note rank(A) says nothing about controllability.
Table 3.2/3.4 columns (:func:`peak_properties`, :func:`step_timing`, :func:`regulation_timing`)
    F_A = setpoint (50 Hz), F_B = first peak of the deviation, F_C = next same-sign peak
    (:func:`lfc.metrics.peaks`), POR = 1 + F_B/F_A (the worked example of Sec. 3.5a; eq.
    (3.31) prints F_B/F_A) and DR = F_C/F_B, eq. (3.32).
Table 3.3/3.5 columns (:func:`capability`)
    σ = sample standard deviation (ddof = 1) over the whole run; Cp = (USL − LSL)/(6σ)
    and the thesis's apparent Cp = 2/(6σ) (worked example "Cp = 2/(6(0.1775))").
0.005 pu crossings (Sec. 3.5c, :func:`threshold_crossings`)
    A crossing is a sample k with q[k] > threshold and q[k−1] <= threshold (q before the
    first sample is taken as 0), counted per area and per disturbance period.
"""

from __future__ import annotations

import numpy as np
from ..analysis import metrics
from ..analysis.controllability import controllability_rank, uncontrollable_modes
from ..model.system import STATE_NAMES
from ..sim.simulate import simulate
from .build import build_controller

__all__ = [
    "peak_properties", "step_timing",
    "regulation_timing", "capability", "crossing_quantity", "threshold_crossings",
    "CROSSING_DEFINITIONS",
]

#: Readings of "the deviation of ΔPm crossed 0.005 pu" (Sec. 3.5c); see crossing_quantity.
CROSSING_DEFINITIONS = ("overshoot", "abs_deviation", "abs_level")


def peak_properties(t, y, reference=0.0, setpoint: float = 50.0) -> dict:
    """Columns F_A, F_B, F_C, POR, DR of Tables 3.2-3.5 for each area.

    F_B and F_C are the first peak and the next same-sign peak of e = y − reference
    (definition of :func:`lfc.metrics.peaks`), POR = 1 + F_B/F_A with F_A = ``setpoint``
    (Sec. 3.5a worked example; eq. (3.31) prints F_B/F_A) and DR = F_C/F_B (eq. 3.32).

    Parameters
    ----------
    t : array_like (n_steps,)
    y : array_like (n_steps, n_areas)
    reference : float or array_like (n_steps, n_areas)
        Value the deviation is taken from (0 for Δf; ΔPL for the ΔPm fluctuation).
    setpoint : float
        F_A [Hz], the nominal frequency.

    Returns
    -------
    dict of ndarray (n_areas,)
        ``F_A, F_B, F_C, t_B, t_C, POR, DR``.
    """
    y = np.asarray(y, dtype=float)
    if y.ndim != 2:
        raise ValueError(f"The 'y' parameter of peak_properties must be (n_steps, n_areas). "
                         f"Got shape {y.shape} instead.")
    e = y - np.broadcast_to(np.asarray(reference, dtype=float), y.shape)
    pk = metrics.peaks(t, e)
    fb = np.array([p.first for p in pk])
    fc = np.array([p.second for p in pk])
    return {
        "F_A": np.full(y.shape[1], float(setpoint)),
        "F_B": fb, "F_C": fc,
        "t_B": np.array([p.t_first for p in pk]), "t_C": np.array([p.t_second for p in pk]),
        "POR": np.asarray(metrics.peak_overshoot_ratio(fb, setpoint)),   # 1 + F_B/F_A
        "DR": np.asarray(metrics.decay_ratio(fb, fc)),                   # (3.32)
    }


def step_timing(t, y, final, band: float = 0.02) -> dict:
    """Tr, Tp, Ts of a step response y: 0 → ``final`` (MATLAB ``stepinfo`` definitions).

    Used for ΔPm, which under integral control goes from 0 to ΔPL. Definitions of
    :mod:`lfc.metrics`: Tr from 10 % to 90 % of the change, Tp the time of max |y − y0|,
    Ts the last time |y − final| exceeds ``band``·|final − y0|.

    Parameters
    ----------
    t : array_like (n_steps,)
    y : array_like (n_steps, n_areas)
    final : array_like (n_areas,)
        Final value of each column (ΔPL per area).

    Returns
    -------
    dict of ndarray (n_areas,): ``Tr, Tp, Ts``.
    """
    y = np.asarray(y, dtype=float)
    final = np.broadcast_to(np.asarray(final, dtype=float), (y.shape[1],))
    tr, tp, ts = [], [], []
    for j in range(y.shape[1]):
        tr.append(metrics.rise_time(t, y[:, j], final=final[j]))
        tp.append(metrics.peak_time(t, y[:, j]))
        ts.append(metrics.settling_time(t, y[:, j], final=final[j], band=band))
    return {"Tr": np.array(tr), "Tp": np.array(tp), "Ts": np.array(ts)}


def regulation_timing(t, y, band: float = 0.02) -> dict:
    """Tr, Tp, Ts of a regulation response that leaves 0 and returns to 0 (e.g. Δf).

    Tp is the time of the first peak (:func:`lfc.metrics.peaks`); Tr is the 10-90 % rise
    time (:func:`lfc.analysis.metrics.rise_time`, linear interpolation between samples) from
    y[0] to that first peak; Ts is the last time |y| exceeds
    ``band`` times the largest |y| (:func:`lfc.metrics.settling_time` with final 0).

    Returns
    -------
    dict of ndarray (n_areas,): ``Tr, Tp, Ts``.
    """
    t = np.asarray(t, dtype=float)
    y = np.asarray(y, dtype=float)
    pk = metrics.peaks(t, y)
    tr, tp, ts = [], [], []
    for j, p in enumerate(pk):
        k_peak = int(np.searchsorted(t, p.t_first))
        # 10-90 % of the way from y[0] to the first peak (lfc.analysis.metrics.rise_time).
        tr.append(float(metrics.rise_time(t[: k_peak + 1], y[: k_peak + 1, j],
                                          final=y[k_peak, j])))
        tp.append(float(p.t_first - t[0]))
        ts.append(metrics.settling_time(t, y[:, j], final=0.0, band=band))
    return {"Tr": np.array(tr), "Tp": np.array(tp), "Ts": np.array(ts)}


def capability(y, usl: float = 0.5, lsl: float = -0.5, thesis_numerator: float = 2.0) -> dict:
    """σ and process capability of each column (Tables 3.3 and 3.5).

    Cp = (USL − LSL)/(6σ) (:func:`lfc.metrics.process_capability`), and the value the
    thesis prints, Cp_thesis = ``thesis_numerator``/(6σ) (worked example
    "Cp = 2/(6(0.1775)) = 1.8779", which is not (USL − LSL)/(6σ) for USL/LSL = ±0.5).

    Returns
    -------
    dict of ndarray (n_areas,): ``sigma, Cp, Cp_thesis``.
    """
    sigma = np.atleast_1d(metrics.standard_deviation(y))
    cp = np.atleast_1d(metrics.process_capability(y, usl, lsl))
    return {"sigma": sigma, "Cp": cp, "Cp_thesis": thesis_numerator / (6.0 * sigma)}


def crossing_quantity(dPm, dPL, definition: str = "overshoot") -> np.ndarray:
    """The quantity q compared with 0.005 pu in the Sec. 3.5c crossing claim.

    With e = ΔPm − ΔPL (the prime mover's deviation from the load it must meet under
    integral control) and Δ the load change of the area at the start of the current
    period (ΔPL now minus ΔPL just before the change):

    ``"overshoot"``
        q = sign(Δ)·e, with Δ the area's most recent load change (the excursion past the
        new load level, in the direction of the change: the part the controller is
        responsible for, not the gap the step itself opens); the sign is kept until the
        area's load changes again, so in later periods only excursions in that direction
        count. q = |e| before the area's first load change.
    ``"abs_deviation"``
        q = |e|; every load change larger than the threshold crosses at once.
    ``"abs_level"``
        q = |ΔPm|, the plotted signal itself against a ±0.005 pu line.

    Parameters
    ----------
    dPm, dPL : array_like (n_steps, n_areas)
    definition : {"overshoot", "abs_deviation", "abs_level"}

    Returns
    -------
    ndarray (n_steps, n_areas)
    """
    if definition not in CROSSING_DEFINITIONS:
        raise ValueError(f"The 'definition' parameter of crossing_quantity must be one of "
                         f"{list(CROSSING_DEFINITIONS)}. Got {definition!r} instead.")
    dPm = np.asarray(dPm, dtype=float)
    dPL = np.asarray(dPL, dtype=float)
    if dPm.shape != dPL.shape or dPm.ndim != 2:
        raise ValueError(f"The 'dPm' and 'dPL' parameters of crossing_quantity must have the "
                         f"same (n_steps, n_areas) shape. Got {dPm.shape} and {dPL.shape}.")
    if definition == "abs_level":
        return np.abs(dPm)
    e = dPm - dPL
    if definition == "abs_deviation":
        return np.abs(e)
    # sign of the most recent load change of each area, held until the next change
    prev = np.vstack([np.zeros((1, dPL.shape[1])), dPL[:-1]])
    change = np.where(np.abs(dPL - prev) > 0, np.sign(dPL - prev), np.nan)
    held = np.empty_like(change)
    last = np.zeros(dPL.shape[1])
    for k in range(len(change)):
        last = np.where(np.isnan(change[k]), last, change[k])
        held[k] = last
    return np.where(held != 0, held * e, np.abs(e))


def threshold_crossings(t, q, period: float, n_periods: int, threshold: float = 0.005,
                        t0: float = 0.0) -> np.ndarray:
    """Number of upward crossings of ``threshold`` by q, per period and area.

    A crossing is a sample k with q[k] > threshold and q[k−1] <= threshold (q[−1] = 0); it
    belongs to period p when t0 + p·period <= t[k] < t0 + (p + 1)·period.

    Parameters
    ----------
    t : array_like (n_steps,)
    q : array_like (n_steps, n_areas)
        E.g. from :func:`crossing_quantity`.
    period : float
        Disturbance period [s] (60 s for Table 3.6).
    n_periods : int
    threshold : float
        0.005 pu in Sec. 3.5c.

    Returns
    -------
    ndarray of int (n_periods, n_areas)
    """
    t = np.asarray(t, dtype=float).reshape(-1)
    q = np.asarray(q, dtype=float)
    if q.ndim != 2 or q.shape[0] != len(t):
        raise ValueError(f"The 'q' parameter of threshold_crossings must be (len(t), n_areas)."
                         f" Got shape {q.shape} instead.")
    if not period > 0:
        raise ValueError(f"The 'period' parameter of threshold_crossings must be > 0. "
                         f"Got {period!r} instead.")
    above = q > threshold
    before = np.vstack([np.zeros((1, q.shape[1]), dtype=bool), above[:-1]])
    up = above & ~before
    index = np.floor((t - t0) / period + 1e-9).astype(int)
    out = np.zeros((int(n_periods), q.shape[1]), dtype=int)
    for p in range(int(n_periods)):
        out[p] = up[index == p].sum(axis=0)
    return out


# -- the chapter-3 tables (Sec. 3.5) ---------------------------------------------------------

#: Definition bases of the Table 3.2-3.5 columns: "primary" (F_B, F_C, σ on Δf, timings on
#: ΔPm) and "alternative" (F_B, F_C, σ on ΔPm − ΔPL, timings on Δf).
BASES = ("primary", "alternative")
#: Columns of the long table of every controller and basis.
STEP_COLUMNS = ("F_B", "F_C", "Tr", "Tp", "Ts", "POR", "DR", "sigma", "Cp", "Cp_thesis")


def step_tables(trace, basis: str = "primary", *, setpoint: float = 50.0,
                spec_limit: float = 0.5, cp_numerator: float = 2.0) -> dict:
    """Per-area columns of Tables 3.2/3.4 and 3.3/3.5 of one step run, for one basis
    (:data:`BASES`): :func:`peak_properties`, :func:`step_timing` or
    :func:`regulation_timing`, and :func:`capability` with USL = −LSL = ``spec_limit``."""
    if basis not in BASES:
        raise ValueError(f"The 'basis' parameter of step_tables must be one of {BASES}. "
                         f"Got {basis!r} instead.")
    fluct = trace.df if basis == "primary" else trace.dPm - trace.dPL
    p = peak_properties(trace.t, fluct, setpoint=setpoint)
    if basis == "primary":
        tim = step_timing(trace.t, trace.dPm, final=trace.dPL[-1])
    else:
        tim = regulation_timing(trace.t, trace.df)
    c = capability(fluct, spec_limit, -spec_limit, cp_numerator)
    return {**p, **tim, **c}


def write_step_tables(out, res: dict, tag: str, props_name: str, perf_name: str,
                      spec_limit: float = 0.5) -> None:
    """Write the reproduced Table 3.2/3.4 (``props_name``) and 3.3/3.5 (``perf_name``)."""
    n = len(res["F_A"])
    props = [[i + 1, res["F_A"][i], res["F_B"][i], res["F_C"][i], res["Tr"][i], res["Tp"][i],
              res["Ts"][i]] for i in range(n)]
    perf = [[i + 1, res["POR"][i], res["DR"][i], spec_limit, -spec_limit, res["sigma"][i],
             res["Cp"][i]] for i in range(n)]
    out.table(props_name, ["area", "F_A", "F_B", "F_C", "Tr", "Tp", "Ts"], props,
              fmt={"F_A": ".0f", "Tr": ".3f", "Tp": ".3f", "Ts": ".3f"},
              comments=[f"Reproduced by lfc, {tag}"], show=False)
    out.table(perf_name, ["area", "POR", "DR", "USL", "LSL", "sigma", "Cp"], perf,
              fmt={"USL": ".1f", "LSL": ".1f"},
              comments=[f"Reproduced by lfc, {tag}; Cp = (USL - LSL)/(6 sigma)"], show=False)


def write_reproduced(out, res: dict, label: str, props_name: str, perf_name: str,
                     spec_limit: float = 0.5) -> None:
    """:func:`write_step_tables` for both bases: ``props_name``/``perf_name`` for the primary
    definitions, the same with ``_alt`` for the alternative ones."""
    for basis, suffix in (("primary", ""), ("alternative", "_alt")):
        write_step_tables(out, res[basis], f"{label}, {basis} definitions",
                          props_name.replace(".csv", f"{suffix}.csv"),
                          perf_name.replace(".csv", f"{suffix}.csv"), spec_limit)


def comparison_table(res: dict, published_props: dict, published_perf: dict):
    """Published (pub), primary (rep) and alternative (alt) values side by side, per area.

    ``res`` maps each basis to :func:`step_tables`; the published tables are
    :meth:`lfc.study.published.PublishedTable.columns`. Returns ``(header, rows)``.
    """
    n = len(res["primary"]["F_A"])
    header = ["quantity"] + [f"{k}_{i}" for i in range(1, n + 1) for k in ("pub", "rep", "alt")]
    rows = []
    for q, src in [("F_B", published_props), ("F_C", published_props), ("Tr", published_props),
                   ("Tp", published_props), ("Ts", published_props), ("POR", published_perf),
                   ("DR", published_perf), ("sigma", published_perf), ("Cp", published_perf),
                   ("Cp_thesis", published_perf)]:
        col = "Cp" if q == "Cp_thesis" else q
        row = [q if q != "Cp_thesis" else "Cp 2/(6 sigma)"]
        for i in range(n):
            row += [src[col][i], float(res["primary"][q][i]), float(res["alternative"][q][i])]
        rows.append(row)
    return header, rows


#: Column headers of the chapter-3 tables written by the notebook.
CONTROLLABILITY_HEADER = ["model", "n_states", "rank_A", "rank_controllability",
                          "uncontrollable_modes"]
CROSSING_SUMMARY_HEADER = ["controller", "definition", "periods_with_crossing", "total_crossings"]
CPU_HEADER = ["controller", "thesis_s", "ours_wall_s", "ours_controller_s", "ours_over_thesis",
              "controller_calls"]
SENSITIVITY_HEADER = ["rate_weight", "sample_time", "Np", "default", "C1", "C2", "C3", "C4", "C5",
                      "C6", "C8", "max_abs_df", "mean_Cp"]


def tie_invariant_summary(system) -> str:
    """The uncontrollable mode of the interconnection and why (Sec. 3.5): Σ ΔPtie is
    conserved, so the row vector selecting every area's ΔPtie annihilates A and B_c."""
    A, Bc, _, _ = system.matrices()
    w = np.tile([float(s == "dPtie") for s in STATE_NAMES], system.n_areas)
    return (f"uncontrollable eigenvalue(s): {np.round(uncontrollable_modes(A, Bc), 12)} | "
            f"max |1_tie^T A|, |1_tie^T B_c|: {np.abs(w @ A).max()} {np.abs(w @ Bc).max()}")


def crossing_header(n_periods: int = 5) -> list:
    """Header of ``crossings_0005.csv``: one count column per disturbance period."""
    return ["controller", "definition", "area"] + [f"period_{k}" for k in range(1, n_periods + 1)]


COMPARISON_NOTE = ("pub: thesis as printed; rep: primary definitions; alt: alternative "
                   "definitions (fluctuation of dPm - dPL, timings on df)")


def step_metrics_rows(results: dict) -> list:
    """Rows (controller, basis, area, :data:`STEP_COLUMNS` ...) of every controller of
    ``results`` ({label: {basis: step_tables}})."""
    n = len(next(iter(results.values()))["primary"]["F_A"])
    return [[name, b, i + 1] + [float(r[b][c][i]) for c in STEP_COLUMNS]
            for name, r in results.items() for b in BASES for i in range(n)]


def steady_state_rows(trace, trace_long, steady_state: dict) -> list:
    """Rows (area, quantity, value at the end of ``trace`` and ``trace_long``, analytic,
    thesis) of the no-control steady state."""
    rows = []
    for i in range(trace.n_areas):
        for q, unit in (("df", "Hz"), ("dPm", "pu"), ("dPtie", "pu")):
            thesis = "about -1.6" if q == "df" else ""
            rows.append([i + 1, f"{q} [{unit}]", float(trace.signal(q)[-1, i]),
                         float(trace_long.signal(q)[-1, i]), float(steady_state[q][i]), thesis])
    return rows


def controllability_rows(system) -> list:
    """Rows (model, n_states, rank A, controllability rank, uncontrollable modes) of each
    area model (A_i, B_i) and of the interconnected system (A, B_c)."""
    rows = []
    for i in range(system.n_areas):
        m = system.area_model(i)
        A_i, B_i = m.A, m.B[:, [0]]
        rows.append([f"area {i + 1} (A_i, B_i)", A_i.shape[0], int(np.linalg.matrix_rank(A_i)),
                     controllability_rank(A_i, B_i), len(uncontrollable_modes(A_i, B_i))])
    A, Bc, _, _ = system.matrices()
    rows.append(["interconnected (A, B_c)", A.shape[0], int(np.linalg.matrix_rank(A)),
                 controllability_rank(A, Bc), len(uncontrollable_modes(A, Bc))])
    return rows


def crossing_counts(trace, definition: str, period: float, threshold: float,
                    n_periods: int = 5) -> np.ndarray:
    """:func:`threshold_crossings` of :func:`crossing_quantity` of a sequence run."""
    q = crossing_quantity(trace.dPm, trace.dPL, definition)
    return threshold_crossings(trace.t, q, period, n_periods, threshold)


def periods_crossed(counts) -> list:
    """1-based disturbance periods in which any area crosses."""
    return [k + 1 for k in range(counts.shape[0]) if counts[k].sum() > 0]


def crossing_tables(runs: dict, period: float, threshold: float):
    """Crossing counts of every run ({label: Trace}) and reading (:data:`CROSSING_DEFINITIONS`).

    Returns
    -------
    rows : list
        (controller, definition, area, count per period ...).
    summary : list
        (controller, definition, periods with a crossing, total).
    counts : dict
        ``{(label, definition): ndarray (n_periods, n_areas)}``.
    """
    rows, summary, counts = [], [], {}
    for name, trace in runs.items():
        for d in CROSSING_DEFINITIONS:
            c = crossing_counts(trace, d, period, threshold)
            counts[name, d] = c
            rows += [[name, d, i + 1] + [int(v) for v in c[:, i]] for i in range(c.shape[1])]
            summary.append([name, d, " ".join(map(str, periods_crossed(c))) or "none",
                            int(c.sum())])
    return rows, summary, counts


def controller_calls(t_end: float, sample_time: float) -> int:
    """Controller evaluations in a run of ``t_end`` seconds (t = 0 included)."""
    return int(np.floor(t_end / sample_time + 1e-9)) + 1


def cpu_rows(runs: dict, published, calls: dict, fast: bool) -> list:
    """Rows of the CPU-time table (Sec. 3.5c) for runs {"PI": Trace, "MPC": Trace} beside
    the thesis's (``cpu_times.csv``, section 3.5c)."""
    cpu = published.columns()
    thesis_cpu = {c: v for s, c, v in zip(cpu["section"], cpu["controller"], cpu["cpu_time_s"])
                  if s == "3.5c"}
    na = "n/a (fast mode)"
    wall = {name: runs[name].metadata["wall_time"] for name in runs}
    rows = []
    for name in ("PI", "MPC"):
        ours = na if fast else f"{wall[name]:.1f}"
        ctrl = na if fast else f"{runs[name].metadata['controller_compute_time']:.1f}"
        ratio = na if fast else f"{wall[name] / thesis_cpu[name]:.3f}"
        rows.append([name, thesis_cpu[name], ours, ctrl, ratio, calls[name]])
    rows.append(["MPC/PI", thesis_cpu["MPC"] / thesis_cpu["PI"],
                 na if fast else f"{wall['MPC'] / wall['PI']:.2f}", "", "", ""])
    return rows


def step_claims(r_pi: dict, r_mpc: dict) -> dict:
    """Areas where each step-response claim C1-C6 of Sec. 3.5 holds (PI against MPC)."""
    count = lambda rel: int(np.sum(rel))  # noqa: E731
    return {
        "C1": count(np.asarray(r_pi["Tr"]) < np.asarray(r_mpc["Tr"])),
        "C2": count(np.asarray(r_pi["Tp"]) < np.asarray(r_mpc["Tp"])),
        "C3": count(np.asarray(r_pi["Ts"]) > np.asarray(r_mpc["Ts"])),
        "C4": count(np.asarray(r_pi["POR"]) < np.asarray(r_mpc["POR"])),
        "C5": count(np.asarray(r_pi["DR"]) > np.asarray(r_mpc["DR"])),
        "C6": count(np.asarray(r_mpc["Cp"]) > 1),
    }


#: The step-response claims C1-C5 of Sec. 3.5c as data: id, claim, source, the column it
#: compares (PI against MPC, :func:`step_claims`), its unit and digits, and how the printed
#: Tables 3.2-3.5 read ("{}" is the count of areas where they agree).
STEP_CLAIMS = (
    ("C1", "PI has a faster rise time than MPC", "Sec. 3.5c", "Tr", " s", 3, "yes ({})"),
    ("C2", "PI has a faster peak time than MPC", "Sec. 3.5c", "Tp", " s", 3, "yes ({})"),
    ("C3", "PI settles later than MPC (higher Ts)", "Sec. 3.5c, 3.6", "Ts", " s", 3,
     "no ({}; PI Ts printed 0)"),
    ("C4", "PI has the smaller POR", "Sec. 3.5c", "POR", "", 4, "partly ({})"),
    ("C5", "PI has the higher DR", "Sec. 3.5c", "DR", "", 4, "partly ({}; only area 2)"),
)


def claims_table(*, res_pi, res_mpc, crossings, published, spec_limit, steady_df, tr_none,
                 t_step, controllability, calls, wall_ratio, fast):
    """The chapter-3 claims C1-C11 with their evidence and verdicts; ``(header, rows)``.

    ``published`` maps "pi_props", "pi_perf", "mpc_props", "mpc_perf" to
    :meth:`~lfc.study.published.PublishedTable.columns` of Tables 3.2-3.5;
    ``controllability`` is :func:`controllability_rows`; ``wall_ratio`` the MPC/PI wall time.
    """
    n = len(res_pi["primary"]["Tr"])
    verdict = lambda k: "confirmed" if k == n else "not confirmed"  # noqa: E731
    keys = ("Tr", "Tp", "Ts", "POR", "DR", "Cp")
    pick = lambda a, b: {k: np.array(a.get(k, b.get(k))) for k in keys}  # noqa: E731
    pub_step = step_claims(pick(published["pi_props"], published["pi_perf"]),
                           pick(published["mpc_props"], published["mpc_perf"]))
    pub_cp_limits = int(np.sum(1.0 / (6 * np.array(published["mpc_perf"]["sigma"]))
                               * 2 * spec_limit > 1))
    prim = step_claims(res_pi["primary"], res_mpc["primary"])
    alt = step_claims(res_pi["alternative"], res_mpc["alternative"])
    seqv = {d: {"C7": periods_crossed(crossings["PI", d]) == [2, 3, 4, 5],
                "C8": int(crossings["MPC", d].sum()) == 0} for d in CROSSING_DEFINITIONS}
    P, M = res_pi["primary"], res_mpc["primary"]
    fmt = lambda a, d=4: ", ".join(f"{v:.{d}f}" for v in a)  # noqa: E731
    per = {name: " ".join(map(str, periods_crossed(crossings[name, "overshoot"]))) or "none"
           for name in ("PI", "MPC")}
    ok = lambda b: "confirmed" if b else "not confirmed"  # noqa: E731
    interconnected = controllability[-1]
    fully_controllable = interconnected[3] == interconnected[1]
    rows = [
        [cid, text, source,
         f"{col} PI {fmt(P[col], digits)}{unit}; MPC {fmt(M[col], digits)}{unit} "
         f"({prim[cid]}/{n} areas)",
         verdict(prim[cid]), f"{verdict(alt[cid])} ({alt[cid]}/{n})",
         printed.format(f"{pub_step[cid]}/{n}")]
        for cid, text, source, col, unit, digits, printed in STEP_CLAIMS
    ] + [
        ["C6", "MPC has Cp > 1 in every area", "Sec. 3.5b",
         f"Cp (USL-LSL)/(6 sigma) {fmt(M['Cp'])}; 2/(6 sigma) {fmt(M['Cp_thesis'])}",
         verdict(prim["C6"]),
         f"{verdict(int(np.sum(M['Cp_thesis'] > 1)))} with 2/(6 sigma); "
         f"{verdict(alt['C6'])} on dPm",
         f"printed yes ({pub_step['C6']}/{n}); {pub_cp_limits}/{n} with the printed limits"],
        ["C7", "PI's dPm deviation crosses 0.005 pu at the 2nd-5th disturbance", "Sec. 3.5c",
         f"periods with a crossing: {per['PI']} (overshoot reading)",
         ok(seqv["overshoot"]["C7"]),
         "; ".join(f"{d}: {ok(seqv[d]['C7'])}" for d in CROSSING_DEFINITIONS[1:]),
         "not testable (figure only)"],
        ["C8", "MPC's dPm deviation never crosses 0.005 pu", "Sec. 3.5c",
         f"periods with a crossing: {per['MPC']} (overshoot reading)",
         ok(seqv["overshoot"]["C8"]),
         "; ".join(f"{d}: {ok(seqv[d]['C8'])}" for d in CROSSING_DEFINITIONS[1:]),
         "not testable (figure only)"],
        ["C9", "MPC needs less CPU time than PI (300 s run)", "Sec. 3.5c",
         "n/a (fast mode)" if fast else
         f"MPC/PI wall-time ratio in cpu_times_ch3.csv; controller calls PI {calls['PI']}, "
         f"MPC {calls['MPC']}",
         "not testable" if fast else ok(wall_ratio < 1),
         "machine- and implementation-dependent", "yes (31.82 s < 32.79 s)"],
        ["C10", "Without control the frequency decays to about 1.6 Hz", "Sec. 3.5",
         f"df analytic {steady_df:.4f} Hz; simulated at {t_step:g} s "
         f"{fmt(tr_none.df[-1])} Hz",
         ok(round(abs(steady_df), 1) == 1.6),
         "as a deviation of -1.6 Hz (to 48.4 Hz), not a frequency of 1.6 Hz", "n/a"],
        ["C11", "Rank of each A_i is 4, therefore fully controllable", "Sec. 3.5",
         f"rank A_i = 4 and ctrb rank 4 per area; interconnected ctrb rank "
         f"{interconnected[3]} of {interconnected[1]}",
         ok(fully_controllable),
         "each local area model is controllable; rank(A) is not the test", "n/a"],
    ]
    header = ["id", "claim", "thesis_source", "evidence", "verdict", "alternative_definition",
              "published_tables"]
    return header, rows


def sensitivity_rows(system, experiment, name: str, *, sample_times, rate_weights, step, sequence,
                     t_step: float, t_seq: float, reference: dict, period: float,
                     threshold: float, spec_limit: float = 0.5,
                     cp_numerator: float = 2.0) -> list:
    """The claims C1-C6 and C8 over a grid of sample times and rate weights of controller
    ``name`` (the prediction window Np·Ts is kept), against the PI ``reference``
    (:func:`step_tables`, primary basis).

    Rows: r_w, Ts, Np, default?, C1-C6 ("k/3"), C8 ("yes"/"no"), max |Δf|, mean Cp.
    """
    base = experiment.controller(name)
    opts = experiment.plant_options()
    window = base.prediction_horizon * base.sample_time
    rows = []
    for ts in sample_times:
        for rw in rate_weights:
            np_ = int(np.ceil(window / ts - 1e-9))
            spec = dict(sample_time=float(ts), rate_weight=float(rw), prediction_horizon=np_)
            tr_s = simulate(system, build_controller(system, experiment, name, **spec), step,
                            t_step, **opts)
            tr_q = simulate(system, build_controller(system, experiment, name, **spec), sequence,
                            t_seq, **opts)
            r = step_tables(tr_s, setpoint=system.nominal_frequency, spec_limit=spec_limit,
                            cp_numerator=cp_numerator)
            v = step_claims(reference, r)
            c8 = int(crossing_counts(tr_q, "overshoot", period, threshold).sum()) == 0
            default = ts == base.sample_time and rw == base.rate_weight
            rows.append([float(rw), float(ts), np_, "yes" if default else "",
                         *(f"{v[k]}/{system.n_areas}"
                           for k in ("C1", "C2", "C3", "C4", "C5", "C6")),
                         "yes" if c8 else "no", float(np.max(np.abs(tr_s.df))),
                         float(np.mean(r["Cp"]))])
    return rows


def sequence_table(published, n_areas: int, n_periods: int = 5) -> np.ndarray:
    """Table 3.6 as an (n_areas, n_periods) array of ΔPL [pu] from its transcription
    (columns area, disturbance_index, dPL)."""
    cols = published.columns()
    table = np.zeros((n_areas, n_periods))
    for a, k, v in zip(cols["area"], cols["disturbance_index"], cols["dPL"]):
        table[int(a) - 1, int(k) - 1] = v
    return table
