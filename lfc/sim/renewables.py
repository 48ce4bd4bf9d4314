"""Renewable-generation disturbances: photovoltaic output with cloud transients, and wind.

Generation that the schedule does not foresee appears to load-frequency control as a load
change of the opposite sign, so each profile returns ΔPL_i(t) = −(P_i(t) − P_i(t0)): the
unscheduled part of the plant's output, relative to its value at the start ``t0`` [pu].
Both profiles are seeded and, like :class:`~lfc.sim.disturbance.Noise`, reproducible for any
time grid: their random parts live on a fixed internal grid of ``hold_time`` seconds and
depend only on the seed and the grid index. They subclass
:class:`~lfc.sim.disturbance.Disturbance` and compose with ``+`` with every other disturbance.
(They live here, not in :mod:`lfc.sim.disturbance`, so that the import graph stays acyclic.)
"""

from __future__ import annotations

from numbers import Integral, Real

import numpy as np

from .._validation import Array, Interval, require, validate_parameters
from .disturbance_base import _N_AREAS, _TIME, MAX_NOISE_INTERVALS, Disturbance, _times

__all__ = ["PhotovoltaicProfile", "WindProfile", "photovoltaic", "wind"]

_SEED = Interval(Integral, 0, None, closed="left")
_POSITIVE = Interval(Real, 0, None, closed="neither")
_FRACTION = Interval(Real, 0, 1, closed="both")
_CAPACITY = Array(("n_areas",), element=Interval(Real, 0, None, closed="left"), scalar=True)


def _validated(cls, owner: str, n_areas, **params) -> dict:
    """``n_areas`` first (it sizes the arrays), then every other parameter of ``cls``."""
    n = validate_parameters({"n_areas": [_N_AREAS]}, {"n_areas": n_areas}, owner)["n_areas"]
    out = validate_parameters(cls._parameter_constraints, params, owner, dims={"n_areas": n})
    out["n_areas"] = n
    return out


class PhotovoltaicProfile(Disturbance):
    """PV output: a clear-sky ramp attenuated by seeded cloud transients.

    Clear sky: over the minutes of an LFC study the clear-sky output is a ramp (the morning or
    evening flank of the daily bell, e.g. the Haurwitz clear-sky irradiance):

        P_cs,i(t) = C_i [s0 + (s1 − s0) clip((t − t0) / T_ramp, 0, 1)].

    Clouds: shadows pass as a Poisson process of rate λ [1/s] in each area (independent
    areas). Shadow k has duration d_k ~ Exp(mean ``cloud_duration``), depth (opacity)
    δ_k ~ U(0.5, 1)·``cloud_depth`` and linear edges of ``edge_time`` seconds (the time a
    cloud edge takes to cross the plant). The attenuation is
    a_i(t) = clip(1 − Σ_k δ_k φ_k(t), 0, 1), with φ_k the unit trapezoid of shadow k, and
    P_i(t) = P_cs,i(t) a_i(t). Event model after Lave & Kleissl, "Solar variability of four
    sites across the state of Colorado", Renewable Energy 35 (2010), and the edge-crossing
    ramps of Marcos et al., "Power output fluctuations in large scale PV plants", Progress
    in Photovoltaics 19 (2011). ΔPL_i(t) = −(P_i(t) − P_i(t0)).

    Parameters
    ----------
    capacity : float or array_like (n_areas,)
        PV capacity C_i per area [pu]; 0 means no PV in that area.
    seed : int
    n_areas : int
    start_level, end_level : float in [0, 1], default 0.2, 0.8
        Clear-sky output s0, s1 as fractions of capacity at the start and end of the ramp.
    ramp_time : float, default 600
        T_ramp [s].
    cloud_rate : float, default 1/60
        λ, shadows per second per area (0 disables clouds).
    cloud_duration : float, default 20
        Mean shadow duration [s].
    cloud_depth : float in [0, 1], default 0.7
        Largest opacity.
    edge_time : float, default 5
        Duration of each shadow edge [s].
    t0 : float, default 0
    """

    _parameter_constraints = {
        "capacity": [_CAPACITY], "seed": [_SEED], "start_level": [_FRACTION],
        "end_level": [_FRACTION], "ramp_time": [_POSITIVE],
        "cloud_rate": [Interval(Real, 0, None, closed="left")], "cloud_duration": [_POSITIVE],
        "cloud_depth": [_FRACTION], "edge_time": [_POSITIVE], "t0": [_TIME],
    }

    def __init__(self, capacity, seed: int, n_areas: int, *, start_level: float = 0.2,
                 end_level: float = 0.8, ramp_time: float = 600.0, cloud_rate: float = 1 / 60,
                 cloud_duration: float = 20.0, cloud_depth: float = 0.7, edge_time: float = 5.0,
                 t0: float = 0.0):
        v = _validated(type(self), "photovoltaic", n_areas, capacity=capacity, seed=seed,
                       start_level=start_level, end_level=end_level, ramp_time=ramp_time,
                       cloud_rate=cloud_rate, cloud_duration=cloud_duration,
                       cloud_depth=cloud_depth, edge_time=edge_time, t0=t0)
        for name, value in v.items():
            setattr(self, name, value)

    def _shadows(self, horizon: float):
        """Start, duration and depth of the shadows starting before ``horizon`` [s after t0],
        each (n_events, n_areas); a prefix of one seeded stream, so longer horizons only
        append events."""
        count = 16
        while True:
            u = np.random.default_rng(self.seed).random((count, self.n_areas, 3))
            start = np.cumsum(-np.log1p(-u[:, :, 0]) / self.cloud_rate, axis=0)
            if np.all(start[-1] > horizon):
                break
            count *= 2
            require(count <= MAX_NOISE_INTERVALS, "t", "photovoltaic.sample",
                    f"a time span with at most {MAX_NOISE_INTERVALS} cloud shadows", horizon)
        duration = -np.log1p(-u[:, :, 1]) * self.cloud_duration
        depth = (0.5 + 0.5 * u[:, :, 2]) * self.cloud_depth
        return start, duration, depth

    def output(self, t) -> np.ndarray:
        """PV output P_i(t) [pu], shape (len(t), n_areas)."""
        t = _times(t, "photovoltaic.output")
        s = np.clip((t - self.t0) / self.ramp_time, 0.0, 1.0)
        clear = (self.start_level + (self.end_level - self.start_level) * s)[:, None]
        attenuation = np.ones((len(t), self.n_areas))
        if self.cloud_rate > 0 and len(t):
            tau = t - self.t0
            start, duration, depth = self._shadows(max(float(tau.max()), 0.0))
            e = self.edge_time
            for k in range(len(start)):
                # unit trapezoid: rises over [s, s+e], holds d, falls over [s+e+d, s+2e+d]
                rise = np.clip((tau[:, None] - start[k]) / e, 0.0, 1.0)
                fall = np.clip((tau[:, None] - start[k] - e - duration[k]) / e, 0.0, 1.0)
                attenuation -= depth[k] * (rise - fall)
            attenuation = np.clip(attenuation, 0.0, 1.0)
        return clear * attenuation * self.capacity

    def sample(self, t) -> np.ndarray:
        t = _times(t, "photovoltaic.sample")
        out = -(self.output(t) - self.output([self.t0]))
        out[t < self.t0] = 0.0
        return out

    def describe(self) -> str:
        caps = ", ".join(f"{c:g}" for c in self.capacity)
        return (f"PV [{caps}] pu, clear-sky ramp {self.start_level:g}->{self.end_level:g} over "
                f"{self.ramp_time:g} s, clouds {self.cloud_rate * 60:g}/min, seed {self.seed}")

    @property
    def seeds(self) -> list[int]:
        return [self.seed]


class WindProfile(Disturbance):
    """Wind-farm output from a turbulent wind speed through a cubic power curve.

    Wind speed: v_i(t) = U + u_i(t), with u_i an Ornstein-Uhlenbeck process of standard
    deviation σ = I·U (turbulence intensity I) and time constant T = L/U, sampled exactly on a
    grid of ``hold_time`` h and held in between:

        u_{k+1} = e^{−h/T} u_k + σ sqrt(1 − e^{−2h/T}) ε_k,   u_0 ~ N(0, σ²),  ε_k ~ N(0, 1).

    Its spectrum matches the Kaimal spectrum of IEC 61400-1 (ed. 3, Annex B),
    S(f) = 4σ²(L/U) / (1 + 6 f L/U)^{5/3}, at zero frequency (the same integral time scale
    L/U), with the Kaimal length L = 8.1·Λ1 = 340.2 m for hub heights above 60 m; it rolls off
    as f^−2 rather than f^−5/3. Power (a generic pitch-regulated turbine, e.g. the NREL 5 MW
    reference: cut-in 3, rated 11.4, cut-out 25 m/s):

        P_i = C_i clip((v³ − v_in³) / (v_r³ − v_in³), 0, 1) for v < v_out, else 0,

    and ΔPL_i(t) = −(P_i(t) − P_i(U)), the deviation from the output scheduled at the mean wind.

    Parameters
    ----------
    capacity : float or array_like (n_areas,)
        Wind capacity C_i per area [pu]; 0 means none.
    seed : int
    n_areas : int
    mean_speed : float, default 9
        U [m/s].
    turbulence_intensity : float, default 0.14
        I (IEC class B reference at 15 m/s is 0.14).
    length_scale : float, default 340.2
        L [m].
    cut_in, rated_speed, cut_out : float, default 3, 11.4, 25
        [m/s].
    hold_time : float, default 0.1
        h [s].
    t0 : float, default 0
    """

    _parameter_constraints = {
        "capacity": [_CAPACITY], "seed": [_SEED], "mean_speed": [_POSITIVE],
        "turbulence_intensity": [Interval(Real, 0, 1, closed="both")],
        "length_scale": [_POSITIVE], "cut_in": [Interval(Real, 0, None, closed="left")],
        "rated_speed": [_POSITIVE], "cut_out": [_POSITIVE],
        "hold_time": [Interval(Real, 1e-6, None, closed="left")], "t0": [_TIME],
    }

    def __init__(self, capacity, seed: int, n_areas: int, *, mean_speed: float = 9.0,
                 turbulence_intensity: float = 0.14, length_scale: float = 340.2,
                 cut_in: float = 3.0, rated_speed: float = 11.4, cut_out: float = 25.0,
                 hold_time: float = 0.1, t0: float = 0.0):
        v = _validated(type(self), "wind", n_areas, capacity=capacity, seed=seed,
                       mean_speed=mean_speed, turbulence_intensity=turbulence_intensity,
                       length_scale=length_scale, cut_in=cut_in, rated_speed=rated_speed,
                       cut_out=cut_out, hold_time=hold_time, t0=t0)
        require(v["cut_in"] < v["rated_speed"] < v["cut_out"], "rated_speed", "wind",
                f"between cut_in = {v['cut_in']:g} and cut_out = {v['cut_out']:g} m/s",
                rated_speed)
        for name, value in v.items():
            setattr(self, name, value)
        self._cache = np.zeros((0, self.n_areas))

    @property
    def time_constant(self) -> float:
        """T = L / U [s]."""
        return self.length_scale / self.mean_speed

    def _turbulence(self, count: int) -> np.ndarray:
        """u_k for k < count, (count, n_areas); a prefix of one seeded stream."""
        require(count <= MAX_NOISE_INTERVALS, "t", "wind.sample",
                f"within {MAX_NOISE_INTERVALS} hold intervals of t0", count)
        if count > len(self._cache):
            n = min(max(count, 2 * len(self._cache)), MAX_NOISE_INTERVALS)
            eps = np.random.default_rng(self.seed).standard_normal((n, self.n_areas))
            sigma = self.turbulence_intensity * self.mean_speed
            a = np.exp(-self.hold_time / self.time_constant)
            u = np.empty_like(eps)
            u[0] = sigma * eps[0]
            gain = sigma * np.sqrt(1.0 - a * a)
            for k in range(1, n):
                u[k] = a * u[k - 1] + gain * eps[k]
            self._cache = u
        return self._cache[:count]

    def power(self, speed) -> np.ndarray:
        """Power curve: output per unit capacity at wind speed ``speed`` [m/s]."""
        v = np.asarray(speed, dtype=float)
        cubic = (v ** 3 - self.cut_in ** 3) / (self.rated_speed ** 3 - self.cut_in ** 3)
        return np.where(v < self.cut_out, np.clip(cubic, 0.0, 1.0), 0.0)

    def speed(self, t) -> np.ndarray:
        """Wind speed v_i(t) [m/s], shape (len(t), n_areas)."""
        t = _times(t, "wind.speed")
        index = np.floor((t - self.t0) / self.hold_time + 1e-9).astype(int)
        active = index >= 0
        out = np.full((len(t), self.n_areas), self.mean_speed)
        if np.any(active):
            u = self._turbulence(int(index[active].max()) + 1)
            out[active] += u[index[active]]
        return out

    def sample(self, t) -> np.ndarray:
        t = _times(t, "wind.sample")
        out = -(self.power(self.speed(t)) - self.power(self.mean_speed)) * self.capacity
        out[t < self.t0] = 0.0
        return out

    def describe(self) -> str:
        caps = ", ".join(f"{c:g}" for c in self.capacity)
        return (f"wind [{caps}] pu, U = {self.mean_speed:g} m/s, I = "
                f"{self.turbulence_intensity:g}, OU T = {self.time_constant:.3g} s, "
                f"seed {self.seed}")

    @property
    def seeds(self) -> list[int]:
        return [self.seed]


def photovoltaic(capacity, seed: int, n_areas: int, **options) -> PhotovoltaicProfile:
    """PV with a clear-sky ramp and cloud transients; see :class:`PhotovoltaicProfile`."""
    return PhotovoltaicProfile(capacity, seed, n_areas, **options)


def wind(capacity, seed: int, n_areas: int, **options) -> WindProfile:
    """Wind output with Ornstein-Uhlenbeck (Kaimal time scale) turbulence; see
    :class:`WindProfile`."""
    return WindProfile(capacity, seed, n_areas, **options)
