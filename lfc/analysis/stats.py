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

import numpy as np
from scipy import stats

__all__ = ["Interval", "mean_interval", "paired_difference", "verdict", "claimed_direction",
           "VERDICTS"]

VERDICTS = ("confirmed", "not confirmed", "not testable")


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
    x = np.asarray(values, dtype=float).reshape(-1)
    if len(x) == 0:
        raise ValueError("mean_interval needs at least one value")
    if not np.all(np.isfinite(x)):
        raise ValueError("mean_interval got NaN or inf")
    if not 0 < level < 1:
        raise ValueError(f"The 'level' parameter must be in (0, 1). Got {level!r} instead.")
    mean = float(x.mean())
    if len(x) == 1:
        return Interval(mean, mean, mean, 1, level)
    sem = float(x.std(ddof=1) / np.sqrt(len(x)))
    half = float(stats.t.ppf(0.5 + level / 2, len(x) - 1) * sem)
    return Interval(mean, mean - half, mean + half, len(x), level)


def paired_difference(a, b, level: float = 0.95) -> Interval:
    """Interval of the mean of ``a − b`` over paired samples (same seeds)."""
    a = np.asarray(a, dtype=float).reshape(-1)
    b = np.asarray(b, dtype=float).reshape(-1)
    if a.shape != b.shape:
        raise ValueError(f"paired samples differ in length: {len(a)} vs {len(b)}")
    return mean_interval(a - b, level)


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
    if claimed_sign not in (-1, 1):
        raise ValueError("claimed_sign must be -1 or +1")
    if claimed_sign < 0:
        return "confirmed" if difference.high < -tolerance else "not confirmed"
    return "confirmed" if difference.low > tolerance else "not confirmed"
