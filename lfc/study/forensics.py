"""Chapter-3 forensics: which documented reading of Tables 3.2-3.5 is closest to the print.

Tables 3.2-3.5 (PI and Laguerre MPC after a 0.6 pu step, Sec. 3.5a-b) leave open the signal
measured and its units, how the step is applied over the areas, the 2π of the tie lines
(3.10), the meaning of the inertia column of Table 3.1, the PI's proportional gain, the MPC
tuning, the settling band and the numerator of Cp. The forensics file
(``data/experiments/ch3_forensics.toml``) lists each as an axis with one line of principle
per value; :func:`search` runs every combination (or, in fast mode, each value alone) and
ranks them per table by the mean symmetric relative error over the table's cells
(:func:`cell_error`). The columns are computed with the definitions of the primary
reproduction (:mod:`lfc.study.ch3`: F_B, F_C the first and next same-sign peaks, POR =
1 + F_B/F_A, DR = F_C/F_B (3.32), Tr/Tp/Ts, σ and Cp).

This is forensics, kept apart from the reproduction: it never replaces the principled
choices of ``ch3.toml``; it only says how far the nearest documented reading is from the
printed numbers.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from .._validation import ParameterFileError, read_toml, validate_file
from ..model import PowerSystem, load_system
from ..sim import disturbance as ld
from ..sim.plant import SimulationDiverged
from ..sim.simulate import simulate
from . import ch3
from .artefacts import read_csv
from .experiments import build_controller, load_experiment, plant_options

__all__ = ["ForensicsFileError", "load_forensics", "TABLES", "cell_error", "table_columns",
           "search", "TableSearch", "forensics_tables"]

#: The searched tables: published file, controller of ``ch3.toml``, compared columns, and
#: the axes that matter for it (besides the common ones).
TABLES = {
    "3.2": ("table_3_2.csv", "pi", ("F_B", "F_C", "Tr", "Tp", "Ts"),
            ("proportional_gain", "settling_band")),
    "3.3": ("table_3_3.csv", "pi", ("POR", "DR", "sigma", "Cp"),
            ("proportional_gain", "capability")),
    "3.4": ("table_3_4.csv", "laguerre", ("F_B", "F_C", "Tr", "Tp", "Ts"),
            ("mpc_tuning", "settling_band")),
    "3.5": ("table_3_5.csv", "laguerre", ("POR", "DR", "sigma", "Cp"),
            ("mpc_tuning", "capability")),
}
_COMMON = ("signal", "step_split", "tie_scale", "inertia")


class ForensicsFileError(ParameterFileError):
    """A forensics file is malformed; the message names the file and the field."""


def _schema():
    from pydantic import BaseModel, ConfigDict, Field

    class _Strict(BaseModel):
        model_config = ConfigDict(extra="forbid")

    class Signal(_Strict):
        principle: str = Field(min_length=1)
        fluctuation: Literal["df", "dPm_deviation", "ace"]
        scale: float = Field(gt=0)
        timing: Literal["dPm_step", "df_regulation"]

    class Split(_Strict):
        principle: str = Field(min_length=1)
        fractions: list[float] = Field(min_length=1)

    class Tie(_Strict):
        principle: str = Field(min_length=1)
        tie_line_scale: float = Field(gt=0)

    class Inertia(_Strict):
        principle: str = Field(min_length=1)
        inertia_factor: float = Field(gt=0)

    class Gain(_Strict):
        principle: str = Field(min_length=1)
        proportional_gain: float

    class Tuning(_Strict):
        principle: str = Field(min_length=1)
        rate_weight: float = Field(gt=0)
        sample_time: float = Field(gt=0)

    class Band(_Strict):
        principle: str = Field(min_length=1)
        band: float = Field(gt=0, lt=1)

    class Capability(_Strict):
        principle: str = Field(min_length=1)
        numerator: float = Field(ge=0)

    def axis(value):
        class Axis(_Strict):
            description: str
            values: dict[str, value] = Field(min_length=1)
        return Axis

    class Axes(_Strict):
        signal: axis(Signal)
        step_split: axis(Split)
        tie_scale: axis(Tie)
        inertia: axis(Inertia)
        proportional_gain: axis(Gain)
        mpc_tuning: axis(Tuning)
        settling_band: axis(Band)
        capability: axis(Capability)

    class Search(_Strict):
        experiment_file: str
        system_file: str
        step_pu: float = Field(gt=0)
        t_end: float = Field(gt=0)
        spec_limit: float = Field(gt=0)
        match_tolerance: float = Field(gt=0)

    class Fast(_Strict):
        t_end: float = Field(gt=0)

    class Forensics(_Strict):
        search: Search
        fast: Fast
        axes: Axes

    return Forensics


def load_forensics(path) -> dict:
    """Read and validate a forensics file; the experiment and system it names are loaded.

    Returns
    -------
    dict
        The file as plain dicts plus ``"path"``, ``"experiment"``
        (:func:`lfc.study.experiments.load_experiment`) and ``"system"``.

    Raises
    ------
    ForensicsFileError
        One line naming the file and the field.
    """
    data, src = read_toml(path, ForensicsFileError)
    spec = validate_file(_schema(), data, src, ForensicsFileError).model_dump()
    base = Path(path).resolve().parent
    experiment = load_experiment(base / spec["search"]["experiment_file"])
    system = load_system(base / spec["search"]["system_file"])
    for name in ("pi", "laguerre"):
        if name not in experiment["controllers"]:
            raise ForensicsFileError(f"{src}: search.experiment_file: needs a [controllers.{name}]")
    for name, value in spec["axes"]["step_split"]["values"].items():
        if len(value["fractions"]) != system.n_areas:
            raise ForensicsFileError(f"{src}: axes.step_split.values.{name}.fractions: needs "
                                     f"{system.n_areas} values, got {len(value['fractions'])}")
    spec.update(path=src, experiment=experiment, system=system)
    return spec


def cell_error(reproduced: float, published: float) -> float:
    """Symmetric relative error |r − p| / ((|r| + |p|)/2) of one cell, in [0, 2].

    0 when both are 0; 2 (the largest) when the reproduced value is not finite, so an
    undefined cell counts as the worst mismatch rather than disappearing. Scale-free, and
    defined for the printed zeros (Table 3.2's Ts).
    """
    r, p = float(reproduced), float(published)
    if not math.isfinite(r):
        return 2.0
    if r == p:
        return 0.0
    return abs(r - p) / ((abs(r) + abs(p)) / 2)


def table_columns(trace, signal: dict, band: float, numerator: float, spec_limit: float,
                  nominal_frequency: float) -> dict:
    """The columns of Tables 3.2-3.5 of one run under one reading.

    Parameters
    ----------
    trace : lfc.sim.Trace
        The step run.
    signal : dict
        An ``[axes.signal.values.*]`` entry: ``fluctuation`` (``"df"``, ``"dPm_deviation"``
        = ΔPm − ΔPL, or ``"ace"``), ``scale`` (units factor) and ``timing``
        (``"dPm_step"``: :func:`lfc.study.ch3.step_timing` of ΔPm to ΔPL;
        ``"df_regulation"``: :func:`lfc.study.ch3.regulation_timing` of Δf).
    band : float
        Settling band (fraction).
    numerator : float
        Cp numerator; 0 means the definition (USL − LSL)/(6σ).
    spec_limit : float
        USL = −LSL.
    nominal_frequency : float
        F_A [Hz] (POR = 1 + F_B/F_A, as printed).

    Returns
    -------
    dict str -> ndarray (n_areas,)
        ``F_B, F_C, Tr, Tp, Ts, POR, DR, sigma, Cp``; a timing that is undefined for this
        reading (e.g. the rise of an area without load change) is NaN, which
        :func:`cell_error` scores as the worst mismatch.
    """
    kind = signal["fluctuation"]
    y = {"df": trace.df, "dPm_deviation": trace.dPm - trace.dPL, "ace": trace.ace}[kind]
    y = signal["scale"] * np.asarray(y)
    props = ch3.peak_properties(trace.t, y, setpoint=nominal_frequency)
    n = y.shape[1]
    try:
        if signal["timing"] == "dPm_step":
            timing = ch3.step_timing(trace.t, trace.dPm, final=trace.dPL[-1], band=band)
        else:
            timing = ch3.regulation_timing(trace.t, trace.df, band=band)
    except (ValueError, IndexError, ZeroDivisionError):
        timing = {k: np.full(n, np.nan) for k in ("Tr", "Tp", "Ts")}
    cap = ch3.capability(y, spec_limit, -spec_limit, numerator if numerator > 0 else 2.0)
    cp = cap["Cp_thesis"] if numerator > 0 else cap["Cp"]
    return {"F_B": props["F_B"], "F_C": props["F_C"], "POR": props["POR"], "DR": props["DR"],
            "sigma": cap["sigma"], "Cp": cp,
            **{k: np.asarray(v, dtype=float) for k, v in timing.items()}}


@dataclass
class TableSearch:
    """The search of one table.

    Attributes
    ----------
    table : str
        "3.2" ... "3.5".
    columns : tuple of str
    published : dict column -> ndarray (n_areas,)
    ranking : list of (residual, choices, values)
        Every reading searched, best first; ``choices`` maps axis -> value name and
        ``values`` column -> ndarray (n_areas,).
    primary : (residual, choices, values)
        The reading of the primary reproduction (the first value of every axis).
    """

    table: str
    columns: tuple
    published: dict
    ranking: list
    primary: tuple

    @property
    def best(self) -> tuple:
        return self.ranking[0]


def _residual(values, published, columns) -> float:
    errors = [cell_error(values[c][i], published[c][i]) for c in columns
              for i in range(len(published[c]))]
    return float(np.mean(errors))


def _published(published_dir, name, columns) -> dict:
    header, rows = read_csv(Path(published_dir) / name)
    return {c: np.array([float(r[header.index(c)]) for r in rows]) for c in columns}


def _system(base, tie, inertia):
    inertia_2h = list(base.parameter("inertia_2h") * inertia["inertia_factor"])
    changed = base.with_areas(inertia_2h=inertia_2h)
    return PowerSystem(changed.areas, changed.tie_coefficients,
                       tie_line_scale=tie["tie_line_scale"], ace_bias=changed.ace_bias,
                       nominal_frequency=changed.nominal_frequency, name=changed.name,
                       source=changed.source)


def _controller_spec(experiment, kind, choice):
    spec = dict(experiment["controllers"][kind])
    if kind == "pi":
        spec["proportional_gain"] = choice["proportional_gain"]
        return spec
    window = spec["prediction_horizon"] * spec["sample_time"]       # keep the 6.1-s window
    spec["rate_weight"] = choice["rate_weight"]
    spec["sample_time"] = choice["sample_time"]
    spec["prediction_horizon"] = int(math.ceil(window / choice["sample_time"] - 1e-9))
    return spec


def _readings(axes: dict, names, fast: bool) -> list[dict]:
    """Every combination of the named axes' values, or (fast) the primary and each value
    alone; a reading maps axis -> value name, the first value of each axis being primary."""
    primary = {a: next(iter(axes[a]["values"])) for a in names}
    if not fast:
        return [dict(zip(names, combo))
                for combo in itertools.product(*(list(axes[a]["values"]) for a in names))]
    out = [primary]
    for a in names:
        for v in list(axes[a]["values"])[1:]:
            out.append({**primary, a: v})
    return out


def search(forensics: dict, published_dir, *, fast: bool = False,
           tables=tuple(TABLES)) -> dict[str, TableSearch]:
    """Search the documented readings of Tables 3.2-3.5 for the one closest to the print.

    Parameters
    ----------
    forensics : dict
        :func:`load_forensics`.
    published_dir : path-like
        ``data/published`` (the transcribed tables).
    fast : bool
        Short runs (``[fast] t_end``) and each axis value alone instead of every combination.
    tables : sequence of str
        Which of "3.2" ... "3.5".

    Returns
    -------
    dict table -> TableSearch
    """
    unknown = [t for t in tables if t not in TABLES]
    if unknown:
        raise ValueError(f"The 'tables' parameter of search must name tables of {sorted(TABLES)}."
                         f" Got {unknown} instead.")
    axes, cfg = forensics["axes"], forensics["search"]
    t_end = forensics["fast"]["t_end"] if fast else cfg["t_end"]
    base, experiment = forensics["system"], forensics["experiment"]
    options = plant_options(experiment)
    runs: dict = {}

    def trace_of(kind, reading):
        ctrl_axis = "proportional_gain" if kind == "pi" else "mpc_tuning"
        key = (kind, reading["step_split"], reading["tie_scale"], reading["inertia"],
               reading[ctrl_axis])
        if key not in runs:
            system = _system(base, axes["tie_scale"]["values"][reading["tie_scale"]],
                             axes["inertia"]["values"][reading["inertia"]])
            fractions = axes["step_split"]["values"][reading["step_split"]]["fractions"]
            load = ld.step([cfg["step_pu"] * f for f in fractions])
            spec = _controller_spec(experiment, kind, axes[ctrl_axis]["values"][reading[ctrl_axis]])
            try:
                runs[key] = simulate(system, build_controller(system, spec), load, t_end,
                                     **options)
            except SimulationDiverged:      # an unstable reading reproduces nothing
                runs[key] = None
        return runs[key]

    out = {}
    for table in tables:
        name, kind, columns, extra = TABLES[table]
        published = _published(published_dir, name, columns)
        names = _COMMON + extra
        ranking = []
        for reading in _readings(axes, names, fast):
            trace = trace_of(kind, reading)
            if trace is None:
                values = {c: np.full(base.n_areas, np.nan) for c in columns}
                ranking.append((_residual(values, published, columns), reading, values))
                continue
            # a table without the axis uses its primary (first) value
            band = reading.get("settling_band", next(iter(axes["settling_band"]["values"])))
            cap = reading.get("capability", next(iter(axes["capability"]["values"])))
            values = table_columns(trace, axes["signal"]["values"][reading["signal"]],
                                   axes["settling_band"]["values"][band]["band"],
                                   axes["capability"]["values"][cap]["numerator"],
                                   cfg["spec_limit"], base.nominal_frequency)
            ranking.append((_residual(values, published, columns), reading, values))
        primary = ranking[0]
        ranking.sort(key=lambda r: r[0])      # stable: ties keep the file's order
        out[table] = TableSearch(table, columns, published, ranking, primary)
    return out


def _describe(reading: dict, axes: dict, primary: dict) -> str:
    changed = [f"{a}={v}" for a, v in reading.items() if v != primary[a]]
    return "; ".join(changed) or "primary"


def forensics_tables(results: dict[str, TableSearch], forensics: dict, top: int = 5) -> dict:
    """The forensics notebook's tables, ready for :func:`lfc.study.artefacts.write_csv`.

    Returns
    -------
    dict
        file name -> ``(header, rows, comments)``: ``forensics_summary.csv`` (per table: the
        primary and the best residual, cells matching within the tolerance, the best reading
        and the conclusion), ``forensics_cells.csv`` (every cell: published, primary, best,
        errors), ``forensics_ranking.csv`` (the ``top`` readings per table) and
        ``forensics_axes.csv`` (every axis value with its principle).
    """
    axes, tol = forensics["axes"], forensics["search"]["match_tolerance"]
    summary, cells, ranking = [], [], []
    for table, res in results.items():
        primary_reading = res.primary[1]
        match = lambda values: sum(cell_error(values[c][i], res.published[c][i]) <= tol
                                   for c in res.columns for i in range(len(res.published[c])))
        n = sum(len(res.published[c]) for c in res.columns)
        best_res, best_reading, best_values = res.best
        k_best, k_primary = match(best_values), match(res.primary[2])
        if k_best == n:
            conclusion = f"the best reading reproduces every cell within {tol:.0%}"
        elif k_best == 0:
            conclusion = f"no documented reading reproduces any cell within {tol:.0%}"
        else:
            conclusion = (f"no documented reading reproduces the table: the best matches "
                          f"{k_best}/{n} cells within {tol:.0%}")
        summary.append([f"Table {table}", n, len(res.ranking), res.primary[0], k_primary,
                        best_res, k_best, _describe(best_reading, axes, primary_reading),
                        conclusion])
        for c in res.columns:
            for i in range(len(res.published[c])):
                p = float(res.published[c][i])
                cells.append([f"Table {table}", c, i + 1, p, _finite(res.primary[2][c][i]),
                              _finite(best_values[c][i]),
                              cell_error(res.primary[2][c][i], p), cell_error(best_values[c][i], p)])
        for rank, (resid, reading, _) in enumerate(res.ranking[:top], start=1):
            ranking.append([f"Table {table}", rank, resid, _describe(reading, axes, primary_reading)])
    axis_rows = [[a, v, e["principle"], "primary" if j == 0 else ""]
                 for a, axis in axes.items() for j, (v, e) in enumerate(axis["values"].items())]
    note = [f"residual: mean symmetric relative error |r - p| / ((|r| + |p|)/2) over the "
            f"table's cells (0 = exact, 2 = worst); match: cell error <= {tol:g}"]
    return {
        "forensics_summary.csv": (["table", "cells", "readings", "primary residual",
                                   "primary matches", "best residual", "best matches",
                                   "best reading", "conclusion"], summary, note),
        "forensics_cells.csv": (["table", "column", "area", "published", "primary", "best",
                                 "primary error", "best error"], cells, note),
        "forensics_ranking.csv": (["table", "rank", "residual", "reading"], ranking, note),
        "forensics_axes.csv": (["axis", "value", "principle", "primary"], axis_rows,
                               [f"from {Path(forensics['path']).name}"]),
    }


def _finite(x):
    x = float(x)
    return x if math.isfinite(x) else "undefined"
