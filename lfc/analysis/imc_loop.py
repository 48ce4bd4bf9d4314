"""The closed loop of an Internal Model Controller on a linear plant, eqs. (4.29)-(4.31).

An IMC (Fig. 4.2) with a linear inner controller, a linear internal model G and the
first-order filter F is itself a linear controller, so its loop on the ZOH plant (3.12) is
one discrete LTI recurrence at the controller's sample time Ts. Per sample k, with the
plant state x, the internal-model state x̂, the filter state and the inner controller
state ξ:

    x̂(k) = A_G x̂(k−1) + B_G p(k−1)              parallel model, input of the last sample
    d̂(k) = Δf(k) − C_G x̂(k)                      disturbance estimate (Fig. 4.2)
    d_F(k) = d_F(k−1) + g (d̂(k) − d_F(k−1))      F = 1/(λ s + 1), g = 1 − exp(−Ts/λ)
    Δf_seen(k) = C_G x̂(k) + d_F(k)                what the inner controller sees
    u(k) = C_K ξ(k) + D_K x_seen(k),  ξ(k+1) = A_K ξ(k) + B_K x_seen(k)
    x(k+1) = A_T x(k) + B_T u(k) + B_L,T ΔPL(k)

where x_seen is x with its Δf entries replaced by Δf_seen (the ACE the inner controller
computes from it is then ΔPtie + β Δf_seen), and the model input p(k) is the net power
ΔPm − ΔPtie sampled at t_k (``"sample"``), its mean over [t_k, t_k+1] (``"interval_mean"``,
the trapezoidal mean over the plant steps, as :func:`lfc.sim.plant.interval_mean`), or the
applied ΔPc (``"control"``).

Why it matters: with F = 1 the inner controller sees Δf itself and the loop is the inner
loop whatever G is; with F ≠ 1 a model error G − P closes an extra loop through (1 − F), so
a stable internal model can still destabilise the IMC. :func:`imc_loop_radius` is the test
an adaptive IMC can apply to each identified model against the plant it knows (the nominal
one), before it deploys the model. Amplitude limits and the generation-rate constraint are
outside this linear analysis.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg

from ..model.discretise import zoh
from ..model.system import frequency_output_matrix

__all__ = ["imc_closed_loop", "imc_loop_radius", "IMC_MODEL_INPUTS"]

#: How the internal model's input is formed (the IMC's model_input and measurement).
IMC_MODEL_INPUTS = ("sample", "interval_mean", "control")


def _plant_over_sample(system, dt: float, ratio: int):
    """ZOH plant at Ts = ratio·dt and the trapezoidal interval means of its state.

    Returns ``(A_T, B_T, L_T, Wx, Wu, Wl)``: x(k+1) = A_T x + B_T u + L_T ΔPL, and the
    mean of the state over the sample, Wx x + Wu u + Wl ΔPL, from the plant-step rows
    x_j = Ad^j x + S_j [u; ΔPL] (j = 0..ratio) with the trapezoidal weights.
    """
    A, Bc, Bl, _ = system.matrices()
    n, m = A.shape[0], Bc.shape[1]
    Ad, Bd = zoh(A, np.hstack([Bc, Bl]), dt)
    power, forced = np.eye(n), np.zeros((n, 2 * m))
    mean_x, mean_in = 0.5 * power, 0.5 * forced
    for j in range(1, ratio + 1):
        forced = Ad @ forced + Bd
        power = Ad @ power
        w = 0.5 if j == ratio else 1.0
        mean_x, mean_in = mean_x + w * power, mean_in + w * forced
    mean_x, mean_in = mean_x / ratio, mean_in / ratio
    return power, forced[:, :m], forced[:, m:], mean_x, mean_in[:, :m], mean_in[:, m:]


def imc_closed_loop(system, controller, model, *, filter_gain: float, model_input: str,
                    dt: float):
    """The IMC loop as ``z(k+1) = M z(k) + N ΔPL(k)`` (module docstring).

    Parameters
    ----------
    system : lfc.model.PowerSystem
        The plant (3.12), state [ΔPg, ΔPm, Δf, ΔPtie] per area.
    controller
        The inner controller: any object with ``sample_time`` and
        ``as_state_space(ace_matrix) -> (A_K, B_K, C_K, D_K)`` (PI, MPC, LaguerreMPC).
    model : control.StateSpace
        The internal model at the controller's sample time, n_areas inputs (ΔP or ΔPc) and
        n_areas outputs (Δf).
    filter_gain : float in (0, 1]
        g of the discretised filter (1: F = 1).
    model_input : {"sample", "interval_mean", "control"}
        The model's input p(k): net power at t_k, its mean over the sample, or ΔPc.
    dt : float
        The plant step [s]; the sample time must be a multiple of it.

    Returns
    -------
    M : ndarray (n_z, n_z)
        z = [x; x̂(k−1); p(k−1); d_F(k−1); ξ].
    N : ndarray (n_z, n_areas)
        The load input.
    n_plant : int
        The first ``n_plant`` entries of z are the plant state.
    """
    if model_input not in IMC_MODEL_INPUTS:
        raise ValueError(f"The 'model_input' parameter of imc_closed_loop must be one of "
                         f"{IMC_MODEL_INPUTS}. Got {model_input!r} instead.")
    if not 0.0 < float(filter_gain) <= 1.0:
        raise ValueError(f"The 'filter_gain' parameter of imc_closed_loop must be in (0, 1]. "
                         f"Got {filter_gain!r} instead.")
    ts = float(controller.sample_time)
    ratio = int(round(ts / dt))
    if ratio < 1 or abs(ratio * dt - ts) > 1e-9 * ratio:
        raise ValueError(f"The controller sample time {ts:g} s of imc_closed_loop is not a "
                         f"multiple of dt = {dt:g} s.")
    n = system.n_areas
    nx = 4 * n
    A_T, B_T, L_T, Wx, Wu, Wl = _plant_over_sample(system, dt, ratio)
    C_ace = system.matrices()[3][:n]
    Ak, Bk, Ck, Dk = (np.atleast_2d(np.asarray(a, dtype=float))
                      for a in controller.as_state_space(C_ace))
    Ag, Bg, Cg = (np.asarray(a, dtype=float) for a in (model.A, model.B, model.C))
    nm, nk = Ag.shape[0], Ak.shape[0]
    freq = frequency_output_matrix(n)
    power = np.zeros((n, nx))                     # ΔPm − ΔPtie of each area (2.11)
    power[np.arange(n), 4 * np.arange(n) + 1] = 1.0
    power[np.arange(n), 4 * np.arange(n) + 3] = -1.0
    keep = np.eye(nx) - freq.T @ freq             # x with its Δf entries removed

    nz = nx + nm + 2 * n + nk
    blocks = np.cumsum([0, nx, nm, n, n, nk])
    sel = [np.eye(nz)[blocks[i]:blocks[i + 1]] for i in range(5)]
    X, PSI, P, D, XI = sel
    g = float(filter_gain)
    xhat = Ag @ PSI + Bg[:, :n] @ P
    y_model = Cg @ xhat
    d_new = (1 - g) * D + g * (freq @ X - y_model)
    seen = keep @ X + freq.T @ (y_model + d_new)
    u = Ck @ XI + Dk @ seen
    if model_input == "sample":
        p_new, p_load = power @ X, np.zeros((n, n))
    elif model_input == "interval_mean":
        p_new, p_load = power @ (Wx @ X + Wu @ u), power @ Wl
    else:
        p_new, p_load = u, np.zeros((n, n))
    M = np.vstack([A_T @ X + B_T @ u, xhat, p_new, d_new, Ak @ XI + Bk @ seen])
    N = np.vstack([L_T, np.zeros((nm, n)), p_load, np.zeros((n, n)), np.zeros((nk, n))])
    return M, N, nx


def _unit_modes(A) -> int:
    """Eigenvalues of ``A`` at 1 to 1e-8: the conserved modes (Σ ΔPtie of symmetric ties)."""
    return int(np.sum(np.abs(np.linalg.eigvals(A) - 1.0) < 1e-8))


def imc_loop_radius(system, controller, model, *, filter_gain: float, model_input: str,
                    dt: float) -> float:
    """Spectral radius of the IMC loop :func:`imc_closed_loop`, without the tie invariants.

    With symmetric ties Σ ΔPtie is conserved: the plant has one eigenvalue exactly 1
    whatever the controller, and an internal model built on the physical structure (the
    ΔPc model of the interconnection, the grey box) has its own, which no input moves.
    As many eigenvalues of the loop as the plant and the model have at 1 are dropped, each
    only when it is at 1 to 1e-8 (as :func:`lfc.analysis.closed_loop.closed_loop_radius`
    does for the plant's), so a nearby unstable eigenvalue is never hidden. A radius < 1
    means the IMC with this model, filter and inner controller stabilises ``system``
    (without limits).
    """
    M, _, _ = imc_closed_loop(system, controller, model, filter_gain=filter_gain,
                              model_input=model_input, dt=dt)
    eig = np.linalg.eigvals(M)
    plant = scipy.linalg.expm(system.matrices()[0] * float(controller.sample_time))
    n_unit = _unit_modes(plant) + _unit_modes(np.asarray(model.A, dtype=float))
    for _ in range(n_unit):
        nearest = int(np.argmin(np.abs(eig - 1.0)))
        if abs(eig[nearest] - 1.0) >= 1e-8:
            break
        eig = np.delete(eig, nearest)
    return float(np.max(np.abs(eig)))
