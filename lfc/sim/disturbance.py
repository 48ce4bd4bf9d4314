"""Load disturbances ΔPL(t): steps, the sequence of Table 3.6, and seeded noise.

A disturbance is a deterministic function of time returning one load change per area,
``sample(t) -> ndarray (len(t), n_areas)`` [pu]. Disturbances compose with ``+``. Random
disturbances take an explicit seed and are reproducible for any time grid: the value in a
hold interval depends only on the seed and the interval's index.
"""

from __future__ import annotations

import numpy as np

from .._validation import check_array, check_int, check_positive, check_real

__all__ = ["Disturbance", "Step", "Sequence", "Noise", "Zero", "step", "sequence", "noise"]


class Disturbance:
    """Base class: a load disturbance ΔPL(t) for ``n_areas`` areas."""

    n_areas: int

    def sample(self, t) -> np.ndarray:
        """ΔPL at times ``t`` [s], shape (len(t), n_areas) [pu]."""
        raise NotImplementedError

    def describe(self) -> str:
        """One-line description for traces and the paper."""
        raise NotImplementedError

    @property
    def seeds(self) -> list[int]:
        """Seeds of every random component."""
        return []

    def __add__(self, other: "Disturbance") -> "Disturbance":
        if not isinstance(other, Disturbance):
            return NotImplemented
        return Sum(self, other)

    def __repr__(self) -> str:
        return self.describe()


class Sum(Disturbance):
    """Sum of two disturbances on the same areas."""

    def __init__(self, left: Disturbance, right: Disturbance):
        if left.n_areas != right.n_areas:
            raise ValueError(f"cannot add disturbances for {left.n_areas} and "
                             f"{right.n_areas} areas")
        self.left, self.right, self.n_areas = left, right, left.n_areas

    def sample(self, t) -> np.ndarray:
        return self.left.sample(t) + self.right.sample(t)

    def describe(self) -> str:
        return f"{self.left.describe()} + {self.right.describe()}"

    @property
    def seeds(self) -> list[int]:
        return self.left.seeds + self.right.seeds


class Zero(Disturbance):
    """No load change."""

    def __init__(self, n_areas: int):
        self.n_areas = check_int(n_areas, "n_areas", 1, "Zero")

    def sample(self, t) -> np.ndarray:
        return np.zeros((np.size(t), self.n_areas))

    def describe(self) -> str:
        return "no disturbance"


class Step(Disturbance):
    """Load steps ΔPL_i(t) = amplitude_i for t >= t0, else 0 (Secs. 3.5, 4.5).

    Parameters
    ----------
    amplitudes : array_like (n_areas,)
        Step size per area [pu].
    t0 : float, default 0
        Step time [s].
    """

    def __init__(self, amplitudes, t0: float = 0.0):
        self.amplitudes = check_array(np.atleast_1d(amplitudes), "amplitudes", (None,), "step")
        self.t0 = check_real(t0, "t0", "step")
        self.n_areas = len(self.amplitudes)

    def sample(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float).reshape(-1)
        return np.where((t >= self.t0)[:, None], self.amplitudes[None, :], 0.0)

    def describe(self) -> str:
        amps = ", ".join(f"{a:g}" for a in self.amplitudes)
        return f"step [{amps}] pu at t = {self.t0:g} s"


class Sequence(Disturbance):
    """Piecewise-constant load sequence, e.g. Table 3.6: one row of loads per period.

    Parameters
    ----------
    table : array_like (n_segments, n_areas)
        ΔPL of each area during each segment [pu]. Table 3.6 prints areas as rows; pass
        its transpose.
    period : float
        Duration of each segment [s] (60 s in Table 3.6).
    t0 : float, default 0
        Start of the first segment. After the last segment the last row is held.
    """

    def __init__(self, table, period: float, t0: float = 0.0):
        self.table = check_array(np.atleast_2d(table), "table", (None, None), "sequence")
        self.period = check_positive(period, "period", "sequence")
        self.t0 = check_real(t0, "t0", "sequence")
        self.n_areas = self.table.shape[1]

    def sample(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float).reshape(-1)
        index = np.floor((t - self.t0) / self.period + 1e-9).astype(int)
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
        Bound of the noise per area [pu] ("maximum 0.1 pu", Sec. 4.5).
    seed : int
        Random seed.
    n_areas : int
        Number of areas.
    hold_time : float, default 0.1
        Zero-order hold of each draw [s].
    t0 : float, default 0
        Start time of the noise.
    distribution : {"uniform", "gaussian"}
    """

    def __init__(self, max_amplitude, seed: int, n_areas: int, hold_time: float = 0.1,
                 t0: float = 0.0, distribution: str = "uniform"):
        self.n_areas = check_int(n_areas, "n_areas", 1, "noise")
        amp = check_array(np.broadcast_to(np.asarray(max_amplitude, dtype=float),
                                          (self.n_areas,)), "max_amplitude", None, "noise")
        if np.any(amp < 0):
            raise ValueError("The 'max_amplitude' parameter of noise must be >= 0. "
                             f"Got {amp} instead.")
        self.max_amplitude = amp
        self.seed = check_int(seed, "seed", 0, "noise")
        self.hold_time = check_positive(hold_time, "hold_time", "noise")
        self.t0 = check_real(t0, "t0", "noise")
        if distribution not in ("uniform", "gaussian"):
            raise ValueError("The 'distribution' parameter of noise must be 'uniform' or "
                             f"'gaussian'. Got {distribution!r} instead.")
        self.distribution = distribution
        self._cache = np.zeros((0, self.n_areas))

    def _draws(self, count: int) -> np.ndarray:
        if count > len(self._cache):
            rng = np.random.default_rng(self.seed)
            if self.distribution == "uniform":
                unit = rng.uniform(-1.0, 1.0, size=(count, self.n_areas))
            else:
                unit = np.clip(rng.standard_normal((count, self.n_areas)) / 3.0, -1.0, 1.0)
            self._cache = unit
        return self._cache[:count]

    def sample(self, t) -> np.ndarray:
        t = np.asarray(t, dtype=float).reshape(-1)
        index = np.floor((t - self.t0) / self.hold_time + 1e-9).astype(int)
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
