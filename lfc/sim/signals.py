"""The one table of per-area signal names, meanings and units used by traces and recordings."""

__all__ = ["SIGNALS"]

#: The per-area signals of every trace, with their meaning and unit.
SIGNALS: dict[str, tuple[str, str]] = {
    "df": ("frequency deviation Δf", "Hz"),
    "dPg": ("governor output deviation ΔPg", "pu"),
    "dPm": ("mechanical power deviation ΔPm", "pu"),
    "dPtie": ("tie-line power deviation ΔPtie", "pu"),
    "ace": ("area control error ACE", "pu"),
    "u": ("supplementary control ΔPc", "pu"),
    "dPL": ("load disturbance ΔPL", "pu"),
}
