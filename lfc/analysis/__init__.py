"""Analysis of traces and models: response metrics, controllability, closed-loop spectra and
seed statistics. Nothing here knows about the thesis."""

from . import metrics, model_error, stats
from .closed_loop import closed_loop_matrix, closed_loop_radius
from .controllability import controllability_rank, uncontrollable_modes

__all__ = ["metrics", "model_error", "stats", "closed_loop_matrix", "closed_loop_radius",
           "controllability_rank", "uncontrollable_modes"]
