"""A small TOML value writer shared by the property tests that generate parameter files."""

import json
import math


def toml_value(v) -> str:
    """``v`` as TOML text: booleans, ints, floats (nan/inf too), strings, lists, inline
    tables; None becomes an empty string (TOML has no null)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        # a TOML basic string; characters kept literal (JSON would escape non-BMP ones as
        # surrogate pairs, which TOML refuses)
        return json.dumps(v, ensure_ascii=False)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k, ensure_ascii=False)} = {toml_value(x)}" for k, x in v.items()) + "}"
    if v is None:
        return '""'
    raise TypeError(v)
