"""Online system identifiers for the adaptive internal model of the IMC-MPC (Sec. 4.3-4.4).

One module per identifier, all sharing :class:`~lfc.ident.base.Identifier`:

- :class:`LeastSquares`, :class:`RecursiveLeastSquares`: first-order MIMO model (4.32)-(4.37);
- :class:`KalmanIdentifier`: the same model, parameters tracked by a Kalman filter (filterpy);
- :class:`PredictionErrorSS`: innovations-form state-space model by prediction-error
  minimisation (4.38), the counterpart of MATLAB ``ssest``;
- :class:`ExtremeLearningMachine`: single-hidden-layer network (4.39)-(4.42), OS-ELM update;
- :class:`GreyBoxAreaModel`: the interconnected areas (3.10)-(3.17) from ΔPc to Δf in their
  physical parameters (2H, D, R, Tg, Tt), output error with variable projection.
"""

from .base import (Identifier, NotFittedError, PoorExcitation, equilibrated_condition,
                   gram_condition, nrmse_fit_percent)
from .elm import ExtremeLearningMachine
from .grey_box import AREA_PARAMETERS, GreyBoxAreaModel
from .kalman import KalmanIdentifier
from .least_squares import LeastSquares, RecursiveLeastSquares
from .pem import PredictionErrorSS

__all__ = [
    "Identifier",
    "NotFittedError",
    "LeastSquares",
    "RecursiveLeastSquares",
    "KalmanIdentifier",
    "PredictionErrorSS",
    "ExtremeLearningMachine",
    "GreyBoxAreaModel",
    "AREA_PARAMETERS",
    "PoorExcitation",
    "gram_condition",
    "equilibrated_condition",
    "nrmse_fit_percent",
]
