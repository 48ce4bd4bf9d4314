"""Closed-loop simulation of a plant, a controller and a load disturbance.

The plant sits behind a small interface, :class:`Plant`, so that the same controllers can
later run against other plants (an identified model, or a nonlinear network simulated by
ANDES). A plant advances by one step ``dt`` under a held control ΔPc and load ΔPL and
reports a :class:`~lfc.control.Measurement`. :class:`LinearPlant` is the linear N-area
model of :mod:`lfc.system`, advanced exactly by its zero-order-hold discretisation.

The controller runs every ``controller.sample_time`` seconds, a multiple of ``dt``; its
output is held in between (zero-order hold).
"""

from __future__ import annotations

import time

import numpy as np
import scipy.linalg

from ._validation import check_positive
from .control.base import Controller, Measurement
from .disturbance import Disturbance, Zero
from .system import PowerSystem
from .trace import SIGNALS, Trace

__all__ = ["Plant", "LinearPlant", "simulate", "SimulationDiverged", "zoh_discretise",
           "RECORD_SIGNALS"]


class SimulationDiverged(FloatingPointError):
    """A simulated signal became non-finite or exceeded the divergence bound."""


def zoh_discretise(A: np.ndarray, B: np.ndarray, dt: float):
    """Exact zero-order-hold discretisation ``(Ad, Bd)`` of ``ẋ = A x + B u`` (4.2)-(4.3).

    Uses the block-matrix exponential expm([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]]
    (Van Loan), exact for inputs held constant over each step.
    """
    n, m = B.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = A, B
    phi = scipy.linalg.expm(block * dt)
    return phi[:n, :n], phi[:n, n:]


class Plant:
    """Interface of a simulated plant.

    A plant holds its own state. ``simulate`` calls :meth:`reset` once, then alternates
    :meth:`measure` (at controller samples) and :meth:`advance` (over the steps during which
    the control is held). Records use the order :data:`RECORD_SIGNALS` = (ΔPg, ΔPm, Δf, ΔPtie).

    Attributes
    ----------
    n_areas : int
    dt : float
        Integration step [s].
    """

    n_areas: int
    dt: float

    def reset(self) -> None:
        """Return to the initial (nominal) condition."""
        raise NotImplementedError

    def measure(self) -> Measurement:
        """What the controller measures now."""
        raise NotImplementedError

    def advance(self, control: np.ndarray, loads: np.ndarray) -> np.ndarray:
        """Advance ``len(loads)`` steps of ``dt`` with ΔPc = ``control`` held.

        Parameters
        ----------
        control : ndarray (n_areas,)
        loads : ndarray (n_steps, n_areas)
            ΔPL held over each step.

        Returns
        -------
        ndarray (n_steps, 4, n_areas)
            The signals (ΔPg, ΔPm, Δf, ΔPtie) after each step.
        """
        raise NotImplementedError

    def area_control_error(self, df: np.ndarray, dptie: np.ndarray) -> np.ndarray:
        """ACE = ΔPtie + β Δf (3.11) for signal histories (n_steps, n_areas)."""
        raise NotImplementedError

    def limit_control(self, control: np.ndarray) -> np.ndarray:
        """The ΔPc actually applied (after actuator limits)."""
        return control

    def describe(self) -> str:
        raise NotImplementedError


#: Order of the signals in :meth:`Plant.advance` records.
RECORD_SIGNALS = ("dPg", "dPm", "df", "dPtie")


class LinearPlant(Plant):
    """The linear N-area system of :class:`~lfc.system.PowerSystem`, stepped exactly.

    Between samples the state advances by the exact zero-order-hold discretisation of
    (3.12). Optional nonlinearities:

    - a generation-rate constraint (GRC) ``|dΔPm/dt| <= generation_rate_limit`` [pu/s]: after
      each exact step the change of ΔPm is clipped to ±limit·dt (first-order accurate in dt;
      exact when the constraint is inactive);
    - amplitude limits on ΔPc, ``control_limits = (low, high)`` [pu].

    Parameters
    ----------
    system : PowerSystem
    dt : float, default 0.01
        Plant step [s].
    generation_rate_limit : float or None
        GRC bound [pu/s]; None disables it.
    control_limits : (float, float) or None
        Bounds on the applied ΔPc [pu]; None disables them.
    divergence_bound : float, default 1e6
        A state whose magnitude exceeds this raises :class:`SimulationDiverged`.
    """

    def __init__(self, system: PowerSystem, dt: float = 0.01, *,
                 generation_rate_limit: float | None = None,
                 control_limits: tuple[float, float] | None = None,
                 divergence_bound: float = 1e6):
        if not isinstance(system, PowerSystem):
            raise TypeError(f"The 'system' parameter of LinearPlant must be an "
                            f"lfc.PowerSystem. Got {type(system).__name__} instead.")
        self.system = system
        self.n_areas = system.n_areas
        self.dt = check_positive(dt, "dt", "LinearPlant")
        if generation_rate_limit is not None:
            generation_rate_limit = check_positive(generation_rate_limit,
                                                   "generation_rate_limit", "LinearPlant")
        self.generation_rate_limit = generation_rate_limit
        if control_limits is not None:
            low, high = (float(v) for v in control_limits)
            if not low <= high:
                raise ValueError("The 'control_limits' parameter of LinearPlant must satisfy "
                                 f"low <= high. Got {control_limits!r} instead.")
            control_limits = (low, high)
        self.control_limits = control_limits
        self.divergence_bound = check_positive(divergence_bound, "divergence_bound")
        A, Bc, Bl, _ = system.matrices()
        self._Ad, Bd = zoh_discretise(A, np.hstack([Bc, Bl]), self.dt)
        self._Bc, self._Bl = Bd[:, :self.n_areas], Bd[:, self.n_areas:]
        self._AdB = np.hstack([self._Ad, Bd])
        self._z = np.empty(6 * self.n_areas)
        self._bias = system.bias
        self._ties = system.tie_coefficients
        self.x = np.zeros(4 * self.n_areas)

    def reset(self) -> None:
        self.x = np.zeros(4 * self.n_areas)

    def measure(self) -> Measurement:
        # Views of the current state are safe: advance() rebinds self.x, never writes into it.
        x = self.x
        x.flags.writeable = False  # a controller must not write into the plant's state
        df, dptie = x[2::4], x[3::4]
        return Measurement(df=df, dPtie=dptie, ace=dptie + self._bias * df, dPm=x[1::4],
                           dPg=x[0::4], neighbour_df=self._ties @ df)

    def area_control_error(self, df, dptie):
        return dptie + self._bias * df

    def limit_control(self, control: np.ndarray) -> np.ndarray:
        if self.control_limits is None:
            return control
        return np.clip(control, *self.control_limits)

    def advance(self, control: np.ndarray, loads: np.ndarray) -> np.ndarray:
        Ad = self._Ad
        n = self.n_areas
        if len(loads) == 1 and self.generation_rate_limit is None:
            # One step (a controller sampled every dt): one product [Ad Bc Bl] @ [x; u; ΔPL].
            z = self._z
            z[:4 * n], z[4 * n:5 * n], z[5 * n:] = self.x, control, loads[0]
            self.x = self._AdB @ z
            return self.x.reshape(1, n, 4).transpose(0, 2, 1)
        forcing = loads @ self._Bl.T + self._Bc @ control     # held inputs, all steps at once
        out = np.empty((len(loads), 4 * n))
        x = self.x
        if self.generation_rate_limit is None:
            for k in range(len(loads)):
                x = Ad @ x + forcing[k]
                out[k] = x
        else:
            step = self.generation_rate_limit * self.dt
            pm = slice(1, None, 4)
            for k in range(len(loads)):
                x_new = Ad @ x + forcing[k]
                x_new[pm] = x[pm] + np.clip(x_new[pm] - x[pm], -step, step)
                x = x_new
                out[k] = x
        self.x = x
        # (n_steps, n_areas, 4) -> (n_steps, 4, n_areas) in RECORD_SIGNALS order
        return out.reshape(len(loads), self.n_areas, 4).transpose(0, 2, 1)

    def describe(self) -> str:
        extras = []
        if self.generation_rate_limit is not None:
            extras.append(f"GRC {self.generation_rate_limit:g} pu/s")
        if self.control_limits is not None:
            extras.append(f"ΔPc in [{self.control_limits[0]:g}, {self.control_limits[1]:g}] pu")
        tail = f", {', '.join(extras)}" if extras else ""
        return f"linear {self.system.name}, exact ZOH, dt = {self.dt:g} s{tail}"


def _check_divergence(plant, block: np.ndarray, t: np.ndarray) -> None:
    """Raise if any recorded signal in ``block`` (n, 4, n_areas) is non-finite or too large."""
    bound = getattr(plant, "divergence_bound", 1e6)
    bad = ~np.isfinite(block) | (np.abs(block) > bound)
    if np.any(bad):
        k, s, i = np.argwhere(bad)[0]
        name = RECORD_SIGNALS[s]
        raise SimulationDiverged(
            f"simulation diverged at t = {t[k]:.4g} s: {name} of area {i + 1} reached "
            f"{block[k, s, i]:.4g} ({SIGNALS[name][0]}; bound {bound:g})"
        )


def simulate(system, controller: Controller | None = None,
             disturbance: Disturbance | None = None, t_end: float = 30.0,
             dt: float | None = None, *, plant: Plant | None = None,
             generation_rate_limit: float | None = None,
             control_limits: tuple[float, float] | None = None,
             metadata: dict | None = None) -> Trace:
    """Simulate ``system`` under ``controller`` and a load ``disturbance``, eqs. (3.12)-(3.13).

    The plant is the state-space model (3.12) with ΔPc = w and ΔPL = u of the thesis's
    notation, advanced exactly between samples; the controller closes the loop on the
    measurements of (3.13) (ACE (3.11), Δf, ΔPtie, ΔPm, ΔPg).

    Parameters
    ----------
    system : PowerSystem or None
        The system; a :class:`LinearPlant` is built from it unless ``plant`` is given.
    controller : Controller or None
        None simulates the uncontrolled system (ΔPc = 0, Fig. 3.11).
    disturbance : Disturbance or None
        Load change ΔPL(t); None means no disturbance.
    t_end : float
        Final time [s]. The trace has ``round(t_end / dt) + 1`` samples from t = 0.
    dt : float, default 0.01
        Plant step [s]; the controller's sample time must be a multiple of it.
    plant : Plant, optional
        Any plant implementing :class:`Plant`, used instead of ``system``'s linear plant;
        ``dt``, ``generation_rate_limit`` and ``control_limits`` are then the plant's own
        (passing them too is an error).
    generation_rate_limit, control_limits
        Passed to :class:`LinearPlant`.
    metadata : dict, optional
        Extra entries for ``Trace.metadata`` (e.g. the case name).

    Returns
    -------
    Trace
        Row k holds the state at ``t[k]`` and the control and load applied over
        ``[t[k], t[k] + dt)``.

    Raises
    ------
    SimulationDiverged
        If a state becomes non-finite or exceeds the plant's divergence bound; the message
        names the time and the signal.
    """
    if plant is None:
        plant = LinearPlant(system, 0.01 if dt is None else dt,
                            generation_rate_limit=generation_rate_limit,
                            control_limits=control_limits)
    else:
        given = [name for name, value in (("dt", dt), ("generation_rate_limit",
                 generation_rate_limit), ("control_limits", control_limits)) if value is not None]
        if given:
            raise ValueError(f"The '{given[0]}' parameter of simulate belongs to the plant; "
                             f"with plant=... set it on the plant instead.")
    dt = plant.dt
    t_end = check_positive(t_end, "t_end", "simulate")
    n_areas = plant.n_areas
    if disturbance is None:
        disturbance = Zero(n_areas)
    if disturbance.n_areas != n_areas:
        raise ValueError(f"The 'disturbance' parameter of simulate is for "
                         f"{disturbance.n_areas} areas; the plant has {n_areas}.")
    ratio = 1
    if controller is not None:
        if controller.n_areas != n_areas:
            raise ValueError(f"The 'controller' parameter of simulate serves "
                             f"{controller.n_areas} areas; the plant has {n_areas}.")
        ratio = int(round(controller.sample_time / dt))
        if ratio < 1 or abs(ratio * dt - controller.sample_time) > 1e-9 * max(1.0, ratio):
            raise ValueError(f"controller sample time {controller.sample_time:g} s is not a "
                             f"multiple of the plant step dt = {dt:g} s")
        controller.reset()
    n_steps = int(round(t_end / dt)) + 1
    t = np.arange(n_steps) * dt
    load = disturbance.sample(t)
    record = np.empty((n_steps, 4, n_areas))
    u_applied = np.zeros((n_steps, n_areas))
    u = np.zeros(n_areas)
    start = time.perf_counter()
    plant.reset()
    record[0] = np.stack([getattr(plant.measure(), s) for s in RECORD_SIGNALS])
    # Between controller samples the held control lets the plant advance a block of steps.
    stride = ratio if controller is not None else n_steps
    # Divergence is checked on the recorded rows every `check_every` steps (and at the end),
    # so the check costs little even when the controller runs at every plant step.
    check_every = max(stride, 100)
    checked = 1
    for k0 in range(0, n_steps, stride):
        k1 = min(k0 + stride, n_steps)
        if controller is not None:
            u = plant.limit_control(controller.step(t[k0], plant.measure()))
            controller.applied(u)
        u_applied[k0:k1] = u
        k_end = min(k1, n_steps - 1)
        if k_end > k0:
            record[k0 + 1:k_end + 1] = plant.advance(u, load[k0:k_end])
            if k_end + 1 - checked >= check_every or k_end == n_steps - 1:
                _check_divergence(plant, record[checked:k_end + 1], t[checked:k_end + 1])
                checked = k_end + 1
    wall = time.perf_counter() - start
    meta = {
        "system": getattr(system, "name", None) if system is not None else None,
        "plant": plant.describe(),
        "disturbance": disturbance.describe(),
        "controller": controller.describe() if controller is not None else "none",
        "seeds": list(disturbance.seeds) + list(getattr(controller, "seeds", [])),
        "dt": dt,
        "t_end": float(t[-1]),
        "wall_time": wall,
        "controller_compute_time": float(np.sum(controller.compute_times_)) if controller else 0.0,
    }
    meta.update(metadata or {})
    extras = controller.extras() if controller is not None and hasattr(controller, "extras") else {}
    dpg, dpm, df, dptie = (record[:, s, :] for s in range(4))
    ace = plant.area_control_error(df, dptie)
    return Trace(t, df, dpg, dpm, dptie, ace, u_applied, load, extras=extras, metadata=meta)
