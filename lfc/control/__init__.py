"""Load-frequency controllers, one module per concept."""

from .base import Controller, Measurement
from .constraints import Constraints
from .hildreth import HildrethResult, hildreth
from .imc import IMC
from .laguerre import LaguerreMPC, laguerre_network, laguerre_prediction, laguerre_sequence
from .mpc import MPC, augment_incremental, discretise_area_models, prediction_matrices
from .pi import PI

__all__ = [
    "Controller", "Measurement", "Constraints", "IMC", "HildrethResult", "hildreth",
    "PI", "MPC", "LaguerreMPC", "augment_incremental", "prediction_matrices",
    "discretise_area_models", "laguerre_network", "laguerre_sequence", "laguerre_prediction",
]
