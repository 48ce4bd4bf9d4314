"""The controller interface shared by every load-frequency controller.

A controller is a discrete-time object that, every ``sample_time`` seconds, receives the
plant's measurements and the time and returns the supplementary control ``ΔPc`` for every
area. It may hold state (integrators, previous inputs, identified models); :meth:`reset`
returns it to its initial condition. It never sees the plant's matrices: anything model-based
is given its model at construction, so the same controller can run against a linear
:class:`~lfc.model.system.PowerSystem`, an identified model or, later, a nonlinear network.

Array convention: every per-area vector has shape ``(n_areas,)``; every signal history
has shape ``(n_steps, n_areas)``.
"""

from __future__ import annotations

import time
from numbers import Integral, Real

import numpy as np

from .._validation import Interval, validate_parameters
from ..sim.plant import Measurement

__all__ = ["Measurement", "Controller"]


class Controller:
    """Base class for discrete-time load-frequency controllers.

    Subclasses implement :meth:`_compute` (and :meth:`reset` when they hold state). The
    public :meth:`step` wraps it, checks the result and records the compute time.

    Parameters
    ----------
    n_areas : int
        Number of control areas the controller serves, >= 1.
    sample_time : float
        Controller sample time [s], in (0, 1e4]. ``simulate`` requires it to be a multiple of the plant
        step ``dt``.

    Attributes
    ----------
    compute_times_ : list of float
        Wall-clock seconds spent in each call of :meth:`step` since the last reset.
    """

    #: Constraints of the parameters every controller has (subclasses extend the table).
    _parameter_constraints = {
        "n_areas": [Interval(Integral, 1, None, closed="left")],
        "sample_time": [Interval(Real, 0, 1e4, closed="right")],     # Ts [s], (0, 1e4]
    }

    def __init__(self, n_areas: int, sample_time: float):
        v = validate_parameters(Controller._parameter_constraints,
                                {"n_areas": n_areas, "sample_time": sample_time},
                                type(self).__name__)
        self.n_areas = v["n_areas"]
        self.sample_time = v["sample_time"]
        self.compute_times_: list[float] = []

    # -- to be provided by subclasses ----------------------------------------------------
    def _compute(self, t: float, measurement: Measurement) -> np.ndarray:
        raise NotImplementedError

    def describe(self) -> str:
        """One-line description printed in traces and in the paper."""
        return f"{type(self).__name__}(Ts={self.sample_time:g} s)"

    def extras(self) -> dict:
        """Extra time series for the trace (name -> :class:`lfc.sim.Series`); none by default."""
        return {}

    @property
    def uses_interval_mean(self) -> bool:
        """Whether :meth:`step` reads ``measurement.interval_mean`` (the means over the
        sample that just ended); ``simulate`` computes them only for such a controller."""
        return False

    @property
    def seeds(self) -> list[int]:
        """Seeds of the controller's random components (none by default), for the trace."""
        return []

    def reset(self) -> None:
        """Return the controller to its initial condition and clear its timings."""
        self.compute_times_ = []

    def applied(self, u: np.ndarray) -> None:
        """Be told the ΔPc the plant actually applied after its actuator limits.

        ``simulate`` calls it after every :meth:`step`. Controllers with memory of their own
        output (integrators, incremental MPC) override it so that they do not wind up when
        the plant saturates; the default does nothing.
        """

    # -- public ---------------------------------------------------------------------------
    def step(self, t: float, measurement: Measurement) -> np.ndarray:
        """Compute ΔPc for all areas at time ``t`` from ``measurement``.

        Returns
        -------
        ndarray (n_areas,)
            Supplementary control ΔPc [pu], held by the plant until the next sample.
        """
        start = time.perf_counter()
        u = np.asarray(self._compute(t, measurement), dtype=float)
        self.compute_times_.append(time.perf_counter() - start)
        if u.shape != (self.n_areas,):
            u = u.reshape(-1)
            if u.shape != (self.n_areas,):      # a bug of the controller, not a bad input
                raise RuntimeError(
                    f"{self.describe()} returned a control of shape {u.shape}; "
                    f"expected ({self.n_areas},)"
                )
        if not np.isfinite(u).all():
            raise FloatingPointError(
                f"{self.describe()} returned a non-finite control {u} at t = {t:g} s"
            )
        return u
