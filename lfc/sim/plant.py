"""The plant interface, the measurement a controller sees, and the exact linear plant.

The plant sits behind a small interface, :class:`Plant`, so that the same controllers run
against other plants (an identified model, or a nonlinear network). A plant advances by one
step ``dt`` under a held control ΔPc and load ΔPL and reports a :class:`Measurement`.
:class:`LinearPlant` is the linear N-area model of :mod:`lfc.model.system`, advanced
exactly by its zero-order-hold discretisation.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from .._validation import Array, check_positive, require, validate_parameters
from ..model.discretise import zoh
from ..model.system import PowerSystem, area_control_error

__all__ = ["Measurement", "Plant", "LinearPlant", "SimulationDiverged", "RECORD_SIGNALS",
           "IntervalMean", "interval_mean"]


class Measurement(NamedTuple):
    """What a load-frequency controller may measure, one value per area.

    Attributes
    ----------
    df : ndarray (n_areas,)
        Frequency deviation Δf_i [Hz].
    dPtie : ndarray (n_areas,)
        Net tie-line power deviation out of area i, ΔP_tie,i [pu], eq. (3.10).
    ace : ndarray (n_areas,)
        Area control error ACE_i = ΔP_tie,i + β_i Δf_i [pu], eq. (3.11).
    dPm : ndarray (n_areas,)
        Mechanical (prime-mover) power deviation ΔP_m,i [pu].
    dPg : ndarray (n_areas,)
        Governor output deviation ΔP_g,i [pu].
    neighbour_df : ndarray (n_areas,)
        Tie-line coupling input Σ_j T_ij Δf_j [pu] seen by each area, the measured
        disturbance of the local model (3.14)-(3.17).
    interval_mean : IntervalMean or None, default None
        The anti-aliased companion: the mean of the recorded signals over the controller
        sample that has just ended, [t − Ts, t] (``None`` at t = 0 and when the simulator
        does not provide it). A sampled signal aliases what moves inside the interval (ΔP
        moves by up to 0.1 pu within a 0.1-s sample after a step); the mean is what the held
        input of a zero-order-hold model stands for.
    """

    df: np.ndarray
    dPtie: np.ndarray
    ace: np.ndarray
    dPm: np.ndarray
    dPg: np.ndarray
    neighbour_df: np.ndarray
    interval_mean: "IntervalMean | None" = None

    def local_state(self, area: int) -> np.ndarray:
        """State of area ``area`` in the order of (3.14): [ΔPg, ΔPm, Δf, ΔPtie]."""
        return np.array(
            [self.dPg[area], self.dPm[area], self.df[area], self.dPtie[area]]
        )

    def local_states(self) -> np.ndarray:
        """States of all areas, shape (n_areas, 4), each row ordered as (3.14)."""
        return np.column_stack([self.dPg, self.dPm, self.df, self.dPtie])


class IntervalMean(NamedTuple):
    """Means over the controller sample [t − Ts, t] of the signals of a :class:`Measurement`.

    The same fields and units as :class:`Measurement` except ``neighbour_df``, which a plant
    does not record (:data:`RECORD_SIGNALS` and the ACE (3.11)); each is computed by
    :func:`interval_mean` from the plant steps of the interval.
    """

    df: np.ndarray
    dPtie: np.ndarray
    ace: np.ndarray
    dPm: np.ndarray
    dPg: np.ndarray


def interval_mean(samples: np.ndarray) -> np.ndarray:
    """Mean of a signal over an interval from its samples at the interval's plant steps.

    Trapezoidal rule on the equally spaced samples ``samples[0]`` (start of the interval)
    to ``samples[-1]`` (its end): (1/T) ∫ x dt with error O(dt²) for a smooth signal.

    Parameters
    ----------
    samples : ndarray (n_points, ...)
        At least two samples, the first at the start and the last at the end.

    Returns
    -------
    ndarray (...)
    """
    samples = np.asarray(samples, dtype=float)
    if samples.shape[0] < 2:
        raise ValueError("The 'samples' parameter of interval_mean must hold at least 2 "
                         f"samples (start and end). Got {samples.shape[0]} instead.")
    n = samples.shape[0] - 1
    return (samples[1:-1].sum(axis=0) + 0.5 * (samples[0] + samples[-1])) / n


class SimulationDiverged(FloatingPointError):
    """A simulated signal became non-finite or exceeded the divergence bound."""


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
    divergence_bound : float
        A recorded signal whose magnitude exceeds it is reported as
        :class:`SimulationDiverged` (1e6 unless the plant sets its own).
    """

    n_areas: int
    dt: float
    divergence_bound: float = 1e6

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
    """The linear N-area system of :class:`~lfc.model.system.PowerSystem`, stepped exactly.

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
        Bounds (low, high) on the applied ΔPc [pu] with low <= 0 <= high; None disables them.
    divergence_bound : float, default 1e6
        A state whose magnitude exceeds this raises :class:`SimulationDiverged`.

    Attributes
    ----------
    ace_matrix : ndarray (n_areas, 4 n_areas)
        C_ace with ACE = C_ace x, eq. (3.11).

    Raises
    ------
    ValueError
        If the discretised plant is not finite (absurd parameters, e.g. damping 1e300).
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
            low, high = validate_parameters({"control_limits": [Array((2,))]},
                                            {"control_limits": control_limits},
                                            "LinearPlant")["control_limits"]
            require(low <= 0.0 <= high, "control_limits", "LinearPlant",
                    "(low, high) with low <= high and low <= 0 <= high (ΔPc = 0 allowed)",
                    control_limits)
            control_limits = (float(low), float(high))
        self.control_limits = control_limits
        self.divergence_bound = check_positive(divergence_bound, "divergence_bound")
        A, Bc, Bl, C = system.matrices()
        with np.errstate(all="ignore"):
            self._Ad, Bd = zoh(A, np.hstack([Bc, Bl]), self.dt)
        for name, m in (("Ad", self._Ad), ("Bd", Bd)):
            if not np.all(np.isfinite(m)):
                raise ValueError(f"The 'system' parameter of LinearPlant gives a non-finite "
                                 f"discretised plant ({name} has NaN or inf at dt = "
                                 f"{self.dt:g} s); check the area parameters of "
                                 f"{system.name!r} for absurd values.")
        self.ace_matrix = np.ascontiguousarray(C[:self.n_areas])   # ACE = C_ace x (3.11)
        self._Bc, self._Bl = Bd[:, :self.n_areas], Bd[:, self.n_areas:]
        self._AdB = np.hstack([self._Ad, Bd])
        self._z = np.empty(6 * self.n_areas)
        self._bias = system.bias
        self._ties = system.tie_coefficients
        self.x = np.zeros(4 * self.n_areas)

    def reset(self) -> None:
        self.x = np.zeros(4 * self.n_areas)

    def discrete_matrices(self):
        """(Ad, Bc, Bl) of x(k+1) = Ad x(k) + Bc ΔPc(k) + Bl ΔPL(k), the ZOH of (3.12)."""
        return self._Ad.copy(), self._Bc.copy(), self._Bl.copy()

    def measure(self) -> Measurement:
        # Views of the current state are safe: advance() rebinds self.x, never writes into it.
        x = self.x
        x.flags.writeable = False  # a controller must not write into the plant's state
        df, dptie = x[2::4], x[3::4]
        return Measurement(df=df, dPtie=dptie, ace=area_control_error(dptie, df, self._bias), dPm=x[1::4],
                           dPg=x[0::4], neighbour_df=self._ties @ df)

    def area_control_error(self, df, dptie):
        return area_control_error(dptie, df, self._bias)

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
