"""Load disturbances ΔPL(t): steps, the sequence of Table 3.6, seeded noise, and the
renewable profiles of :mod:`lfc.sim.renewables` (PV and wind, re-exported here).

A disturbance is a deterministic function of time returning one load change per area,
``sample(t) -> ndarray (len(t), n_areas)`` [pu]. Disturbances compose with ``+``. Random
disturbances take an explicit seed and are reproducible for any time grid: the value in a
hold interval depends only on the seed and the interval's index.
"""

from __future__ import annotations

import numpy as np

from numbers import Integral, Real

from .._validation import Array, Interval, StrOptions, require, validate_parameters

from .disturbance_base import _N_AREAS, _TIME, MAX_NOISE_INTERVALS, Disturbance, Sum, _times
from .renewables import PhotovoltaicProfile, WindProfile, photovoltaic, wind

__all__ = ["Disturbance", "Sum", "Step", "Sequence", "Noise", "Zero", "step", "sequence",
           "noise", "MAX_NOISE_INTERVALS", "PhotovoltaicProfile", "WindProfile",
           "photovoltaic", "wind"]

class Zero(Disturbance):
    """No load change."""

    _parameter_constraints = {"n_areas": [_N_AREAS]}

    def __init__(self, n_areas: int):
        self.n_areas = validate_parameters(self._parameter_constraints, {"n_areas": n_areas},
                                           "Zero")["n_areas"]

    def sample(self, t) -> np.ndarray:
        return np.zeros((np.size(t), self.n_areas))

    def describe(self) -> str:
        return "no disturbance"


class Step(Disturbance):
    """Load steps ΔPL_i(t) = amplitude_i for t >= t0, else 0 (Secs. 3.5, 4.5).

    Parameters
    ----------
    amplitudes : float or array_like (n_areas,)
        Step size per area [pu], finite (NaN, inf and strings are refused).
    t0 : float, default 0
        Step time [s], finite.
    """

    _parameter_constraints = {"amplitudes": [Array((None,), scalar=True)], "t0": [_TIME]}

    def __init__(self, amplitudes, t0: float = 0.0):
        v = validate_parameters(self._parameter_constraints,
                                {"amplitudes": amplitudes, "t0": t0},
                                "step")
        require(len(v["amplitudes"]) >= 1, "amplitudes", "step", "one value per area",
                amplitudes)
        self.amplitudes, self.t0 = v["amplitudes"], v["t0"]
        self.n_areas = len(self.amplitudes)

    def sample(self, t) -> np.ndarray:
        t = _times(t, "step.sample")
        return np.where((t >= self.t0)[:, None], self.amplitudes[None, :], 0.0)

    def describe(self) -> str:
        amps = ", ".join(f"{a:g}" for a in self.amplitudes)
        return f"step [{amps}] pu at t = {self.t0:g} s"


class Sequence(Disturbance):
    """Piecewise-constant load sequence, e.g. Table 3.6: one row of loads per period.

    Parameters
    ----------
    table : array_like (n_segments, n_areas)
        ΔPL of each area during each segment [pu], finite. Table 3.6 prints areas as rows;
        pass its transpose. A 1-D table is one segment.
    period : float
        Duration of each segment [s] (60 s in Table 3.6), in [1e-6, 1e9].
    t0 : float, default 0
        Start of the first segment, finite. After the last segment the last row is held.
    """

    _parameter_constraints = {"table": [Array((None, None), scalar=True)],
                              "period": [Interval(Real, 1e-6, 1e9, closed="both")],
                              "t0": [_TIME]}

    def __init__(self, table, period: float, t0: float = 0.0):
        if np.ndim(table) == 1 and not isinstance(table, str):
            table = [table]
        v = validate_parameters(self._parameter_constraints,
                                {"table": table, "period": period, "t0": t0}, "sequence")
        require(v["table"].size >= 1, "table", "sequence",
                "a non-empty array (n_segments, n_areas)", table)
        self.table, self.period, self.t0 = v["table"], v["period"], v["t0"]
        self.n_areas = self.table.shape[1]

    def sample(self, t) -> np.ndarray:
        t = _times(t, "sequence.sample")
        index = np.floor(np.clip((t - self.t0) / self.period, -1.0, len(self.table)) + 1e-9)
        index = index.astype(int)
        out = self.table[np.clip(index, 0, len(self.table) - 1)]
        out[t < self.t0] = 0.0
        return out

    def describe(self) -> str:
        return (f"sequence of {len(self.table)} load levels, {self.period:g} s each, "
                f"from t = {self.t0:g} s")


class Noise(Disturbance):
    """Seeded random load noise, bounded by ``max_amplitude`` (Sec. 4.5, Table 4.3).

    Distribution: in each hold interval ``[t0 + k h, t0 + (k + 1) h)`` every area's load is an
    independent draw, uniform on ``[-max_amplitude, +max_amplitude]`` (``"uniform"``), or
    Gaussian with standard deviation ``max_amplitude / 3`` clipped to ±``max_amplitude``
    (``"gaussian"``). The draw for interval k is row k of
    ``numpy.random.default_rng(seed)`` drawing an array (n_intervals, n_areas), so it depends
    only on the seed and k, never on the simulation step.

    Parameters
    ----------
    max_amplitude : float or array_like (n_areas,)
        Bound of the noise per area [pu] ("maximum 0.1 pu", Sec. 4.5), finite, >= 0.
    seed : int
        Random seed, >= 0.
    n_areas : int
        Number of areas, >= 1.
    hold_time : float, default 0.1
        Zero-order hold of each draw [s], in [1e-6, 1e9].
    t0 : float, default 0
        Start time of the noise, finite.
    distribution : {"uniform", "gaussian"}

    Sampling more than :data:`MAX_NOISE_INTERVALS` hold intervals raises ``ValueError``
    before allocating.
    """

    _parameter_constraints = {
        "max_amplitude": [Array(("n_areas",), scalar=True,
                                element=Interval(Real, 0, None, closed="left"))],
        "seed": [Interval(Integral, 0, None, closed="left")],
        "n_areas": [_N_AREAS],
        "hold_time": [Interval(Real, 1e-6, 1e9, closed="both")],
        "t0": [_TIME],
        "distribution": [StrOptions({"uniform", "gaussian"})],
    }

    def __init__(self, max_amplitude, seed: int, n_areas: int, hold_time: float = 0.1,
                 t0: float = 0.0, distribution: str = "uniform"):
        n = validate_parameters(self._parameter_constraints, {"n_areas": n_areas},
                                "noise")["n_areas"]
        v = validate_parameters(self._parameter_constraints,
                                dict(max_amplitude=max_amplitude, seed=seed, hold_time=hold_time,
                                     t0=t0, distribution=distribution),
                                "noise", dims={"n_areas": n})
        self.n_areas = n
        self.max_amplitude = v["max_amplitude"]
        self.seed, self.hold_time, self.t0 = v["seed"], v["hold_time"], v["t0"]
        self.distribution = v["distribution"]
        self._cache = np.zeros((0, self.n_areas))

    def _draws(self, count: int) -> np.ndarray:
        require(count <= MAX_NOISE_INTERVALS, "t", "noise.sample",
                f"at most {MAX_NOISE_INTERVALS} hold intervals of {self.hold_time:g} s after "
                f"t0 = {self.t0:g} s", f"{count} intervals")
        if count > len(self._cache):
            rng = np.random.default_rng(self.seed)
            if self.distribution == "uniform":
                unit = rng.uniform(-1.0, 1.0, size=(count, self.n_areas))
            else:
                unit = np.clip(rng.standard_normal((count, self.n_areas)) / 3.0, -1.0, 1.0)
            self._cache = unit
        return self._cache[:count]

    def sample(self, t) -> np.ndarray:
        t = _times(t, "noise.sample")
        index = np.floor((t - self.t0) / self.hold_time + 1e-9)
        require(np.all(index < MAX_NOISE_INTERVALS), "t", "noise.sample",
                f"at most {MAX_NOISE_INTERVALS} hold intervals of {self.hold_time:g} s after "
                f"t0 = {self.t0:g} s", t.max(initial=self.t0))
        index = index.astype(int)
        active = index >= 0
        out = np.zeros((len(t), self.n_areas))
        if np.any(active):
            draws = self._draws(int(index[active].max()) + 1)
            out[active] = draws[index[active]] * self.max_amplitude
        return out

    def describe(self) -> str:
        amps = ", ".join(f"{a:g}" for a in self.max_amplitude)
        return (f"{self.distribution} noise |ΔPL| <= [{amps}] pu, hold {self.hold_time:g} s, "
                f"seed {self.seed}")

    @property
    def seeds(self) -> list[int]:
        return [self.seed]


def step(amplitudes, t0: float = 0.0) -> Step:
    """Load steps of ``amplitudes`` [pu] per area at ``t0`` [s]; see :class:`Step`."""
    return Step(amplitudes, t0)


def sequence(table, period: float, t0: float = 0.0) -> Sequence:
    """Piecewise-constant load sequence (Table 3.6); see :class:`Sequence`."""
    return Sequence(table, period, t0)


def noise(max_amplitude, seed: int, n_areas: int, hold_time: float = 0.1, t0: float = 0.0,
          distribution: str = "uniform") -> Noise:
    """Seeded bounded load noise; see :class:`Noise` for the exact distribution."""
    return Noise(max_amplitude, seed, n_areas, hold_time, t0, distribution)
