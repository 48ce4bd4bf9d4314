"""Closed-loop simulation: plants, measurements, disturbances, traces and rerun recordings."""

from . import disturbance
from .plant import (RECORD_SIGNALS, IntervalMean, LinearPlant, Measurement, Plant,
                    SimulationDiverged, interval_mean)
from .signals import SIGNALS
from .simulate import simulate
from .trace import Series, Trace

__all__ = ["Plant", "LinearPlant", "Measurement", "SimulationDiverged", "RECORD_SIGNALS",
           "IntervalMean", "interval_mean",
           "simulate", "Trace", "Series", "SIGNALS", "disturbance"]
