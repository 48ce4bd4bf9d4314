"""Hildreth's quadratic-programming procedure, eqs. (4.24)-(4.28).

Solves the strictly convex QP

    minimise  ½ xᵀ E x + xᵀ F    subject to  M x <= γ

through its dual. With H = M E⁻¹ Mᵀ and K = γ + M E⁻¹ F the dual is

    maximise  −½ λᵀ H λ − λᵀ K − ½ Fᵀ E⁻¹ F    subject to  λ >= 0,

which Hildreth solves by coordinate ascent, one multiplier at a time (Wang 2009, *Model
Predictive Control System Design and Implementation Using MATLAB*, Sec. 2.4, eq. 2.44):

    w_i = −(k_i + Σ_{j<i} h_ij λ_j^{m+1} + Σ_{j>i} h_ij λ_j^m) / h_ii,   λ_i^{m+1} = max(0, w_i)

and recovers the primal solution x = −E⁻¹(F + Mᵀ λ*) (4.27). The multipliers of the inactive
constraints end at zero; those of the active set satisfy (4.28). The thesis prints only
(4.24)-(4.28), not the iteration itself.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numba
import numpy as np
import scipy.linalg

from ..sim.compiled import NONFINITE_CONTROL, CompiledLaw, hold_and_step, measure_ace

__all__ = ["HildrethResult", "hildreth", "ConstrainedMPCLaw"]


@dataclass(frozen=True)
class HildrethResult:
    """Result of :func:`hildreth`.

    Attributes
    ----------
    x : ndarray (n,)
        Primal solution, eq. (4.27). When ``converged`` is False it is the primal point of the
        last multiplier iterate (finite, but not a certified optimum).
    lambda_ : ndarray (n_constraints,)
        Lagrange multipliers λ* >= 0 (``lambda`` is a Python keyword).
    converged : bool
        True when the multipliers converged *and* x satisfies M x <= γ to the tolerance.
    n_iter : int
        Number of full sweeps over the multipliers (0 when the unconstrained optimum is
        feasible).
    active : ndarray of bool (n_constraints,)
        Constraints with a positive multiplier (the active set of (4.26)-(4.28)).
    max_violation : float
        max(M x − γ, 0).
    message : str
        Why the iteration stopped.
    """

    x: np.ndarray
    lambda_: np.ndarray
    converged: bool
    n_iter: int
    active: np.ndarray
    max_violation: float
    message: str

    @property
    def lam(self) -> np.ndarray:
        """Alias of :attr:`lambda_`."""
        return self.lambda_


# ``result.lambda_`` is the attribute; ``getattr(result, "lambda")`` works too.
setattr(HildrethResult, "lambda", property(lambda self: self.lambda_,
                                            doc="Alias of :attr:`lambda_`."))


def _check_qp(E, F, M, gamma):
    E = np.asarray(E, dtype=float)
    if E.ndim != 2 or E.shape[0] != E.shape[1] or E.shape[0] == 0:
        raise ValueError(f"The 'E' parameter of hildreth must be a square (n, n) matrix. "
                         f"Got shape {E.shape} instead.")
    n = E.shape[0]
    F = np.asarray(F, dtype=float).reshape(-1)
    if F.shape != (n,):
        raise ValueError(f"The 'F' parameter of hildreth must have shape ({n},). "
                         f"Got {F.shape} instead.")
    M = np.asarray(M, dtype=float)
    if M.ndim == 1 and M.size == n:
        M = M.reshape(1, n)
    if M.ndim != 2 or M.shape[1] != n:
        raise ValueError(f"The 'M' parameter of hildreth must have shape (n_constraints, {n}). "
                         f"Got {M.shape} instead.")
    gamma = np.asarray(gamma, dtype=float).reshape(-1)
    if gamma.shape != (M.shape[0],):
        raise ValueError(f"The 'gamma' parameter of hildreth must have shape ({M.shape[0]},). "
                         f"Got {gamma.shape} instead.")
    for name, arr in (("E", E), ("F", F), ("M", M), ("gamma", gamma)):
        if not np.all(np.isfinite(arr)):
            raise ValueError(f"The '{name}' parameter of hildreth contains NaN or inf.")
    scale = max(1.0, float(np.max(np.abs(E))))
    if not np.allclose(E, E.T, rtol=0, atol=1e-10 * scale):
        raise ValueError("The 'E' parameter of hildreth must be symmetric; "
                         f"max |E - E^T| = {np.max(np.abs(E - E.T)):.3g}.")
    try:
        chol = scipy.linalg.cho_factor(0.5 * (E + E.T), lower=True, check_finite=False)
    except np.linalg.LinAlgError:
        raise ValueError("The 'E' parameter of hildreth must be positive definite "
                         "(the QP must be strictly convex); Cholesky factorisation failed.") from None
    if np.any(np.diag(chol[0]) <= 1e-12 * np.sqrt(scale)):
        raise ValueError("The 'E' parameter of hildreth must be positive definite "
                         "(the QP must be strictly convex); it is numerically singular.")
    return E, F, M, gamma, chol


def hildreth(E, F, M, gamma, *, max_iter: int = 500, tol: float = 1e-10,
             feas_tol: float = 1e-9, compiled: bool = True) -> HildrethResult:
    """Solve min ½xᵀEx + xᵀF s.t. Mx <= γ by Hildreth's procedure, eqs. (4.24)-(4.28).

    The unconstrained optimum x = −E⁻¹F is tried first and returned if it is feasible
    (Wang 2009, Sec. 2.4). Otherwise the dual multipliers are updated by coordinate ascent
    (see the module docstring). After each sweep the KKT conditions of x(λ) (4.27) are
    checked: stationarity and λ >= 0 hold by construction, so the iteration stops as soon as
    x is feasible (M x − γ <= feas_tol) and every constraint with λ_i > 0 is tight
    (γ_i − M_i x <= feas_tol), or when the largest change of a multiplier in a sweep is below
    ``tol`` (relative to max(1, max λ), Wang's criterion); ``max_iter`` bounds the sweeps.
    The KKT test matters for degenerate duals (more active constraints than free
    directions), where λ is not unique and may converge very slowly while x already has.

    Parameters
    ----------
    E : array_like (n, n)
        Symmetric positive-definite Hessian.
    F : array_like (n,)
        Linear term.
    M : array_like (n_constraints, n)
        Constraint matrix.
    gamma : array_like (n_constraints,)
        Constraint bounds γ.
    max_iter : int, default 500
        Maximum number of sweeps over all multipliers.
    tol : float, default 1e-10
        Tolerance on the multiplier change per sweep.
    feas_tol : float, default 1e-9
        Primal feasibility / complementarity tolerance, relative to max(1, max |γ|).
    compiled : bool, default True
        Run the sweeps in compiled code (numba, cached on disk); False runs the Python
        reference implementation of the same iteration (equal to rounding).

    Returns
    -------
    HildrethResult
        ``converged`` is True only when the final x satisfies the KKT conditions to
        ``feas_tol``. It is False (and the result still finite) when the sweeps did not
        converge, when the multipliers grew without bound (the signature of infeasible
        constraints: the dual is then unbounded), or when x violates a constraint.

    Raises
    ------
    ValueError
        If shapes disagree, an input is not finite, or E is not symmetric positive definite.
    """
    if isinstance(max_iter, bool) or not isinstance(max_iter, (int, np.integer)) or max_iter < 1:
        raise ValueError(f"The 'max_iter' parameter of hildreth must be an integer >= 1. "
                         f"Got {max_iter!r} instead.")
    for name, value in (("tol", tol), ("feas_tol", feas_tol)):
        if isinstance(value, bool) or not isinstance(value, (int, float, np.floating)) \
                or not (np.isfinite(value) and value > 0):
            raise ValueError(f"The '{name}' parameter of hildreth must be a positive float. "
                             f"Got {value!r} instead.")
    E, F, M, gamma, chol = _check_qp(E, F, M, gamma)
    E_inv_F = scipy.linalg.cho_solve(chol, F, check_finite=False)
    E_inv_Mt = scipy.linalg.cho_solve(chol, M.T, check_finite=False)
    return _hildreth_factored(E_inv_F, E_inv_Mt, M, gamma, M @ E_inv_Mt,
                              max_iter=int(max_iter), tol=float(tol),
                              feas_tol=float(feas_tol), compiled=bool(compiled))


def _hildreth_factored(E_inv_F, E_inv_Mt, M, gamma, H, *, max_iter, tol,
                       feas_tol=1e-9, compiled=True) -> HildrethResult:
    """Hildreth's iteration with E⁻¹F, E⁻¹Mᵀ and H = M E⁻¹ Mᵀ precomputed (no validation)."""
    if not compiled:
        return _hildreth_python(E_inv_F, E_inv_Mt, M, gamma, H, max_iter=max_iter, tol=tol,
                                feas_tol=feas_tol)
    x, lam, status, n_iter, viol, converged = hildreth_kernel(
        np.ascontiguousarray(E_inv_F, dtype=float), np.ascontiguousarray(E_inv_Mt, dtype=float),
        np.ascontiguousarray(M, dtype=float), np.ascontiguousarray(gamma, dtype=float),
        np.ascontiguousarray(H, dtype=float), int(max_iter), float(tol), float(feas_tol))
    if status == _MULTIPLIERS and not converged:
        message = f"multipliers converged but the KKT conditions fail (violation {viol:.3g})"
    elif status == _NOT_CONVERGED:
        message = f"not converged in {max_iter} sweeps"
    else:
        message = _MESSAGES[status]
    return HildrethResult(x, lam, bool(converged), int(n_iter), lam > 0.0, float(viol), message)


# Why :func:`hildreth_kernel` stopped.
(_NO_CONSTRAINTS, _FREE_OPTIMUM, _KKT, _MULTIPLIERS, _NOT_CONVERGED, _DIVERGED,
 _ZERO_ROW) = range(7)
_MESSAGES = {
    _NO_CONSTRAINTS: "no constraints",
    _FREE_OPTIMUM: "unconstrained optimum is feasible",
    _KKT: "converged (KKT conditions hold)",
    _MULTIPLIERS: "multipliers converged",
    _DIVERGED: "multipliers diverge: the constraints are infeasible",
    _ZERO_ROW: "infeasible: a constraint row of M is zero but its γ is negative",
}


@numba.njit(cache=True, nogil=True)
def hildreth_kernel(E_inv_F, E_inv_Mt, M, gamma, H, max_iter, tol,
                    feas_tol):  # pragma: no cover - compiled
    """Compiled Hildreth iteration, the same arithmetic as :func:`_hildreth_python`.

    Returns
    -------
    (x, lambda, status, n_iter, max_violation, kkt)
        ``status`` is why the iteration stopped (one of the exit states above); ``kkt``
        whether the final x satisfies the KKT conditions to the tolerance, which is the
        result's ``converged`` for the iterating states.
    """
    n_con, n = M.shape
    g_max = 0.0
    for i in range(n_con):
        g_max = max(g_max, abs(gamma[i]))
    feas = feas_tol * max(1.0, g_max)
    x0 = -E_inv_F
    lam = np.zeros(n_con)
    if n_con == 0:
        return x0, lam, _NO_CONSTRAINTS, 0, 0.0, True
    viol0 = M @ x0 - gamma
    if np.all(viol0 <= feas):
        return x0, lam, _FREE_OPTIMUM, 0, max(0.0, viol0.max()), True
    K = gamma + M @ E_inv_F                                   # K = γ + M E⁻¹ F
    h_diag = np.diag(H).copy()
    h_scale = 1.0
    for i in range(n_con):
        h_scale = max(h_scale, abs(h_diag[i]))
    skip = h_diag <= 1e-14 * h_scale
    for i in range(n_con):
        if skip[i] and gamma[i] < -feas:
            return x0, lam, _ZERO_ROW, 0, max(0.0, viol0.max()), False
    v = K.copy()
    k_max = 1.0
    for i in range(n_con):
        k_max = max(k_max, abs(K[i]))
    blowup = 1e12 * k_max
    status, n_iter = _NOT_CONVERGED, 0
    for sweep in range(1, max_iter + 1):
        n_iter = sweep
        change = 0.0
        for i in range(n_con):
            if skip[i]:
                continue
            old = lam[i]
            w = old - v[i] / h_diag[i]            # Wang (2009) eq. 2.44
            new = w if w > 0.0 else 0.0
            d = new - old
            if d != 0.0:
                lam[i] = new
                for j in range(n_con):
                    v[j] += d * H[j, i]
                d = abs(d)
                if d > change:
                    change = d
        big = lam.max()
        if not np.isfinite(big) or big > blowup:
            status = _DIVERGED
            break
        kkt = v.min() >= -feas
        if kkt:
            for i in range(n_con):
                if lam[i] > 0.0 and v[i] > feas:
                    kkt = False
                    break
        if kkt:
            status = _KKT
            break
        if change <= tol * max(1.0, big):
            status = _MULTIPLIERS
            break
    x = -E_inv_F - E_inv_Mt @ lam                             # x = −E⁻¹(F + Mᵀλ*), (4.27)
    slack = gamma - M @ x
    viol = max(0.0, -slack.min())
    ok = viol <= feas
    for i in range(n_con):
        if lam[i] > 0.0 and slack[i] > feas:
            ok = False
    return x, lam, status, n_iter, viol, ok


def _hildreth_python(E_inv_F, E_inv_Mt, M, gamma, H, *, max_iter, tol,
                     feas_tol=1e-9) -> HildrethResult:
    """The reference Python implementation of Hildreth's iteration (see :func:`hildreth`)."""
    n_con = M.shape[0]
    feas = feas_tol * max(1.0, float(np.max(np.abs(gamma), initial=0.0)))
    x0 = -E_inv_F                                             # unconstrained optimum
    if n_con == 0:
        return HildrethResult(x0, np.zeros(0), True, 0, np.zeros(0, bool), 0.0,
                              "no constraints")
    viol0 = M @ x0 - gamma
    if np.all(viol0 <= feas):
        return HildrethResult(x0, np.zeros(n_con), True, 0, np.zeros(n_con, bool),
                              max(0.0, float(viol0.max())), "unconstrained optimum is feasible")
    K = gamma + M @ E_inv_F                                   # K = γ + M E⁻¹ F
    h_diag = np.diag(H).copy()
    degenerate = h_diag <= 1e-14 * max(1.0, float(np.max(np.abs(h_diag))))
    if np.any(degenerate & (gamma < -feas)):
        # a zero constraint row 0 <= γ_i with γ_i < 0 can never hold
        return HildrethResult(x0, np.zeros(n_con), False, 0, np.zeros(n_con, bool),
                              max(0.0, float(viol0.max())),
                              "infeasible: a constraint row of M is zero but its γ is negative")
    # v = K + Hλ = γ − M x(λ) is kept up to date: a multiplier that stays at zero costs one
    # comparison, a changed one a rank-one update of v (the sweep is exact Gauss-Seidel).
    lam = np.zeros(n_con)
    v = K.copy()
    H_cols = np.ascontiguousarray(H.T)
    hd = h_diag.tolist()
    skip = degenerate.tolist()
    blowup = 1e12 * max(1.0, float(np.max(np.abs(K))))
    message, n_iter = f"not converged in {max_iter} sweeps", 0
    for n_iter in range(1, max_iter + 1):
        change = 0.0
        for i in range(n_con):
            if skip[i]:
                continue
            old = lam[i]
            # w_i = −(k_i + Σ_{j≠i} h_ij λ_j) / h_ii, λ_i = max(0, w_i) (Wang 2009, eq. 2.44)
            w = old - v[i] / hd[i]
            new = w if w > 0.0 else 0.0
            d = new - old
            if d != 0.0:
                lam[i] = new
                v += d * H_cols[i]
                d = abs(d)
                if d > change:
                    change = d
        big = float(lam.max())
        if not np.isfinite(big) or big > blowup:
            message = "multipliers diverge: the constraints are infeasible"
            break
        if v.min() >= -feas and np.all(v[lam > 0.0] <= feas):
            message = "converged (KKT conditions hold)"
            break
        if change <= tol * max(1.0, big):
            message = "multipliers converged"
            break
    x = -E_inv_F - E_inv_Mt @ lam                             # x = −E⁻¹(F + Mᵀλ*), (4.27)
    slack = gamma - M @ x
    viol = float(max(0.0, -slack.min()))
    converged = viol <= feas and bool(np.all(slack[lam > 0.0] <= feas))
    if not converged and message.startswith("multipliers converged"):
        message = f"multipliers converged but the KKT conditions fail (violation {viol:.3g})"
    return HildrethResult(x, lam, bool(converged), n_iter, lam > 0.0, viol, message)


# --- the constrained MPC step, compiled and fused with the plant --------------------------------


@numba.njit(cache=True, nogil=True)
def constrained_mpc_loop(Ad, Bc, Bl, bias, load, ratio, low, high, grc_step, bound, out, U,
                         n_loc, velocity, K, g0, gx, gu, members, M, M_theta, E_inv_Mt, H,
                         E_inv_G, T0, bounds, n_theta, max_iter, tol, feas_tol, active,
                         slack_max, failures):  # pragma: no cover - compiled
    """The constrained (Laguerre) MPC of :mod:`lfc.control.mpc` fused with the plant.

    Per controller sample and agent a (an area, or the whole system when centralised) it
    does what ``_PredictiveController._compute`` and ``_constrained_move`` do, in the same
    order: x̃ from the measured state, the unconstrained move Δu = −K x̃ (4.23), the bounds
    γ = g0 + gx x̃ + gu u(k−1) (tightest of merged rows), and, when the unconstrained optimum
    violates them, Hildreth's QP (4.24)-(4.28) by :func:`hildreth_kernel`; a QP that fails
    falls back to the clipped unconstrained move. The plant step is
    :func:`lfc.sim.compiled.hold_and_step`. Per agent arrays are stacked on axis 0.

    Returns (status, k) as :func:`lfc.sim.compiled.fused_loop`; ``active[s]`` and
    ``slack_max[s]`` record sample s, ``failures[0]`` the failed QPs and ``failures[1]`` the
    first sample with a failure (−1 if none).
    """
    n_steps, n, m = load.shape[0], Ad.shape[0], Bc.shape[1]
    n_ag, m_a, n_aug = K.shape
    n_z = M.shape[2]
    du_lo, du_hi, u_lo, u_hi = bounds[0], bounds[1], bounds[2], bounds[3]
    x, x_prev, x_new = np.zeros(n), np.zeros(n), np.zeros(n)
    ace, u, u_req = np.zeros(m), np.zeros(m), np.zeros(m)
    x_aug, du, gamma = np.zeros(n_aug), np.zeros(m_a), np.zeros(M.shape[1])
    out[:, 0, :] = 0.0
    sample = 0
    for k in range(n_steps):
        if k % ratio == 0:
            measure_ace(x, bias, ace)                                # ACE (3.11)
            any_active = False
            worst_slack = 0.0
            for a in range(n_ag):
                xo, uo = a * n_loc, a * m_a
                for j in range(n_loc):
                    x_aug[j] = x[xo + j] - x_prev[xo + j] if velocity else x[xo + j]
                for j in range(m_a):
                    x_aug[n_loc + j] = ace[uo + j] if velocity else u[uo + j]
                for i in range(m_a):
                    s = 0.0
                    for j in range(n_aug):
                        s += K[a, i, j] * x_aug[j]
                    du[i] = -s                                   # Δu = −K x̃ (4.23)
                gu_u = np.zeros(g0.shape[1])
                for r in range(g0.shape[1]):
                    for j in range(m_a):
                        gu_u[r] += gu[a, r, j] * u[uo + j]
                gamma_all = g0[a] + gx[a] @ x_aug + gu_u
                for r in range(gamma.shape[0]):
                    gamma[r] = gamma_all[members[a, 0, r]]
                    for c in range(1, members.shape[1]):
                        gamma[r] = min(gamma[r], gamma_all[members[a, c, r]])
                theta_free = E_inv_G[a] @ x_aug
                theta_free *= -1.0
                g_max = 0.0
                for r in range(gamma.shape[0]):
                    g_max = max(g_max, abs(gamma[r]))
                feas = feas_tol * max(1.0, g_max)
                if (M_theta[a] @ theta_free - gamma).max() > feas:
                    any_active = True
                    E_inv_F = np.zeros(n_z)
                    E_inv_F[:n_theta] = -theta_free
                    z, lam, status, n_iter, viol, ok = hildreth_kernel(
                        E_inv_F, E_inv_Mt[a], M[a], gamma.copy(), H[a], max_iter, tol, feas_tol)
                    if ok:
                        for i in range(m_a):
                            s = 0.0
                            for j in range(n_theta):
                                s += T0[a, i, j] * z[j]
                            du[i] = s
                        sl = 0.0
                        for j in range(n_theta, n_z):
                            sl = max(sl, z[j])
                        worst_slack = max(worst_slack, sl)
                    else:
                        failures[0] += 1
                        if failures[1] < 0:
                            failures[1] = sample
                for i in range(m_a):
                    u_prev = u[uo + i]
                    u_new = min(max(u_prev + min(max(du[i], du_lo), du_hi), u_lo), u_hi)
                    u_req[uo + i] = u_prev + (u_new - u_prev)
            for i in range(m):
                if not np.isfinite(u_req[i]):
                    return NONFINITE_CONTROL, k
            for i in range(m):
                u[i] = min(max(u_req[i], low[i]), high[i])           # the plant's limits
            for j in range(n):
                x_prev[j] = x[j]
            active[sample] = any_active
            slack_max[sample] = worst_slack
            sample += 1
        done = hold_and_step(Ad, Bc, Bl, bias, x, x_new, u, load, k, grc_step, bound, out, U)
        if done[0] >= 0:
            return done
    return 0, n_steps - 1


class ConstrainedMPCLaw(CompiledLaw):
    """A constrained (Laguerre) MPC packed for :func:`constrained_mpc_loop`.

    Built by ``_PredictiveController.linear_law`` from its agents' designs (all agents must
    have the same dimensions); :meth:`finish` writes the per-sample QP records back into the
    controller (``qp_active_``, ``slack_``, ``qp_failures_`` and the fallback warning), so its
    ``extras()`` are those of a generic run.
    """

    def __init__(self, controller, designs, n_loc: int, velocity: bool):
        qps = [d.qp for d in designs]
        self.controller = controller
        self.n_loc, self.velocity = int(n_loc), bool(velocity)
        stack = (lambda key: np.ascontiguousarray(np.stack([q[key] for q in qps]), dtype=float))
        self.K = np.ascontiguousarray(np.stack([d.K for d in designs]), dtype=float)
        self.arrays = {key: stack(key) for key in ("g0", "gx", "gu", "M", "M_theta", "E_inv_Mt",
                                                     "H", "E_inv_G")}
        self.members = np.ascontiguousarray(np.stack([q["members"] for q in qps]), dtype=np.int64)
        m_a = self.K.shape[1]
        self.T0 = np.ascontiguousarray(np.stack([d.T[:m_a] for d in designs]), dtype=float)
        self.bounds = np.array(qps[0]["bounds"], dtype=float)
        self.n_theta = int(qps[0]["n_theta"])
        self.records = None

    @staticmethod
    def compatible(designs) -> bool:
        """True when every agent has a QP of the same dimensions and bounds."""
        qps = [d.qp for d in designs]
        if any(q is None for q in qps):
            return False
        keys = ("g0", "gx", "gu", "M", "members", "E_inv_G")
        return all(np.shape(q[k]) == np.shape(qps[0][k]) for q in qps for k in keys) and \
            all(q["bounds"] == qps[0]["bounds"] for q in qps)

    def run(self, Ad, Bc, Bl, bias, load, ratio, low, high, grc_step, bound, out, U):
        n_samples = len(range(0, load.shape[0], ratio))
        active = np.zeros(n_samples, dtype=np.bool_)
        slack = np.zeros(n_samples)
        failures = np.array([0, -1], dtype=np.int64)
        c, a = self.controller, self.arrays
        status, k = constrained_mpc_loop(
            Ad, Bc, Bl, bias, load, ratio, low, high, grc_step, bound, out, U, self.n_loc,
            self.velocity, self.K, a["g0"], a["gx"], a["gu"], self.members, a["M"],
            a["M_theta"], a["E_inv_Mt"], a["H"], a["E_inv_G"], self.T0, self.bounds,
            self.n_theta, int(c.qp_max_iter), float(c.qp_tol), float(c.qp_feas_tol), active,
            slack, failures)
        self.records = (active, slack, failures)
        return status, k

    def finish(self, n_samples: int) -> None:
        active, slack, failures = self.records
        c = self.controller
        c.qp_active_ = [bool(v) for v in active[:n_samples]]
        c.slack_ = [float(v) for v in slack[:n_samples]]
        c.qp_failures_ = int(failures[0])
        if failures[0] > 0:
            t_fail = failures[1] * c.sample_time
            warnings.warn(f"{c._owner}: QP not solved at t = {t_fail:g} s (compiled loop); "
                          f"applying the unconstrained move clipped to the rate and amplitude "
                          f"bounds", RuntimeWarning, stacklevel=4)
