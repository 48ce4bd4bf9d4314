"""Closed-loop simulation: plants, measurements, disturbances, traces and rerun recordings."""

from . import disturbance
from .batch import BatchTrace, perturbed_systems, simulate_batch
from .plant import RECORD_SIGNALS, LinearPlant, Measurement, Plant, SimulationDiverged
from .signals import SIGNALS
from .simulate import simulate
from .trace import Series, Trace

__all__ = ["Plant", "LinearPlant", "Measurement", "SimulationDiverged", "RECORD_SIGNALS",
           "simulate", "simulate_batch", "perturbed_systems", "BatchTrace", "Trace", "Series",
           "SIGNALS", "disturbance"]
