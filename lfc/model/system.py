"""The N-area interconnected power system of the thesis, eqs. (3.10)-(3.17).

Each area is the governor-turbine-generator chain of Fig. 3.7:

    sΔPg = (ΔPc − Δf/R − ΔPg) / Tg                 (2.13), (3.8)-(3.9)
    sΔPm = (ΔPg − ΔPm) / Tt                         (2.12), (3.7)
    sΔf  = (ΔPm − ΔPL − D Δf − ΔPtie) / (2H)        (2.11), (3.4)-(3.6)
    sΔPtie = 2π Σ_j T_ij (Δf_i − Δf_j)              (3.10)

and the area control error is ACE_i = ΔPtie_i + β_i Δf_i (3.11).

State ordering (documented once, used everywhere): the states of area i are
``[ΔPg_i, ΔPm_i, Δf_i, ΔPtie_i]`` at indices ``4 i .. 4 i + 3``. The inputs of
:meth:`PowerSystem.state_space` are ΔPc for all areas, then ΔPL for all areas. The outputs are
ACE, Δf, ΔPtie and ΔPm, each for all areas (4 N outputs).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, replace
import numbers
from numbers import Real

import control
import numpy as np

from .._validation import (Array, Interval, ParameterFileError, StrOptions, read_toml, require,
                           validate_file, validate_parameters)

__all__ = ["Area", "PowerSystem", "load_system", "area_control_error", "STATE_NAMES",
           "SystemFileError", "PARAMETER_RANGES", "frequency_output_matrix"]

#: Names of the four states of one area, in order.
STATE_NAMES = ("dPg", "dPm", "df", "dPtie")

# Plausible ranges of the physical parameters, on one principle: every quantity is refused
# when it is more than four decades away from the per-unit scale (time constants from 0.1 ms
# to about 3 h, per-unit gains from 1e-4 to 1e4). Inside these ranges every rate of the model
# (1/Tg, 1/(R Tg), D/2H, 2π T_ij / 2H) lies in [1e-12, 1e12] 1/s, so the matrices, their
# exponential and the simulation stay finite; outside them a value is a unit or typing error
# (damping = 1e300, governor_time_constant = 1e-300).
_TIME_CONSTANT = Interval(Real, 1e-4, 1e4, closed="both")
_PER_UNIT = Interval(Real, 1e-4, 1e4, closed="both")
_PER_UNIT_OR_ZERO = Interval(Real, 0, 1e4, closed="both")
_BIAS = Interval(Real, 0, 1e4, closed="right")

#: The documented range of every parameter of the model (also enforced on files).
PARAMETER_RANGES = {
    "damping": _PER_UNIT_OR_ZERO,               # D [pu/Hz], >= 0 (no frequency-sensitive load)
    "inertia_2h": _PER_UNIT,                    # 2H [pu s]
    "droop": _PER_UNIT,                         # R [Hz/pu]
    "governor_time_constant": _TIME_CONSTANT,   # Tg [s]
    "turbine_time_constant": _TIME_CONSTANT,    # Tt [s]
    "bias": _BIAS,                              # β [pu/Hz], > 0
    "tie_coefficient": _PER_UNIT_OR_ZERO,       # T_ij [pu/Hz]
    "tie_line_scale": Interval(Real, 0, 1e4, closed="right"),
    "nominal_frequency": Interval(Real, 1, 1e4, closed="both"),   # f0 [Hz]
}


class SystemFileError(ParameterFileError):
    """A power-system parameter file is malformed; the message names file and field."""


def area_control_error(dPtie, df, bias):
    """Area control error ACE_i = ΔPtie_i + β_i Δf_i [pu], eq. (3.11).

    Parameters
    ----------
    dPtie : array_like (..., n_areas)
        Net tie-line power deviation out of each area [pu].
    df : array_like (..., n_areas)
        Frequency deviation of each area [Hz].
    bias : array_like (n_areas,)
        Frequency bias β_i [pu/Hz].

    Returns
    -------
    ndarray (..., n_areas)
    """
    return np.asarray(dPtie) + np.asarray(bias) * np.asarray(df)      # (3.11)


def frequency_output_matrix(n_areas: int) -> np.ndarray:
    """Output matrix C with Δf = C x for the state x of the N-area system (3.12).

    The state is ordered [ΔPg, ΔPm, Δf, ΔPtie] per area (:data:`STATE_NAMES`), so row i
    selects state 4 i + 2, the frequency deviation of area i (the output of the internal
    models of Sec. 4.4).

    Parameters
    ----------
    n_areas : int
        Number of areas N >= 1.

    Returns
    -------
    ndarray (N, 4 N)
    """
    if int(n_areas) != n_areas or n_areas < 1:
        raise ValueError("The 'n_areas' parameter of frequency_output_matrix must be an "
                         f"integer >= 1. Got {n_areas!r} instead.")
    n = int(n_areas)
    C = np.zeros((n, 4 * n))
    C[np.arange(n), 4 * np.arange(n) + STATE_NAMES.index("df")] = 1.0
    return C


def _area_block(inertia_2h, damping, droop, governor_time_constant, turbine_time_constant):
    """The governor-turbine-generator chain of one area, states ``[ΔPg, ΔPm, Δf]``.

    Returns ``(A, b_control, b_power)``: ``ẋ = A x + b_control ΔPc + b_power P``, where P is
    any power drawn from the area (ΔPL, and in the multi-area model ΔPtie), eqs. (2.11)-(2.13)
    and (3.14)-(3.17). The one implementation of the area dynamics, used by
    :class:`PowerSystem` and by :func:`lfc.model.machine.generator_load_model`.
    """
    tg, tt, m = governor_time_constant, turbine_time_constant, inertia_2h
    A = np.array([
        [-1 / tg, 0.0, -1 / (droop * tg)],       # governor (2.13) with droop feedback (3.8)
        [1 / tt, -1 / tt, 0.0],                  # turbine (2.12)
        [0.0, 1 / m, -damping / m],              # generator-load (2.11)
    ])
    b_control = np.array([1 / tg, 0.0, 0.0])     # ΔPc enters the governor (3.15)
    b_power = np.array([0.0, 0.0, -1 / m])       # a load drawn from the area (3.17)
    return A, b_control, b_power


@dataclass(frozen=True)
class Area:
    """Parameters of one control area (Table 3.1).

    Validated on creation against :data:`PARAMETER_RANGES` (bounds stated there and here).

    Attributes
    ----------
    damping : float
        Load damping D [pu/Hz], eq. (3.6), in [0, 1e4].
    inertia_2h : float
        Inertia coefficient 2H [pu s], in [1e-4, 1e4]; the thesis tabulates 2H, not H.
    droop : float
        Speed droop R [Hz/pu], eq. (3.8), in [1e-4, 1e4].
    governor_time_constant : float
        Governor time constant Tg [s], eq. (3.9), in [1e-4, 1e4].
    turbine_time_constant : float
        Turbine (prime-mover) time constant Tt [s], eq. (3.7), in [1e-4, 1e4].
    bias : float or None
        Published frequency bias β [pu/Hz], in (0, 1e4]. ``None`` means β = D + 1/R.
    name : str
        Area name; :class:`PowerSystem` names an unnamed area ``area<i+1>``.
    """

    damping: float
    inertia_2h: float
    droop: float
    governor_time_constant: float
    turbine_time_constant: float
    bias: float | None = None
    name: str = ""

    _parameter_constraints = {
        **{f: [PARAMETER_RANGES[f]] for f in ("damping", "inertia_2h", "droop",
                                               "governor_time_constant",
                                               "turbine_time_constant")},
        "bias": [PARAMETER_RANGES["bias"], None],
        "name": [str],
    }

    def __post_init__(self):
        values = validate_parameters(self._parameter_constraints,
                                     {f: getattr(self, f) for f in self._parameter_constraints},
                                     "Area")
        for field, value in values.items():
            object.__setattr__(self, field, value)

    @property
    def natural_bias(self) -> float:
        """Area frequency response characteristic β = D + 1/R [pu/Hz], eq. (3.22)."""
        return self.damping + 1.0 / self.droop

    def block(self):
        """``(A, b_control, b_power)`` of this area's states ``[ΔPg, ΔPm, Δf]``, eqs.
        (2.11)-(2.13); see :func:`_area_block`."""
        return _area_block(self.inertia_2h, self.damping, self.droop,
                           self.governor_time_constant, self.turbine_time_constant)


_AREA_FIELDS = ("name", "damping", "inertia_2h", "droop", "governor_time_constant",
                "turbine_time_constant", "bias")


def _tie_matrix_problem(ties: np.ndarray) -> tuple[str, str] | None:
    """Why a square matrix of tie-line coefficients is not a valid one: ``(entry, reason)``,
    or None.

    T_ij must be symmetric (T_ij = T_ji, the same line seen from both ends) with a zero
    diagonal (an area is not tied to itself); the entries' range is checked by the caller.
    """
    n = ties.shape[0]
    for i in range(n):
        if ties[i, i] != 0:
            return (f"[{i}][{i}]", f"must be 0 (an area cannot be tied to itself), got "
                                   f"{ties[i, i]:g}")
    for i in range(n):
        for j in range(i + 1, n):
            if abs(ties[i, j] - ties[j, i]) > 1e-12:
                return (f"[{i}][{j}]", f"must equal [{j}][{i}] (symmetric, T_ij = T_ji), got "
                                       f"{ties[i, j]:g} and {ties[j, i]:g}")
    return None


def _names_problem(names) -> str | None:
    seen = set()
    for i, name in enumerate(names):
        if name in seen:
            return f"area[{i}].name {name!r} is used twice; area names must be unique"
        seen.add(name)
    return None


class PowerSystem:
    """An interconnected N-area power system, eqs. (3.10)-(3.17) generalised to N areas.

    Build it with :func:`load_system` from a TOML file or with :meth:`from_areas`. Every
    argument is validated before any computation (one line naming the parameter):

    Parameters
    ----------
    areas : sequence of Area
        The control areas, at least one, with distinct names (unnamed areas are named
        ``area1``, ``area2``, ...).
    tie_coefficients : array_like (n_areas, n_areas)
        Symmetric tie-line synchronising coefficients T_ij [pu/Hz] with zero diagonal, every
        entry in [0, 1e4]. Strings are refused.
    tie_line_scale : float, default 2π
        Factor in front of T_ij in (3.10), in (0, 1e4]. The thesis writes 2π·T_ij; the
        inter-area modes change completely without it.
    ace_bias : {"published", "natural"}, default "published"
        Which β the area control error (3.11) uses: the published Table 3.1 values (every
        area then needs a ``bias``), or D + 1/R. The physics always uses D and R.
    nominal_frequency : float, default 50
        Nominal frequency f0 [Hz] in [1, 1e4], used only for reporting.
    name : str
        System name.
    source : str
        Where the parameters came from (a file path, or "code").
    """

    _parameter_constraints = {
        "areas": [tuple],
        "tie_coefficients": [Array(("n_areas", "n_areas"),
                                   element=PARAMETER_RANGES["tie_coefficient"])],
        "tie_line_scale": [PARAMETER_RANGES["tie_line_scale"]],
        "ace_bias": [StrOptions({"published", "natural"})],
        "nominal_frequency": [PARAMETER_RANGES["nominal_frequency"]],
        "name": [str],
        "source": [str],
    }

    def __init__(self, areas, tie_coefficients, *, tie_line_scale: float = 2 * math.pi,
                 ace_bias: str = "published", nominal_frequency: float = 50.0,
                 name: str = "power system", source: str = "code"):
        owner = "PowerSystem"
        if isinstance(areas, (str, bytes)) or not hasattr(areas, "__iter__"):
            require(False, "areas", owner, "a sequence of lfc.Area", areas)
        areas = tuple(areas)
        require(len(areas) >= 1, "areas", owner, "a sequence of at least one lfc.Area", areas)
        for i, area in enumerate(areas):
            require(isinstance(area, Area), "areas", owner,
                    f"a sequence of lfc.Area (areas[{i}] is not)", area)
        areas = tuple(a if a.name else replace(a, name=f"area{i + 1}")
                      for i, a in enumerate(areas))
        v = validate_parameters(
            self._parameter_constraints,
            dict(areas=areas, tie_coefficients=tie_coefficients, tie_line_scale=tie_line_scale,
                 ace_bias=ace_bias, nominal_frequency=nominal_frequency, name=name,
                 source=source),
            owner, dims={"n_areas": len(areas)})
        problem = _names_problem([a.name for a in areas])
        require(problem is None, "areas", owner, f"areas with distinct names ({problem})",
                [a.name for a in areas])
        problem = _tie_matrix_problem(v["tie_coefficients"])
        require(problem is None, "tie_coefficients", owner,
                "a valid tie-line matrix (entry {} {})".format(*(problem or ("", ""))),
                v["tie_coefficients"])
        missing = [i for i, a in enumerate(areas) if a.bias is None]
        require(v["ace_bias"] == "natural" or not missing, "ace_bias", owner,
                f"'natural' when an area has no published bias (area[{missing[0] if missing else 0}]"
                ".bias is None)", ace_bias)
        self.areas = areas
        self.tie_coefficients = v["tie_coefficients"]
        self.tie_coefficients.setflags(write=False)
        self.tie_line_scale = v["tie_line_scale"]
        self.ace_bias = v["ace_bias"]
        self.nominal_frequency = v["nominal_frequency"]
        self.name = v["name"]
        self.source = v["source"]
        self._matrices = None

    # -- construction ------------------------------------------------------------------------
    @classmethod
    def from_areas(cls, areas, tie_coefficients, **kwargs) -> "PowerSystem":
        """Build a system in code; same validation as :func:`load_system`.

        ``areas`` may hold :class:`Area` objects or dicts of their fields.
        """
        areas = [a if isinstance(a, Area) else Area(**a) for a in areas]  # validated on creation
        return cls(areas, tie_coefficients, **kwargs)

    def with_areas(self, **changes) -> "PowerSystem":
        """A copy with per-area parameters changed, e.g. the mismatched plant of case III.

        Each keyword is an Area field and its value a sequence with one entry per area,
        e.g. ``governor_time_constant=[0.09, 0.05, 0.08]``.
        """
        owner = "PowerSystem.with_areas"
        areas = list(self.areas)
        for field, values in changes.items():
            require(field in _AREA_FIELDS, field, owner,
                    f"an Area field, one of {sorted(_AREA_FIELDS)}", values)
            values = validate_parameters({field: [list, tuple, np.ndarray]}, {field: values},
                                         owner)[field]
            require(len(values) == self.n_areas, field, owner,
                    f"a sequence of {self.n_areas} values (one per area)", values)
            areas = [replace(a, **{field: v}) for a, v in zip(areas, values)]   # Area validates
        return PowerSystem(areas, self.tie_coefficients, tie_line_scale=self.tie_line_scale,
                           ace_bias=self.ace_bias, nominal_frequency=self.nominal_frequency,
                           name=self.name + " (modified)", source=self.source)

    # -- parameters as arrays ----------------------------------------------------------------
    @property
    def n_areas(self) -> int:
        """Number of control areas N."""
        return len(self.areas)

    def parameter(self, field: str) -> np.ndarray:
        """Per-area parameter ``field`` as an array (n_areas,)."""
        return np.array([getattr(a, field) for a in self.areas], dtype=float)

    @property
    def bias(self) -> np.ndarray:
        """β used by the area control error (3.11), shape (n_areas,)."""
        if self.ace_bias == "natural":
            return self.natural_bias
        return self.parameter("bias")

    @property
    def natural_bias(self) -> np.ndarray:
        """D + 1/R for every area [pu/Hz], shape (n_areas,)."""
        return np.array([a.natural_bias for a in self.areas])

    # -- models ------------------------------------------------------------------------------
    def matrices(self):
        """Continuous-time matrices ``(A, B_control, B_load, C)`` of the whole system.

        Returns
        -------
        A : ndarray (4N, 4N)
        B_control : ndarray (4N, N)
            Input matrix of ΔPc.
        B_load : ndarray (4N, N)
            Input matrix of ΔPL.
        C : ndarray (4N, 4N)
            Output matrix for [ACE; Δf; ΔPtie; ΔPm].
        """
        if self._matrices is None:
            self._matrices = self._build_matrices()
        return tuple(m.copy() for m in self._matrices)

    def _build_matrices(self):
        n = self.n_areas
        ties = self.tie_line_scale * self.tie_coefficients
        A = np.zeros((4 * n, 4 * n))
        Bc = np.zeros((4 * n, n))
        Bl = np.zeros((4 * n, n))
        for i, area in enumerate(self.areas):
            a3, b_control, b_power = area.block()        # (2.11)-(2.13), (3.15), (3.17)
            g, f, e = 4 * i, 4 * i + 2, 4 * i + 3
            A[g:g + 3, g:g + 3] = a3
            A[g:g + 3, e] = b_power                      # tie-line export loads the area (3.14)
            A[e, f] = ties[i].sum()                      # 2π Σ_j T_ij Δf_i (3.10)
            for j in range(n):
                if j != i:
                    A[e, 4 * j + 2] = -ties[i, j]        # −2π T_ij Δf_j (3.10)
            Bc[g:g + 3, i] = b_control
            Bl[g:g + 3, i] = b_power
        beta = self.bias
        C = np.zeros((4 * n, 4 * n))
        for i in range(n):
            C[i, 4 * i + 3] = 1.0                        # ACE = ΔPtie + β Δf (3.11)
            C[i, 4 * i + 2] = beta[i]
            C[n + i, 4 * i + 2] = 1.0
            C[2 * n + i, 4 * i + 3] = 1.0
            C[3 * n + i, 4 * i + 1] = 1.0
        return A, Bc, Bl, C

    def state_space(self) -> control.StateSpace:
        """Continuous ``control.StateSpace`` of the interconnected system, eqs. (3.12)-(3.17).

        States per area ``[ΔPg, ΔPm, Δf, ΔPtie]``; inputs ΔPc (all areas) then ΔPL (all
        areas); outputs ACE, Δf, ΔPtie, ΔPm (each for all areas).
        """
        A, Bc, Bl, C = self.matrices()
        n = self.n_areas
        names = [f"{s}[{i + 1}]" for i in range(n) for s in STATE_NAMES]
        return control.ss(
            A, np.hstack([Bc, Bl]), C, np.zeros((4 * n, 2 * n)),
            states=names,
            inputs=[f"dPc[{i + 1}]" for i in range(n)] + [f"dPL[{i + 1}]" for i in range(n)],
            outputs=[f"{s}[{i + 1}]" for s in ("ace", "df", "dPtie", "dPm") for i in range(n)],
            name=self.name,
        )

    def area_model(self, i: int) -> control.StateSpace:
        """Local model of area ``i`` for decentralised control, eqs. (3.14)-(3.17).

        States ``[ΔPg, ΔPm, Δf, ΔPtie]``; inputs ``[ΔPc, ΔPL, Δv]`` where
        Δv = Σ_j T_ij Δf_j is the tie-line coupling from the neighbours, a measured input
        (:attr:`lfc.control.Measurement.neighbour_df`); outputs ``[ACE, Δf, ΔPtie, ΔPm]``.
        """
        n = self.n_areas
        i = validate_parameters({"i": [Interval(numbers.Integral, 0, n - 1, closed="both")]},
                                {"i": i}, "PowerSystem.area_model")["i"]
        a3, b_control, b_power = self.areas[i].block()
        s = self.tie_line_scale
        A = np.zeros((4, 4))
        A[:3, :3] = a3
        A[:3, 3] = b_power                                   # (3.14)
        A[3, 2] = s * self.tie_coefficients[i].sum()
        B = np.zeros((4, 3))
        B[:3, 0] = b_control                                 # (3.15)
        B[:3, 1] = b_power                                   # (3.17), ΔPL column
        B[3, 2] = -s                                         # (3.17), Δv column
        beta = self.bias[i]
        C = np.array([[0, 0, beta, 1],                       # (3.16)
                      [0, 0, 1, 0],
                      [0, 0, 0, 1],
                      [0, 1, 0, 0]], dtype=float)
        return control.ss(A, B, C, np.zeros((4, 3)),
                          states=list(STATE_NAMES), inputs=["dPc", "dPL", "dv"],
                          outputs=["ace", "df", "dPtie", "dPm"], name=f"area {i + 1}")

    def coupling(self, df: np.ndarray) -> np.ndarray:
        """Tie-line coupling input Δv_i = Σ_j T_ij Δf_j of every area, shape (..., n_areas)."""
        return np.asarray(df) @ self.tie_coefficients.T

    def steady_state(self, load) -> dict:
        """Analytic steady state with no supplementary control (ΔPc = 0), eqs. (3.18)-(3.25).

        Generalised to N areas: the frequency is common, Δf = −Σ ΔPL / Σ (D_i + 1/R_i); each
        area's generation is ΔPm_i = −Δf / R_i and its tie-line export is
        ΔPtie_i = ΔPm_i − ΔPL_i − D_i Δf.

        Parameters
        ----------
        load : array_like (n_areas,)
            Constant load steps ΔPL [pu].

        Returns
        -------
        dict with keys ``df``, ``dPm``, ``dPg``, ``dPtie``, ``ace`` (each (n_areas,)).
        """
        load = validate_parameters({"load": [Array(("n_areas",))]}, {"load": load},
                                   "PowerSystem.steady_state",
                                   dims={"n_areas": self.n_areas})["load"]
        d, r = self.parameter("damping"), self.parameter("droop")
        df = -load.sum() / (d + 1 / r).sum()
        dpm = -df / r
        dptie = dpm - load - d * df
        return {"df": np.full(self.n_areas, df), "dPm": dpm, "dPg": dpm.copy(),
                "dPtie": dptie, "ace": self.area_control_error(dptie, np.full(self.n_areas, df))}

    def area_control_error(self, dPtie, df) -> np.ndarray:
        """ACE of every area with this system's β (:attr:`bias`), eq. (3.11); see
        :func:`area_control_error`. Shapes (..., n_areas)."""
        return area_control_error(dPtie, df, self.bias)

    def __repr__(self) -> str:
        return f"PowerSystem(name={self.name!r}, n_areas={self.n_areas}, ace_bias={self.ace_bias!r})"


@functools.lru_cache(maxsize=1)
def _file_schema():
    """pydantic models of a system file, built from :data:`PARAMETER_RANGES` (one table)."""
    from typing import Literal, Union

    from pydantic import BaseModel, ConfigDict, Field, model_validator

    strict = ConfigDict(extra="forbid", strict=True)
    R = {k: v.file_type() for k, v in PARAMETER_RANGES.items()}

    class AreaFile(BaseModel):
        model_config = strict
        name: str | None = None
        damping: R["damping"]
        inertia_2h: R["inertia_2h"]
        droop: R["droop"]
        governor_time_constant: R["governor_time_constant"]
        turbine_time_constant: R["turbine_time_constant"]
        bias: R["bias"] | None = None

    class TieLinesFile(BaseModel):
        model_config = strict
        unit: str | None = None
        coefficients: list[list[R["tie_coefficient"]]]

    class SystemFile(BaseModel):
        model_config = strict
        name: str
        source: str | None = None
        description: str | None = None
        nominal_frequency: R["nominal_frequency"] = 50.0
        tie_line_scale: Union[Literal["2pi"], R["tie_line_scale"]] = "2pi"
        ace_bias: Literal["published", "natural"] = "published"
        units: dict[str, str] = Field(default_factory=dict)
        area: list[AreaFile] = Field(min_length=1)
        tie_lines: TieLinesFile

        @model_validator(mode="after")
        def _relations(self):
            n = len(self.area)
            names = [a.name or f"area{i + 1}" for i, a in enumerate(self.area)]
            problem = _names_problem(names)
            if problem:
                raise ValueError(problem)
            rows = self.tie_lines.coefficients
            if len(rows) != n or any(len(r) != n for r in rows):
                raise ValueError(f"tie_lines.coefficients: must be a square {n}x{n} matrix "
                                 f"(one row per area), got {len(rows)} rows of lengths "
                                 f"{[len(r) for r in rows]}")
            problem = _tie_matrix_problem(np.array(rows, dtype=float))
            if problem:
                raise ValueError(f"tie_lines.coefficients{problem[0]}: {problem[1]}")
            if self.ace_bias == "published":
                for i, a in enumerate(self.area):
                    if a.bias is None:
                        raise ValueError(f"area[{i}].bias: missing field, needed because "
                                         "ace_bias = 'published'")
            return self

    return SystemFile


def load_system(path) -> PowerSystem:
    """Load an N-area power system from a TOML parameter file (e.g. Table 3.1).

    The file has top-level ``name``, optional ``source``, ``description``, ``units``,
    ``nominal_frequency`` [Hz] in [1, 1e4], ``tie_line_scale`` (a number in (0, 1e4] or the
    string ``"2pi"``), ``ace_bias`` (``"published"``|``"natural"``), one ``[[area]]`` table
    per area with the fields of :class:`Area` in the ranges of :data:`PARAMETER_RANGES`
    (names distinct), and ``[tie_lines] coefficients`` as a symmetric N×N matrix [pu/Hz]
    with zero diagonal. Numbers must be TOML numbers (``"50"`` is refused), unknown keys
    are refused.

    Parameters
    ----------
    path : str or path-like
        The file. Anything else (e.g. the int 0, which ``open`` would take as standard
        input) is refused.

    Raises
    ------
    SystemFileError
        One line naming the file and the field, before any computation, for a file that is
        missing, a directory, not UTF-8, not TOML, or has a bad field.
    """
    data, src = read_toml(path, SystemFileError)
    spec = validate_file(_file_schema(), data, src, SystemFileError)
    areas = [Area(damping=a.damping, inertia_2h=a.inertia_2h, droop=a.droop,
                  governor_time_constant=a.governor_time_constant,
                  turbine_time_constant=a.turbine_time_constant, bias=a.bias,
                  name=a.name or f"area{i + 1}") for i, a in enumerate(spec.area)]
    scale = 2 * math.pi if spec.tie_line_scale == "2pi" else spec.tie_line_scale
    try:
        return PowerSystem(areas, spec.tie_lines.coefficients, tie_line_scale=scale,
                           ace_bias=spec.ace_bias, nominal_frequency=spec.nominal_frequency,
                           name=spec.name, source=src)
    except ValueError as exc:      # the schema and the API share their ranges; keep the file
        raise SystemFileError(f"{src}: {exc}") from None
