"""Discretisation of continuous-time linear models.

One function does the zero-order hold for the whole package: the plant simulator, the
closed-loop analysis and the model-based controllers all discretise through :func:`zoh`.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

__all__ = ["zoh"]


def zoh(A: np.ndarray, B: np.ndarray, dt: float):
    """Exact zero-order-hold discretisation ``(Ad, Bd)`` of ``ẋ = A x + B u`` (4.2)-(4.3).

    Uses the block-matrix exponential expm([[A, B], [0, 0]] dt) = [[Ad, Bd], [0, I]]
    (Van Loan), exact for inputs held constant over each step.
    """
    n, m = B.shape
    block = np.zeros((n + m, n + m))
    block[:n, :n], block[:n, n:] = A, B
    phi = scipy.linalg.expm(block * dt)
    return phi[:n, :n], phi[:n, n:]
