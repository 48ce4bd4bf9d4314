"""Simulation traces: the signals of one closed-loop run plus what produced them.

A :class:`Trace` is what :func:`lfc.simulate` returns. It carries the time vector, the
per-area signals as ``(n_steps, n_areas)`` arrays, optional extra series recorded by the
controller (for example the parameters of an adaptive internal model) and metadata: the
system, the disturbance, the controller description, the seeds and the wall time.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validation import require
from .signals import SIGNALS

__all__ = ["Trace", "Series", "SIGNALS"]

@dataclass
class Series:
    """An extra time series on its own time base (e.g. one sample per re-identification).

    Attributes
    ----------
    t : ndarray (n_samples,)
        Sample times [s].
    values : ndarray (n_samples, n_channels)
        Values, one column per channel.
    labels : list of str
        One label per channel.
    unit : str
        Unit of the values.
    """

    t: np.ndarray
    values: np.ndarray
    labels: list[str]
    unit: str = ""

    def __post_init__(self):
        self.t = np.asarray(self.t, dtype=float).reshape(-1)
        self.values = np.asarray(self.values, dtype=float).reshape(len(self.t), -1)
        require(len(self.labels) == self.values.shape[1], "labels", "Series",
                f"one label per channel ({self.values.shape[1]} channels)", self.labels)


@dataclass(repr=False)
class Trace:
    """Signals of one simulation run: the states and outputs of (3.12)-(3.13) over time.

    Attributes
    ----------
    t : ndarray (n_steps,)
        Time [s], uniformly spaced by the plant step ``metadata['dt']``.
    df, dPg, dPm, dPtie, ace, u, dPL : ndarray (n_steps, n_areas)
        Per-area signals, see :data:`SIGNALS`. ``u`` is the ΔPc actually applied
        (after amplitude limits).
    extras : dict of str to Series
        Extra series recorded by the controller, e.g. ``"model/A"``.
    metadata : dict
        ``system``, ``disturbance``, ``controller``, ``seeds``, ``dt``, ``wall_time`` [s],
        ``controller_compute_time`` [s], ``plant`` and any case-specific entries.
    """

    t: np.ndarray
    df: np.ndarray
    dPg: np.ndarray
    dPm: np.ndarray
    dPtie: np.ndarray
    ace: np.ndarray
    u: np.ndarray
    dPL: np.ndarray
    extras: dict[str, Series] = field(default_factory=dict)
    metadata: dict[str, Any] = field(default_factory=dict)

    @property
    def n_areas(self) -> int:
        """Number of areas."""
        return self.df.shape[1]

    def __repr__(self) -> str:
        """A one-line summary: areas, steps, time span, controller, extras; no arrays."""
        t = np.asarray(self.t)
        span = f"t = {t[0]:g}..{t[-1]:g} s" if t.size else "empty"
        controller = self.metadata.get("controller", "?")
        text = (f"Trace({self.n_areas} areas, {t.size} steps, {span}, "
                f"controller={str(controller)!r}")
        if self.extras:
            text += f", extras={sorted(self.extras)}"
        text = " ".join((text + ")").split())
        return text if len(text) <= 200 else text[:196] + "...)"

    def signal(self, name: str) -> np.ndarray:
        """The per-area signal ``name`` (one of :data:`SIGNALS`), shape (n_steps, n_areas)."""
        if name not in SIGNALS:
            raise KeyError(f"unknown signal {name!r}; expected one of {sorted(SIGNALS)}")
        return getattr(self, name)

    def window(self, t_start: float, t_stop: float) -> "Trace":
        """The part of the trace with ``t_start <= t < t_stop`` (extras clipped likewise)."""
        keep = (self.t >= t_start) & (self.t < t_stop)
        extras = {
            k: Series(s.t[(s.t >= t_start) & (s.t < t_stop)],
                      s.values[(s.t >= t_start) & (s.t < t_stop)], s.labels, s.unit)
            for k, s in self.extras.items()
        }
        return Trace(self.t[keep], **{n: getattr(self, n)[keep] for n in SIGNALS},
                     extras=extras, metadata=dict(self.metadata))

    def to_rerun(self, path, *, application_id: str = "lfc") -> None:
        """Write the trace to a rerun ``.rrd`` recording with a default blueprint.

        One time-series view per signal group, with the areas as separate series; the
        extras get one view each. The file is written atomically (temporary file, then
        rename). Open it with ``rerun path.rrd``.
        """
        from .rerun import write_rrd

        write_rrd(self, path, application_id=application_id)
