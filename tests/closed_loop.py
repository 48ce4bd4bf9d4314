"""Closed-loop matrices of the discretised plant and a linear controller, for the tests."""

import numpy as np

from lfc.simulate import zoh_discretise


def closed_loop_matrix(system, controller, dt):
    """Acl of [x; ξ] for plant x+ = Ad x + Bd u and controller ξ+ = Ak ξ + Bk x, u = Ck ξ + Dk x.

    ``dt`` must equal the controller sample time (the plant is discretised by ZOH at it).
    """
    A, Bc, _, C = system.matrices()
    n = system.n_areas
    Ad, Bd = zoh_discretise(A, Bc, dt)
    Ak, Bk, Ck, Dk = controller.as_state_space(C[:n])
    return np.block([[Ad + Bd @ Dk, Bd @ Ck], [Bk, Ak]])


def check_stable(system, Acl):
    """Assert that Acl is Schur stable apart from the conserved Σ ΔPtie mode.

    With symmetric tie coefficients d/dt Σ_i ΔPtie_i = 0, so wᵀ Acl = wᵀ for w selecting the
    tie-line states: one eigenvalue is exactly 1 whatever the controller, and the motion on
    wᵀx = 0 (every physical initial condition) must decay.
    """
    n_x = 4 * system.n_areas
    w = np.zeros(Acl.shape[0])
    w[3:n_x:4] = 1.0
    np.testing.assert_allclose(w @ Acl, w, atol=1e-10)
    eig = np.linalg.eigvals(Acl)
    k = int(np.argmin(np.abs(eig - 1.0)))
    assert abs(eig[k] - 1.0) < 1e-8
    rest = np.delete(eig, k)
    assert np.max(np.abs(rest)) < 1.0 - 1e-6, np.max(np.abs(rest))
    return np.max(np.abs(rest))
