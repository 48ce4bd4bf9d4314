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
    "ParameterFileError",
    "read_toml",
    "validate_file",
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


class ParameterFileError(ValueError):
    """A parameter file is unreadable or malformed; the one-line message names the file and
    the field (``three_area.toml: area[2].droop: must be > 0, got -3``)."""


def read_toml(path, error: type[Exception] = ParameterFileError) -> tuple[dict, str]:
    """Parse a TOML parameter file; anything that is not a readable TOML file raises ``error``
    with one line naming it (missing, a directory, not UTF-8, binary, malformed).

    Returns the parsed table and the path as a string (for error messages).
    """
    import os
    import tomllib

    # An int is a file descriptor to open(); refuse it rather than read (and close) stdin.
    if not isinstance(path, (str, os.PathLike)):
        raise error(f"parameter file path must be a str or path-like; got {path!r}")
    src = str(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except FileNotFoundError:
        raise error(f"{src}: file not found") from None
    except IsADirectoryError:
        raise error(f"{src}: is a directory, not a TOML file") from None
    except OSError as exc:
        raise error(f"{src}: cannot be read ({exc.strerror or exc})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{src}: not a UTF-8 text file (byte {exc.start})") from None
    try:
        return tomllib.loads(text), src
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{src}: not valid TOML: {exc}") from None


def _location(loc) -> str:
    """pydantic error location ('area', 2, 'droop') -> 'area[2].droop'."""
    out = ""
    for part in loc:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _message(err: dict) -> str:
    kind, ctx = err["type"], err.get("ctx", {})
    if kind == "missing":
        return "missing field"
    if kind == "extra_forbidden":
        return "unknown field"
    bounds = {"greater_than": "> {gt}", "greater_than_equal": ">= {ge}",
              "less_than": "< {lt}", "less_than_equal": "<= {le}"}
    if kind in bounds:
        return "must be " + bounds[kind].format(**ctx)
    if kind in ("float_type", "float_parsing", "finite_number"):
        return "must be a finite number"
    if kind in ("int_type", "int_parsing"):
        return "must be an integer"
    if kind == "bool_type":
        return "must be true or false"
    if kind == "string_type":
        return "must be a string"
    if kind == "literal_error":
        return f"must be one of {ctx.get('expected')}"
    msg = err["msg"]
    return msg[len("Value error, "):] if msg.startswith("Value error, ") else msg[:1].lower() + msg[1:]


def validate_file(schema, data: dict, src: str, error: type[Exception] = ParameterFileError):
    """Validate parsed file ``data`` against the pydantic model ``schema``.

    The first error becomes one line ``<file>: <field path>: <message>, got <value>``; a
    model validator's ``ValueError`` keeps its own message.
    """
    from pydantic import ValidationError

    try:
        return schema.model_validate(data)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        where = _location(err["loc"])
        where = f"{src}: {where}" if where else src
        got = "" if err["type"] == "missing" else f", got {err.get('input')!r}"
        if len(got) > 80:
            got = got[:77] + "..."
        raise error(f"{where}: {_message(err)}{got}") from None
