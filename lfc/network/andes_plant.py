"""A nonlinear network plant: an ANDES time-domain simulation behind :class:`lfc.sim.Plant`.

The plant is a power-flow-initialised ANDES case (by default the IEEE 39-bus system bundled
with ANDES: 10 GENROU machines with TGOV1N governors, IEEEX1 exciters and IEEEST
stabilisers) regrouped into control areas by a grouping file (:mod:`lfc.network.grouping`).
The controllers of :mod:`lfc.control` run on it unchanged: the plant measures, per area,

- Δf_i: the centre-of-inertia frequency deviation of the area's machines,
  f0 (Σ_k M_k ω_k / Σ_k M_k − 1) [Hz];
- ΔPtie_i: the change of the net active power leaving the area through its tie lines, each
  line measured at its own end (``Line.a1.e`` / ``Line.a2.e``) [pu of S_b];
- ΔPm_i = Σ_k Δτ_m,k (TGOV1N output) and ΔPg_i = Σ_k Δ(valve position) (TGOV1N lag state);
- ACE_i = ΔPtie_i + β_i Δf_i (3.11), with β_i of the equivalent model
  (:func:`lfc.network.equivalent.equivalent_system`), computed outside ANDES;
- Σ_j T_ij Δf_j with the equivalent T_ij, for the model-based controllers.

Inputs: the area's ΔPc_i enters the governors as TGOV1N ``paux0`` (system base, added after
the droop), shared by droop share (1/R_k)/Σ(1/R); the area's ΔPL_i changes the constant-power
loads of the area (PQ ``Ppf``) in proportion to their base-case power.

Stepping: ANDES integrates with the implicit trapezoidal rule at the fixed step ``dt``. Every
plant step is one call of ``TDS.run`` whose end time is ANDES's own current time plus ``dt``
(an end time computed as k·dt can fall a rounding error past ANDES's accumulated time, and the
resulting near-zero step fails); the return value of every call is checked. ANDES cannot
rewind, so :meth:`AndesPlant.reset` re-loads the case (about 1.5 s).

ANDES generates numerical code on first use (about 5-10 s). It is kept in
``<repository>/build/andes/pycode`` (or ``code_cache``), never in the user's home.
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from .._validation import InvalidParameterError, check_positive
from ..sim.plant import Measurement, Plant, SimulationDiverged
from .equivalent import NetworkData, equivalent_system, tie_stiffness
from .grouping import Grouping, load_grouping

__all__ = ["AndesPlant", "default_code_cache"]


def default_code_cache() -> Path:
    """``<repository>/build/andes/pycode``: ANDES's generated code, inside the build folder."""
    return Path(__file__).resolve().parents[2] / "build" / "andes" / "pycode"


class AndesPlant(Plant):
    """An ANDES network grouped into control areas, as an :class:`lfc.sim.Plant`.

    Parameters
    ----------
    grouping : Grouping or str or Path
        The grouping (or its TOML file), e.g. ``data/systems/ieee39_three_area.toml``. It is
        checked against the case's buses and lines before any simulation.
    code_cache : str or Path, optional
        Folder for ANDES's generated code; default :func:`default_code_cache`.
    divergence_bound : float, default 1e3
        A recorded signal beyond this magnitude raises :class:`lfc.sim.SimulationDiverged`.

    Attributes
    ----------
    n_areas : int
    dt : float
        Plant step = ANDES step [s] (the grouping's ``network.dt``).
    equivalent : PowerSystem
        The equivalent LFC model (:func:`~lfc.network.equivalent.equivalent_system`) at the
        power-flow operating point.
    network_data : NetworkData
    bias : ndarray (n_areas,)
        β of the ACE [pu/Hz].
    andes_system : andes.System
        The ANDES system being simulated (re-created by :meth:`reset`).
    """

    def __init__(self, grouping, *, code_cache=None, divergence_bound: float = 1e3):
        if isinstance(grouping, (str, Path)):
            grouping = load_grouping(grouping)
        elif not isinstance(grouping, Grouping):
            raise InvalidParameterError("The 'grouping' parameter of AndesPlant must be a "
                                        "Grouping or the "
                                        f"path of a grouping file. Got "
                                        f"{type(grouping).__name__} instead.")
        self.grouping = grouping
        self.n_areas = grouping.n_areas
        self.dt = check_positive(grouping.dt, "dt", "AndesPlant")
        self.divergence_bound = check_positive(divergence_bound, "divergence_bound",
                                               "AndesPlant")
        self.code_cache = Path(code_cache) if code_cache is not None else default_code_cache()
        self.andes_system = None
        self._load()
        self.network_data = self._network_data()
        self.equivalent = equivalent_system(self.network_data, grouping.turbine_rule,
                                            name=f"{grouping.name} equivalent")
        self.bias = self.equivalent.bias
        self._ties = self.equivalent.tie_coefficients

    # -- ANDES -------------------------------------------------------------------------------
    def _load(self) -> None:
        """Load the case, check the grouping, solve the power flow and initialise the TDS."""
        import andes

        logging.getLogger("andes").setLevel(logging.ERROR)
        self.code_cache.mkdir(parents=True, exist_ok=True)
        g = self.grouping
        case = andes.get_case(g.case)
        ss = andes.load(case, setup=False, no_output=True, default_config=True,
                        pycode_path=str(self.code_cache))
        if ss is None:
            raise RuntimeError(f"andes could not load case {g.case!r}")
        g.check_against(ss.Bus.idx.v, zip(ss.Line.bus1.v, ss.Line.bus2.v))
        if g.load_model == "constant_power":
            ss.PQ.config.p2p, ss.PQ.config.p2i, ss.PQ.config.p2z = 1.0, 0.0, 0.0
            ss.PQ.config.q2q, ss.PQ.config.q2i, ss.PQ.config.q2z = 1.0, 0.0, 0.0
            ss.PQ.config.pq2z = 0
        ss.setup()
        if g.disable_events:
            for name in ("Toggle", "Fault", "Alter"):
                model = getattr(ss, name)
                if model.n:                  # off, and its switch time out of reach
                    model.u.v[:] = 0.0
                    model.t.v[:] = 1e9
        if not ss.PFlow.run():
            raise RuntimeError(f"power flow of {g.case!r} did not converge")
        tds = ss.TDS.config
        tds.tstep, tds.fixt = self.dt, 1
        tds.no_tqdm, tds.save_every, tds.criteria = 1, 0, 0
        tds.tf = 0.0
        ss.TDS.init()
        if not ss.TDS.initialized:
            raise RuntimeError(f"ANDES time-domain initialisation of {g.case!r} failed")
        self.andes_system = ss
        self._index(ss)

    def _index(self, ss) -> None:
        """Area membership of machines, governors, loads and tie lines; base-case values."""
        area_of = self.grouping.area_of()
        gen_bus = np.array(ss.GENROU.bus.v, dtype=int)
        self._gen_area = np.array([area_of[b] for b in gen_bus])
        syn = list(ss.GENROU.idx.v)
        gov_gen = np.array([syn.index(s) for s in ss.TGOV1N.syn.v])
        self._gov_area = self._gen_area[gov_gen]
        self._gov_gen = gov_gen
        self._gov_sum = np.zeros((len(gov_gen), self.n_areas))   # governor -> area sums
        self._gov_sum[np.arange(len(gov_gen)), self._gov_area] = 1.0
        missing = sorted(set(range(self.n_areas)) - set(self._gov_area))
        if missing:
            raise ValueError(f"{self.grouping.source}: area[{missing[0]}]: has no governed "
                             f"machine (TGOV1N)")
        load_area = np.array([area_of[b] for b in ss.PQ.bus.v])
        missing = sorted(set(range(self.n_areas)) - set(load_area))
        if missing:
            raise ValueError(f"{self.grouping.source}: area[{missing[0]}]: has no load (PQ)")
        self._load_area = load_area
        self._p_load0 = ss.PQ.Ppf.v.copy()
        # ΔPL_i shared by base-case load: column i of (n_loads, n_areas)
        share = np.zeros((len(load_area), self.n_areas))
        for i in range(self.n_areas):
            k = load_area == i
            share[k, i] = self._p_load0[k] / self._p_load0[k].sum()
        self._load_share = share
        gain = 1.0 / ss.TGOV1N.R.v
        share = np.zeros((len(gain), self.n_areas))
        for i in range(self.n_areas):
            k = self._gov_area == i
            share[k, i] = gain[k] / gain[k].sum()
        self._control_share = share
        lines = list(zip(ss.Line.bus1.v, ss.Line.bus2.v))
        self._tie_index, self._tie_sign_from = [], np.zeros((len(self.grouping.tie_lines),
                                                              self.n_areas))
        self._tie_sign_to = np.zeros_like(self._tie_sign_from)
        for k, (a, b) in enumerate(self.grouping.tie_lines):
            j = lines.index((a, b)) if (a, b) in lines else lines.index((b, a))
            a, b = lines[j]
            self._tie_index.append(j)
            self._tie_sign_from[k, area_of[a]] = 1.0   # a1.e: power leaving bus a into the line
            self._tie_sign_to[k, area_of[b]] = 1.0     # a2.e: power leaving bus b into the line
        self._tie_index = np.array(self._tie_index)
        self._mass = np.zeros((len(gen_bus), self.n_areas))
        for i in range(self.n_areas):
            k = self._gen_area == i
            self._mass[k, i] = ss.GENROU.M.v[k] / ss.GENROU.M.v[k].sum()
        self._f0 = float(ss.config.freq)
        self._t = 0.0
        self._inputs_set = False
        self._base = None
        self._base = self._raw()

    def _raw(self) -> np.ndarray:
        """(ΔPg, ΔPm, Δf, ΔPtie) per area, (4, n_areas), relative to the base case."""
        ss = self.andes_system
        gov = ss.TGOV1N
        valve = gov.LAG_y.v @ self._gov_sum
        mech = gov.pout.v @ self._gov_sum
        df = self._f0 * (ss.GENROU.omega.v @ self._mass - 1.0)
        line = ss.Line
        tie = (line.a1.e[self._tie_index] @ self._tie_sign_from
               + line.a2.e[self._tie_index] @ self._tie_sign_to)
        raw = np.stack([valve, mech, df, tie])
        # Δf is a deviation already; the others are taken from the initialised base case.
        return raw if self._base is None else raw - self._base * [[1.0], [1.0], [0.0], [1.0]]

    def _network_data(self) -> NetworkData:
        ss = self.andes_system
        gov = ss.TGOV1N
        bus = list(ss.Bus.idx.v)
        area_of = self.grouping.area_of()
        v, theta = ss.Bus.v.v, ss.Bus.a.v
        line = ss.Line
        ends, stiff = [], []
        for j in self._tie_index:
            a, b = bus.index(line.bus1.v[j]), bus.index(line.bus2.v[j])
            ends.append((area_of[line.bus1.v[j]], area_of[line.bus2.v[j]]))
            stiff.append(float(tie_stiffness(v[a], v[b], theta[a], theta[b], line.x.v[j])))
        machine_gov = np.full(ss.GENROU.n, -1)
        machine_gov[self._gov_gen] = np.arange(gov.n)
        if np.any(machine_gov < 0):
            raise ValueError(f"{self.grouping.source}: every GENROU of {self.grouping.case!r} "
                             f"needs a TGOV1N governor")
        return NetworkData(
            machine_area=self._gen_area, starting_time=ss.GENROU.M.v.copy(),
            damping=ss.GENROU.D.v.copy(), droop=gov.R.v[machine_gov].copy(),
            governor_time_constant=gov.T1.v[machine_gov].copy(),
            turbine_lead=gov.T2.v[machine_gov].copy(), turbine_lag=gov.T3.v[machine_gov].copy(),
            tie_areas=np.array(ends), tie_stiffness=np.array(stiff),
            nominal_frequency=float(ss.config.freq), area_names=self.grouping.area_names)

    # -- Plant interface ---------------------------------------------------------------------
    def reset(self) -> None:
        if self._t > 0.0 or self._inputs_set:
            self._load()

    def measure(self) -> Measurement:
        raw = self._raw()
        dpg, dpm, df, dptie = raw
        return Measurement(df=df, dPtie=dptie, ace=dptie + self.bias * df, dPm=dpm, dPg=dpg,
                           neighbour_df=df @ self._ties.T)

    def area_control_error(self, df, dptie):
        return dptie + self.bias * df

    def apply(self, control=None, load=None) -> None:
        """Set the inputs ANDES holds from now on, without stepping.

        Parameters
        ----------
        control : array_like (n_areas,), optional
            ΔPc per area [pu]; the governors' ``paux0`` are set to their droop shares of it.
        load : array_like (n_areas,), optional
            ΔPL per area [pu]; each constant-power load of the area takes its base-case
            share of it (``Ppf``).
        """
        ss = self.andes_system
        self._inputs_set = True
        if control is not None:
            ss.TGOV1N.paux0.v[:] = self._control_share @ np.asarray(control, dtype=float)
        if load is not None:
            ss.PQ.Ppf.v[:] = self._p_load0 + self._load_share @ np.asarray(load, dtype=float)

    def advance(self, control: np.ndarray, loads: np.ndarray) -> np.ndarray:
        ss = self.andes_system
        self.apply(control=control)
        out = np.empty((len(loads), 4, self.n_areas))
        last = None
        for k, load in enumerate(loads):
            if last is None or np.any(load != last):
                self.apply(load=load)
                last = load
            ss.TDS.config.tf = ss.dae.t + self.dt
            if not ss.TDS.run(no_summary=True) or ss.TDS.busted:
                raise SimulationDiverged(f"ANDES step failed at t = "
                                         f"{self._t:.4g} s ({self.describe()})")
            self._t += self.dt
            out[k] = self._raw()
        if not np.all(np.isfinite(out)):
            raise SimulationDiverged(f"ANDES returned non-finite signals by t = {self._t:.4g} s")
        return out

    def describe(self) -> str:
        g = self.grouping
        return (f"ANDES {g.case} as {g.name} ({self.n_areas} areas, "
                f"{len(g.tie_lines)} tie lines), trapezoidal dt = {self.dt:g} s, "
                f"{g.load_model.replace('_', '-')} loads")
