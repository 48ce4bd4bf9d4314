"""Closed-loop checks shared by the controller tests."""

import numpy as np

from lfc.analysis.closed_loop import closed_loop_matrix  # noqa: F401  (re-exported for the tests)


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


def assert_offset_free(trace, load, atol):
    """The LFC objective after a load step: ACE and Δf back to 0, each area serving its own
    load ΔPm_i = ΔPL_i (the analytic steady state of a loop with integral action)."""
    np.testing.assert_allclose(trace.ace[-1], 0.0, atol=atol)
    np.testing.assert_allclose(trace.df[-1], 0.0, atol=atol)
    np.testing.assert_allclose(trace.dPm[-1], load, atol=atol)
