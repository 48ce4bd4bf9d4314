"""Closed-loop simulation: plants, measurements, disturbances, traces and rerun recordings."""

from . import disturbance
from .plant import RECORD_SIGNALS, LinearPlant, Measurement, Plant, SimulationDiverged
from .signals import SIGNALS
from .simulate import simulate
from .trace import Series, Trace

__all__ = ["Plant", "LinearPlant", "Measurement", "SimulationDiverged", "RECORD_SIGNALS",
           "simulate", "Trace", "Series", "SIGNALS", "disturbance"]
