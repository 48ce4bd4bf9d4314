"""Interpretation sweep of the chapter-4 claims on Dask, with a Parquet cache.

The sweep file (``data/experiments/ch4_sweep.toml``) lists the open choices of Sec. 4.5 as
*axes*; each axis value maps to the constructor keyword arguments it changes
(:func:`lfc.study.build.build_imc`, the identifiers, the load noise), with one line of
principle, or is marked ``requires = "..."`` when it needs an option the code does not have
yet. :func:`plan` turns it into *interpretations* (the primary choices, then one axis varied
at a time, or the full factorial) and into *runs*: one simulation of one case, controller
and seed, plus the MPC baselines and the oracle controllers (:mod:`lfc.study.oracle`).

:func:`run_sweep` executes the runs on Dask: a ``LocalCluster`` with one single-threaded
worker process per core by default; the scheduler address in the ``scheduler`` argument or
in the environment variable ``LFC_DASK_SCHEDULER`` sends them to an existing cluster
instead (``"synchronous"`` runs them in this process). A progress bar counts the runs as
they complete. Every run's metrics are cached in one tidy Parquet table
(``<cache_dir>/ch4_sweep.parquet``: key, case, role, seed, metric, area, value), keyed by a
SHA-256 of the run's full configuration and of the contents of ``lfc/`` and ``data/``; the
table is rewritten atomically every few seconds and when the sweep stops, so a killed sweep
resumes from the cache and only missing runs are computed. A worker process that dies loses
only its runs, which the scheduler reassigns (up to ``distributed.scheduler.allowed-failures``
times). Every run is seeded, so the table does not depend on the number of workers.

:func:`claim_verdicts` then gives every claim the paired 95 % verdict
(:func:`lfc.analysis.stats.verdict`) under each interpretation, :func:`oracle_cells` the
oracle bound of every published cell, and :func:`claims_overview` the final verdict per
claim: "refuted by the oracle bound", "confirmed under interpretation X" or "not confirmed
under any of N interpretations".
"""

from __future__ import annotations

import hashlib
import itertools
import copy
import json
import logging
import os
import signal
import sys
import time
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path
from typing import Callable, Literal

import numpy as np

from .._validation import ParameterFileError, read_toml, validate_file
from ..analysis.stats import paired_difference, verdict
from ..model import load_system
from ..sim.plant import SimulationDiverged
from .artefacts import read_csv
from .build import build_controller, build_imc
from .config import SWEEP_MODES, StudyFile, load_study
from .runs import response_metrics, run_case
from .oracle import cell_bound, claim_bound, oracle_imc, oracle_mpc

__all__ = ["MODES", "CACHE_ENV", "cache_directory", "SweepFileError", "load_sweep", "Interpretation", "Plan", "plan", "run_one",
           "run_key", "source_hash", "run_sweep", "SweepResult", "published_cells",
           "claim_verdicts", "oracle_cells", "claims_overview", "adaptation_counts",
           "verdict_tables", "oracle_bounds_figure", "claims_figure", "SCHEDULER_ENV", "main"]

#: Environment variable holding the address of an existing Dask scheduler.
SCHEDULER_ENV = "LFC_DASK_SCHEDULER"
#: Environment variable naming the sweep cache; the Makefile sets it to ``build/sweep`` for
#: ``make paper`` and ``make sweep`` so that both share one cache.
CACHE_ENV = "LFC_SWEEP_CACHE"
#: Sweep modes of :func:`plan` (declared with the notebook parameters).
MODES = SWEEP_MODES
#: Prefix of the cached count of the frozen updates of one reason (its kind, e.g. "data too
#: poor to identify from", :meth:`lfc.control.IMC.adaptation_counts`).
FREEZE_REASON = "frozen: "
#: File name of the cache table inside the cache directory.
CACHE_FILE = "ch4_sweep.parquet"
_METRIC_COLUMNS = ("df_overshoot", "df_decay_ratio", "df_std", "dPm_overshoot",
                   "dPm_decay_ratio", "dPm_std", "iae", "ise", "itae")


class SweepFileError(ParameterFileError):
    """A sweep file is malformed; the message names the file and the field."""


# -- the sweep file ----------------------------------------------------------------------

def _schema():
    from pydantic import BaseModel, ConfigDict, Field, model_validator

    class _Strict(BaseModel):
        model_config = ConfigDict(extra="forbid")

    class Value(_Strict):
        principle: str = Field(min_length=1)
        scenario: Literal["static", "adaptive"] | None = None
        identifier: str | None = None
        imc: dict = {}
        identifier_options: dict[str, dict] = {}
        simulation: dict = {}
        seeds: int | None = Field(default=None, ge=2)
        requires: str | None = None

    class Axis(_Strict):
        description: str
        primary: str | dict[str, str]
        values: dict[str, Value]
        vary_alone: bool = True

        @model_validator(mode="after")
        def _primary_exists(self):
            names = self.primary.values() if isinstance(self.primary, dict) else [self.primary]
            for name in names:
                if name not in self.values:
                    raise ValueError(f"primary value {name!r} is not one of {sorted(self.values)}")
                if self.values[name].requires:
                    raise ValueError(f"primary value {name!r} cannot require a missing option")
            return self

    class Part(_Strict):
        cases: list[str] = Field(min_length=1)
        metrics: list[Literal[_METRIC_COLUMNS]] = Field(min_length=1)  # type: ignore[valid-type]
        areas: list[int] = Field(min_length=1)
        sign: Literal[-1, 1]

    class Claim(_Strict):
        text: str
        source: str
        group: str
        parts: list[Part] = Field(min_length=1)
        at_least: int | None = Field(default=None, ge=1)

    class Group(_Strict):
        description: str
        controller: str
        cases: dict[str, str] = Field(min_length=1)
        tables: dict[Literal["df", "dPm", "index"], str]
        published_controllers: list[str] = Field(min_length=2, max_length=2)
        errata: list[list[str]] = []

    class Settings(_Strict):
        study_file: str
        system_file: str
        seeds: int = Field(ge=2)
        seeds_per_interpretation: int = Field(ge=2)
        hinge_axes: list[str] = []
        combinations: list[dict[str, str]] = []

    class Fast(_Strict):
        seeds: int = Field(ge=2)
        t_end: float = Field(gt=0)
        axes: list[str] = []
        groups: list[str] = []

    class Oracle(_Strict):
        filter_time_constants: list[float] = Field(min_length=1)
        published_rounding: float = Field(ge=0)

    class Sweep(_Strict):
        sweep: Settings
        fast: Fast
        oracle: Oracle
        groups: dict[str, Group] = Field(min_length=1)
        axes: dict[str, Axis] = Field(min_length=1)
        claims: dict[str, Claim] = Field(min_length=1)

        @model_validator(mode="after")
        def _references(self):
            for name in (*self.sweep.hinge_axes, *self.fast.axes):
                if name not in self.axes:
                    raise ValueError(f"axis {name!r} is not one of {sorted(self.axes)}")
            for name in self.fast.groups:
                if name not in self.groups:
                    raise ValueError(f"fast.groups: {name!r} is not one of {sorted(self.groups)}")
            for j, combo in enumerate(self.sweep.combinations):
                if len(combo) < 2:
                    raise ValueError(f"sweep.combinations[{j}] must combine at least 2 axes")
                for name, value in combo.items():
                    if name not in self.axes:
                        raise ValueError(f"sweep.combinations[{j}]: axis {name!r} is not one "
                                         f"of {sorted(self.axes)}")
                    if value not in self.axes[name].values:
                        raise ValueError(f"sweep.combinations[{j}]: {value!r} is not a value "
                                         f"of axis {name!r}")
            for axis_name, axis in self.axes.items():
                if isinstance(axis.primary, dict) and set(axis.primary) != set(self.groups):
                    raise ValueError(f"axes.{axis_name}.primary must name a value for every "
                                     f"group {sorted(self.groups)}")
            for claim_name, claim in self.claims.items():
                if claim.group not in self.groups:
                    raise ValueError(f"claims.{claim_name}.group: {claim.group!r} is not one "
                                     f"of {sorted(self.groups)}")
                for part in claim.parts:
                    for case in part.cases:
                        if case not in self.groups[claim.group].cases:
                            raise ValueError(f"claims.{claim_name}: case {case!r} is not a "
                                             f"case of group {claim.group!r}")
                n = sum(len(p.cases) * len(p.metrics) * len(p.areas) for p in claim.parts)
                if claim.at_least is not None and claim.at_least > n:
                    raise ValueError(f"claims.{claim_name}.at_least: {claim.at_least} > its "
                                     f"{n} cells")
            return self

    return Sweep


def load_sweep(path) -> dict:
    """Read and validate a sweep file; the study and system it names are loaded too.

    Returns
    -------
    dict
        The validated file as plain dicts, plus ``"path"``, ``"study"`` (the
        :class:`lfc.study.config.StudyFile` it names), ``"study_file"`` and
        ``"system_file"`` (absolute paths).

    Raises
    ------
    SweepFileError
        One line naming the file and the field: unknown key, missing field, wrong type, a
        primary value that does not exist, a claim on an unknown group or case, an
        identifier or controller the study does not define, an ``imc``,
        ``identifier_options`` or ``simulation`` override that the study file's own schema
        (:mod:`lfc.study.config`) refuses.
    """
    data, src = read_toml(path, SweepFileError)
    spec = validate_file(_schema(), data, src, SweepFileError).model_dump()
    base = Path(path).resolve().parent
    study_file = (base / spec["sweep"]["study_file"]).resolve()
    system_file = (base / spec["sweep"]["system_file"]).resolve()
    if not system_file.is_file():
        raise SweepFileError(f"{src}: sweep.system_file: file not found, got {str(system_file)!r}")
    study = load_study(study_file, n_areas=load_system(system_file).n_areas)
    for gname, group in spec["groups"].items():
        if group["controller"] not in study.controllers:
            raise SweepFileError(f"{src}: groups.{gname}.controller: not a controller of "
                                 f"{study_file.name}, got {group['controller']!r}")
        for label, case in group["cases"].items():
            if case not in study.cases:
                raise SweepFileError(f"{src}: groups.{gname}.cases.{label}: not a case of "
                                     f"{study_file.name}, got {case!r}")
    for aname, axis in spec["axes"].items():
        for vname, value in axis["values"].items():
            where = f"{src}: axes.{aname}.values.{vname}"
            if value["identifier"] is not None and value["identifier"] not in study.identifiers:
                raise SweepFileError(f"{where}.identifier: not an identifier of "
                                     f"{study_file.name}, got {value['identifier']!r}")
            _overridden(study.imc, value["imc"], f"{where}.imc")
            unknown = set(value["simulation"]) - {"noise_distribution"}
            if unknown:
                raise SweepFileError(f"{where}.simulation: unknown key(s) {sorted(unknown)}; "
                                     "an axis may only change noise_distribution")
            _overridden(study.simulation, value["simulation"], f"{where}.simulation")
            kinds = {ident.kind for ident in study.identifiers.values()}
            for kind, options in value["identifier_options"].items():
                if kind not in kinds:
                    raise SweepFileError(f"{where}.identifier_options.{kind}: no identifier of "
                                         f"{study_file.name} has this kind; it has "
                                         f"{sorted(kinds)}")
                for iname, ident in study.identifiers.items():
                    if ident.kind == kind:
                        _overridden(ident, options, f"{where}.identifier_options.{kind} "
                                                    f"(on identifiers.{iname})")
    # the structure axis must name an identifier for each group's primary
    for gname in spec["groups"]:
        if _primary_settings(spec, gname)["identifier"] is None:
            raise SweepFileError(f"{src}: axes: no primary value names an identifier for "
                                 f"group {gname!r}")
    spec.update(path=src, study=study, study_file=str(study_file), system_file=str(system_file))
    return spec


def _overridden(table, overrides: dict, where: str):
    """``table`` (a table of a study file) with ``overrides`` applied, validated by the same
    schema as the study file (:mod:`lfc.study.config`); a refused value raises one line
    naming ``where`` and the field."""
    if not overrides:
        return table
    return validate_file(type(table), {**table.model_dump(exclude_unset=True), **overrides},
                         where, SweepFileError)


# -- interpretations and runs -------------------------------------------------------------

def _primary_value(spec, axis_name, group):
    primary = spec["axes"][axis_name]["primary"]
    return primary[group] if isinstance(primary, dict) else primary


def _merge(settings: dict, value: dict) -> dict:
    out = {k: (dict(v) if isinstance(v, dict) else v) for k, v in settings.items()}
    for key in ("scenario", "identifier"):
        if value.get(key) is not None:
            out[key] = value[key]
    out["imc"].update(value.get("imc", {}))
    out["simulation"].update(value.get("simulation", {}))
    for kind, options in value.get("identifier_options", {}).items():
        out["identifier_options"][kind] = {**out["identifier_options"].get(kind, {}), **options}
    return out


def _empty_settings() -> dict:
    return {"scenario": "adaptive", "identifier": None, "imc": {}, "identifier_options": {},
            "simulation": {}}


def _primary_settings(spec, group) -> dict:
    settings = _empty_settings()
    for axis_name, axis in spec["axes"].items():
        settings = _merge(settings, axis["values"][_primary_value(spec, axis_name, group)])
    return settings


@dataclass(frozen=True)
class Interpretation:
    """One reading of the open choices for one claim group.

    Attributes
    ----------
    group : str
        The claim group (``[groups.NAME]``).
    name : str
        ``"primary"``, ``"axis=value"`` or, in the factorial, ``"a=v; b=w"``.
    choices : tuple of (axis, value)
        The non-primary axis values of this interpretation.
    seeds : tuple of int
        Seeds of its noisy cases.
    requires : str or None
        The missing option when it cannot run yet.
    settings : dict
        Merged axis entries (scenario, identifier, imc, identifier_options, simulation).
    """

    group: str
    name: str
    choices: tuple
    seeds: tuple
    requires: str | None = None
    settings: dict = field(default_factory=dict, compare=False, hash=False)

    @property
    def principle(self) -> str:
        return self.settings.get("_principle", "")


@dataclass
class Plan:
    """Interpretations and runs of one sweep (see :func:`plan`)."""

    sweep: dict
    mode: str
    interpretations: list
    runs: dict            # key -> run spec
    cells: dict           # (group, interpretation name, case label, seed) -> key
    baselines: dict       # (group, simulation json, case label, seed) -> key
    oracles: dict         # (group, oracle name, case label, seed) -> key
    t_end: float | None
    code_hash: str

    @property
    def not_run(self) -> list:
        return [i for i in self.interpretations if i.requires]


def _interpretations(spec, group, mode) -> list:
    first = spec["study"].simulation.first_seed
    fast = mode == "fast"
    n_primary = spec["fast"]["seeds"] if fast else spec["sweep"]["seeds"]
    n_other = (spec["sweep"]["seeds_per_interpretation"] if mode == "default" else n_primary)
    seeds = lambda n: tuple(range(first, first + n))
    primary = _primary_settings(spec, group)
    primary["_principle"] = "the primary choices of the study file"
    out = [Interpretation(group, "primary", (), seeds(n_primary), None, primary)]
    axes = spec["fast"]["axes"] if fast else list(spec["axes"])
    if mode == "factorial":
        options = []
        for axis_name in spec["axes"]:
            values = [v for v, e in spec["axes"][axis_name]["values"].items()]
            options.append([(axis_name, v) for v in values])
        for combo in itertools.product(*options):
            choices = tuple((a, v) for a, v in combo if v != _primary_value(spec, a, group))
            if choices:
                out.append(_combined(spec, group, primary, choices, seeds(n_primary)))
        return out
    for axis_name in axes:
        axis = spec["axes"][axis_name]
        if not axis["vary_alone"] and not fast:
            continue                 # without effect at the primary: only in combinations
        for value_name, entry in axis["values"].items():
            if value_name == _primary_value(spec, axis_name, group):
                continue
            settings = _merge(primary, entry)
            settings["_principle"] = entry["principle"]
            n = n_primary if axis_name in spec["sweep"]["hinge_axes"] else n_other
            if mode == "default" and entry["seeds"] is not None:
                n = min(n, entry["seeds"])      # a costly value's own budget reduction
            out.append(Interpretation(group, f"{axis_name}={value_name}",
                                      ((axis_name, value_name),), seeds(n),
                                      entry["requires"], settings))
    if not fast:
        for combo in spec["sweep"]["combinations"]:
            choices = tuple((a, v) for a, v in combo.items()
                            if v != _primary_value(spec, a, group))
            if len(choices) >= 2:
                out.append(_combined(spec, group, primary, choices, seeds(n_other)))
            elif len(choices) == 1 and not spec["axes"][choices[0][0]]["vary_alone"]:
                # the one-axis reading of this group, not run above: run it here (once)
                inter = _combined(spec, group, primary, choices, seeds(n_other))
                if all(i.name != inter.name for i in out):
                    out.append(inter)
    return out


def _combined(spec, group, primary, choices, seeds) -> Interpretation:
    """The interpretation ``"a=v; b=w"`` of several non-primary axis values at once."""
    settings, requires = primary, None
    for a, v in choices:
        entry = spec["axes"][a]["values"][v]
        settings = _merge(settings, entry)
        requires = requires or entry["requires"]
    settings["_principle"] = "; ".join(spec["axes"][a]["values"][v]["principle"]
                                      for a, v in choices)
    return Interpretation(group, "; ".join(f"{a}={v}" for a, v in choices), choices, seeds,
                          requires, settings)


def _canonical(obj) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=float)


def _file_hash(path) -> str:
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def source_hash(root=None) -> str:
    """SHA-256 of the contents of ``lfc/`` and ``data/`` (paths and bytes, sorted).

    ``root`` is the repository (default: the one this package is imported from). Compiled
    files (``__pycache__``) are ignored.
    """
    root = Path(root) if root is not None else Path(__file__).resolve().parents[2]
    digest = hashlib.sha256()
    for top in ("lfc", "data"):
        for path in sorted((root / top).rglob("*")):
            if not path.is_file() or "__pycache__" in path.parts or path.suffix == ".pyc":
                continue
            digest.update(str(path.relative_to(root)).encode())
            digest.update(b"\0")
            digest.update(path.read_bytes())
            digest.update(b"\0")
    return digest.hexdigest()


def run_key(run: dict, code_hash: str) -> str:
    """The cache key of a run: SHA-256 of its configuration (study and system files by
    content, not by path) and of ``code_hash`` (:func:`source_hash`)."""
    config = {k: v for k, v in run.items() if k not in ("study", "system")}
    config["study_sha"] = _file_hash(run["study"])
    config["system_sha"] = _file_hash(run["system"])
    return hashlib.sha256((_canonical(config) + code_hash).encode()).hexdigest()


def _simulation(study: StudyFile, case_name: str, overrides: dict) -> dict:
    sim = {**study.simulation.model_dump(), **overrides}
    if study.case(case_name).noise == 0:      # the noise model cannot matter
        sim["noise_distribution"] = study.simulation.noise_distribution
    return sim


def plan(sweep: dict, mode: str = "default", code_hash: str | None = None) -> Plan:
    """Interpretations and runs of a sweep.

    Parameters
    ----------
    sweep : dict
        :func:`load_sweep`.
    mode : {"default", "fast", "full", "factorial"}
        ``"default"``: the primary choices and every axis value varied alone (hinge axes with
        the primary's seeds, the others with ``seeds_per_interpretation``); ``"fast"``: the
        ``[fast]`` subset on short runs; ``"full"``: every axis value varied alone with the
        primary's seeds; ``"factorial"``: every combination of axis values, each with the
        primary's seeds (for a cluster).
    code_hash : str, optional
        :func:`source_hash` (computed when omitted).

    Returns
    -------
    Plan
        Interpretations that need a missing option are listed but get no runs.

    Raises
    ------
    SweepFileError
        An interpretation pairs a grey-box identifier with the ``net_power`` model input.
    """
    if mode not in MODES:
        raise ValueError(f"The 'mode' parameter of plan must be one of {MODES}. "
                         f"Got {mode!r} instead.")
    code_hash = code_hash or source_hash()
    study = sweep["study"]
    t_end = sweep["fast"]["t_end"] if mode == "fast" else None
    groups = sweep["fast"]["groups"] if mode == "fast" and sweep["fast"]["groups"] else list(sweep["groups"])
    common = {"study": sweep["study_file"], "system": sweep["system_file"], "t_end": t_end}
    runs, cells, baselines, oracles, interpretations = {}, {}, {}, {}, []

    def add(run):
        key = run_key(run, code_hash)
        runs.setdefault(key, run)
        return key

    for gname in groups:
        group = sweep["groups"][gname]
        controller = group["controller"]
        inters = _interpretations(sweep, gname, mode)
        interpretations += inters
        primary_seeds = inters[0].seeds
        for inter in inters:
            if inter.requires:
                continue
            s = inter.settings
            ident = s["identifier"]
            table = study.identifier(ident)
            ident_spec = {**table.model_dump(), **s["identifier_options"].get(table.kind, {})}
            imc = {**study.imc.model_dump(), **s["imc"]}
            if table.kind == "grey_box" and imc["model_input"] != "control":
                raise SweepFileError(
                    f"{sweep['path']}: interpretation {inter.name!r} of group {gname!r}: the "
                    f"grey_box identifier {ident!r} needs imc.model_input = 'control' (it "
                    f"models dPc -> df), got {imc['model_input']!r}")
            for label, case in group["cases"].items():
                sim = _simulation(study, case, s["simulation"])
                for seed in study.case_seeds(case, inter.seeds):
                    base = add({**common, "role": "mpc", "case": case, "controller": controller,
                                "seed": seed, "simulation": sim})
                    baselines[gname, _canonical(s["simulation"]), label, seed] = base
                    cells[gname, inter.name, label, seed] = add(
                        {**common, "role": "imc", "case": case, "controller": controller,
                         "seed": seed, "simulation": sim, "scenario": s["scenario"],
                         "identifier": ident, "identifier_spec": ident_spec, "imc": imc})
        for label, case in group["cases"].items():
            sim = _simulation(study, case, {})
            for seed in study.case_seeds(case, primary_seeds):
                baselines.setdefault((gname, _canonical({}), label, seed), add(
                    {**common, "role": "mpc", "case": case, "controller": controller,
                     "seed": seed, "simulation": sim}))
                oracles[gname, "MPC on the true plant", label, seed] = add(
                    {**common, "role": "oracle_mpc", "case": case, "controller": controller,
                     "seed": seed, "simulation": sim})
                for tau in sweep["oracle"]["filter_time_constants"]:
                    oracles[gname, f"IMC, true model, lambda {tau:g} s", label, seed] = add(
                        {**common, "role": "oracle_imc", "case": case, "controller": controller,
                         "seed": seed, "simulation": sim, "filter_time_constant": float(tau)})
    return Plan(sweep, mode, interpretations, runs, cells, baselines, oracles, t_end, code_hash)


# -- one run (executed on a worker) --------------------------------------------------------

@lru_cache(maxsize=8)
def _load(study_file: str, system_file: str):
    system = load_system(system_file)
    return load_study(study_file, n_areas=system.n_areas), system


def _design_key(run: dict) -> dict:
    """What a controller's construction depends on: the run without its seed, unless the
    seed enters the design (the ELM draws its hidden layer from it)."""
    key = {k: v for k, v in run.items() if k not in ("seed", "t_end", "simulation")}
    if run["role"] == "imc" and run["identifier_spec"]["kind"] == "elm":
        key["seed"] = run["seed"]
    return key


_PROTOTYPES: dict = {}


def _prototype(design: str, study: StudyFile, system):
    """A never-run controller of a run (MPC gains, internal model, identifier), built once
    per worker process for each ``design`` (:func:`_design_key`) and deep-copied for each
    run: the design dominates a short run."""
    if design not in _PROTOTYPES:
        if len(_PROTOTYPES) > 256:
            _PROTOTYPES.clear()
        _PROTOTYPES[design] = _build(json.loads(design), study, system)
    return _PROTOTYPES[design]


def _build(run: dict, study: StudyFile, system):
    role, case, name = run["role"], run["case"], run["controller"]
    if role == "mpc":
        return build_controller(system, study, name)
    if role == "oracle_mpc":
        return oracle_mpc(study, system, case, name)
    if role == "oracle_imc":
        return oracle_imc(study, system, case, name, run["filter_time_constant"])
    if role == "imc":
        return build_imc(study, system, name, run["identifier"], scenario=run["scenario"],
                         seed=run.get("seed", 0), **run["imc"])
    raise ValueError(f"run_one: unknown role {role!r}")


def run_one(run: dict) -> list[tuple[str, int, float]]:
    """Simulate one run of a :class:`Plan` and return its metrics as tidy rows.

    Parameters
    ----------
    run : dict
        A run spec of :func:`plan` (role ``"mpc"``, ``"imc"``, ``"oracle_mpc"`` or
        ``"oracle_imc"``; case, controller, seed, resolved simulation/IMC/identifier
        settings).

    Returns
    -------
    list of (metric, area, value)
        The columns of Tables 4.1-4.5 (:func:`lfc.study.runs.response_metrics`) per area
        (1-based), ``diverged`` (area 0: 1 when the closed loop diverged, then no other
        metric) and, for the IMC, the adaptation counts (area 0): ``updates`` (all
        re-identifications), ``updates_frozen`` and ``redesigns`` (deployed).
    """
    study, system = _load(run["study"], run["system"])
    study = _run_study(study, run)
    case, seed = run["case"], run["seed"]
    if run["role"] == "imc" and run["identifier_spec"]["kind"] == "grey_box":
        # The grey-box redesign (lfc.study.build.area_redesign) reads the parameters of the
        # identifier it was built with; a deep copy of a prototype would keep that closure
        # on the prototype's never-fitted identifier, so this controller is built afresh.
        controller = _build(run, study, system)
    else:
        controller = copy.deepcopy(_prototype(_canonical(_design_key(run)), study, system))
    try:
        trace = run_case(study, system, case, controller, seed=seed, t_end=run["t_end"])
    except SimulationDiverged:
        # The closed loop went unstable: recorded as an outcome, not as missing metrics.
        rows = [("diverged", 0, 1.0)]
    else:
        metrics = response_metrics(trace, study.case(case).step)
        rows = [("diverged", 0, 0.0)] + [
            (metric, area + 1, float(values[area]))
            for metric, values in sorted(metrics.items()) for area in range(len(values))]
    if run["role"] == "imc":
        counts = controller.adaptation_counts()
        rows += [("updates", 0, float(counts["updates"])),
                 ("updates_frozen", 0, float(counts["frozen"] + counts["unstable"])),
                 ("updates_unstable", 0, float(counts["unstable"])),
                 ("updates_unsafe_loop", 0, float(counts["unsafe_loop"])),
                 ("redesigns", 0, float(counts["redesign_deployed"])),
                 ("redesigns_refused", 0, float(counts["redesign_refused"]))]
        rows += [(f"{FREEZE_REASON}{reason}", 0, float(n))
                 for reason, n in sorted(counts["frozen_reasons"].items())]
    return rows


def _run_study(study: StudyFile, run: dict) -> StudyFile:
    """The study file as one run sees it: the run's ``[simulation]`` and, for an IMC, its
    identifier table with the run's options, each validated by the study file's schema
    (``model_copy`` keeps the file's path for messages); the run's ``[imc]`` table is
    passed to :func:`lfc.study.build.build_imc` as overrides."""
    where = f"{study.path} (sweep run {_describe(run)})"
    update = {"simulation": _overridden(study.simulation, run["simulation"],
                                        f"{where}: simulation")}
    if run["role"] == "imc":
        name = run["identifier"]
        update["identifiers"] = {**study.identifiers, name: _overridden(
            study.identifier(name), run["identifier_spec"], f"{where}: identifiers.{name}")}
    return study.model_copy(update=update)


# -- the engine -----------------------------------------------------------------------------

@dataclass
class SweepResult:
    """Outcome of :func:`run_sweep`.

    Attributes
    ----------
    table : pandas.DataFrame
        The tidy results of the plan's runs (key, case, role, seed, metric, area, value),
        sorted by key, metric and area.
    computed, cached : int
        Runs computed now and runs taken from the cache.
    wall_time : float
        Seconds spent.
    scheduler : str
        What ran them ("LocalCluster (n workers)", an address, or "synchronous").
    """

    table: object
    computed: int
    cached: int
    wall_time: float
    scheduler: str

    def values(self) -> dict:
        """key -> {(metric, area): value}."""
        out: dict = {}
        for key, metric, area, value in zip(self.table["key"], self.table["metric"],
                                            self.table["area"], self.table["value"]):
            out.setdefault(key, {})[metric, int(area)] = float(value)
        return out


class _Cache:
    """The Parquet table: read once, appended in memory, rewritten atomically."""

    COLUMNS = ("key", "code", "case", "role", "seed", "metric", "area", "value")

    def __init__(self, directory, code_hash: str):
        import pandas as pd

        self.path = Path(directory) / CACHE_FILE
        self.code_hash = code_hash
        self.rows: dict[str, list] = {}
        if self.path.exists():
            frame = pd.read_parquet(self.path)
            if tuple(frame.columns) != self.COLUMNS:
                raise ValueError(f"{self.path}: not a sweep cache (columns {list(frame.columns)})")
            frame = frame[frame["code"] == code_hash]     # stale code or data: dropped
            for rec in frame.itertuples(index=False):
                self.rows.setdefault(rec.key, []).append(tuple(rec))
        self._dirty = False

    def __contains__(self, key):
        return key in self.rows

    def add(self, key, run, rows):
        self.rows[key] = [(key, self.code_hash, run["case"], run["role"], int(run["seed"]),
                           m, int(a), float(v)) for m, a, v in rows]
        self._dirty = True

    def drop(self, keys):
        for key in keys:
            self._dirty |= self.rows.pop(key, None) is not None

    def frame(self, keys=None):
        import pandas as pd

        keys = sorted(self.rows if keys is None else keys)
        records = [r for k in keys for r in sorted(self.rows[k], key=lambda r: (r[5], r[6]))]
        frame = pd.DataFrame.from_records(records, columns=list(self.COLUMNS))
        return frame.astype({"seed": "int64", "area": "int64", "value": "float64"})

    def flush(self):
        if not self._dirty:
            return
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_name(f".{self.path.name}.{os.getpid()}.tmp")
        self.frame().to_parquet(tmp, index=False, engine="pyarrow")
        os.replace(tmp, self.path)
        self._dirty = False


def _describe(run) -> str:
    extra = f", {run['identifier']} {run['scenario']}" if run["role"] == "imc" else ""
    return f"{run['role']} {run['controller']} on {run['case']}, seed {run['seed']}{extra}"


def cache_directory(cache_dir: str, output_root) -> Path:
    """Where the sweep cache lives: ``cache_dir`` if given, else ``$LFC_SWEEP_CACHE``, else
    a ``sweep`` folder beside the notebook's outputs (a private cache, e.g. in the tests)."""
    if cache_dir:
        return Path(cache_dir)
    if os.environ.get(CACHE_ENV):
        return Path(os.environ[CACHE_ENV])
    return Path(output_root).parent / "sweep"


def run_sweep(the_plan: Plan, cache_dir, *, scheduler: str | None = None,
              n_workers: int | None = None, force: bool = False, progress: bool = True,
              run: Callable = run_one, flush_every: float = 2.0) -> SweepResult:
    """Execute the runs of a plan that are not in the cache, on Dask.

    Parameters
    ----------
    the_plan : Plan
    cache_dir : path-like
        Directory of the Parquet cache (``build/sweep`` for ``make paper``).
    scheduler : str or None
        ``None`` or ``""``: the address in ``$LFC_DASK_SCHEDULER`` if set, else a new
        ``LocalCluster`` on this machine (``n_workers`` single-threaded processes, default
        one per core); an address such as ``"tcp://host:8786"``: that existing scheduler
        (its workers must have this ``lfc`` installed); ``"synchronous"``: in this process.
    n_workers : int or None
        Workers of the LocalCluster (default ``os.cpu_count()``).
    force : bool
        Recompute every run of the plan, replacing its cached rows (``make sweep``).
    progress : bool
        Show a progress bar (tqdm over ``as_completed``) on stderr.
    run : callable
        The function executed per run (default :func:`run_one`); tests substitute one.
    flush_every : float
        Seconds between atomic rewrites of the cache table while runs complete.

    Returns
    -------
    SweepResult

    Raises
    ------
    RuntimeError
        A run raised; the message names the run. Runs completed before are kept in the cache.
    """
    from tqdm import tqdm

    start = time.perf_counter()
    cache = _Cache(cache_dir, the_plan.code_hash)
    if force:
        cache.drop(the_plan.runs)
    # The cheapest runs first (baselines, oracles, then identifiers by cost), so that an
    # interrupted sweep has cached whole tables; the order never changes a result.
    todo = sorted((k for k in the_plan.runs if k not in cache),
                  key=lambda k: (-_cost_rank(the_plan.runs[k]), k))
    cached = len(the_plan.runs) - len(todo)
    address = scheduler if scheduler else os.environ.get(SCHEDULER_ENV, "")
    bar = tqdm(total=len(todo), desc="sweep runs", unit="run", file=sys.stderr,
               disable=not progress or not todo, mininterval=0.5)
    last_flush = time.perf_counter()
    client = cluster = None
    label = "synchronous"
    try:
        if todo and address == "synchronous":
            for key in todo:
                cache.add(key, the_plan.runs[key], _guarded(run, the_plan.runs[key]))
                bar.update()
                if time.perf_counter() - last_flush > flush_every:
                    cache.flush()
                    last_flush = time.perf_counter()
        elif todo:
            from distributed import Client, LocalCluster, as_completed

            if address:
                client, label = Client(address), address
            else:
                n = int(n_workers or os.cpu_count() or 1)
                # Workers' logs stay quiet: a heartbeat racing the cluster's shutdown is logged
                # as an ERROR although nothing failed; a run that fails still raises through
                # its future, and a dead worker's runs are retried by the scheduler.
                cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=logging.CRITICAL)
                client, label = Client(cluster), f"LocalCluster ({n} workers)"
            futures = {client.submit(_guarded, run, the_plan.runs[k], key=f"lfc-run-{k}",
                                     pure=False): k for k in todo}
            for future in as_completed(futures):
                key = futures[future]
                cache.add(key, the_plan.runs[key], future.result())
                bar.update()
                if time.perf_counter() - last_flush > flush_every:
                    cache.flush()
                    last_flush = time.perf_counter()
        elif address:
            label = address
    finally:
        bar.close()
        cache.flush()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    return SweepResult(cache.frame(the_plan.runs), len(todo), cached,
                       time.perf_counter() - start, label)


def _cost_rank(run: dict) -> int:
    if run["role"] != "imc":
        return 3
    return {"pem": 0, "least_squares": 1}.get(run["identifier_spec"]["kind"], 2)


def _guarded(run: Callable, spec: dict):
    try:
        return run(spec)
    except Exception as exc:  # re-raised with the run named (one line)
        raise RuntimeError(f"sweep run failed ({_describe(spec)}): "
                           f"{type(exc).__name__}: {exc}") from exc


# -- published cells, verdicts, oracle bounds -------------------------------------------------

def published_cells(sweep: dict, group: str, published_dir) -> dict:
    """The published cells of a group's tables: (case label, metric, area) -> (MPC, IMC).

    ``metric`` is a column of :func:`lfc.study.runs.response_metrics`; erratum cells are
    left out (no claim can rest on them).
    """
    spec = sweep["groups"][group]
    mpc_name, imc_name = spec["published_controllers"]
    values: dict = {}
    for signal, name in spec["tables"].items():
        header, rows = read_csv(Path(published_dir) / name)
        for row in rows:
            rec = dict(zip(header, row))
            if signal == "index":
                if rec["area"] == "avg":
                    continue
                for metric in ("IAE", "ISE", "ITAE"):
                    values[rec["case"], metric.lower(), int(rec["area"]), rec["controller"]] = \
                        float(rec[metric])
            elif rec.get("signal", signal) == signal:
                values[rec["case"], f"{signal}_{rec['metric']}", int(rec["area"]),
                       rec["controller"]] = float(rec["value"])
    errata = {tuple(e) for e in spec["errata"]}
    out = {}
    for (case, metric, area, ctrl), value in values.items():
        if ctrl != mpc_name or (case, metric) in errata or case not in spec["cases"]:
            continue
        if (case, metric, area, imc_name) in values:
            out[case, metric, area] = (value, values[case, metric, area, imc_name])
    return out


def _claim_cells(claim) -> list:
    return [(case, metric, area, part["sign"]) for part in claim["parts"]
            for case in part["cases"] for metric in part["metrics"] for area in part["areas"]]


def _series(the_plan, values, table: dict, group, name, label, seeds, metric, area):
    out = []
    for seed in seeds:
        key = table.get((group, name, label, seed))
        if key is None:
            return None
        out.append(values[key].get((metric, area), np.nan))
    return np.asarray(out, dtype=float)


def _case_seeds(the_plan, group, label, seeds):
    case = the_plan.sweep["groups"][group]["cases"][label]
    return the_plan.sweep["study"].case_seeds(case, seeds)


def claim_verdicts(the_plan: Plan, result: SweepResult) -> list[dict]:
    """The verdict of every claim under every interpretation of the plan.

    Each cell is the paired 95 % t-interval of IMC − MPC over the interpretation's seeds
    (same seeds, same noise model for both), decided by :func:`lfc.analysis.stats.verdict`;
    a cell whose metric is undefined for some seed (e.g. no second peak for the decay
    ratio) is "not testable"; a cell where the IMC diverged for some seed is not confirmed
    (counted in ``diverged``). A claim is confirmed when at least ``at_least`` (default all)
    cells are confirmed. Interpretations that need a missing option are returned as
    "not run: requires ...".

    Returns
    -------
    list of dict
        ``claim, interpretation, principle, seeds, confirmed, cells, not_testable,
        diverged, verdict, mean_difference_min, mean_difference_max``.
    """
    values = result.values()
    out = []
    for cname, claim in the_plan.sweep["claims"].items():
        group = claim["group"]
        cells = _claim_cells(claim)
        need = len(cells) if claim["at_least"] is None else claim["at_least"]
        for inter in the_plan.interpretations:
            if inter.group != group:
                continue
            row = {"claim": cname, "interpretation": inter.name, "principle": inter.principle,
                   "seeds": len(inter.seeds), "cells": len(cells)}
            if inter.requires:
                out.append({**row, "confirmed": 0, "not_testable": 0, "diverged": 0,
                            "verdict": f"not run: requires {inter.requires}",
                            "mean_difference_min": np.nan, "mean_difference_max": np.nan})
                continue
            sim = _canonical(inter.settings["simulation"])
            ok = untestable = diverged = 0
            means = []
            for label, metric, area, sign in cells:
                seeds = _case_seeds(the_plan, group, label, inter.seeds)
                cand = _series(the_plan, values, the_plan.cells, group, inter.name, label,
                               seeds, metric, area)
                lost = _series(the_plan, values, the_plan.cells, group, inter.name, label,
                               seeds, "diverged", 0)
                base = np.asarray([values[the_plan.baselines[group, sim, label, s]]
                                   .get((metric, area), np.nan) for s in seeds])
                if np.any(lost > 0):          # an unstable loop does not improve anything
                    diverged += 1
                    continue
                if not (np.all(np.isfinite(cand)) and np.all(np.isfinite(base))):
                    untestable += 1
                    continue
                diff = paired_difference(cand, base)
                means.append(diff.mean)
                ok += verdict(diff, sign) == "confirmed"
            out.append({**row, "confirmed": ok, "not_testable": untestable,
                        "diverged": diverged, "verdict": "confirmed" if ok >= need else "not confirmed",
                        "mean_difference_min": min(means) if means else np.nan,
                        "mean_difference_max": max(means) if means else np.nan})
    return out


def oracle_cells(the_plan: Plan, result: SweepResult, published_dir) -> list[dict]:
    """The oracle bound of every published cell of the plan's groups (Tables 4.1-4.5).

    The claimed sign of a cell is the direction of the published values
    (:func:`lfc.analysis.stats.claimed_direction`); cells printed equal claim nothing and
    are listed with bound "n/a (equal)". See :func:`lfc.study.oracle.cell_bound`.

    Returns
    -------
    list of dict
        ``group, case, metric, area, published_mpc, published_imc, sign,
        published_improvement, oracle, oracle_change, oracle_improvement, bound``.
    """
    from ..analysis.stats import claimed_direction

    values = result.values()
    rounding = the_plan.sweep["oracle"]["published_rounding"]
    groups = {i.group for i in the_plan.interpretations}
    names = sorted({k[1] for k in the_plan.oracles})
    out = []
    for group in the_plan.sweep["groups"]:
        if group not in groups:
            continue
        primary = next(i for i in the_plan.interpretations if i.group == group)
        published = published_cells(the_plan.sweep, group, published_dir)
        for (label, metric, area), (p_mpc, p_imc) in sorted(published.items()):
            row = {"group": group, "case": label, "metric": metric, "area": area,
                   "published_mpc": p_mpc, "published_imc": p_imc}
            _, sign = claimed_direction(p_mpc, p_imc)
            row["sign"] = sign
            if sign == 0:
                out.append({**row, "bound": "n/a (equal)"})
                continue
            out.append({**row, **_bound(the_plan, values, group, primary.seeds, label, metric,
                                        area, p_mpc, p_imc, sign, rounding, names)})
    return out


def _bound(the_plan, values, group, seeds, label, metric, area, p_mpc, p_imc, sign, rounding,
           names):
    seeds = _case_seeds(the_plan, group, label, seeds)
    base = np.asarray([values[the_plan.baselines[group, _canonical({}), label, s]]
                       .get((metric, area), np.nan) for s in seeds])
    oracles = {n: _series(the_plan, values, the_plan.oracles, group, n, label, seeds, metric,
                          area) for n in names}
    try:
        b = cell_bound(base, oracles, p_mpc, p_imc, sign, rounding)
    except ValueError as exc:
        return {"bound": f"not testable ({exc})"}
    return {"published_improvement": b.published_improvement, "oracle": b.oracle,
            "oracle_change": b.oracle_change, "oracle_improvement": b.oracle_improvement,
            "bound": "exceeds the bound" if b.exceeds else "within the bound", "_cell": b}


def claims_overview(the_plan: Plan, result: SweepResult, published_dir) -> list[dict]:
    """One row per claim: primary verdict, best interpretation, oracle bound, final verdict.

    The final verdict is "refuted by the oracle bound" when the thesis's published
    improvements exceed what perfect knowledge achieves in more cells than the claim can
    spare (:func:`lfc.study.oracle.claim_bound`); else "confirmed under interpretation X"
    when the primary or any interpretation run confirms it; else "not confirmed under any of
    N interpretations" (N counts the interpretations run; those not run are named).
    """
    verdicts = claim_verdicts(the_plan, result)
    values = result.values()
    rounding = the_plan.sweep["oracle"]["published_rounding"]
    names = sorted({k[1] for k in the_plan.oracles})
    out = []
    for cname, claim in the_plan.sweep["claims"].items():
        group = claim["group"]
        rows = [v for v in verdicts if v["claim"] == cname]
        if not rows:
            continue
        primary = next(i for i in the_plan.interpretations if i.group == group)
        ran = [v for v in rows if not v["verdict"].startswith("not run")]
        not_run = [v for v in rows if v["verdict"].startswith("not run")]
        confirmed = [v for v in ran if v["verdict"] == "confirmed"]
        best = max(ran, key=lambda v: (v["verdict"] == "confirmed", v["confirmed"],
                                       v["interpretation"] == "primary"))
        published = published_cells(the_plan.sweep, group, published_dir)
        bounds, untestable = [], 0
        for label, metric, area, sign in _claim_cells(claim):
            if (label, metric, area) not in published:
                untestable += 1
                continue
            p_mpc, p_imc = published[label, metric, area]
            b = _bound(the_plan, values, group, primary.seeds, label, metric, area, p_mpc,
                       p_imc, sign, rounding, names)
            if "_cell" in b:
                bounds.append(b["_cell"])
            else:
                untestable += 1
        need = len(_claim_cells(claim)) if claim["at_least"] is None else claim["at_least"]
        if bounds:
            bound, exceeding, n = claim_bound(bounds, min(need, len(bounds)))
        else:
            bound, exceeding, n = "not testable", 0, 0
        p = rows[0]
        if bound == "refuted by the oracle bound":
            final = bound
        elif confirmed:
            final = "confirmed under interpretation " + ", ".join(v["interpretation"]
                                                                   for v in confirmed)
        else:
            final = f"not confirmed under any of {len(ran)} interpretations"
        out.append({
            "claim": cname, "text": claim["text"], "source": claim["source"],
            "primary": f"{p['verdict']} ({p['confirmed']}/{p['cells']})",
            "best": f"{best['verdict']} ({best['confirmed']}/{best['cells']}) under "
                    f"{best['interpretation']}",
            "interpretations_run": len(ran),
            "not_run": "; ".join(v["interpretation"] for v in not_run) or "-",
            "oracle": f"{bound} ({exceeding}/{n} cells exceed"
                      + (f", {untestable} not testable)" if untestable else ")"),
            "verdict": final,
        })
    return out


def adaptation_counts(the_plan: Plan, result: SweepResult) -> list[dict]:
    """Adaptation of every interpretation and case, averaged over its runs.

    Returns
    -------
    list of dict
        ``group, interpretation, case, runs, updates, frozen, unstable, unsafe_loop,
        redesigns, refused, reasons, diverged``: mean re-identifications, frozen updates (of
        which rejected as unstable, and of those refused by the IMC-loop check), deployed
        and refused redesigns per run, the mean count per
        run of each freeze reason (dict reason -> float), and the number of runs whose
        closed loop diverged.
    """
    values = result.values()
    out = []
    for inter in the_plan.interpretations:
        if inter.requires:
            continue
        for label in the_plan.sweep["groups"][inter.group]["cases"]:
            keys = [the_plan.cells[inter.group, inter.name, label, s]
                    for s in _case_seeds(the_plan, inter.group, label, inter.seeds)]
            get = lambda m: np.array([values[k].get((m, 0), 0.0) for k in keys])
            reasons = sorted({m for k in keys for m, _ in values[k]
                              if m.startswith(FREEZE_REASON)})
            out.append({"group": inter.group, "interpretation": inter.name, "case": label,
                        "runs": len(keys), "updates": float(get("updates").mean()),
                        "frozen": float(get("updates_frozen").mean()),
                        "unstable": float(get("updates_unstable").mean()),
                        "unsafe_loop": float(get("updates_unsafe_loop").mean()),
                        "redesigns": float(get("redesigns").mean()),
                        "refused": float(get("redesigns_refused").mean()),
                        "reasons": {m[len(FREEZE_REASON):]: float(get(m).mean())
                                    for m in reasons},
                        "diverged": int(get("diverged").sum())})
    return out


def verdict_tables(the_plan: Plan, result: SweepResult, published_dir) -> dict:
    """The tables of the verdicts notebook, ready for :func:`lfc.study.artefacts.write_csv`.

    Returns
    -------
    dict
        file name -> ``(header, rows, comments)`` for ``claims_overview.csv`` (item 7: per
        claim the primary verdict, the best interpretation, the oracle bound and the final
        verdict), ``claim_interpretations.csv`` (every claim under every interpretation),
        ``oracle_bounds.csv`` (every published cell of Tables 4.1, 4.2, 4.4, 4.5),
        ``adaptation.csv`` and ``axes.csv`` (every axis value with its principle and status).
    """
    from .artefacts import format_interval

    sweep = the_plan.sweep
    seeds = {i.group: len(i.seeds) for i in the_plan.interpretations if i.name == "primary"}
    dash = lambda x: "-" if x is None or (isinstance(x, float) and not np.isfinite(x)) else x
    overview = claims_overview(the_plan, result, published_dir)
    tables = {"claims_overview.csv": (
        ["claim", "source", "primary verdict", "best interpretation", "interpretations run",
         "not run (requires a missing option)", "oracle bound", "verdict"],
        [[r["text"], r["source"], r["primary"], r["best"], r["interpretations_run"],
          r["not_run"], r["oracle"], r["verdict"]] for r in overview],
        [f"mode {the_plan.mode}; primary seeds {seeds}; verdicts: paired 95 % t-intervals "
         "of IMC - MPC; oracle: lfc.study.oracle"])}
    tables["claim_interpretations.csv"] = (
        ["claim", "interpretation", "seeds", "confirmed cells", "cells", "not testable",
         "diverged", "verdict", "mean diff min", "mean diff max"],
        [[r["claim"], r["interpretation"], r["seeds"], r["confirmed"], r["cells"],
          r["not_testable"], r["diverged"], r["verdict"], dash(r["mean_difference_min"]),
          dash(r["mean_difference_max"])] for r in claim_verdicts(the_plan, result)],
        ["mean diff: range over the claim's cells of the mean paired difference IMC - MPC"])
    rows = []
    for r in oracle_cells(the_plan, result, published_dir):
        has = "oracle" in r
        rows.append([r["group"], r["case"], r["metric"], r["area"], r["published_mpc"],
                     r["published_imc"], 100 * r["published_improvement"] if has else "-",
                     r.get("oracle", "-"),
                     format_interval(r["oracle_change"], ".5f") if has else "-",
                     100 * r["oracle_improvement"] if has else "-", r["bound"]])
    tables["oracle_bounds.csv"] = (
        ["group", "case", "metric", "area", "MPC pub.", "IMC pub.", "pub. improvement [%]",
         "best oracle", "oracle - MPC [95% CI]", "oracle improvement [%]", "bound"],
        rows,
        ["improvement: in the published direction, as % of the MPC value (published: less "
         f"the {sweep['oracle']['published_rounding']:g} rounding allowance; oracle: the "
         "optimistic end of the paired 95 % interval over the primary seeds)"])
    tables["adaptation.csv"] = (
        ["group", "interpretation", "case", "runs", "updates per run", "frozen per run",
         "unstable per run", "unsafe IMC loop per run", "redesigns per run",
         "refused per run", "diverged runs", "freeze reasons per run"],
        [[r["group"], r["interpretation"], r["case"], r["runs"], r["updates"], r["frozen"],
          r["unstable"], r["unsafe_loop"], r["redesigns"], r["refused"], r["diverged"],
          "; ".join(f"{k} {v:.1f}" for k, v in r["reasons"].items()) or "-"]
         for r in adaptation_counts(the_plan, result)],
        ["frozen: the identifier judged the data unexciting, failed or gave an unstable model "
         "(unstable: rejected after the fit, the model or its IMC loop; unsafe IMC loop: "
         "of those, the loop check); refused: a redesign the safety check kept out"])
    status = {}
    for inter in the_plan.interpretations:
        for axis, value in inter.choices:
            status.setdefault((axis, value), []).append(
                f"not run: requires {inter.requires}" if inter.requires
                else f"{inter.group}: {len(inter.seeds)} seeds")
    axis_rows = []
    for axis_name, axis in sweep["axes"].items():
        for value_name, entry in axis["values"].items():
            primary = [g for g in sweep["groups"] if _primary_value(sweep, axis_name, g) == value_name]
            state = [f"primary of {', '.join(primary)}"] if primary else []
            state += sorted(set(status.get((axis_name, value_name), [])))
            axis_rows.append([axis_name, value_name, entry["principle"],
                              "; ".join(state) or "not in this mode"])
    tables["axes.csv"] = (["axis", "value", "principle", "status"], axis_rows,
                          [f"from {Path(sweep['path']).name}"])
    return tables


# -- figures of the verdicts notebook ----------------------------------------------------------

def oracle_bounds_figure(tables: dict):
    """Published improvement of every cell against its oracle bound (``oracle_bounds.csv``
    of :func:`verdict_tables`), log scale, the bound's verdict by marker."""
    import matplotlib.pyplot as plt

    header, rows, _ = tables["oracle_bounds.csv"]
    col = {h: i for i, h in enumerate(header)}
    fig, ax = plt.subplots(figsize=(6.2, 4.4))
    for bound, marker, colour in (("within the bound", "o", "C0"),
                                  ("exceeds the bound", "x", "C3")):
        sel = [r for r in rows if r[col["bound"]] == bound]
        ax.scatter([r[col["pub. improvement [%]"]] for r in sel],
                   [max(r[col["oracle improvement [%]"]], 1e-3) for r in sel], marker=marker,
                   color=colour, label=f"{bound} ({len(sel)} cells)", s=22)
    ax.set_yscale("log")
    ax.axvline(0, color="k", lw=0.6)
    ax.set(xlabel="published improvement of IMC over MPC [% of the MPC value]",
           ylabel="best oracle improvement [%] (floored at 1e-3)",
           title="Tables 4.1, 4.2, 4.4, 4.5: published improvement vs oracle bound")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def claims_figure(tables: dict):
    """Fraction of each claim's cells confirmed under each interpretation
    (``claim_interpretations.csv`` of :func:`verdict_tables`; blank: not run)."""
    import matplotlib.pyplot as plt

    header, rows, _ = tables["claim_interpretations.csv"]
    col = {h: i for i, h in enumerate(header)}
    claims = list(dict.fromkeys(r[col["claim"]] for r in rows))
    inters = list(dict.fromkeys(r[col["interpretation"]] for r in rows))
    grid = np.full((len(claims), len(inters)), np.nan)
    for r in rows:
        if not r[col["verdict"]].startswith("not run"):
            grid[claims.index(r[col["claim"]]), inters.index(r[col["interpretation"]])] = \
                r[col["confirmed cells"]] / r[col["cells"]]
    fig, ax = plt.subplots(figsize=(10, 3.6))
    im = ax.imshow(np.ma.masked_invalid(grid), vmin=0, vmax=1, cmap="viridis", aspect="auto")
    ax.set_yticks(range(len(claims)), claims, fontsize=7)
    ax.set_xticks(range(len(inters)), inters, rotation=75, fontsize=6)
    ax.set_title("fraction of a claim's cells confirmed (blank: not run, requires a missing "
                 "option)")
    fig.colorbar(im, ax=ax, fraction=0.03)
    fig.tight_layout()
    return fig


# -- command line (make sweep) ----------------------------------------------------------------

def _interrupt(signum, frame):
    raise KeyboardInterrupt(f"signal {signum}")


def main(argv=None) -> int:
    """``python -m lfc.study.sweep [--mode default|full|factorial|fast] [--force] [--cache
    DIR] [--scheduler ADDR] [--workers N] [--sweep-file FILE]``: run the sweep into the
    cache and print the claims overview."""
    import argparse

    root = Path(__file__).resolve().parents[2]
    parser = argparse.ArgumentParser(prog="python -m lfc.study.sweep",
                                     description="chapter-4 interpretation sweep on Dask")
    parser.add_argument("--sweep-file", default=str(root / "data/experiments/ch4_sweep.toml"))
    parser.add_argument("--published-dir", default=str(root / "data/published"))
    parser.add_argument("--cache", default=str(root / "build/sweep"))
    parser.add_argument("--scheduler", default="",
                        help=f"Dask scheduler address (default ${SCHEDULER_ENV}, else a LocalCluster)")
    parser.add_argument("--workers", type=int, default=0, help="LocalCluster workers (0: all cores)")
    parser.add_argument("--force", action="store_true", help="recompute every run")
    parser.add_argument("--mode", choices=MODES, default="default",
                        help="default: one axis at a time plus the file's combinations, with "
                             "its seeds_per_interpretation; full: the same with the primary's "
                             "seeds everywhere; factorial: every combination; fast: the test "
                             "subset")
    args = parser.parse_args(argv)
    try:
        sweep = load_sweep(args.sweep_file)
    except SweepFileError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    the_plan = plan(sweep, args.mode)
    # `kill` (SIGTERM) stops the sweep like Ctrl-C: the finished runs are flushed to the cache.
    signal.signal(signal.SIGTERM, _interrupt)
    print(f"== sweep: {len(the_plan.interpretations)} interpretations, "
          f"{len(the_plan.runs)} runs ({len(the_plan.not_run)} interpretations not run: "
          "they require missing options)")
    result = run_sweep(the_plan, args.cache, scheduler=args.scheduler or None,
                       n_workers=args.workers or None, force=args.force)
    print(f"== sweep: {result.computed} computed, {result.cached} from the cache, "
          f"{result.wall_time:.1f} s on {result.scheduler}; cache {Path(args.cache) / CACHE_FILE}")
    for row in claims_overview(the_plan, result, args.published_dir):
        print(f"{row['claim']}: {row['verdict']} | primary {row['primary']} | {row['oracle']}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    raise SystemExit(main())
