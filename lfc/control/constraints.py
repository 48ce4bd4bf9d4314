"""Constraints of a predictive controller, Sec. 4.2.3.

Three kinds (Sec. 4.2.3, first list): bounds on the rate of change of the manipulated
variable, du_min <= Δu <= du_max (per sample, the discrete form of the printed
du_min <= u̇ <= du_max); bounds on its amplitude, u_min <= u <= u_max; and output bounds
y_min − s_v <= y <= y_max + s_v made soft by a slack variable s_v >= 0 penalised in the cost.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from numbers import Integral, Real

from .._validation import Interval, require, validate_parameters

__all__ = ["Constraints", "MAX_HORIZON"]

#: Upper bound of every horizon of a predictive controller [samples]: prediction and control
#: horizons, Laguerre N and the constraint horizons. Principle: 1000 samples is 100 s at the
#: thesis's Ts = 0.1 s, far beyond any LFC settling time. At the bound the worst design
#: (three areas, Np = Nc = 1000, centralised or with output bounds) takes 13-23 s and about
#: 0.5 GB peak; a larger horizon is refused before anything is allocated.
MAX_HORIZON = 1000

_NON_POSITIVE = Interval(Real, None, 0, closed="right")
_NON_NEGATIVE = Interval(Real, 0, None, closed="left")
_FINITE = Interval(Real, None, None, closed="neither")
_HORIZON = Interval(Integral, 1, MAX_HORIZON, closed="both")


@dataclass(frozen=True)
class Constraints:
    """Bounds imposed by :class:`~lfc.control.mpc.MPC` and
    :class:`~lfc.control.laguerre.LaguerreMPC`, Sec. 4.2.3.

    Every bound is a float [pu] applied to every area (every manipulated input / controlled
    output), or None for no bound. Zero must lie inside the rate and amplitude bounds so
    that "no change" is always feasible; this is what makes the fallback action of a
    failed QP (the unconstrained move clipped to the bounds) feasible.

    Parameters
    ----------
    du_min, du_max : float or None
        Bounds on Δu(k + i) = u(k + i) − u(k + i − 1) per controller sample [pu];
        du_min <= 0 <= du_max.
    u_min, u_max : float or None
        Bounds on u(k + i) = ΔPc [pu]; u_min <= 0 <= u_max.
    y_min, y_max : float or None
        Soft bounds on the controlled output (ACE) y(k + m) [pu], finite, y_min <= y_max.
    slack_weight : float, default 100
        In (0, 1e12].
        ρ in the added cost ρ s_v² of the slack variable (one slack per controlled output,
        shared by all its predicted bounds). Default principle: with q = r_w = 1, a 0.01 pu
        excess of the ACE bound costs as much as a 0.1 pu control increment. Much larger ρ
        makes the dual of the QP ill-conditioned (the output rows are nearly parallel) and
        Hildreth's procedure slow to converge. Output bounds should be combined with rate
        bounds: the first predicted outputs respond little to Δu(k) (the governor-turbine-
        inertia lag), so output bounds alone can demand very large moves.
    input_horizon : int, default 1
        In [1, :data:`MAX_HORIZON`]. Rate and amplitude bounds are imposed on Δu(k + i), u(k + i) for
        i = 0 .. input_horizon − 1 (capped at the control horizon of a classical MPC).
    output_horizon : int or None, default None
        In [1, :data:`MAX_HORIZON`]. Output bounds are imposed on y(k + m) for m = 1 .. output_horizon; None means the
        whole prediction horizon.
    """

    du_min: float | None = None
    du_max: float | None = None
    u_min: float | None = None
    u_max: float | None = None
    y_min: float | None = None
    y_max: float | None = None
    slack_weight: float = 100.0
    input_horizon: int = 1
    output_horizon: int | None = None

    _parameter_constraints = {
        "du_min": [_NON_POSITIVE, None], "du_max": [_NON_NEGATIVE, None],
        "u_min": [_NON_POSITIVE, None], "u_max": [_NON_NEGATIVE, None],
        "y_min": [_FINITE, None], "y_max": [_FINITE, None],
        "slack_weight": [Interval(Real, 0, 1e12, closed="right")],
        "input_horizon": [_HORIZON],
        "output_horizon": [_HORIZON, None],
    }

    def __post_init__(self):
        values = validate_parameters(self._parameter_constraints,
                                     {f: getattr(self, f) for f in self._parameter_constraints},
                                     "Constraints")
        for name, value in values.items():
            object.__setattr__(self, name, value)
        lo, hi = self.y_min, self.y_max
        require(lo is None or hi is None or lo <= hi, "y_min", "Constraints",
                f"<= 'y_max' = {hi!r}", lo)

    @property
    def has_input_bounds(self) -> bool:
        """True when a rate or amplitude bound is set."""
        return any(v is not None for v in (self.du_min, self.du_max, self.u_min, self.u_max))

    @property
    def has_output_bounds(self) -> bool:
        """True when an output bound is set."""
        return self.y_min is not None or self.y_max is not None

    def clip_move(self, du: float, u_prev: float) -> float:
        """Fallback move: ``du`` clipped to the rate bounds, then u to the amplitude bounds.

        With u_prev inside [u_min, u_max] and 0 inside [du_min, du_max] the result satisfies
        both (the amplitude clip only moves u towards u_prev).
        """
        lo = -math.inf if self.du_min is None else self.du_min
        hi = math.inf if self.du_max is None else self.du_max
        u = u_prev + min(max(du, lo), hi)
        lo = -math.inf if self.u_min is None else self.u_min
        hi = math.inf if self.u_max is None else self.u_max
        return min(max(u, lo), hi) - u_prev

    def describe(self) -> str:
        """Short description of the bounds that are set."""
        parts = []
        for label, lo, hi in (("Δu", self.du_min, self.du_max), ("u", self.u_min, self.u_max),
                              ("y", self.y_min, self.y_max)):
            if lo is not None or hi is not None:
                parts.append(f"{label} in [{'-inf' if lo is None else f'{lo:g}'}, "
                             f"{'inf' if hi is None else f'{hi:g}'}]")
        return "; ".join(parts) if parts else "none"
