"""Input validation shared by the whole package: one mechanism, one voice.

Two entry points, both raising before any computation with a single line:

* **API arguments** are declared in one constraints table per class or function, in the
  style of scikit-learn's ``_parameter_constraints``::

      _parameter_constraints = {
          "droop": [Interval(Real, 1e-4, 1e4, closed="both")],
          "ace_bias": [StrOptions({"published", "natural"})],
          "bias": [Interval(Real, 0, 1e4, closed="right"), None],
      }

  and checked by :func:`validate_parameters` (or the :func:`validate_params` decorator for
  functions). A value is valid when it satisfies one of the listed constraints. A failure
  raises :class:`InvalidParameterError` (both a ``ValueError`` and a ``TypeError``) whose
  message names the parameter and its owner: ``The 'droop' parameter of Area must be a
  float in [0.0001, 10000]. Got -3 instead.`` Relations between parameters (``u_min <=
  u_max``) go through :func:`require`, which speaks in the same words.

* **Parameter files** are parsed by :func:`read_toml` and validated by a pydantic v2 model
  with :func:`validate_file`; the first error becomes ``<file>: <field>: <message>, got
  <value>``. The pydantic field types are derived from the same constraints
  (:meth:`Interval.file_type`), so a file and the API accept exactly the same values.

Constraints understood by :func:`validate_parameters`:

``Interval(Integral | Real, left, right, closed=...)``
    A number in an interval. Real intervals refuse NaN and ±inf; neither accepts ``bool``
    or strings.
``Options(type, {...})`` / ``StrOptions({...})``
    One of a set of values.
``Array(shape=..., element=Interval(...), scalar=False)``
    A finite real array-like (not a string, not booleans) converted to a float ndarray;
    ``shape`` entries may be ints, ``None`` (free) or names resolved from ``dims``;
    ``element`` bounds every entry.
``"array-like"``
    Shorthand for ``Array()``.
``"boolean"``
    ``bool`` or ``numpy.bool_``.
``None``
    The value ``None``.
a class
    Any instance of it.
"""

from __future__ import annotations

import functools
import inspect
import math
import numbers
from numbers import Integral, Real

import numpy as np

__all__ = [
    "InvalidParameterError",
    "Interval",
    "Options",
    "StrOptions",
    "Array",
    "validate_parameters",
    "validate_params",
    "require",
    "state_space_matrices",
    "check_positive",
    "ParameterFileError",
    "read_toml",
    "validate_file",
]


class InvalidParameterError(ValueError, TypeError):
    """An API argument violates its declared constraints (one line naming parameter and owner).

    Subclasses both ``ValueError`` and ``TypeError``, as scikit-learn's error of the same
    name, so that callers catching either keep working.
    """


def _short(value, limit: int = 80) -> str:
    """One-line repr of ``value``, at most ``limit`` characters."""
    if isinstance(value, np.ndarray):
        text = np.array2string(value, threshold=8, max_line_width=10**6, separator=", ")
        text = f"array of shape {value.shape}: {text}" if value.ndim else text
    else:
        try:
            text = repr(value)
        except Exception:  # a repr that raises must not hide the parameter error
            text = f"<{type(value).__name__}>"
    text = " ".join(text.split())
    return text if len(text) <= limit else text[:limit - 3] + "..."


def _fmt(x) -> str:
    return f"{x:g}" if isinstance(x, float) else str(x)


def _is_real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


# --------------------------------------------------------------------------- constraints


class Interval:
    """A number in an interval, e.g. ``Interval(Real, 0, None, closed="neither")`` (> 0).

    Parameters
    ----------
    type : {numbers.Integral, numbers.Real}
        Integral accepts ints (Python or numpy, not bool); Real accepts any finite real
        number (not bool, not a string).
    left, right : float or None
        Bounds; None is unbounded on that side.
    closed : {"left", "right", "both", "neither"}
        Which bounds belong to the interval.
    """

    def __init__(self, type, left, right, *, closed: str):
        if type not in (Integral, Real):
            raise TypeError("Interval type must be numbers.Integral or numbers.Real")
        if closed not in ("left", "right", "both", "neither"):
            raise ValueError("Interval closed must be 'left', 'right', 'both' or 'neither'")
        if left is not None and right is not None and left > right:
            raise ValueError("Interval left bound must not exceed the right bound")
        self.type, self.left, self.right, self.closed = type, left, right, closed

    def _left_closed(self) -> bool:
        return self.closed in ("left", "both")

    def _right_closed(self) -> bool:
        return self.closed in ("right", "both")

    def type_ok(self, value) -> bool:
        if self.type is Integral:
            return isinstance(value, numbers.Integral) and not isinstance(value, (bool, np.bool_))
        try:
            return _is_real(value) and math.isfinite(value)
        except OverflowError:   # an int too large for a float (a 400-digit integer)
            return False

    def __contains__(self, value) -> bool:
        if not self.type_ok(value):
            return False
        if self.left is not None:
            if value < self.left or (value == self.left and not self._left_closed()):
                return False
        if self.right is not None:
            if value > self.right or (value == self.right and not self._right_closed()):
                return False
        return True

    def is_satisfied_by(self, value) -> bool:
        return value in self

    def convert(self, value):
        return int(value) if self.type is Integral else float(value)

    def bounds_text(self) -> str:
        """The bounds alone, e.g. ``> 0``, ``in [0, 1)``, ``"" `` when unbounded."""
        lo, hi = self.left, self.right
        if lo is None and hi is None:
            return ""
        if hi is None:
            return f"{'>=' if self._left_closed() else '>'} {_fmt(lo)}"
        if lo is None:
            return f"{'<=' if self._right_closed() else '<'} {_fmt(hi)}"
        lb = "[" if self._left_closed() else "("
        rb = "]" if self._right_closed() else ")"
        return f"in {lb}{_fmt(lo)}, {_fmt(hi)}{rb}"

    def __str__(self) -> str:
        kind = "an int" if self.type is Integral else "a float"
        bounds = self.bounds_text()
        return f"{kind} {bounds}" if bounds else ("an int" if self.type is Integral
                                                 else "a finite float")

    def file_type(self):
        """The pydantic v2 field type accepting exactly this interval from a parameter file.

        Strict (a string such as ``"50"`` is refused, and so is ``true``), finite, bounded.
        """
        from typing import Annotated

        from pydantic import Field

        bounds = {}
        if self.left is not None:
            bounds["ge" if self._left_closed() else "gt"] = self.left
        if self.right is not None:
            bounds["le" if self._right_closed() else "lt"] = self.right
        if self.type is Integral:
            return Annotated[int, Field(strict=True, **bounds)]
        return Annotated[float, Field(strict=True, allow_inf_nan=False, **bounds)]


class Options:
    """One of a set of values of a given type, e.g. ``Options(Integral, {-1, 1})``."""

    def __init__(self, type, options):
        self.type, self.options = type, set(options)

    def is_satisfied_by(self, value) -> bool:
        return (isinstance(value, self.type) and not isinstance(value, (bool, np.bool_))
                and value in self.options)

    def convert(self, value):
        return value

    def __str__(self) -> str:
        items = ", ".join(repr(o) for o in sorted(self.options, key=repr))
        return f"one of {{{items}}}"


class StrOptions(Options):
    """One of a set of strings, e.g. ``StrOptions({"uniform", "gaussian"})``."""

    def __init__(self, options):
        super().__init__(str, options)


class Array:
    """A finite real array-like, converted to a float ndarray.

    Parameters
    ----------
    shape : tuple or None
        Required shape; entries are ints, None (any length) or names looked up in the
        ``dims`` given to :func:`validate_parameters` (e.g. ``("n_areas",)``). None: any.
    element : Interval or None
        Bounds every entry must satisfy.
    scalar : bool
        Also accept a single real number, broadcast to ``shape``.
    finite : bool
        Refuse NaN and ±inf (default).
    """

    def __init__(self, shape=None, *, element: Interval | None = None, scalar: bool = False,
                 finite: bool = True):
        self.shape, self.element, self.scalar, self.finite = shape, element, scalar, finite
        self._dims: dict = {}

    def _resolved(self, dims):
        if self.shape is None:
            return None
        return tuple(dims[s] if isinstance(s, str) else s for s in self.shape)

    def _as_array(self, value, dims):
        """The converted array, or None when ``value`` does not satisfy the constraint."""
        if isinstance(value, (str, bytes, dict, set)) or value is None:
            return None
        try:
            raw = np.asarray(value)
        except Exception:
            return None
        if raw.dtype.kind not in "iuf":       # strings, objects, booleans, complex refused
            return None
        arr = raw.astype(float)
        shape = self._resolved(dims)
        if shape is not None:
            if arr.ndim == 0 and self.scalar:      # broadcast; a free dimension gets length 1
                arr = np.full(tuple(1 if s is None else s for s in shape), float(arr))
            if arr.ndim != len(shape) or any(s is not None and s != a
                                             for s, a in zip(shape, arr.shape)):
                return None
        elif arr.ndim == 0 and not self.scalar:
            return None
        if self.finite and not np.all(np.isfinite(arr)):
            return None
        if self.element is not None and arr.size:
            lo, hi = self.element.left, self.element.right
            if lo is not None and not np.all(arr >= lo if self.element._left_closed() else arr > lo):
                return None
            if hi is not None and not np.all(arr <= hi if self.element._right_closed() else arr < hi):
                return None
        return arr

    def reason(self, value, dims) -> str | None:
        """Why a numeric array-like ``value`` fails (NaN, shape, range), or None."""
        try:
            raw = np.asarray(value)
        except Exception:
            return None
        if isinstance(value, (str, bytes)) or raw.dtype.kind not in "iuf":
            return "it is not an array of real numbers"
        arr = raw.astype(float)
        shape = self._resolved(dims)
        if shape is not None and not (arr.ndim == 0 and self.scalar) and (
                arr.ndim != len(shape) or any(s is not None and s != a
                                              for s, a in zip(shape, arr.shape))):
            return f"its shape is {arr.shape}"
        if self.finite and not np.all(np.isfinite(arr)):
            return "it contains NaN or inf"
        if self.element is not None:
            return f"an entry is not {self.element.bounds_text()}"
        return None

    def describe(self, dims) -> str:
        shape = self._resolved(dims)
        text = "a finite real array" if self.finite else "a real array"
        if shape is not None:
            free = iter("nmk")
            text += " of shape (" + ", ".join(next(free) if s is None else str(s)
                                              for s in shape) + \
                    ("," if len(shape) == 1 else "") + ")"
        if self.element is not None and self.element.bounds_text():
            text += f" with every entry {self.element.bounds_text()}"
        if self.scalar:
            text = "a finite float or " + text
        return text


def _make(constraint):
    if isinstance(constraint, (Interval, Options, Array)) or constraint is None:
        return constraint
    if constraint == "array-like":
        return Array()
    if constraint == "boolean" or isinstance(constraint, type):
        return constraint
    raise ValueError(f"unknown constraint {constraint!r}")


def _satisfies(constraint, value, dims):
    """(True, converted value) when ``value`` satisfies ``constraint``, else (False, None)."""
    if constraint is None:
        return value is None, None
    if constraint == "boolean":
        ok = isinstance(value, (bool, np.bool_))
        return ok, (bool(value) if ok else None)
    if isinstance(constraint, type):
        return isinstance(value, constraint), value
    if isinstance(constraint, Array):
        arr = constraint._as_array(value, dims)
        return arr is not None, arr
    if constraint.is_satisfied_by(value):
        return True, constraint.convert(value)
    return False, None


def _describe(constraint, dims) -> str:
    if constraint is None:
        return "None"
    if constraint == "boolean":
        return "a bool"
    if isinstance(constraint, type):
        return f"an instance of {constraint.__module__.split('.')[0]}.{constraint.__name__}" \
            if constraint.__module__.startswith("lfc") else f"a {constraint.__name__}"
    if isinstance(constraint, Array):
        return constraint.describe(dims)
    return str(constraint)


def _owner_text(owner: str) -> str:
    return f" of {owner}" if owner else ""


def validate_parameters(constraints: dict, params: dict, owner: str, *,
                        dims: dict | None = None) -> dict:
    """Check ``params`` against the ``constraints`` table and return the converted values.

    Parameters
    ----------
    constraints : dict of str to list
        ``parameter name -> list of constraints`` (see the module docstring); a value is
        valid when it satisfies any one of them.
    params : dict of str to object
        The values to check. Names missing from ``constraints`` are a programming error.
    owner : str
        The class or function the parameters belong to, named in the message.
    dims : dict, optional
        Values of named array dimensions, e.g. ``{"n_areas": 3}``.

    Returns
    -------
    dict
        The values converted: reals to float, integers to int, arrays to float ndarrays,
        everything else unchanged.

    Raises
    ------
    InvalidParameterError
        For the first parameter that satisfies none of its constraints.
    """
    dims = dims or {}
    out = {}
    for name, value in params.items():
        options = [_make(c) for c in constraints[name]]
        for constraint in options:
            ok, converted = _satisfies(constraint, value, dims)
            if ok:
                out[name] = converted
                break
        else:
            texts = [_describe(c, dims) for c in options]
            must = texts[0] if len(texts) == 1 else ", ".join(texts[:-1]) + " or " + texts[-1]
            reasons = [c.reason(value, dims) for c in options if isinstance(c, Array)]
            reasons = [r for r in reasons if r]
            # the most specific reason: NaN or range before shape, shape before type
            why = next((r for key in ("NaN", "entry", "shape", "real") for r in reasons
                        if key in r), None)
            why = f" ({why})" if why else ""
            raise InvalidParameterError(
                f"The '{name}' parameter{_owner_text(owner)} must be {must}. "
                f"Got {_short(value)} instead{why}."
            )
    return out


def validate_params(constraints: dict, owner: str | None = None):
    """Decorator: validate a function's arguments against ``constraints`` before it runs.

    The owner named in the messages is the function's name unless given.
    """
    def decorate(func):
        signature = inspect.signature(func)
        name = owner or func.__name__

        @functools.wraps(func)
        def wrapper(*args, **kwargs):
            bound = signature.bind(*args, **kwargs)
            bound.apply_defaults()
            validate_parameters(constraints, {k: v for k, v in bound.arguments.items()
                                              if k in constraints}, name)
            return func(*args, **kwargs)

        wrapper._parameter_constraints = constraints
        return wrapper
    return decorate


def require(condition: bool, name: str, owner: str, must: str, value) -> None:
    """Raise :class:`InvalidParameterError` ``The '<name>' parameter of <owner> must be <must>.
    Got <value> instead.`` unless ``condition`` holds; for relations between parameters."""
    if not condition:
        raise InvalidParameterError(
            f"The '{name}' parameter{_owner_text(owner)} must be {must}. "
            f"Got {_short(value)} instead."
        )


def state_space_matrices(owner: str, A, B, C=None):
    """Finite float matrices ``A`` (n, n), ``B`` (n, m) and ``C`` (p, n) of a linear model.

    A 1-D ``B`` is one input column, a 1-D ``C`` one output row. Returns ``(A, B)`` or
    ``(A, B, C)``; any violation raises :class:`InvalidParameterError` naming the matrix.
    """
    A = validate_parameters({"A": [Array((None, None), scalar=True)]}, {"A": A}, owner)["A"]
    require(A.shape[0] == A.shape[1] and A.size > 0, "A", owner, "a non-empty square matrix", A)
    n = A.shape[0]
    B = validate_parameters({"B": [Array(("n",)), Array(("n", None))]}, {"B": B}, owner,
                            dims={"n": n})["B"]
    B = B.reshape(n, 1) if B.ndim == 1 else B
    if C is None:
        return A, B
    C = validate_parameters({"C": [Array(("n",)), Array((None, "n"))]}, {"C": C}, owner,
                            dims={"n": n})["C"]
    return A, B, (C.reshape(1, n) if C.ndim == 1 else C)


def check_positive(value, name: str, owner: str = "", allow_zero: bool = False) -> float:
    """``value`` as a float > 0 (>= 0 when ``allow_zero``): one row of a constraints table.

    Kept for modules not yet migrated to a table of their own.
    """
    interval = Interval(Real, 0, None, closed="left" if allow_zero else "neither")
    return validate_parameters({name: [interval]}, {name: value}, owner)[name]


# --------------------------------------------------------------------------- parameter files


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
        raise error(f"parameter file path must be a str or path-like; got {_short(path)}")
    src = str(path)
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except FileNotFoundError:
        raise error(f"{src}: file not found") from None
    except IsADirectoryError:
        raise error(f"{src}: is a directory, not a TOML file") from None
    except (OSError, ValueError) as exc:   # ValueError: embedded NUL in the path
        raise error(f"{src}: cannot be read ({getattr(exc, 'strerror', None) or exc})") from None
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{src}: not a UTF-8 text file (byte {exc.start})") from None
    try:
        return tomllib.loads(text), src
    except tomllib.TOMLDecodeError as exc:
        raise error(f"{src}: not valid TOML: {' '.join(str(exc).split())}") from None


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
    if kind in ("list_type", "tuple_type"):
        return "must be an array"
    if kind in ("model_type", "model_attributes_type", "dict_type"):
        return "must be a table"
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
        root = not err["loc"]         # a model validator: its message carries the values
        got = "" if err["type"] == "missing" or root else f", got {_short(err.get('input'), 77)}"
        raise error(" ".join(f"{where}: {_message(err)}{got}".split())) from None
