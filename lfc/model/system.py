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

import math
from dataclasses import dataclass, replace

import control
import numpy as np

from .._validation import check_positive, read_toml

__all__ = ["Area", "PowerSystem", "load_system", "STATE_NAMES", "SystemFileError"]

#: Names of the four states of one area, in order.
STATE_NAMES = ("dPg", "dPm", "df", "dPtie")

_AREA_FIELDS = {
    "name": "area name",
    "damping": "D [pu/Hz]",
    "inertia_2h": "2H [pu s]",
    "droop": "R [Hz/pu]",
    "governor_time_constant": "Tg [s]",
    "turbine_time_constant": "Tt [s]",
    "bias": "published frequency bias β [pu/Hz]",
}
_TOP_FIELDS = {"name", "source", "description", "nominal_frequency", "tie_line_scale",
               "ace_bias", "units", "area", "tie_lines"}


class SystemFileError(ValueError):
    """A power-system parameter file is malformed; the message names file and field."""


@dataclass(frozen=True)
class Area:
    """Parameters of one control area (Table 3.1).

    Attributes
    ----------
    damping : float
        Load damping D [pu/Hz], eq. (3.6).
    inertia_2h : float
        Inertia coefficient 2H [pu s]; the thesis tabulates 2H, not H.
    droop : float
        Speed droop R [Hz/pu], eq. (3.8).
    governor_time_constant : float
        Governor time constant Tg [s], eq. (3.9).
    turbine_time_constant : float
        Turbine (prime-mover) time constant Tt [s], eq. (3.7).
    bias : float or None
        Published frequency bias β [pu/Hz]. ``None`` means β = D + 1/R.
    name : str
        Area name.
    """

    damping: float
    inertia_2h: float
    droop: float
    governor_time_constant: float
    turbine_time_constant: float
    bias: float | None = None
    name: str = ""

    def __post_init__(self):
        _check_area(self, "Area")

    @property
    def natural_bias(self) -> float:
        """Area frequency response characteristic β = D + 1/R [pu/Hz], eq. (3.22)."""
        return self.damping + 1.0 / self.droop


def _check_area(area: Area, where: str) -> None:
    for field in ("damping", "inertia_2h", "droop", "governor_time_constant",
                  "turbine_time_constant"):
        value = getattr(area, field)
        try:
            check_positive(value, field, allow_zero=(field == "damping"))
        except (TypeError, ValueError) as exc:
            raise SystemFileError(f"{where}.{field}: {exc}") from None
    if area.bias is not None:
        try:
            check_positive(area.bias, "bias")
        except (TypeError, ValueError) as exc:
            raise SystemFileError(f"{where}.bias: {exc}") from None


def _check_ties(ties: np.ndarray, n: int, where: str) -> np.ndarray:
    try:
        ties = np.asarray(ties, dtype=float)
    except (TypeError, ValueError):
        raise SystemFileError(f"{where}: must be a numeric matrix") from None
    if ties.shape != (n, n):
        raise SystemFileError(
            f"{where}: must be a square {n}x{n} matrix (one row per area); got shape "
            f"{ties.shape}"
        )
    if not np.all(np.isfinite(ties)):
        raise SystemFileError(f"{where}: contains NaN or inf")
    if np.any(ties < 0):
        i, j = np.argwhere(ties < 0)[0]
        raise SystemFileError(
            f"{where}[{i}][{j}]: synchronising coefficients must be >= 0; got {ties[i, j]}"
        )
    if np.any(np.diag(ties) != 0):
        i = int(np.flatnonzero(np.diag(ties))[0])
        raise SystemFileError(
            f"{where}[{i}][{i}]: an area cannot be tied to itself; the diagonal must be 0"
        )
    if not np.allclose(ties, ties.T, rtol=0, atol=1e-12):
        i, j = np.argwhere(~np.isclose(ties, ties.T, rtol=0, atol=1e-12))[0]
        raise SystemFileError(
            f"{where}: must be symmetric (T_ij = T_ji); entry [{i}][{j}] = {ties[i, j]} "
            f"but [{j}][{i}] = {ties[j, i]}"
        )
    return ties


class PowerSystem:
    """An interconnected N-area power system, eqs. (3.10)-(3.17) generalised to N areas.

    Build it with :func:`load_system` from a TOML file or with :meth:`from_areas`.

    Parameters
    ----------
    areas : sequence of Area
        The control areas.
    tie_coefficients : array_like (n_areas, n_areas)
        Symmetric tie-line synchronising coefficients T_ij [pu/Hz] with zero diagonal.
    tie_line_scale : float, default 2π
        Factor in front of T_ij in (3.10). The thesis writes 2π·T_ij; the inter-area modes
        change completely without it.
    ace_bias : {"published", "natural"}, default "published"
        Which β the area control error (3.11) uses: the published Table 3.1 values, or
        D + 1/R. The physics always uses D and R.
    nominal_frequency : float, default 50
        Nominal frequency f0 [Hz], used only for reporting.
    name : str
        System name.
    """

    def __init__(self, areas, tie_coefficients, *, tie_line_scale: float = 2 * math.pi,
                 ace_bias: str = "published", nominal_frequency: float = 50.0,
                 name: str = "power system", source: str = "code"):
        areas = tuple(areas)
        if len(areas) < 1:
            raise SystemFileError(f"{source}: area: at least one area is required")
        for i, area in enumerate(areas):
            if not isinstance(area, Area):
                raise TypeError(f"{source}: area[{i}] must be an lfc.Area, got {type(area)}")
            _check_area(area, f"{source}: area[{i}]")
        self.areas = areas
        self.tie_coefficients = _check_ties(tie_coefficients, len(areas),
                                            f"{source}: tie_lines.coefficients")
        self.tie_coefficients.setflags(write=False)
        try:
            self.tie_line_scale = check_positive(tie_line_scale, "tie_line_scale")
        except (TypeError, ValueError) as exc:
            raise SystemFileError(f"{source}: {exc}") from None
        if ace_bias not in ("published", "natural"):
            raise SystemFileError(
                f"{source}: ace_bias must be 'published' or 'natural'; got {ace_bias!r}"
            )
        if ace_bias == "published" and any(a.bias is None for a in areas):
            i = next(i for i, a in enumerate(areas) if a.bias is None)
            raise SystemFileError(
                f"{source}: area[{i}].bias is missing but ace_bias = 'published'"
            )
        self.ace_bias = ace_bias
        self.nominal_frequency = check_positive(nominal_frequency, "nominal_frequency")
        self.name = name
        self.source = source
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
        areas = list(self.areas)
        for field, values in changes.items():
            if field not in _AREA_FIELDS:
                raise ValueError(f"unknown area field {field!r}; expected one of "
                                 f"{sorted(_AREA_FIELDS)}")
            if len(values) != self.n_areas:
                raise ValueError(f"'{field}' needs {self.n_areas} values, got {len(values)}")
            areas = [replace(a, **{field: v}) for a, v in zip(areas, values)]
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
        tg, tt = self.parameter("governor_time_constant"), self.parameter("turbine_time_constant")
        m, d, r = self.parameter("inertia_2h"), self.parameter("damping"), self.parameter("droop")
        ties = self.tie_line_scale * self.tie_coefficients
        A = np.zeros((4 * n, 4 * n))
        Bc = np.zeros((4 * n, n))
        Bl = np.zeros((4 * n, n))
        for i in range(n):
            g, p, f, e = 4 * i, 4 * i + 1, 4 * i + 2, 4 * i + 3
            A[g, g] = -1 / tg[i]                     # (2.13)
            A[g, f] = -1 / (r[i] * tg[i])            # droop feedback (3.8)
            A[p, g] = 1 / tt[i]                      # (2.12)
            A[p, p] = -1 / tt[i]
            A[f, p] = 1 / m[i]                       # (2.11)
            A[f, f] = -d[i] / m[i]
            A[f, e] = -1 / m[i]                      # tie-line export loads the area (3.14)
            A[e, f] = ties[i].sum()                  # 2π Σ_j T_ij Δf_i (3.10)
            for j in range(n):
                if j != i:
                    A[e, 4 * j + 2] = -ties[i, j]    # −2π T_ij Δf_j (3.10)
            Bc[g, i] = 1 / tg[i]                     # (3.15)
            Bl[f, i] = -1 / m[i]                     # (3.17)
        beta = self.bias
        C = np.zeros((4 * n, 4 * n))
        for i in range(n):
            C[i, 4 * i + 3] = 1.0                    # ACE = ΔPtie + β Δf (3.11)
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
        if not (isinstance(i, (int, np.integer)) and 0 <= i < n):
            raise ValueError(f"The 'i' parameter of area_model must be an area index in "
                             f"[0, {n - 1}]. Got {i!r} instead.")
        a = self.areas[i]
        tg, tt, m = a.governor_time_constant, a.turbine_time_constant, a.inertia_2h
        s = self.tie_line_scale
        A = np.array([
            [-1 / tg, 0, -1 / (a.droop * tg), 0],
            [1 / tt, -1 / tt, 0, 0],
            [0, 1 / m, -a.damping / m, -1 / m],
            [0, 0, s * self.tie_coefficients[i].sum(), 0],
        ])                                                   # (3.14)
        B = np.array([[1 / tg, 0, 0],                        # (3.15)
                      [0, 0, 0],
                      [0, -1 / m, 0],                        # (3.17), ΔPL column
                      [0, 0, -s]])                           # (3.17), Δv column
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
        load = np.asarray(load, dtype=float).reshape(-1)
        if load.shape != (self.n_areas,):
            raise ValueError(f"The 'load' parameter of steady_state must have {self.n_areas} "
                             f"entries. Got {load.shape} instead.")
        d, r = self.parameter("damping"), self.parameter("droop")
        df = -load.sum() / (d + 1 / r).sum()
        dpm = -df / r
        dptie = dpm - load - d * df
        return {"df": np.full(self.n_areas, df), "dPm": dpm, "dPg": dpm.copy(),
                "dPtie": dptie, "ace": dptie + self.bias * df}

    def __repr__(self) -> str:
        return f"PowerSystem(name={self.name!r}, n_areas={self.n_areas}, ace_bias={self.ace_bias!r})"


def load_system(path) -> PowerSystem:
    """Load an N-area power system from a TOML parameter file (e.g. Table 3.1).

    The file has top-level ``name``, optional ``source``, ``nominal_frequency`` [Hz],
    ``tie_line_scale`` (a number or the string ``"2pi"``), ``ace_bias``
    (``"published"``|``"natural"``), one ``[[area]]`` table per area with the fields of
    :class:`Area`, and ``[tie_lines] coefficients`` as a symmetric N×N matrix [pu/Hz].
    Validation happens before any computation; each error names the file and field.
    """
    data, src = read_toml(path, SystemFileError)
    unknown = sorted(set(data) - _TOP_FIELDS)
    if unknown:
        raise SystemFileError(f"{src}: unknown key {unknown[0]!r}; expected one of "
                              f"{sorted(_TOP_FIELDS)}")
    for key in ("name", "area", "tie_lines"):
        if key not in data:
            raise SystemFileError(f"{src}: missing field {key!r}")
    raw_areas = data["area"]
    if not isinstance(raw_areas, list) or not raw_areas:
        raise SystemFileError(f"{src}: area: expected one or more [[area]] tables")
    areas = []
    required = [f for f in _AREA_FIELDS if f not in ("name", "bias")]
    for i, raw in enumerate(raw_areas):
        where = f"{src}: area[{i}]"
        bad = sorted(set(raw) - set(_AREA_FIELDS))
        if bad:
            raise SystemFileError(f"{where}: unknown key {bad[0]!r}; expected one of "
                                  f"{sorted(_AREA_FIELDS)}")
        for f in required:
            if f not in raw:
                raise SystemFileError(f"{where}.{f}: missing field ({_AREA_FIELDS[f]})")
        for f, v in raw.items():
            if f != "name" and (isinstance(v, bool) or not isinstance(v, (int, float))):
                raise SystemFileError(f"{where}.{f}: must be a number; got {v!r}")
        try:
            area = Area(**{**raw, "name": str(raw.get("name", f"area{i + 1}"))})
        except SystemFileError as exc:   # name the file and the area, not just "Area"
            raise SystemFileError(where + str(exc)[len("Area"):]) from None
        areas.append(area)
    ties = data["tie_lines"]
    if not isinstance(ties, dict) or "coefficients" not in ties:
        raise SystemFileError(f"{src}: tie_lines.coefficients: missing field")
    bad = sorted(set(ties) - {"coefficients", "unit"})
    if bad:
        raise SystemFileError(f"{src}: tie_lines: unknown key {bad[0]!r}")
    scale = data.get("tie_line_scale", "2pi")
    if scale == "2pi":
        scale = 2 * math.pi
    elif isinstance(scale, bool) or not isinstance(scale, (int, float)):
        raise SystemFileError(f"{src}: tie_line_scale: must be a number or '2pi'; got {scale!r}")
    return PowerSystem(
        areas, ties["coefficients"], tie_line_scale=scale,
        ace_bias=data.get("ace_bias", "published"),
        nominal_frequency=data.get("nominal_frequency", 50.0),
        name=str(data["name"]), source=src,
    )
