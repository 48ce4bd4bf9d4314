"""Control-area grouping of a network case: which buses form each area, which lines are ties.

A grouping file (TOML, e.g. ``data/systems/ieee39_three_area.toml``) names the network case,
lists the buses of every area and the tie lines, and records the open choices of the network
plant. :func:`load_grouping` checks the file on its own (types, a bus in two areas, a tie
line inside one area); :meth:`Grouping.check_against` checks it against the case's buses and
lines (an unknown bus, a bus in no area, a tie line that does not exist, an area-crossing line
that is not declared). Every error is one line naming the file and the field.
"""

from __future__ import annotations

from dataclasses import dataclass

from .._validation import ParameterFileError, read_toml

__all__ = ["Grouping", "GroupingFileError", "load_grouping"]

_TOP_FIELDS = {"name", "source", "description", "case", "network", "equivalent", "area",
               "tie_lines"}
_NETWORK_FIELDS = {"dt", "load_model", "disable_events"}
_LOAD_MODELS = ("constant_power", "constant_impedance")
_TURBINE_RULES = ("mean_delay", "lag")


class GroupingFileError(ParameterFileError):
    """A grouping file is malformed or does not fit its case; the message names file and field."""


@dataclass(frozen=True)
class Grouping:
    """Areas and tie lines of a network case.

    Attributes
    ----------
    name, case : str
        Grouping name; case path inside the andes package (``andes.get_case``).
    area_names : tuple of str
    area_buses : tuple of tuple of int
        Bus numbers of every area.
    tie_lines : tuple of (int, int)
        (from bus, to bus) of every tie line.
    dt : float
        Plant step [s].
    load_model : {"constant_power", "constant_impedance"}
    disable_events : bool
        Switch off the case's scheduled events (Toggle, Fault, Alter).
    turbine_rule : {"mean_delay", "lag"}
        How the lead-lag turbine maps to the lag Tt of (2.12); see
        :func:`lfc.network.equivalent.equivalent_system`.
    source : str
        The file, for error messages.
    """

    name: str
    case: str
    area_names: tuple
    area_buses: tuple
    tie_lines: tuple
    dt: float = 0.05
    load_model: str = "constant_power"
    disable_events: bool = True
    turbine_rule: str = "mean_delay"
    source: str = "code"

    @property
    def n_areas(self) -> int:
        return len(self.area_buses)

    def area_of(self) -> dict:
        """{bus: area index} for every grouped bus."""
        return {bus: i for i, buses in enumerate(self.area_buses) for bus in buses}

    def check_against(self, buses, lines) -> None:
        """Check the grouping against the case's bus numbers and (from, to) lines.

        Raises
        ------
        GroupingFileError
            A grouped bus the case lacks, a case bus in no area, a tie line the case lacks,
            or a line joining two areas that is not a declared tie line.
        """
        src = self.source
        buses = [int(b) for b in buses]
        known = set(buses)
        area_of = self.area_of()
        for i, members in enumerate(self.area_buses):
            for bus in members:
                if bus not in known:
                    raise GroupingFileError(f"{src}: area[{i}].buses: bus {bus} is not in case "
                                            f"{self.case!r}")
        missing = [b for b in buses if b not in area_of]
        if missing:
            raise GroupingFileError(f"{src}: area: bus {missing[0]} of case {self.case!r} is "
                                    f"in no area")
        pairs = {frozenset((int(a), int(b))) for a, b in lines}
        for k, (a, b) in enumerate(self.tie_lines):
            if frozenset((a, b)) not in pairs:
                raise GroupingFileError(f"{src}: tie_lines.lines[{k}]: case {self.case!r} has "
                                        f"no line {a}-{b}")
        declared = {frozenset(t) for t in self.tie_lines}
        for a, b in lines:
            a, b = int(a), int(b)
            if area_of[a] != area_of[b] and frozenset((a, b)) not in declared:
                raise GroupingFileError(f"{src}: tie_lines.lines: line {a}-{b} joins areas "
                                        f"{area_of[a] + 1} and {area_of[b] + 1} but is not "
                                        f"listed")


def _int_list(value, where: str) -> tuple:
    if not isinstance(value, list) or not value:
        raise GroupingFileError(f"{where}: must be a non-empty list of bus numbers; got "
                                f"{value!r}")
    for v in value:
        if isinstance(v, bool) or not isinstance(v, int):
            raise GroupingFileError(f"{where}: bus numbers must be integers; got {v!r}")
    return tuple(value)


def load_grouping(path) -> Grouping:
    """Read and validate a grouping file; see the module docstring for the checks.

    Parameters
    ----------
    path : str or Path
        The TOML file.

    Returns
    -------
    Grouping
    """
    data, src = read_toml(path, GroupingFileError)
    unknown = sorted(set(data) - _TOP_FIELDS)
    if unknown:
        raise GroupingFileError(f"{src}: unknown key {unknown[0]!r}; expected one of "
                                f"{sorted(_TOP_FIELDS)}")
    for key in ("name", "case", "area", "tie_lines"):
        if key not in data:
            raise GroupingFileError(f"{src}: missing field {key!r}")
    if not isinstance(data["case"], str) or not data["case"]:
        raise GroupingFileError(f"{src}: case: must be a case path inside andes; got "
                                f"{data['case']!r}")
    raw_areas = data["area"]
    if not isinstance(raw_areas, list) or len(raw_areas) < 1:
        raise GroupingFileError(f"{src}: area: expected one or more [[area]] tables")
    names, members, seen = [], [], {}
    for i, raw in enumerate(raw_areas):
        bad = sorted(set(raw) - {"name", "buses"})
        if bad:
            raise GroupingFileError(f"{src}: area[{i}]: unknown key {bad[0]!r}")
        if "buses" not in raw:
            raise GroupingFileError(f"{src}: area[{i}].buses: missing field")
        buses = _int_list(raw["buses"], f"{src}: area[{i}].buses")
        for bus in buses:
            if bus in seen:
                where = ("twice in this area" if seen[bus] == i
                         else f"also in area[{seen[bus]}]")
                raise GroupingFileError(f"{src}: area[{i}].buses: bus {bus} is {where}")
            seen[bus] = i
        names.append(str(raw.get("name", f"area{i + 1}")))
        members.append(buses)
    ties = data["tie_lines"]
    if not isinstance(ties, dict) or "lines" not in ties:
        raise GroupingFileError(f"{src}: tie_lines.lines: missing field")
    lines = ties["lines"]
    if not isinstance(lines, list):
        raise GroupingFileError(f"{src}: tie_lines.lines: must be a list of [from, to] pairs")
    tie_lines = []
    for k, pair in enumerate(lines):
        where = f"{src}: tie_lines.lines[{k}]"
        pair = _int_list(pair, where)
        if len(pair) != 2:
            raise GroupingFileError(f"{where}: must be a [from, to] pair; got {list(pair)}")
        a, b = pair
        for bus in pair:
            if bus not in seen:
                raise GroupingFileError(f"{where}: bus {bus} is in no area")
        if seen[a] == seen[b]:
            raise GroupingFileError(f"{where}: line {a}-{b} lies inside area[{seen[a]}]; a "
                                    f"tie line joins two areas")
        if frozenset(pair) in {frozenset(t) for t in tie_lines}:
            raise GroupingFileError(f"{where}: line {a}-{b} is listed twice")
        tie_lines.append((a, b))
    network = data.get("network", {})
    bad = sorted(set(network) - _NETWORK_FIELDS)
    if bad:
        raise GroupingFileError(f"{src}: network: unknown key {bad[0]!r}; expected one of "
                                f"{sorted(_NETWORK_FIELDS)}")
    dt = network.get("dt", 0.05)
    if isinstance(dt, bool) or not isinstance(dt, (int, float)) or not 0 < dt <= 1:
        raise GroupingFileError(f"{src}: network.dt: must be a step in (0, 1] s; got {dt!r}")
    load_model = network.get("load_model", "constant_power")
    if load_model not in _LOAD_MODELS:
        raise GroupingFileError(f"{src}: network.load_model: must be one of {_LOAD_MODELS}; "
                                f"got {load_model!r}")
    disable = network.get("disable_events", True)
    if not isinstance(disable, bool):
        raise GroupingFileError(f"{src}: network.disable_events: must be true or false; got "
                                f"{disable!r}")
    equivalent = data.get("equivalent", {})
    bad = sorted(set(equivalent) - {"turbine_time_constant"})
    if bad:
        raise GroupingFileError(f"{src}: equivalent: unknown key {bad[0]!r}")
    rule = equivalent.get("turbine_time_constant", "mean_delay")
    if rule not in _TURBINE_RULES:
        raise GroupingFileError(f"{src}: equivalent.turbine_time_constant: must be one of "
                                f"{_TURBINE_RULES}; got {rule!r}")
    return Grouping(name=str(data["name"]), case=data["case"], area_names=tuple(names),
                    area_buses=tuple(members), tie_lines=tuple(tie_lines), dt=float(dt),
                    load_model=load_model, disable_events=disable, turbine_rule=rule,
                    source=src)
