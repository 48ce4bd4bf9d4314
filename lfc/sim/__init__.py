"""Closed-loop simulation: plants, measurements, disturbances, traces, rerun recordings, the
compiled closed loop and batches of scenarios."""

from . import disturbance
from .batch import BatchTrace, perturbed_systems, simulate_batch
from .plant import (RECORD_SIGNALS, IntervalMean, LinearPlant, Measurement, Plant,
                    SimulationDiverged, interval_mean)
from .signals import SIGNALS
from .simulate import MAX_TRACE_BYTES, simulate
from .trace import Series, Trace

__all__ = ["Plant", "LinearPlant", "Measurement", "SimulationDiverged", "RECORD_SIGNALS",
           "IntervalMean", "interval_mean",
           "simulate", "simulate_batch", "MAX_TRACE_BYTES", "perturbed_systems", "BatchTrace",
           "Trace", "Series", "SIGNALS", "disturbance"]
