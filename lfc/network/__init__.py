"""Network plants: control areas of a full nonlinear power-system simulation.

:class:`AndesPlant` runs an ANDES case (IEEE 39-bus by default) behind :class:`lfc.sim.Plant`,
so the controllers of :mod:`lfc.control` run on it unchanged; :func:`equivalent_system`
derives the N-area LFC model (3.10)-(3.17) of a grouped network; :func:`load_grouping` reads
and validates the grouping of buses into areas.
"""

from .andes_plant import AndesPlant, default_code_cache
from .equivalent import NetworkData, equivalent_system, tie_stiffness
from .grouping import Grouping, GroupingFileError, load_grouping

__all__ = ["AndesPlant", "default_code_cache", "NetworkData", "equivalent_system",
           "tie_stiffness", "Grouping", "GroupingFileError", "load_grouping"]
