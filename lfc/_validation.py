"""Input validation shared by the whole package.

Every check raises before any computation with a single line that names the offending
parameter (and, for parameter files, the file and field).
"""

from __future__ import annotations

import math
from numbers import Real

import numpy as np

__all__ = [
    "check_real",
    "check_positive",
    "check_in_range",
    "check_int",
    "check_array",
]


def check_real(value, name: str, owner: str = "") -> float:
    """Return ``value`` as a finite float or raise naming ``name``."""
    where = f" of {owner}" if owner else ""
    if isinstance(value, bool) or not isinstance(value, (Real, np.floating, np.integer)):
        raise TypeError(
            f"The '{name}' parameter{where} must be a real number. Got {value!r} instead."
        )
    value = float(value)
    if not math.isfinite(value):
        raise ValueError(
            f"The '{name}' parameter{where} must be finite. Got {value!r} instead."
        )
    return value


def check_positive(value, name: str, owner: str = "", allow_zero: bool = False) -> float:
    """Return ``value`` as a float > 0 (or >= 0 when ``allow_zero``) or raise."""
    value = check_real(value, name, owner)
    if value < 0 or (value == 0 and not allow_zero):
        where = f" of {owner}" if owner else ""
        bound = ">= 0" if allow_zero else "> 0"
        raise ValueError(
            f"The '{name}' parameter{where} must be {bound}. Got {value!r} instead."
        )
    return value


def check_in_range(value, name: str, low: float, high: float, owner: str = "",
                   closed: str = "both") -> float:
    """Return ``value`` if it lies in the interval; ``closed`` in {both, left, right, neither}."""
    value = check_real(value, name, owner)
    left = low <= value if closed in ("both", "left") else low < value
    right = value <= high if closed in ("both", "right") else value < high
    if not (left and right):
        where = f" of {owner}" if owner else ""
        lb = "[" if closed in ("both", "left") else "("
        rb = "]" if closed in ("both", "right") else ")"
        raise ValueError(
            f"The '{name}' parameter{where} must be in the range {lb}{low:g}, {high:g}{rb}. "
            f"Got {value!r} instead."
        )
    return value


def check_int(value, name: str, minimum: int = 1, owner: str = "") -> int:
    """Return ``value`` as an int >= ``minimum`` or raise."""
    where = f" of {owner}" if owner else ""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(
            f"The '{name}' parameter{where} must be an integer >= {minimum}. "
            f"Got {value!r} instead."
        )
    if value < minimum:
        raise ValueError(
            f"The '{name}' parameter{where} must be an integer >= {minimum}. "
            f"Got {value!r} instead."
        )
    return int(value)


def check_array(value, name: str, shape: tuple | None = None, owner: str = "",
                finite: bool = True) -> np.ndarray:
    """Return ``value`` as a float ndarray of ``shape`` (None entries are free) or raise."""
    where = f" of {owner}" if owner else ""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(
            f"The '{name}' parameter{where} must be a numeric array. Got {value!r} instead."
        ) from None
    if shape is not None:
        ok = arr.ndim == len(shape) and all(
            s is None or s == a for s, a in zip(shape, arr.shape)
        )
        if not ok:
            want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
            raise ValueError(
                f"The '{name}' parameter{where} must have shape {want}. "
                f"Got shape {arr.shape} instead."
            )
    if finite and not np.all(np.isfinite(arr)):
        raise ValueError(f"The '{name}' parameter{where} contains NaN or inf.")
    return arr


def read_toml(path, error: type[Exception]) -> tuple[dict, str]:
    """Parse a TOML parameter file; a missing or malformed file raises ``error`` naming it.

    Returns the parsed table and the path as a string (for error messages).
    """
    import tomllib

    src = str(path)
    try:
        with open(path, "rb") as fh:
            return tomllib.load(fh), src
    except FileNotFoundError:
        raise error(f"{src}: file not found") from None
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{src}: not valid TOML: {exc}") from None
