"""The figures the chapter notebooks share: per-area responses of a run."""

from __future__ import annotations

import matplotlib.pyplot as plt

__all__ = ["area_responses", "response_figure", "DEFAULT_SIGNALS", "WITH_CONTROL"]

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
