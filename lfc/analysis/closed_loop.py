"""Closed-loop analysis of the nominal linear plant with an unconstrained linear controller.

Every linear controller of :mod:`lfc.control` (PI, MPC, LaguerreMPC) can express its law as
a discrete LTI system from the plant state to ΔPc, ``as_state_space(C_ace)``; together with
the ZOH-discretised plant (3.12) this gives the closed-loop matrix of eq. (4.21).
"""

from __future__ import annotations

import numpy as np

from ..model.discretise import zoh

__all__ = ["closed_loop_matrix", "closed_loop_radius"]

#: ZOH plants of the last few (system, sample time) pairs: an adaptive redesign checks every
#: new design against the same plant, whose discretisation need not be repeated.
_PLANT_CACHE: dict = {}
_PLANT_CACHE_SIZE = 8


def _discrete_plant(system, sample_time):
    """``(Ad, Bd, C)`` of ``system`` at ``sample_time`` (ZOH of (3.12)), memoised on the
    matrices' contents so a changed system is never served a stale plant."""
    A, Bc, _, C = system.matrices()
    key = (A.shape, A.tobytes(), Bc.shape, Bc.tobytes(), float(sample_time))
    hit = _PLANT_CACHE.get(key)
    if hit is None:
        Ad, Bd = zoh(A, Bc, sample_time)
        if len(_PLANT_CACHE) >= _PLANT_CACHE_SIZE:
            _PLANT_CACHE.pop(next(iter(_PLANT_CACHE)))
        hit = _PLANT_CACHE[key] = (Ad, Bd, C)
    return hit


def closed_loop_matrix(system, controller) -> np.ndarray:
    """Closed-loop matrix of [x; ξ], eq. (4.21) with a dynamic controller.

    Plant x+ = Ad x + Bd u (ZOH of (3.12) at the controller's sample time), controller
    ξ+ = Ak ξ + Bk x, u = Ck ξ + Dk x from ``controller.as_state_space``.
    """
    Ad, Bd, C = _discrete_plant(system, controller.sample_time)
    Ak, Bk, Ck, Dk = controller.as_state_space(C[:system.n_areas])
    n = Ad.shape[0]
    M = np.empty((n + Ak.shape[0], n + Ak.shape[0]))
    M[:n, :n], M[:n, n:] = Ad + Bd @ Dk, Bd @ Ck
    M[n:, :n], M[n:, n:] = Bk, Ak
    return M


def closed_loop_radius(system, controller) -> float:
    """Spectral radius of :func:`closed_loop_matrix`, excluding the tie-line invariant.

    With symmetric ties Σ ΔPtie is conserved, so one eigenvalue is exactly 1 whatever the
    controller; it is dropped only when it really is at 1, so a nearby unstable eigenvalue
    is never hidden.
    """
    eig = np.linalg.eigvals(closed_loop_matrix(system, controller))
    nearest = int(np.argmin(np.abs(eig - 1.0)))
    if abs(eig[nearest] - 1.0) < 1e-8:
        eig = np.delete(eig, nearest)
    return float(np.max(np.abs(eig)))
