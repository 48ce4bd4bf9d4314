"""Figures of the chapter notebooks that take more than a few plotting calls: per-area
responses of a run, and the chapter-2 capability chart and static-stability circles."""

from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..model import machine

__all__ = ["area_responses", "response_figure", "capability_chart", "static_stability",
           "case_responses", "overshoot_bars", "filter_sensitivity", "internal_model_diagonals",
           "controller_comparison", "sequence_responses",
           "DEFAULT_SIGNALS", "WITH_CONTROL"]

#: Signals of Figs. 3.11 and 3.14-3.15, with their axis labels.
DEFAULT_SIGNALS = (("df", r"$\Delta f$ [Hz]"), ("dPm", r"$\Delta P_m$ [pu]"),
                   ("dPtie", r"$\Delta P_{tie}$ [pu]"))
#: The same plus the supplementary control (Figs. 3.12-3.13).
WITH_CONTROL = DEFAULT_SIGNALS + (("u", r"$\Delta P_c$ [pu]"),)


def area_responses(trace, title: str, signals=DEFAULT_SIGNALS, band=None, sharex=True):
    """One axis per signal, one line per area; ``band`` shades ΔPL ± band on the ΔPm axis."""
    n = trace.n_areas
    fig, axes = plt.subplots(len(signals), 1, figsize=(7.5, 2.1 * len(signals)), sharex=sharex)
    for ax, (name, label) in zip(axes, signals):
        y = trace.signal(name)
        for i in range(n):
            ax.plot(trace.t, y[:, i], lw=1.1, label=f"area {i + 1}")
            if band is not None and name == "dPm":
                ax.fill_between(trace.t, trace.dPL[:, i] - band, trace.dPL[:, i] + band,
                                color=f"C{i}", alpha=0.12, lw=0)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="best", ncol=n, fontsize=8)
    axes[0].set_title(title)
    axes[-1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def response_figure(trace, title: str, reference=None):
    """Δf and ΔPm per area of a chapter-4 run, with ``reference`` (e.g. the MPC) dashed grey."""
    fig, axes = plt.subplots(2, 1, figsize=(7.5, 5.2), sharex=True)
    for ax, name, unit in ((axes[0], "df", "Δf [Hz]"), (axes[1], "dPm", "ΔPm [pu]")):
        if reference is not None:
            ax.plot(reference.t, reference.signal(name), color="0.6", ls="--", lw=0.8)
        for i in range(trace.n_areas):
            ax.plot(trace.t, trace.signal(name)[:, i], lw=1.0, label=f"area {i + 1}")
        ax.set_ylabel(unit)
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=3, fontsize=8, loc="upper right")
    axes[0].set_title(title)
    axes[1].set_xlabel("t [s]")
    fig.tight_layout()
    return fig


def capability_chart(chart, stability_margin: float, rated_power_factor: float, vt, xs, xe):
    """Fig. 2.2: the P-Q capability chart of a machine (:func:`lfc.model.machine.pq_capability_points`)."""
    fig, ax = plt.subplots(figsize=(7, 6))
    ax.fill(chart.boundary[:, 0], chart.boundary[:, 1], color="tab:green", alpha=0.15,
            label="permitted operation")
    ax.plot(*chart.armature.T, label="armature-current limit")
    ax.plot(*chart.field.T, label=f"field-current limit (E = {chart.e_max:.3f} pu)")
    ax.plot(*chart.prime_mover.T, label=f"prime-mover limit (P = {chart.p_max:g} pu)")
    ax.plot(*chart.stability.T, "k--", label="static stability limit (2.34)")
    ax.plot(*chart.practical_stability.T, "k:",
            label=f"practical limit ({stability_margin:g} pu margin)")
    ax.plot(*chart.rated_point, "ko")
    ax.annotate(f"rated\n{rated_power_factor:g} pf", chart.rated_point, xytext=(8, -4),
                textcoords="offset points")
    ax.axvline(0.0, color="grey", lw=0.6)
    ax.set_xlim(-1.1, 1.1)
    ax.set_ylim(0.0, 1.25)
    ax.set_aspect("equal")
    ax.set_xlabel("Q [pu]  (under-excited < 0 < over-excited)")
    ax.set_ylabel("P [pu]")
    ax.set_title(f"Capability chart, Vt = {vt:g}, Xs = {xs:g}, Xe = {xe:g} pu (Fig. 2.2)")
    ax.legend(loc="lower left", fontsize=8)
    return fig


def static_stability(circles: dict, limit, vt, xs, xe, n_grid: int):
    """Fig. 2.4: the constant-δ circles (2.30)-(2.33) over the load-angle contours of the
    phasor solution (:func:`lfc.model.machine.operating_point`) and the stable region
    δ < 90° (2.34)."""
    degrees = sorted(circles)
    q_lo = min(c.q0 - c.radius for c in circles.values()) - 0.1
    q_hi = max(c.q0 + c.radius for c in circles.values()) + 0.1
    p_hi = min(3.0, max(c.p0 + c.radius for c in circles.values()) + 0.1)
    qg, pg = np.meshgrid(np.linspace(q_lo, q_hi, n_grid), np.linspace(0.01, p_hi, n_grid))
    delta_grid = np.vectorize(lambda p, q: machine.operating_point(p, q, vt, xs, xe).delta)(pg, qg)

    fig, ax = plt.subplots(figsize=(7.5, 5))
    cs = ax.contour(qg, pg, np.degrees(delta_grid), levels=degrees,
                    colors="grey", linewidths=3, alpha=0.4)
    ax.clabel(cs, fmt="%g°", fontsize=8)
    phi = np.linspace(0.0, 2.0 * np.pi, 721)
    for deg, c in circles.items():
        p_c, q_c = c.p0 + c.radius * np.cos(phi), c.q0 + c.radius * np.sin(phi)
        style = dict(color="k", lw=1.5) if deg == 90.0 else dict(lw=1)
        ax.plot(np.where(p_c >= 0, q_c, np.nan), np.where(p_c >= 0, p_c, np.nan),
                label=f"δ = {deg:g}° circle (2.30)", **style)
    q_fill = np.linspace(limit.q0 - limit.radius, limit.q0 + limit.radius, 400)
    ax.fill_between(q_fill, np.sqrt(np.clip(limit.radius**2 - (q_fill - limit.q0) ** 2, 0, None)),
                    color="tab:blue", alpha=0.08, label="δ < 90° (stable)")
    ax.set_xlim(q_lo, q_hi)
    ax.set_ylim(0.0, p_hi)
    ax.set_aspect("equal")
    ax.set_xlabel("Q [pu]")
    ax.set_ylabel("P [pu]")
    ax.set_title("Constant-δ circles and the static stability limit (Fig. 2.4)\n"
                 "grey: δ contours of the phasor solution")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    return fig


def case_responses(traces: dict, kind: str, cases, seeds: dict, title: str, reference=None):
    """Δf and ΔPm of ``kind`` in each case side by side (Figs. 4.9-4.10), with the
    ``reference`` controller's run dashed grey."""
    fig, axes = plt.subplots(2, len(cases), figsize=(10, 5.2), sharex=True)
    for j, label in enumerate(cases):
        tr = traces[label, kind]
        for r, (name, unit) in enumerate((("df", "Δf [Hz]"), ("dPm", "ΔPm [pu]"))):
            ax = axes[r, j]
            if reference is not None:
                ref = traces[label, reference]
                ax.plot(ref.t, ref.signal(name), color="0.6", ls="--", lw=0.8)
            for i in range(tr.n_areas):
                ax.plot(tr.t, tr.signal(name)[:, i], lw=1.0, label=f"area {i + 1}")
            ax.set_ylabel(unit)
            ax.grid(alpha=0.3)
        axes[0, j].set_title(f"({'abcdefgh'[j]}) case {label}, seed {seeds[label]}")
        axes[1, j].set_xlabel("t [s]")
    axes[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    return fig


def overshoot_bars(comparisons: dict, published: dict, signal: str, cases, controllers,
                   n_areas: int, title: str):
    """Our overshoot (bars, 95 % interval) beside the thesis's (diamonds) per area, for each
    case and controller (Figs. 4.11-4.12); ``controllers[0]`` is the baseline."""
    fig, ax = plt.subplots(figsize=(7.5, 3.4))
    k = 0
    areas = range(n_areas)
    for label in cases:
        for kind in controllers:
            ivs = [comparisons[label, f"{signal}_overshoot", a].baseline if kind == controllers[0]
                   else comparisons[label, f"{signal}_overshoot", a].candidate for a in areas]
            x = np.arange(n_areas) + (k - 1.5) * 0.2
            ax.bar(x, [v.mean for v in ivs], width=0.19, label=f"{kind}, case {label}",
                   yerr=[[v.mean - v.low for v in ivs], [v.high - v.mean for v in ivs]], capsize=2)
            ax.plot(x, [published[signal, "overshoot", str(a + 1), kind, label] for a in areas],
                    "kd", ms=4)
            k += 1
    ax.set_xticks(range(n_areas), [f"area {a + 1}" for a in areas])
    ax.set_ylabel("overshoot")
    ax.set_title(title)
    ax.legend(fontsize=7, ncol=2)
    ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    return fig


def filter_sensitivity(diffs: dict, taus, n_areas: int):
    """IMC − MPC overshoot of Δf and ΔPm (mean and 95 % interval) against the IMC filter
    time constant, static and adaptive, per area."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.4), sharey=False)
    for ax, metric in zip(axes, ("df_overshoot", "dPm_overshoot")):
        for j, kind in enumerate(("IMC static", "IMC adaptive")):
            for a in range(n_areas):
                d = [diffs[tau, kind, metric, a] for tau in taus]
                x = np.array(taus) + (a - 1) * 0.02 + j * 0.005
                ax.errorbar(x, [v.mean for v in d],
                            yerr=[[v.mean - v.low for v in d], [v.high - v.mean for v in d]],
                            marker="o" if j else "s", ms=3, lw=0.8, capsize=2,
                            color=f"C{a}", ls="-" if j else ":", label=f"{kind}, area {a + 1}")
        ax.axhline(0, color="k", lw=0.6)
        ax.set_xlabel("filter time constant λ [s]")
        ax.set_title(f"{metric}: IMC − MPC (case I)")
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=6)
    fig.tight_layout()
    return fig


def internal_model_diagonals(t, diag_a, diag_b, nominal):
    """diag(A) and diag(B) of the identified internal model over time, with the nominal
    model's dashed."""
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.2))
    for ax, diag, mat, name in ((axes[0], diag_a, nominal.A, "A"), (axes[1], diag_b, nominal.B, "B")):
        for i in range(diag.shape[1]):
            ax.step(t, diag[:, i], where="post", color=f"C{i}", label=f"{name}[{i + 1},{i + 1}]")
            ax.axhline(mat[i, i], color=f"C{i}", ls="--", lw=0.7)
        ax.set_xlabel("t [s]")
        ax.set_title(f"diag({name}) of the internal model")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def controller_comparison(traces: dict):
    """Δf and ΔPm of several controllers' runs ({label: Trace}), one column per area."""
    first = next(iter(traces.values()))
    n = first.n_areas
    fig, axes = plt.subplots(2, n, figsize=(10, 4.5), sharex=True)
    for i in range(n):
        for lab, tr in traces.items():
            axes[0, i].plot(tr.t, tr.df[:, i], lw=1, label=lab)
            axes[1, i].plot(tr.t, tr.dPm[:, i], lw=1, label=lab)
        axes[0, i].set_title(f"area {i + 1}")
        axes[1, i].set_xlabel("t [s]")
    axes[0, 0].set_ylabel(r"$\Delta f$ [Hz]")
    axes[1, 0].set_ylabel(r"$\Delta P_m$ [pu]")
    axes[0, 0].legend(fontsize=7)
    fig.tight_layout()
    return fig


def sequence_responses(trace, title: str, band: float, period: float, n_periods: int = 5):
    """:func:`area_responses` of a Table 3.6 sequence run with ΔPL ± ``band`` shaded and the
    period boundaries dotted (Figs. 3.14-3.15)."""
    fig = area_responses(trace, title, band=band)
    for ax in fig.axes:
        for k in range(1, n_periods):
            ax.axvline(k * period, color="0.6", lw=0.6, ls=":")
    return fig
