"""Classical model predictive control, eqs. (4.2)-(4.10), and the shared predictive machinery.

The plant model x(k+1) = A x(k) + B u(k), y(k) = C x(k) (4.3)-(4.4) is augmented so that the
decision variables are control increments Δu (4.5)-(4.7); the outputs over the prediction
horizon are Y = F x̃(k) + Φ ΔU (4.8)-(4.9) and the cost (4.10) is minimised over ΔU; only
the first increment is applied (receding horizon).

Two augmentations are provided (:func:`augment_incremental`):

``"input"``
    The printed (4.6)-(4.7): x̃ = [x(k); u(k−1)]. It has no integral action: against an
    unmeasured constant load the predicted ACE keeps an offset.
``"velocity"`` (default)
    The velocity form of the same reference (Wang 2009, eq. 1.4):
    x̃ = [Δx(k); y(k)], Ã = [[A, 0], [CA, I]], B̃ = [B; CB], C̃ = [0, I]. A constant unmeasured
    disturbance drops out of Δx, so the closed loop is offset-free (the ACE returns to 0).

Decentralised design (default): one controller per area, built from that area's local model
:meth:`~lfc.model.system.PowerSystem.area_model` discretised by zero-order hold at the sample time,
with ΔPc as the manipulated input, ACE as the controlled output (set point 0) and the local
state [ΔPg, ΔPm, Δf, ΔPtie] measured. The load ΔPL and the neighbour coupling Δv are treated
as unmeasured disturbances, rejected by the integral action of the velocity form (Δv is not
used as a measured disturbance).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from numbers import Integral, Real

import numpy as np
import scipy.linalg

from .._validation import (Interval, Options, StrOptions, require, state_space_matrices,
                           validate_parameters)
from ..model.discretise import zoh
from ..model.system import PowerSystem
from ..sim.compiled import LinearController, LinearLaw
from .base import Controller, Measurement
from .constraints import MAX_HORIZON, Constraints
from .hildreth import ConstrainedMPCLaw, _hildreth_factored

__all__ = ["augment_incremental", "prediction_matrices", "discretise_area_models", "MPC"]

_AUGMENTATIONS = ("velocity", "input")
_HORIZON = Interval(Integral, 1, MAX_HORIZON, closed="both")


def augment_incremental(Ad, Bd, Cd, *, augmentation: str = "velocity"):
    """Augmented model with the control increment Δu(k) as input, eqs. (4.5)-(4.7).

    Parameters
    ----------
    Ad : array_like (n, n)
    Bd : array_like (n, m)
    Cd : array_like (p, n)
        Discrete model (4.3)-(4.4).
    augmentation : {"velocity", "input"}
        ``"input"``: the printed (4.6)-(4.7), x̃ = [x(k); u(k−1)],
        Ã = [[A, B], [0, I]], B̃ = [B; I], C̃ = [C, 0].
        ``"velocity"``: Wang (2009) eq. 1.4, x̃ = [Δx(k); y(k)],
        Ã = [[A, 0], [CA, I]], B̃ = [B; CB], C̃ = [0, I] (offset-free).

    Returns
    -------
    (A_aug, B_aug, C_aug) : ndarrays
        Shapes (n + m, n + m), (n + m, m), (p, n + m) for ``"input"`` and
        (n + p, n + p), (n + p, m), (p, n + p) for ``"velocity"``.
    """
    A, B, C = state_space_matrices("augment_incremental", Ad, Bd, Cd)
    if augmentation not in _AUGMENTATIONS:
        require(False, "augmentation", "augment_incremental", f"one of {_AUGMENTATIONS}",
                augmentation)
    return _augment(A, B, C, augmentation)


def _augment(A, B, C, augmentation):
    """:func:`augment_incremental` of matrices already checked (float arrays of matching
    shapes, a known augmentation), as :meth:`_PredictiveController.set_models` has them."""
    n, m, p = A.shape[0], B.shape[1], C.shape[0]
    if augmentation == "input":
        A_aug = np.zeros((n + m, n + m))                               # (4.6)
        A_aug[:n, :n], A_aug[:n, n:] = A, B
        A_aug[n:, n:] = np.eye(m)
        B_aug = np.vstack([B, np.eye(m)])                              # (4.6)
        C_aug = np.hstack([C, np.zeros((p, m))])                       # (4.7)
    elif augmentation == "velocity":
        A_aug = np.zeros((n + p, n + p))                               # Wang (2009) eq. 1.4
        A_aug[:n, :n], A_aug[n:, :n] = A, C @ A
        A_aug[n:, n:] = np.eye(p)
        B_aug = np.vstack([B, C @ B])
        C_aug = np.hstack([np.zeros((p, n)), np.eye(p)])
    return A_aug, B_aug, C_aug


def prediction_matrices(A_aug, B_aug, C_aug, Np: int, Nc: int):
    """Prediction matrices (F, Φ) with Y = F x̃(k) + Φ ΔU, eqs. (4.8)-(4.9).

    Y = [y(k+1); …; y(k+Np)] (Np·p) and ΔU = [Δu(k); …; Δu(k+Nc−1)] (Nc·m); Δu is zero
    after the control horizon. F stacks C̃Ã^j (j = 1..Np) and block (i, j) of Φ is
    C̃Ã^(i−j)B̃ for i >= j (the printed (4.8) writes these sums for the input form, with
    x(k) and u(k−1) split; the augmented form merges them).

    Parameters
    ----------
    A_aug, B_aug, C_aug : array_like
        Augmented model from :func:`augment_incremental`.
    Np : int
        Prediction horizon [samples], Nc <= Np <= :data:`~lfc.control.constraints.MAX_HORIZON`.
    Nc : int
        Control horizon [samples], >= 1.

    Returns
    -------
    F : ndarray (Np·p, n_aug)
    Phi : ndarray (Np·p, Nc·m)
    """
    v = validate_parameters({"Np": [_HORIZON], "Nc": [_HORIZON]}, {"Np": Np, "Nc": Nc},
                            "prediction_matrices")
    Np, Nc = v["Np"], v["Nc"]
    require(Np >= Nc, "Np", "prediction_matrices", f">= Nc = {Nc}", Np)
    A, B, C = state_space_matrices("prediction_matrices", A_aug, B_aug, C_aug)
    p, m = C.shape[0], B.shape[1]
    F = np.empty((Np * p, A.shape[0]))
    markov = np.empty((Np, p, m))                 # C̃ Ã^j B̃, j = 0..Np−1
    CA = C.copy()
    for j in range(Np):
        markov[j] = CA @ B
        CA = CA @ A
        F[j * p:(j + 1) * p] = CA                 # C̃ Ã^(j+1)
    Phi = np.zeros((Np * p, Nc * m))
    for i in range(Np):
        for j in range(min(i + 1, Nc)):
            Phi[i * p:(i + 1) * p, j * m:(j + 1) * m] = markov[i - j]
    return F, Phi


def discretise_area_models(system, sample_time: float):
    """ZOH-discretised local models of every area at ``sample_time``, eqs. (4.2)-(4.3).

    Returns a list of (A, B, C), one per area: B is the ΔPc column of
    :meth:`~lfc.model.system.PowerSystem.area_model` (3.15) and C the ACE row (3.16).
    Discretised by :func:`lfc.model.zoh` (all three inputs held, then the ΔPc column kept).
    """
    models = []
    for i in range(system.n_areas):
        area = system.area_model(i)
        Ad, Bd = zoh(np.asarray(area.A), np.asarray(area.B), sample_time)
        models.append((Ad, Bd[:, :1], np.asarray(area.C)[:1, :]))
    return models


def _centralised_model(system, sample_time: float):
    A, Bc, _, C = system.matrices()
    Ad, Bd = zoh(A, Bc, sample_time)
    return [(Ad, Bd, C[:system.n_areas].copy())]


@dataclass
class _Design:
    """Per-agent QP data; the cost over θ is ½ θᵀ E θ + θᵀ (G x̃) (half of (4.10)/(4.19))."""

    A_aug: np.ndarray
    B_aug: np.ndarray
    C_aug: np.ndarray
    E: np.ndarray          # Hessian (n_θ, n_θ)
    G: np.ndarray          # linear term per state (n_θ, n_aug)
    T: np.ndarray          # ΔU stack over the horizon = T θ, (Np·m, n_θ)
    Yx: np.ndarray         # Y = Yx x̃ + Yθ θ
    Ytheta: np.ndarray
    K: np.ndarray = None   # Δu(k) = −K x̃ (unconstrained receding-horizon gain)
    qp: dict = None


class _PredictiveController(Controller, LinearController):
    """Common machinery of :class:`MPC` and :class:`~lfc.control.laguerre.LaguerreMPC`.

    Holds one *agent* per area (decentralised) or one for the whole system (centralised):
    its discrete model, augmentation, gains and constraint matrices; tracks the augmented
    state; solves the constrained QP by Hildreth's procedure and falls back to the clipped
    unconstrained move when the QP fails.

    Subclasses implement :meth:`_parametrise` (how θ maps to ΔU and the cost).

    Attributes
    ----------
    models_ : list of (A, B, C)
        Discrete models at the sample time, one per agent.
    gains_ : list of ndarray (m, n_aug)
        Unconstrained receding-horizon gains K, Δu(k) = −K x̃(k).
    qp_failures_ : int
        Steps whose QP did not converge (fallback action applied) since the last reset.
    qp_active_ : list of bool
        Per step: True when the unconstrained move violated a constraint and the QP ran.
    slack_ : list of float
        Per step: largest output-constraint slack s_v (0 when output bounds are met).
    """

    _owner = "MPC"

    #: Shared constraints; subclasses add their own rows. Weights: only r_w / q shapes the
    #: controller, so both are bounded to [1e-6, 1e6] (q may also be 0), which keeps the
    #: Hessian ΦᵀQΦ + R factorisable; horizons to [1, MAX_HORIZON].
    _parameter_constraints = {
        "sample_time": Controller._parameter_constraints["sample_time"],
        "prediction_horizon": [_HORIZON],
        "output_weight": [Interval(Real, 1e-6, 1e6, closed="both"), Options(Real, {0})],
        "rate_weight": [Interval(Real, 1e-6, 1e6, closed="both")],
        "constraints": [Constraints, None],
        "decentralised": ["boolean"],
        "augmentation": [StrOptions(set(_AUGMENTATIONS))],
    }

    def __init__(self, system_or_models, *, sample_time, prediction_horizon, output_weight,
                 rate_weight, constraints, decentralised, augmentation, **specific):
        # Validation first, for every parameter, before any design computation.
        v = validate_parameters(
            self._parameter_constraints,
            dict(sample_time=sample_time, prediction_horizon=prediction_horizon,
                 output_weight=output_weight, rate_weight=rate_weight,
                 constraints=constraints, decentralised=decentralised,
                 augmentation=augmentation, **specific), self._owner)
        self.prediction_horizon = v["prediction_horizon"]
        self.output_weight = float(v["output_weight"])
        self.rate_weight = v["rate_weight"]
        self.constraints = v["constraints"]
        self.decentralised = v["decentralised"]
        self.augmentation = v["augmentation"]
        for name in specific:
            setattr(self, name, v[name])
        self._validate_specific()
        models, n_areas = self._resolve_models(system_or_models, v["sample_time"])
        super().__init__(n_areas, sample_time)
        self.set_models(models)
        self.reset()

    # -- validation ----------------------------------------------------------------------
    def _validate_specific(self):
        """Subclass hook for relations between its own parameters (before any design)."""

    def _resolve_models(self, system_or_models, sample_time):
        if isinstance(system_or_models, PowerSystem):
            system = system_or_models
            if self.decentralised:
                return discretise_area_models(system, sample_time), system.n_areas
            return _centralised_model(system, sample_time), system.n_areas
        require(isinstance(system_or_models, (list, tuple)), "system", self._owner,
                "an lfc.PowerSystem or a list of (A, B, C) models", system_or_models)
        models = list(system_or_models)
        require(len(models) >= 1, "models", self._owner, "a list of at least one (A, B, C) model",
                models)
        if self.decentralised:
            return models, len(models)
        require(len(models) == 1, "models", f"a centralised {self._owner}",
                "exactly one (A, B, C) model of the whole system", f"{len(models)} models")
        A, B, _ = self._triple(models[0], 0)
        return models, B.shape[1]

    def _triple(self, model, k):
        require(isinstance(model, (list, tuple)) and len(model) == 3, f"models[{k}]",
                self._owner, "a triple (A, B, C)", model)
        return state_space_matrices(f"models[{k}] of {self._owner}", *model)

    # -- design --------------------------------------------------------------------------
    @classmethod
    def from_models(cls, models, **kwargs):
        """Build the controller from explicit discrete models at the sample time.

        Parameters
        ----------
        models : list of (A, B, C)
            Decentralised: one model per area in the measured local-state coordinates
            [ΔPg, ΔPm, Δf, ΔPtie], B (4, 1) the ΔPc input, C (1, 4) the ACE output.
            Centralised (``decentralised=False``): one model of the whole system,
            state ordered as :mod:`lfc.model.system`, B (4N, N), C (N, 4N).
        **kwargs
            The other constructor parameters.
        """
        return cls(models, **kwargs)

    def set_models(self, models) -> "_PredictiveController":
        """Replace the internal models and recompute gains and constraint matrices.

        The controller's memory (previous state and control) is kept, so an adaptive
        scheme (IMC) can redesign the controller online. Returns self.
        """
        models = list(models)
        n_agents = self.n_areas if self.decentralised else 1
        require(len(models) == n_agents, "models", f"{self._owner}.set_models",
                f"a list of {n_agents} (A, B, C) models (must hold {n_agents})",
                f"{len(models)} models")
        checked, designs = [], []
        n_in = 1 if self.decentralised else self.n_areas
        want_n = 4 if self.decentralised else 4 * self.n_areas
        for k, model in enumerate(models):
            A, B, C = self._triple(model, k)
            require(A.shape[0] == want_n and B.shape[1] == n_in and C.shape[0] == n_in,
                    f"models[{k}]", self._owner,
                    f"a model with {want_n} states (the measured state), {n_in} input(s) ΔPc "
                    f"and {n_in} output(s) ACE",
                    f"A {A.shape}, B {B.shape}, C {C.shape}")
            checked.append((A, B, C))
            designs.append(self._design(A, B, C))
        self.models_ = checked
        self._designs = designs
        return self

    @property
    def gains_(self) -> list:
        """Unconstrained receding-horizon gains K, Δu(k) = −K x̃(k), one per agent (4.22)."""
        return [d.K for d in self._designs]

    def _design(self, A, B, C) -> _Design:
        # A, B, C were checked by set_models; the augmentation by the constructor.
        A_aug, B_aug, C_aug = _augment(A, B, C, self.augmentation)
        d = self._parametrise(A_aug, B_aug, C_aug)
        d.E = 0.5 * (d.E + d.E.T)
        if not (np.all(np.isfinite(d.E)) and np.all(np.isfinite(d.G))):
            raise ValueError(f"{self._owner}.set_models: the model gives a non-finite cost "
                             f"(Hessian or linear term overflows); no gains computed")
        chol = scipy.linalg.cho_factor(d.E, lower=True, check_finite=False)  # finite: checked
        E_inv_G = scipy.linalg.cho_solve(chol, d.G, check_finite=False)
        m = B.shape[1]
        d.K = d.T[:m] @ E_inv_G                              # K = L(0)ᵀ Ω⁻¹ Ψ (4.22) / first rows
        d.qp = self._constraint_matrices(d, chol, E_inv_G, m, C.shape[0])
        return d

    def _parametrise(self, A_aug, B_aug, C_aug) -> _Design:
        raise NotImplementedError

    def _weights(self, p: int, m: int):
        return np.full(p, self.output_weight), np.full(m, self.rate_weight)

    def _constraint_matrices(self, d: _Design, chol, E_inv_G, m: int, p: int):
        """Static constraint rows M z <= γ0 + Γx x̃ + Γu u_prev with z = [θ; s]."""
        c = self.constraints
        if c is None:
            return None
        n_theta = d.E.shape[0]
        n_slack = p if c.has_output_bounds else 0
        rows, g0, gx, gu = [], [], [], []
        n_aug = d.A_aug.shape[0]
        zero_x, zero_u = np.zeros(n_aug), np.zeros(m)

        def add(row_theta, const, coef_x=zero_x, coef_u=zero_u, slack=None):
            row = np.zeros(n_theta + n_slack)
            row[:n_theta] = row_theta
            if slack is not None:
                row[n_theta + slack] = -1.0
            rows.append(row), g0.append(const), gx.append(coef_x), gu.append(coef_u)

        n_moves = int(np.count_nonzero(np.any(d.T != 0, axis=1))) // m
        n_steps = min(c.input_horizon, n_moves)
        cumulative = np.zeros((m, n_theta))
        for i in range(n_steps):
            for j in range(m):
                t_row = d.T[i * m + j]
                cumulative[j] += t_row
                e_j = np.zeros(m)
                e_j[j] = 1.0
                if c.du_max is not None:
                    add(t_row, c.du_max)                         # Δu <= du_max
                if c.du_min is not None:
                    add(-t_row, -c.du_min)                       # −Δu <= −du_min
                if c.u_max is not None:
                    add(cumulative[j].copy(), c.u_max, coef_u=-e_j)    # u_prev + SΔU <= u_max
                if c.u_min is not None:
                    add(-cumulative[j].copy(), -c.u_min, coef_u=e_j)
        if n_slack:
            n_out = d.Yx.shape[0] // p
            horizon = n_out if c.output_horizon is None else min(c.output_horizon, n_out)
            for r in range(horizon * p):
                o = r % p
                if c.y_max is not None:                          # y <= y_max + s
                    add(d.Ytheta[r], c.y_max, coef_x=-d.Yx[r], slack=o)
                if c.y_min is not None:                          # −y <= −y_min + s
                    add(-d.Ytheta[r], -c.y_min, coef_x=d.Yx[r], slack=o)
            for o in range(p):                                   # s >= 0
                add(np.zeros(n_theta), 0.0, slack=o)
        if not rows:
            return None
        M_all = np.array(rows)
        # Rows with the same direction (the rate and amplitude bounds of the first move, both
        # on Δu(k)) are merged, keeping the tightest bound at each step: parallel constraints
        # make Hildreth's coordinate ascent shuttle between their multipliers very slowly.
        M, inverse = np.unique(M_all, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        groups = [np.flatnonzero(inverse == r) for r in range(len(M))]
        width = max(len(g) for g in groups)
        # column c holds the c-th original row of each merged row (padded by repetition)
        members = np.array([[g[min(c, len(g) - 1)] for c in range(width)] for g in groups])
        inf = np.inf
        bounds = (-inf if c.du_min is None else c.du_min, inf if c.du_max is None else c.du_max,
                  -inf if c.u_min is None else c.u_min, inf if c.u_max is None else c.u_max)
        E_inv_Mt = np.empty((n_theta + n_slack, M.shape[0]))
        E_inv_Mt[:n_theta] = scipy.linalg.cho_solve(chol, M[:, :n_theta].T,
                                                     check_finite=False)
        E_inv_Mt[n_theta:] = M[:, n_theta:].T / c.slack_weight   # slack Hessian ρ I
        return {"M": M, "members": members.T.copy(), "bounds": bounds,
                "M_theta": M[:, :n_theta].copy(),
                "g0": np.array(g0), "gx": np.array(gx), "gu": np.array(gu),
                "E_inv_Mt": E_inv_Mt, "H": M @ E_inv_Mt, "E_inv_G": E_inv_G,
                "n_theta": n_theta, "n_slack": n_slack}

    # -- state handling ------------------------------------------------------------------
    def reset(self) -> None:
        super().reset()
        self._x_prev = None
        self._u_prev = np.zeros(self.n_areas)
        self.qp_failures_ = 0
        self.qp_active_: list[bool] = []
        self.slack_: list[float] = []
        self._warned = False

    def _agent_slices(self, k: int):
        if self.decentralised:
            return slice(4 * k, 4 * k + 4), slice(k, k + 1)
        return slice(0, 4 * self.n_areas), slice(0, self.n_areas)

    def _measured_states(self, measurement: Measurement) -> np.ndarray:
        """Full measured state (4N,) ordered as :mod:`lfc.model.system`; override for observers."""
        return measurement.local_states().reshape(-1)

    def _compute(self, t: float, measurement: Measurement) -> np.ndarray:
        x = self._measured_states(measurement)
        if self._x_prev is None:
            self._x_prev = x.copy()                              # bumpless start: Δx(0) = 0
        ace = measurement.ace
        u = self._u_prev.copy()
        active_any, slack_max = False, 0.0
        for k, d in enumerate(self._designs):
            xs, us = self._agent_slices(k)
            if self.augmentation == "velocity":
                x_aug = np.concatenate([x[xs] - self._x_prev[xs], ace[us]])
            else:
                x_aug = np.concatenate([x[xs], self._u_prev[us]])
            du = -d.K @ x_aug                                    # Δu = −K_mpc x̃ (4.23)
            if d.qp is not None:
                du, active, slack = self._constrained_move(t, d, x_aug, self._u_prev[us], du)
                active_any |= active
                slack_max = max(slack_max, slack)
            u[us] = self._u_prev[us] + du
        self._x_prev = x
        self._u_prev = u
        if self.constraints is not None:
            self.qp_active_.append(active_any)
            self.slack_.append(slack_max)
        return u

    def applied(self, u: np.ndarray) -> None:
        """Continue from the ΔPc the plant applied, so a saturated plant causes no windup."""
        self._u_prev = np.array(u, dtype=float)

    def _constrained_move(self, t, d: _Design, x_aug, u_prev, du_free):
        qp = d.qp
        gamma_all = qp["g0"] + qp["gx"] @ x_aug + qp["gu"] @ u_prev
        members = qp["members"]
        gamma = gamma_all[members[0]]
        for extra in members[1:]:                        # tightest bound of merged rows
            gamma = np.minimum(gamma, gamma_all[extra])
        theta_free = qp["E_inv_G"] @ x_aug
        theta_free *= -1.0
        du_lo, du_hi, u_lo, u_hi = qp["bounds"]
        feas = self.qp_feas_tol * max(1.0, float(np.abs(gamma).max()))
        if float((qp["M_theta"] @ theta_free - gamma).max()) <= feas:
            # the unconstrained optimum (slack 0) is feasible: no QP needed (Wang 2009, 2.4)
            du, active, slack = du_free, False, 0.0
        else:
            E_inv_F = np.zeros(qp["n_theta"] + qp["n_slack"])
            E_inv_F[:qp["n_theta"]] = -theta_free
            res = _hildreth_factored(E_inv_F, qp["E_inv_Mt"], qp["M"], gamma, qp["H"],
                                     max_iter=self.qp_max_iter, tol=self.qp_tol,
                                     feas_tol=self.qp_feas_tol, compiled=self.qp_compiled)
            active = True
            if res.converged:
                du = d.T[:len(u_prev)] @ res.x[:qp["n_theta"]]
                slack = float(np.max(res.x[qp["n_theta"]:], initial=0.0))
            else:
                self.qp_failures_ += 1
                if not self._warned:
                    warnings.warn(f"{self._owner}: QP not solved at t = {t:g} s "
                                  f"({res.message}); applying the unconstrained move clipped "
                                  f"to the rate and amplitude bounds", RuntimeWarning,
                                  stacklevel=4)
                    self._warned = True
                du, slack = du_free, 0.0
        # Clip also after a converged QP (removes violations at the solver tolerance). The
        # fallback: Δu clipped to the rate bounds, then u to the amplitude bounds; with
        # u(k−1) inside the amplitude bounds and 0 inside the rate bounds this is feasible.
        u = np.minimum(np.maximum(u_prev + np.minimum(np.maximum(du, du_lo), du_hi), u_lo), u_hi)
        return u - u_prev, active, slack

    #: Hildreth settings of the per-step QP: sweeps, multiplier tolerance and the primal
    #: feasibility tolerance [pu] (relative to max(1, max |γ|)).
    qp_max_iter = 2000
    qp_tol = 1e-12
    qp_feas_tol = 1e-8
    #: Run Hildreth's sweeps compiled (numba); False runs the Python reference iteration.
    qp_compiled = True

    # -- analysis ------------------------------------------------------------------------
    def _stacked_gains(self):
        """Gains of all agents on the full state: Δu = −(KX x_part + KZ z_part), shapes
        (N, 4N) and (N, N), z = y(k) (velocity form) or u(k−1) (input form)."""
        N = self.n_areas
        KX, KZ = np.zeros((N, 4 * N)), np.zeros((N, N))
        for k, d in enumerate(self._designs):
            xs, us = self._agent_slices(k)
            n_loc = xs.stop - xs.start
            KX[us, xs] = d.K[:, :n_loc]
            KZ[us, us] = d.K[:, n_loc:]
        return KX, KZ

    def as_state_space(self, ace_matrix: np.ndarray):
        """The unconstrained control law as a discrete LTI system from plant state to ΔPc.

        Valid for models in the measured state coordinates and no active constraints.

        Parameters
        ----------
        ace_matrix : ndarray (n_areas, 4 n_areas)
            C_ace with ACE = C_ace x (used by the velocity form, whose state holds y(k)).

        Returns
        -------
        (Ak, Bk, Ck, Dk)
            ξ(k+1) = Ak ξ + Bk x, u(k) = Ck ξ + Dk x. Velocity form: ξ = [x(k−1); u(k−1)];
            input form: ξ = u(k−1).
        """
        N, nx = self.n_areas, 4 * self.n_areas
        KX, KZ = self._stacked_gains()
        I = np.eye(N)
        if self.augmentation == "velocity":
            Dk = -(KX + KZ @ ace_matrix)
            Ak = np.zeros((nx + N, nx + N))
            Ak[nx:, :nx], Ak[nx:, nx:] = KX, I
            Bk = np.vstack([np.eye(nx), Dk])
            Ck = np.hstack([KX, I])
            return Ak, Bk, Ck, Dk
        return I - KZ, -KX, I - KZ, -KX

    def linear_law(self) -> LinearLaw | ConstrainedMPCLaw | None:
        """The unconstrained law Δu(k) = −K x̃(k) (4.22)-(4.23) as an ``"incremental"`` law,
        or, with constraints, the compiled constrained step (:class:`ConstrainedMPCLaw`).

        Kx and Kz are the blocks of the gains K on the local states and on y(k) (velocity
        form) or u(k−1) (input form), as in :meth:`as_state_space`; the controller continues
        from the ΔPc the plant applied (:meth:`applied`). None when the agents' QPs differ in
        size, and for a subclass that changes the measurement, the law, the QP step or the
        anti-windup.
        """
        cls = type(self)
        if cls._compute is not _PredictiveController._compute \
                or cls._measured_states is not _PredictiveController._measured_states \
                or cls.applied is not _PredictiveController.applied \
                or cls._constrained_move is not _PredictiveController._constrained_move:
            return None
        if self.constraints is not None:
            if not ConstrainedMPCLaw.compatible(self._designs):
                return None
            n_loc = 4 if self.decentralised else 4 * self.n_areas
            return ConstrainedMPCLaw(self, self._designs, n_loc, self.augmentation == "velocity")
        KX, KZ = self._stacked_gains()
        return LinearLaw("incremental", state_gain=KX, output_gain=KZ,
                         velocity=self.augmentation == "velocity")

    def extras(self) -> dict:
        """Trace extras: per-step QP activity and output slack (only with constraints)."""
        if self.constraints is None or not self.qp_active_:
            return {}
        from ..sim.trace import Series
        t = np.arange(len(self.qp_active_)) * self.sample_time
        return {"mpc/qp_active": Series(t, np.array(self.qp_active_, float), ["qp_active"]),
                "mpc/slack": Series(t, np.array(self.slack_), ["slack"], "pu")}

    def _describe_common(self) -> str:
        mode = "decentralised" if self.decentralised else "centralised"
        cons = "" if self.constraints is None else f", constraints: {self.constraints.describe()}"
        return (f"{mode}, {self.augmentation} form, Ts={self.sample_time:g} s, "
                f"Np={self.prediction_horizon}, q={self.output_weight:g}, "
                f"r_w={self.rate_weight:g}{cons}")


class MPC(_PredictiveController):
    """Classical MPC minimising (4.10) over the control increments, receding horizon.

    Cost J = Σ_{m=1}^{Np} q·y(k+m)² + Σ_{i=0}^{Nc−1} r_w·Δu(k+i)² with y = ACE and set point
    0, i.e. (4.10) with Q = q I and R = r_w I (the thesis's λ = r_w / q). Unconstrained:
    ΔU = −(ΦᵀQΦ + R)⁻¹ ΦᵀQ F x̃(k) and Δu(k) = −K x̃(k) with K the first row(s). With
    ``constraints`` the QP is solved by :func:`~lfc.control.hildreth.hildreth` each step.

    Parameters
    ----------
    system : PowerSystem or list of (A, B, C)
        The system (its area models are discretised by ZOH at ``sample_time``) or explicit
        discrete models at the sample time (see :meth:`from_models`).
    sample_time : float
        Ts [s], in (0, 1e4].
    prediction_horizon : int
        Np [samples], in [Nc, 1000] (:data:`~lfc.control.constraints.MAX_HORIZON`).
    control_horizon : int
        Nc [samples], 1 <= Nc <= Np.
    output_weight : float
        q on the ACE: 0 or in [1e-6, 1e6].
    rate_weight : float
        r_w on Δu, in [1e-6, 1e6].
    constraints : Constraints or None
        Rate/amplitude/soft output bounds, Sec. 4.2.3.
    decentralised : bool, default True
        One controller per area from its local model; False: one centralised controller
        on the full model (all ACEs, all ΔPc).
    augmentation : {"velocity", "input"}, default "velocity"
        See :func:`augment_incremental`.
    """

    _owner = "MPC"

    _parameter_constraints = {**_PredictiveController._parameter_constraints,
                              "control_horizon": [_HORIZON]}

    def __init__(self, system, *, sample_time: float, prediction_horizon: int,
                 control_horizon: int, output_weight: float = 1.0, rate_weight: float = 1.0,
                 constraints: Constraints | None = None, decentralised: bool = True,
                 augmentation: str = "velocity"):
        super().__init__(system, sample_time=sample_time, prediction_horizon=prediction_horizon,
                         output_weight=output_weight, rate_weight=rate_weight,
                         constraints=constraints, decentralised=decentralised,
                         augmentation=augmentation, control_horizon=control_horizon)

    def _validate_specific(self):
        require(self.prediction_horizon >= self.control_horizon, "prediction_horizon", "MPC",
                f">= control_horizon = {self.control_horizon}", self.prediction_horizon)

    def _parametrise(self, A_aug, B_aug, C_aug) -> _Design:
        Np, Nc = self.prediction_horizon, self.control_horizon
        F, Phi = prediction_matrices(A_aug, B_aug, C_aug, Np, Nc)       # (4.8)-(4.9)
        p, m = C_aug.shape[0], B_aug.shape[1]
        q, r = self._weights(p, m)
        Qbar = np.tile(q, Np)
        E = Phi.T @ (Qbar[:, None] * Phi) + np.diag(np.tile(r, Nc))   # ΦᵀQΦ + R (4.10)
        G = Phi.T @ (Qbar[:, None] * F)                                # ΦᵀQ F
        T = np.vstack([np.eye(Nc * m), np.zeros(((Np - Nc) * m, Nc * m))])
        return _Design(A_aug, B_aug, C_aug, E, G, T, F, Phi)

    def describe(self) -> str:
        return f"MPC({self._describe_common()}, Nc={self.control_horizon})"
