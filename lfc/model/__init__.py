"""Models of the power system: the N-area LFC model (3.10)-(3.17), its discretisation, and
the chapter-2 machine models."""

from .discretise import zoh
from .system import Area, PowerSystem, SystemFileError, area_control_error, load_system

__all__ = ["Area", "PowerSystem", "SystemFileError", "area_control_error", "load_system", "zoh"]
