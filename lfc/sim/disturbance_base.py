"""The disturbance interface: a load change ΔPL(t) per area, composable with ``+``.

Kept apart from the concrete profiles so that both :mod:`lfc.sim.disturbance` (steps, the
Table 3.6 sequence, noise) and :mod:`lfc.sim.renewables` (PV, wind) build on it and
:mod:`lfc.sim.disturbance` can offer all of them in one namespace.
"""

from __future__ import annotations

from numbers import Integral, Real

import numpy as np

from .._validation import Array, Interval, require, validate_parameters

__all__ = ["Disturbance", "Sum", "MAX_NOISE_INTERVALS"]

_TIME = Interval(Real, None, None, closed="neither")        # a finite time [s]
_N_AREAS = Interval(Integral, 1, None, closed="left")

#: Most hold intervals a :class:`Noise` draws at once (10^7 intervals, 240 MB for 3 areas):
#: sampling further (a huge time or a tiny hold time) is refused before allocating.
MAX_NOISE_INTERVALS = 10**7


def _times(t, owner: str) -> np.ndarray:
    """Sample times as a finite 1-D float array, or one line naming ``t``."""
    return validate_parameters({"t": [Array(scalar=True)]}, {"t": t}, owner)["t"].reshape(-1)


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
        require(left.n_areas == right.n_areas, "right", "Disturbance.__add__",
                f"a disturbance for {left.n_areas} areas like the left one (cannot add "
                f"disturbances for {left.n_areas} and {right.n_areas} areas)", right)
        self.left, self.right, self.n_areas = left, right, left.n_areas

    def sample(self, t) -> np.ndarray:
        return self.left.sample(t) + self.right.sample(t)

    def describe(self) -> str:
        return f"{self.left.describe()} + {self.right.describe()}"

    @property
    def seeds(self) -> list[int]:
        return self.left.seeds + self.right.seeds
