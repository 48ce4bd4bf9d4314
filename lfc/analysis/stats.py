"""Seed statistics and verdicts for the thesis's claims.

The thesis's differences between controllers are often in the fourth decimal, so every
noisy case is run over many seeds and compared with a paired t-interval. A claim such as
"IMC-MPC has a smaller overshoot than MPC" is **confirmed** only when the whole 95 %
interval of the paired difference lies on the claimed side of zero, **not confirmed** when
it lies on the other side or contains zero, and **not testable** when there is nothing to
compute it from.
"""

from __future__ import annotations

from dataclasses import dataclass

from numbers import Integral, Real

import numpy as np
from scipy import stats

from .._validation import Array, Interval, Options, require, validate_parameters

__all__ = ["Interval", "mean_interval", "paired_difference", "verdict", "claimed_direction",
           "VERDICTS"]

VERDICTS = ("confirmed", "not confirmed", "not testable")

_parameter_constraints = {
    "values": [Array((None,), scalar=True)],
    "a": [Array((None,), scalar=True)],
    "b": [Array((None,), scalar=True)],
    "level": [Interval(Real, 0, 1, closed="neither")],
    "claimed_sign": [Options(Integral, {-1, 1})],
    "tolerance": [Interval(Real, 0, None, closed="left")],
}


@dataclass(frozen=True)
class Interval:
    """Mean and two-sided confidence interval of a sample.

    ``low == high == mean`` for a single deterministic value (n = 1).
    """

    mean: float
    low: float
    high: float
    n: int
    level: float = 0.95

    def contains(self, value: float) -> bool:
        """Whether ``value`` lies in [low, high]."""
        return self.low <= value <= self.high

    def __str__(self) -> str:
        if self.n == 1:
            return f"{self.mean:.4f}"
        return f"{self.mean:.4f} [{self.low:.4f}, {self.high:.4f}]"


def mean_interval(values, level: float = 0.95) -> Interval:
    """Mean and Student-t confidence interval of ``values`` (1-D).

    For one value the interval is degenerate (a deterministic case). NaN is refused.
    """
    v = validate_parameters(_parameter_constraints, {"values": np.ravel(values)
                                                     if isinstance(values, np.ndarray) else values,
                                                     "level": level}, "mean_interval")
    x, level = v["values"], v["level"]
    require(len(x) >= 1, "values", "mean_interval", "at least one value", values)
    with np.errstate(over="ignore", invalid="ignore"):
        mean = float(x.mean())
        sem = float(x.std(ddof=1) / np.sqrt(len(x))) if len(x) > 1 else 0.0
        half = float(stats.t.ppf(0.5 + level / 2, len(x) - 1) * sem) if len(x) > 1 else 0.0
    require(np.isfinite(mean) and np.isfinite(half), "values", "mean_interval",
            "values whose mean and spread are representable in floating point", values)
    if len(x) == 1:
        return Interval(mean, mean, mean, 1, level)
    return Interval(mean, mean - half, mean + half, len(x), level)


def paired_difference(a, b, level: float = 0.95) -> Interval:
    """Interval of the mean of ``a − b`` over paired samples (same seeds)."""
    v = validate_parameters(_parameter_constraints, {"a": a, "b": b}, "paired_difference")
    require(v["a"].shape == v["b"].shape, "b", "paired_difference",
            f"paired with a (the same length, {len(v['a'])} values)", f"{len(v['b'])} values")
    return mean_interval(v["a"] - v["b"], level)


def claimed_direction(published_baseline: float, published_candidate: float,
                      erratum: bool = False) -> tuple[str, int]:
    """The direction a published pair claims: ("smaller", −1), ("larger", +1), or no claim
    (sign 0) when the values are equal or the cell is an erratum."""
    if erratum:
        return "n/a (erratum)", 0
    if published_candidate < published_baseline:
        return "smaller", -1
    if published_candidate > published_baseline:
        return "larger", +1
    return "n/a (equal)", 0


def verdict(difference: Interval | None, claimed_sign: int, tolerance: float = 1e-9) -> str:
    """Verdict on a claim that ``difference`` has sign ``claimed_sign`` (−1 or +1).

    Confirmed when the whole interval lies beyond ``tolerance`` on the claimed side;
    otherwise not confirmed. ``None`` (nothing to compute from) is not testable.
    """
    if difference is None:
        return "not testable"
    validate_parameters(_parameter_constraints,
                        {"claimed_sign": claimed_sign, "tolerance": tolerance}, "verdict")
    if claimed_sign < 0:
        return "confirmed" if difference.high < -tolerance else "not confirmed"
    return "confirmed" if difference.low > tolerance else "not confirmed"
