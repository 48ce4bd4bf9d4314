"""Decentralised PI load-frequency control on the area control error, Sec. 3.5a.

Each area i applies ΔPc_i = Kp_i ACE_i + Ki_i ∫ ACE_i dt. The thesis (Sec. 3.5a) gives only
the integral gains, about −0.3, −0.2 and −0.4 for areas 1-3; it gives no proportional gain, so
the default is Kp = 0 (a pure integral controller, the classical LFC secondary loop).
"""

from __future__ import annotations

import numpy as np

from .._validation import Array, validate_parameters
from ..model.system import PowerSystem
from ..sim.compiled import LinearController, LinearLaw
from .base import Controller, Measurement

__all__ = ["PI"]


class PI(Controller, LinearController):
    """Discrete PI controller on the area control error of every area, Sec. 3.5a.

    Discretisation (forward Euler): with samples ACE(k) at t_k = k·Ts,

        I(k) = Ts Σ_{j<k} ACE(j),    ΔPc(k) = Kp ACE(k) + Ki I(k),

    i.e. I(k) is the exact integral of the zero-order-held ACE samples up to t_k. With the
    default Ts = 0.01 s (the plant step of the simulations) this emulates the thesis's
    continuous PI.

    Parameters
    ----------
    system_or_n_areas : PowerSystem or int
        The system served (only its number of areas is used) or the number of areas (>= 1).
    integral_gain : float or sequence (n_areas,), default (−0.3, −0.2, −0.4)
        Ki [pu/(pu s)], Sec. 3.5a, finite real numbers (strings are refused). Negative:
        ACE > 0 (area exporting too much / frequency high) lowers the set point.
    proportional_gain : float or sequence (n_areas,), default 0
        Kp [pu/pu], finite; not given in the thesis.
    sample_time : float, default 0.01
        Ts [s], in (0, 1e4].

    Attributes
    ----------
    integral_ : ndarray (n_areas,)
        ∫ ACE dt accumulated so far [pu s].
    """

    _parameter_constraints = {
        **Controller._parameter_constraints,
        "integral_gain": [Array(("n_areas",), scalar=True)],
        "proportional_gain": [Array(("n_areas",), scalar=True)],
    }

    def __init__(self, system_or_n_areas, *, integral_gain=(-0.3, -0.2, -0.4),
                 proportional_gain=0.0, sample_time: float = 0.01):
        n_areas = (system_or_n_areas.n_areas if isinstance(system_or_n_areas, PowerSystem)
                   else system_or_n_areas)
        super().__init__(n_areas, sample_time)
        gains = validate_parameters(self._parameter_constraints,
                                    {"integral_gain": integral_gain,
                                     "proportional_gain": proportional_gain},
                                    "PI", dims={"n_areas": self.n_areas})
        self.integral_gain = gains["integral_gain"]
        self.proportional_gain = gains["proportional_gain"]
        self.integral_ = np.zeros(self.n_areas)

    def reset(self) -> None:
        super().reset()
        self.integral_ = np.zeros(self.n_areas)
        self._requested = None
        self._increment = np.zeros(self.n_areas)

    def _compute(self, t: float, measurement: Measurement) -> np.ndarray:
        ace = measurement.ace
        u = self.proportional_gain * ace + self.integral_gain * self.integral_
        self._increment = self.sample_time * ace
        self._requested = u
        self.integral_ = self.integral_ + self._increment           # forward Euler
        return u

    def applied(self, u: np.ndarray) -> None:
        """Anti-windup by conditional integration: where the plant limited ΔPc and the last
        integration step pushed further into the limit, that step is undone; steps that
        lead out of saturation are kept."""
        if self._requested is None:
            return
        excess = self._requested - np.asarray(u)
        push = self.integral_gain * self._increment          # change of ΔPc from this step
        windup = (np.abs(excess) > 1e-12) & (push * excess > 0)
        if np.any(windup):
            self.integral_ = self.integral_ - np.where(windup, self._increment, 0.0)

    def describe(self) -> str:
        ki = ", ".join(f"{v:g}" for v in self.integral_gain)
        kp = ", ".join(f"{v:g}" for v in self.proportional_gain)
        return f"PI(Ki=[{ki}], Kp=[{kp}], Ts={self.sample_time:g} s)"

    def as_state_space(self, ace_matrix: np.ndarray):
        """The PI as a discrete LTI system from the plant state to ΔPc.

        Parameters
        ----------
        ace_matrix : ndarray (n_areas, n_states)
            C_ace with ACE = C_ace x.

        Returns
        -------
        (Ak, Bk, Ck, Dk)
            ξ(k+1) = Ak ξ(k) + Bk x(k), u(k) = Ck ξ(k) + Dk x(k), with ξ = I.
        """
        n = self.n_areas
        Ak = np.eye(n)
        Bk = self.sample_time * ace_matrix
        Ck = np.diag(self.integral_gain)
        Dk = np.diag(self.proportional_gain) @ ace_matrix
        return Ak, Bk, Ck, Dk

    def linear_law(self) -> LinearLaw | None:
        """This PI, with its conditional integration, as the compiled loop's ``"pi"`` law.

        In exact arithmetic it is :meth:`as_state_space` plus the anti-windup of
        :meth:`applied`. None for a subclass that changes the law or the anti-windup.
        """
        if type(self)._compute is not PI._compute or type(self).applied is not PI.applied:
            return None
        return LinearLaw("pi", proportional_gain=self.proportional_gain,
                         integral_gain=self.integral_gain, sample_time=self.sample_time)
