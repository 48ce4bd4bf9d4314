"""Load-frequency controllers, one module per concept."""

from .base import Controller, Measurement

__all__ = ["Controller", "Measurement"]
