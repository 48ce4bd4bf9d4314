"""Experiment files: the open choices of a case study, validated, and the controllers they define.

An experiment file (``data/experiments/*.toml``) has three kinds of table:

``[simulation]``
    ``dt`` [s] and any ``t_end_*`` / ``*_period`` durations [s] (all positive floats).
``[plant]``
    ``grc`` (bool) and, when ``grc = true``, ``generation_rate_limit`` [pu/s].
``[controllers.NAME]``
    ``kind`` = ``"pi"``, ``"mpc"`` or ``"laguerre"`` and that controller's parameters, with an
    optional ``[controllers.NAME.constraints]`` table (fields of
    :class:`~lfc.control.Constraints`) for the predictive controllers.

:func:`load_experiment` validates everything before anything is built: an unknown key, a
wrong type or an out-of-range value raises :class:`ExperimentFileError` with one line naming
the file and the field. :func:`build_controller` turns one controller table into a
controller for a given system.
"""

from __future__ import annotations

import math

from .._validation import read_toml
from ..control import PI, Constraints, LaguerreMPC, MPC

__all__ = ["ExperimentFileError", "load_experiment", "build_controller", "plant_options"]


class ExperimentFileError(ValueError):
    """An experiment file is malformed; the message names the file and the field."""


# field -> (type, check, description); check returns True when the value is acceptable
_POS = (lambda v: v > 0, "> 0")
_NONNEG = (lambda v: v >= 0, ">= 0")
_ANY = (lambda v: True, "any value")
_INT1 = (lambda v: v >= 1, ">= 1")
_A = (lambda v: 0 <= v < 1, "in [0, 1)")

_PREDICTIVE = {
    "kind": ("str", None),
    "sample_time": ("float", _POS),
    "prediction_horizon": ("int", _INT1),
    "output_weight": ("float", _NONNEG),
    "rate_weight": ("float", _POS),
    "augmentation": ("choice:velocity,input", None),
    "decentralised": ("bool", None),
    "constraints": ("table", None),
}
_SCHEMAS = {
    "pi": {
        "kind": ("str", None),
        "integral_gain": ("floats", _ANY),
        "proportional_gain": ("floats", _ANY),
        "sample_time": ("float", _POS),
    },
    "mpc": {**_PREDICTIVE, "control_horizon": ("int", _INT1)},
    "laguerre": {**_PREDICTIVE, "a": ("float", _A), "N": ("int", _INT1)},
}
_REQUIRED = {
    "pi": ("integral_gain",),
    "mpc": ("sample_time", "prediction_horizon", "control_horizon"),
    "laguerre": ("sample_time", "prediction_horizon"),
}
_CONSTRAINTS = {
    "du_min": ("float", _ANY), "du_max": ("float", _ANY),
    "u_min": ("float", _ANY), "u_max": ("float", _ANY),
    "y_min": ("float", _ANY), "y_max": ("float", _ANY),
    "slack_weight": ("float", _POS),
    "input_horizon": ("int", _INT1), "output_horizon": ("int", _INT1),
}
_PLANT = {"grc": ("bool", None), "generation_rate_limit": ("float", _POS)}


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _check_field(where: str, key: str, value, kind: str, check):
    here = f"{where}.{key}"
    if kind == "float":
        if not _is_number(value) or not math.isfinite(value):
            raise ExperimentFileError(f"{here}: must be a finite number; got {value!r}")
        value = float(value)
    elif kind == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ExperimentFileError(f"{here}: must be an integer; got {value!r}")
    elif kind == "bool":
        if not isinstance(value, bool):
            raise ExperimentFileError(f"{here}: must be true or false; got {value!r}")
    elif kind == "str":
        if not isinstance(value, str):
            raise ExperimentFileError(f"{here}: must be a string; got {value!r}")
    elif kind == "floats":
        items = value if isinstance(value, list) else [value]
        if not items or not all(_is_number(v) and math.isfinite(v) for v in items):
            raise ExperimentFileError(f"{here}: must be a number or a list of numbers; "
                                      f"got {value!r}")
        value = [float(v) for v in items] if isinstance(value, list) else float(value)
        items = value if isinstance(value, list) else [value]
        if check is not None and not all(check[0](v) for v in items):
            raise ExperimentFileError(f"{here}: every value must be {check[1]}; got {value!r}")
        return value
    elif kind.startswith("choice:"):
        options = kind.split(":", 1)[1].split(",")
        if value not in options:
            raise ExperimentFileError(f"{here}: must be one of {options}; got {value!r}")
    elif kind == "table":
        if not isinstance(value, dict):
            raise ExperimentFileError(f"{here}: must be a table; got {value!r}")
        return value
    if check is not None and not check[0](value):
        raise ExperimentFileError(f"{here}: must be {check[1]}; got {value!r}")
    return value


def _check_table(where: str, table, schema: dict) -> dict:
    if not isinstance(table, dict):
        raise ExperimentFileError(f"{where}: must be a table; got {table!r}")
    out = {}
    for key, value in table.items():
        if key not in schema:
            raise ExperimentFileError(f"{where}.{key}: unknown key {key!r}; expected one of "
                                      f"{sorted(schema)}")
        kind, check = schema[key]
        out[key] = _check_field(where, key, value, kind, check)
    return out


def _check_controller(where: str, raw) -> dict:
    if not isinstance(raw, dict):
        raise ExperimentFileError(f"{where}: must be a table; got {raw!r}")
    kind = raw.get("kind")
    if kind not in _SCHEMAS:
        raise ExperimentFileError(f"{where}.kind: must be one of {sorted(_SCHEMAS)}; "
                                  f"got {kind!r}")
    spec = _check_table(where, raw, _SCHEMAS[kind])
    for key in _REQUIRED[kind]:
        if key not in spec:
            raise ExperimentFileError(f"{where}.{key}: missing field")
    if kind == "mpc" and spec["prediction_horizon"] < spec["control_horizon"]:
        raise ExperimentFileError(f"{where}.prediction_horizon: must be >= control_horizon = "
                                  f"{spec['control_horizon']}; got {spec['prediction_horizon']}")
    if kind == "laguerre" and spec["prediction_horizon"] < spec.get("N", 4):
        raise ExperimentFileError(f"{where}.prediction_horizon: must be >= N = "
                                  f"{spec.get('N', 4)}; got {spec['prediction_horizon']}")
    if "constraints" in spec:
        cons = _check_table(f"{where}.constraints", spec["constraints"], _CONSTRAINTS)
        try:
            Constraints(**cons)
        except (TypeError, ValueError) as exc:
            raise ExperimentFileError(f"{where}.constraints: {exc}") from None
        spec["constraints"] = cons
    spec["_where"] = where
    return spec


def load_experiment(path) -> dict:
    """Read and validate an experiment file (e.g. ``data/experiments/ch3.toml``).

    Returns
    -------
    dict
        ``{"path": str, "simulation": {...}, "plant": {...}, "controllers": {name: spec}}``
        with every value checked; pass a spec to :func:`build_controller`.

    Raises
    ------
    ExperimentFileError
        One line naming the file and the field: unknown key, wrong type, out-of-range value,
        missing field, or inconsistent values (e.g. Np < Nc, lower bound > upper bound).
    """
    data, src = read_toml(path, ExperimentFileError)
    allowed = {"simulation", "plant", "controllers"}
    for key in data:
        if key not in allowed:
            raise ExperimentFileError(f"{src}: {key}: unknown key {key!r}; expected one of "
                                      f"{sorted(allowed)}")
    sim_raw = data.get("simulation", {})
    if not isinstance(sim_raw, dict):
        raise ExperimentFileError(f"{src}: simulation: must be a table")
    sim_schema = {k: ("float", _POS) for k in sim_raw
                  if k == "dt" or k.startswith("t_end") or k.endswith("_period")}
    simulation = _check_table(f"{src}: simulation", sim_raw, sim_schema)
    plant = _check_table(f"{src}: plant", data.get("plant", {}), _PLANT)
    if plant.get("grc") and "generation_rate_limit" not in plant:
        raise ExperimentFileError(f"{src}: plant.generation_rate_limit: missing field "
                                  f"(required when grc = true)")
    raw_ctrl = data.get("controllers", {})
    if not isinstance(raw_ctrl, dict):
        raise ExperimentFileError(f"{src}: controllers: must be a table of tables")
    controllers = {name: _check_controller(f"{src}: controllers.{name}", spec)
                   for name, spec in raw_ctrl.items()}
    return {"path": src, "simulation": simulation, "plant": plant, "controllers": controllers}


def plant_options(experiment: dict) -> dict:
    """Keyword arguments of :func:`lfc.simulate` from the ``[plant]`` and ``[simulation]`` tables
    (``dt`` and ``generation_rate_limit``)."""
    plant = experiment.get("plant", {})
    options = {"generation_rate_limit": plant.get("generation_rate_limit") if plant.get("grc")
               else None}
    if "dt" in experiment.get("simulation", {}):
        options["dt"] = experiment["simulation"]["dt"]
    return options


def build_controller(system, spec: dict):
    """Build the controller described by one validated ``[controllers.NAME]`` table.

    Parameters
    ----------
    system : PowerSystem
        The system the controller serves (predictive controllers use its area models).
    spec : dict
        ``load_experiment(path)["controllers"][name]``.

    Returns
    -------
    PI, MPC or LaguerreMPC
    """
    params = {k: v for k, v in spec.items() if k not in ("kind", "_where")}
    where = spec.get("_where", "controller spec")
    kind = spec.get("kind")
    try:
        if kind == "pi":
            return PI(system, **params)
        if "constraints" in params:
            params["constraints"] = Constraints(**params["constraints"])
        if kind == "mpc":
            return MPC(system, **params)
        if kind == "laguerre":
            return LaguerreMPC(system, **params)
    except (TypeError, ValueError) as exc:
        raise ExperimentFileError(f"{where}: {exc}") from None
    raise ExperimentFileError(f"{where}.kind: must be one of {sorted(_SCHEMAS)}; got {kind!r}")
