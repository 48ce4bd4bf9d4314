"""lfc: reproducible load frequency control of interconnected power systems.

Reproduces and extends the thesis *An Advanced Load Frequency Control Based on Adaptive
Model Predictive Control*: an N-area power system (eqs. 3.10-3.17), PI, classical and
Laguerre MPC with Hildreth's QP, and an adaptive Internal Model Control whose model is
re-identified online.

Layers, imports pointing one way: :mod:`lfc.study` (the thesis) → :mod:`lfc.analysis`,
:mod:`lfc.control`, :mod:`lfc.ident` → :mod:`lfc.sim` → :mod:`lfc.model`.
"""

from .analysis import metrics
from .model import Area, PowerSystem, SystemFileError, load_system
from .sim import (BatchTrace, LinearPlant, Plant, Series, SimulationDiverged, Trace, disturbance,
                  perturbed_systems, simulate, simulate_batch)

__all__ = [
    "Area", "PowerSystem", "SystemFileError", "load_system",
    "Plant", "LinearPlant", "SimulationDiverged", "simulate", "simulate_batch",
    "perturbed_systems", "BatchTrace",
    "Trace", "Series", "disturbance", "metrics",
]
__version__ = "0.1.0"
