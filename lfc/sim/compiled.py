"""The compiled closed loop: the exact linear plant fused with a linear controller law.

When the controller's law is linear and time-invariant (the PI of Sec. 3.5a, the
unconstrained classical MPC (4.10) and Laguerre MPC (4.22)-(4.23)), plant and controller form
one recurrence with two nonlinearities: the amplitude limits on ΔPc with the controller's
anti-windup, and the generation-rate constraint. :func:`fused_loop` runs it in machine code
(numba, compiled on first use and cached on disk next to this file) instead of one Python
call of the controller per sample. Every plant step (``ratio`` steps per controller sample):

    at controller samples:  ACE = ΔPtie + β Δf (3.11);  u_req from the :class:`LinearLaw`;
                            u = clip(u_req, low, high); the law's state follows u
    every plant step:       x ← Ad x + (Bl ΔPL(k) + Bc u)      (ZOH of (3.12))
                            ΔPm clipped to ±GRC·dt per step     (optional)
                            |x| <= divergence bound, else stop at this step

The law is evaluated in the order the controller's own ``step``/``applied`` evaluate it
(not as the equivalent ``as_state_space`` realisation, whose cancellations round
differently), so the traces equal those of :func:`~lfc.sim.simulate`'s generic loop to
rounding (tested to 1e-12).

:func:`batch_loop` runs :func:`fused_loop` for many scenarios (stacked plants, gains and
loads) in one call, in parallel over the scenarios (``numba.prange``); each scenario is
``fused_loop`` itself, so it equals the single run to the last bit whatever the number of
threads. :func:`~lfc.sim.simulate_batch` uses it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

__all__ = ["CompiledLaw", "LinearLaw", "LinearController", "fused_loop", "batch_loop",
           "plant_step", "measure_ace", "area_ace", "hold_and_step", "DIVERGED",
           "NONFINITE_CONTROL", "CONTROL_ROW"]

#: Status codes of :func:`fused_loop` besides 0 (completed).
DIVERGED, NONFINITE_CONTROL = 1, 2

_KINDS = ("pi", "incremental")


class CompiledLaw:
    """A controller law that runs fused with the plant in compiled code.

    :func:`~lfc.sim.simulate` calls :meth:`run` with the ZOH plant and the load, then
    :meth:`finish` so that the law can hand per-sample records back to its controller.
    """

    def run(self, Ad, Bc, Bl, bias, load, ratio, low, high, grc_step, bound, out, U):
        """Run the closed loop; same arguments and return value as :func:`fused_loop`."""
        raise NotImplementedError

    def finish(self, n_samples: int) -> None:
        """Called after a completed run with the number of controller samples."""


@dataclass(frozen=True)
class LinearLaw(CompiledLaw):
    """A linear controller law in the arithmetic of the controller itself.

    Two kinds cover the linear controllers of :mod:`lfc.control`; both equal their
    ``as_state_space`` realisation in exact arithmetic, but are evaluated in the order the
    controller evaluates them, so the compiled loop rounds like the generic one.

    ``"pi"`` (Sec. 3.5a), per area i, with ACE_i = ΔPtie_i + β_i Δf_i (3.11):
        u_req = Kp ACE + Ki I,  I ← I + Ts ACE; where the plant limited u
        (|u_req − u| > 1e-12) and the step pushed further into the limit
        (Ki · Ts ACE · (u_req − u) > 0) the step is undone (conditional integration).
    ``"incremental"`` (MPC and Laguerre MPC, (4.22)-(4.23)):
        Δu = −(Kx (x − x_prev) + Kz ACE) (velocity form) or −(Kx x + Kz u_prev) (input
        form), u_req = u_prev + Δu; then x_prev ← x and u_prev ← u, the applied ΔPc.

    Attributes
    ----------
    kind : {"pi", "incremental"}
    proportional_gain, integral_gain : ndarray (n_areas,)
        Kp, Ki of ``"pi"`` (zeros otherwise).
    sample_time : float
        Ts [s] of ``"pi"``.
    state_gain : ndarray (n_areas, 4 n_areas)
        Kx of ``"incremental"`` (block-diagonal for a decentralised MPC).
    output_gain : ndarray (n_areas, n_areas)
        Kz of ``"incremental"``, on the ACE (velocity form) or on u(k−1) (input form).
    velocity : bool
        Velocity (True) or input (False) augmentation of ``"incremental"``.
    """

    kind: str
    proportional_gain: np.ndarray | None = None
    integral_gain: np.ndarray | None = None
    sample_time: float = 0.0
    state_gain: np.ndarray | None = None
    output_gain: np.ndarray | None = None
    velocity: bool = True

    def __post_init__(self):
        if self.kind not in _KINDS:
            raise ValueError(f"The 'kind' parameter of LinearLaw must be one of {_KINDS}. "
                             f"Got {self.kind!r} instead.")
        given = self.integral_gain if self.kind == "pi" else self.output_gain
        if given is None:
            raise ValueError(f"LinearLaw of kind {self.kind!r} needs its gains")
        n = np.shape(given)[0]
        shapes = {"proportional_gain": (n,), "integral_gain": (n,),
                  "state_gain": (n, 4 * n), "output_gain": (n, n)}
        for name, shape in shapes.items():
            value = getattr(self, name)
            value = np.zeros(shape) if value is None else np.array(value, dtype=float)
            if value.shape != shape:
                raise ValueError(f"The '{name}' parameter of LinearLaw must have shape "
                                 f"{shape}. Got {value.shape} instead.")
            if not np.all(np.isfinite(value)):
                raise ValueError(f"The '{name}' parameter of LinearLaw contains NaN or inf.")
            object.__setattr__(self, name, np.ascontiguousarray(value))
        object.__setattr__(self, "sample_time", float(self.sample_time))
        object.__setattr__(self, "velocity", bool(self.velocity))

    @classmethod
    def none(cls, n_areas: int) -> "LinearLaw":
        """ΔPc = 0 (the uncontrolled system)."""
        return cls("incremental", output_gain=np.zeros((n_areas, n_areas)))

    def run(self, Ad, Bc, Bl, bias, load, ratio, low, high, grc_step, bound, out, U):
        return fused_loop(Ad, Bc, Bl, bias, load, ratio, self.kind == "pi",
                          self.proportional_gain, self.integral_gain, self.sample_time,
                          self.state_gain, self.output_gain, self.velocity, low, high,
                          grc_step, bound, out, U)


class LinearController:
    """Mixin of the controllers whose law :func:`~lfc.sim.simulate` may run compiled.

    A controller class inherits it and implements :meth:`linear_law`; ``simulate`` then
    fuses it with a :class:`~lfc.sim.plant.LinearPlant` (``Trace.metadata["path"] ==
    "compiled"``). Any other controller runs in the generic Python loop. The mixin adds no
    requirement to the :class:`~lfc.control.Controller` interface.
    """

    def linear_law(self) -> CompiledLaw | None:
        """The law as a :class:`CompiledLaw` (a :class:`LinearLaw` for an LTI law), or None
        when this configuration cannot run compiled."""
        raise NotImplementedError


@numba.njit(cache=True, nogil=True, inline="always")
def area_ace(x, bias, i):  # pragma: no cover - compiled
    """ACE_i = ΔPtie_i + β_i Δf_i (3.11) of area ``i`` of the state x (the plant's order)."""
    return x[4 * i + 3] + bias[i] * x[4 * i + 2]


@numba.njit(cache=True, nogil=True)
def measure_ace(x, bias, ace):  # pragma: no cover - compiled
    """ACE (3.11) of every area of the state x into ``ace``, in place (:func:`area_ace`)."""
    for i in range(ace.shape[0]):
        ace[i] = area_ace(x, bias, i)


@numba.njit(cache=True, nogil=True, inline="always")
def plant_step(Ad, Bc, Bl, bias, x, x_new, u, load, k, grc_step, bound,
               out):  # pragma: no cover - compiled
    """One exact plant step from row k to k + 1 under the held ΔPc ``u``, in place.

    x ← Ad x + (Bl ΔPL(k) + Bc u), ΔPm clipped to ±``grc_step`` (if > 0); writes ΔPg, ΔPm,
    Δf, ΔPtie and ACE of row k + 1 into ``out``. Returns True if the new state is
    non-finite or beyond ``bound``.
    """
    n = Ad.shape[0]
    m = Bc.shape[1]
    # The four rows of an area at once: four independent sums in flight instead of one.
    # Each row still sums in the order j = 0, 1, ..., so the rounding is that of
    # s_i = Σ_j Ad[i, j] x[j], f_i = Σ_j Bl[i, j] ΔPL_j, g_i = Σ_j Bc[i, j] u_j,
    # x_new[i] = s_i + (f_i + g_i).
    for a in range(m):
        i = 4 * a
        s0 = s1 = s2 = s3 = 0.0
        for j in range(n):
            xj = x[j]
            s0 += Ad[i, j] * xj
            s1 += Ad[i + 1, j] * xj
            s2 += Ad[i + 2, j] * xj
            s3 += Ad[i + 3, j] * xj
        f0 = f1 = f2 = f3 = 0.0
        for j in range(m):
            lj = load[k, j]
            f0 += Bl[i, j] * lj
            f1 += Bl[i + 1, j] * lj
            f2 += Bl[i + 2, j] * lj
            f3 += Bl[i + 3, j] * lj
        g0 = g1 = g2 = g3 = 0.0
        for j in range(m):
            uj = u[j]
            g0 += Bc[i, j] * uj
            g1 += Bc[i + 1, j] * uj
            g2 += Bc[i + 2, j] * uj
            g3 += Bc[i + 3, j] * uj
        x_new[i] = s0 + (f0 + g0)
        x_new[i + 1] = s1 + (f1 + g1)
        x_new[i + 2] = s2 + (f2 + g2)
        x_new[i + 3] = s3 + (f3 + g3)
    if grc_step > 0.0:
        for i in range(1, n, 4):                                 # ΔPm of each area
            d = x_new[i] - x[i]
            x_new[i] = x[i] + min(max(d, -grc_step), grc_step)
    bad = False
    for a in range(m):                  # area by area: no index arithmetic, no array views
        for q in range(4):
            i = 4 * a + q
            x[i] = x_new[i]
            out[q, k + 1, a] = x_new[i]
            if not abs(x_new[i]) <= bound:                      # also catches NaN
                bad = True
    for a in range(m):
        out[4, k + 1, a] = area_ace(x, bias, a)
    return bad


@numba.njit(cache=True, nogil=True)
def hold_and_step(Ad, Bc, Bl, bias, x, x_new, u, load, k, grc_step, bound, out,
                  U):  # pragma: no cover - compiled
    """Record the held ΔPc of row k, then take the plant step to row k + 1.

    Returns the loop's result (status, k) when it must stop (0 after the last row,
    :data:`DIVERGED` if row k + 1 diverged), else (−1, k) to go on.
    """
    for i in range(u.shape[0]):
        U[k, i] = u[i]
    if k == load.shape[0] - 1:
        return 0, k
    if plant_step(Ad, Bc, Bl, bias, x, x_new, u, load, k, grc_step, bound, out):
        return DIVERGED, k + 1
    return -1, k


@numba.njit(cache=True, nogil=True)
def fused_loop(Ad, Bc, Bl, bias, load, ratio, pi_law, Kp, Ki, Ts, Kx, Kz, velocity,
               low, high, grc_step, bound, out, U):  # pragma: no cover - compiled
    """Run the fused closed loop; write the signals into ``out`` and the applied ΔPc into U.

    Parameters
    ----------
    Ad, Bc, Bl : ndarray
        ZOH plant x(k+1) = Ad x(k) + Bc ΔPc(k) + Bl ΔPL(k) at the plant step, state
        ordered [ΔPg, ΔPm, Δf, ΔPtie] per area.
    bias : ndarray (n_areas,)
        β of the ACE (3.11).
    load : ndarray (n_steps, n_areas)
        ΔPL held over each step.
    ratio : int
        Plant steps per controller sample.
    pi_law : bool
        True: the ``"pi"`` law (Kp, Ki, Ts); False: ``"incremental"`` (Kx, Kz, velocity).
    low, high : ndarray (n_areas,)
        Amplitude limits on ΔPc (±inf when absent).
    grc_step : float
        Largest |ΔPm(k+1) − ΔPm(k)| (GRC · dt); <= 0 disables the constraint.
    bound : float
        Divergence bound on |x|.
    out : ndarray (5, n_steps, n_areas), out
        ΔPg, ΔPm, Δf, ΔPtie (the state, :data:`~lfc.sim.plant.RECORD_SIGNALS` order) and ACE.
    U : ndarray (n_steps, n_areas), out

    Returns
    -------
    (status, k)
        status 0: completed; :data:`DIVERGED`: the state at step k is non-finite or beyond
        the bound (the loop stops there, rows after k are not written);
        :data:`NONFINITE_CONTROL`: the control at step k was not finite.
    """
    n_steps, n, m = load.shape[0], Ad.shape[0], Bc.shape[1]
    x, x_prev, x_new = np.zeros(n), np.zeros(n), np.zeros(n)
    ace, u, u_new, integral = np.zeros(m), np.zeros(m), np.zeros(m), np.zeros(m)
    out[:, 0, :] = 0.0
    last = n_steps - 1
    for k in range(n_steps):
        if k % ratio == 0:                      # a controller sample; the law is chosen once
            for i in range(m):
                ace[i] = area_ace(x, bias, i)                        # ACE (3.11)
            if pi_law:                                               # Sec. 3.5a
                for i in range(m):
                    u_req = Kp[i] * ace[i] + Ki[i] * integral[i]
                    inc = Ts * ace[i]
                    integral[i] = integral[i] + inc                  # forward Euler
                    if not np.isfinite(u_req):
                        return NONFINITE_CONTROL, k
                    applied = min(max(u_req, low[i]), high[i])
                    excess = u_req - applied
                    if abs(excess) > 1e-12 and Ki[i] * inc * excess > 0.0:
                        integral[i] = integral[i] - inc              # conditional integration
                    u_new[i] = applied
            else:                                                    # (4.22)-(4.23)
                for i in range(m):
                    s = 0.0
                    if velocity:
                        for j in range(n):
                            s += Kx[i, j] * (x[j] - x_prev[j])
                        for j in range(m):
                            s += Kz[i, j] * ace[j]
                    else:
                        for j in range(n):
                            s += Kx[i, j] * x[j]
                        for j in range(m):
                            s += Kz[i, j] * u[j]
                    u_req = u[i] - s                                 # u(k−1) + Δu (4.23)
                    if not np.isfinite(u_req):
                        return NONFINITE_CONTROL, k
                    u_new[i] = min(max(u_req, low[i]), high[i])
            for i in range(m):
                u[i] = u_new[i]                                      # u(k), the applied ΔPc
            for j in range(n):
                x_prev[j] = x[j]
        for i in range(m):                      # hold_and_step, without its call and tuple
            U[k, i] = u[i]
        if k == last:
            return 0, k
        if plant_step(Ad, Bc, Bl, bias, x, x_new, u, load, k, grc_step, bound, out):
            return DIVERGED, k + 1
    return 0, n_steps - 1


#: Row of the applied ΔPc in the ``rows`` of :func:`batch_loop` (rows 0-4 are those of
#: ``out`` in :func:`fused_loop`: ΔPg, ΔPm, Δf, ΔPtie, ACE).
CONTROL_ROW = 5


@numba.njit(cache=True, nogil=True, parallel=True)
def batch_loop(Ad, Bc, Bl, bias, load, ratio, pi_law, Kp, Ki, Ts, Kx, Kz, velocity, low, high,
               grc_step, bound, rows, n_blocks, dest, status, step,
               last):  # pragma: no cover - compiled
    """Run :func:`fused_loop` for S scenarios in one call, in parallel over the scenarios.

    Scenario s is exactly ``fused_loop`` on its own slices (``Ad[s]``, ``Kp[s]``, ...), so
    it rounds as the single run does, and no scenario depends on another or on the number
    of threads. Each thread runs its scenarios into one reused scratch trace
    (5 + 1 signals of ``n_steps`` rows) and copies only the requested ``rows`` out.

    Parameters
    ----------
    Ad, Bc, Bl : ndarray (S, n, n), (S, n, m), (S, n, m)
        ZOH plants, as for :func:`fused_loop`.
    bias : ndarray (S, m)
    load : ndarray (L, n_steps, m)
        ΔPL held over each step, L = 1 (shared by every scenario) or S.
    ratio, pi_law, velocity, grc_step, bound
        Shared by the scenarios, as for :func:`fused_loop`.
    Kp, Ki : ndarray (S, m)
    Ts : ndarray (S,)
    Kx, Kz : ndarray (S, m, n), (S, m, m)
    low, high : ndarray (S, m)
    rows : ndarray of int (R,)
        Signals to keep: 0-4 the rows of ``fused_loop``'s ``out``, :data:`CONTROL_ROW` the
        applied ΔPc.
    n_blocks : int >= 1
        Scenario blocks run in parallel, one scratch trace each: ``numba.get_num_threads()``
        (passed in: reading it inside the kernel would stop numba caching it). Block b runs
        scenarios b, b + n_blocks, ...; the results do not depend on it.
    dest : ndarray (R, S, n_steps, m), out
        The kept signals; every row of a scenario that did not complete is NaN.
    status, step : ndarray of int (S,), out
        ``fused_loop``'s (status, k) of each scenario.
    last : ndarray (S, 4, m), out
        The state (ΔPg, ΔPm, Δf, ΔPtie) at row ``step[s]``: the diverged state, for the
        message.
    """
    n_scen, n_steps, m = Ad.shape[0], load.shape[1], Bc.shape[2]
    n_blocks = max(1, min(n_scen, n_blocks))
    for b in numba.prange(n_blocks):
        out = np.empty((5, n_steps, m))
        U = np.empty((n_steps, m))
        for s in range(b, n_scen, n_blocks):
            load_s = load[s] if load.shape[0] > 1 else load[0]
            st, k = fused_loop(Ad[s], Bc[s], Bl[s], bias[s], load_s, ratio, pi_law, Kp[s], Ki[s],
                               Ts[s], Kx[s], Kz[s], velocity, low[s], high[s], grc_step, bound,
                               out, U)
            status[s], step[s] = st, k
            for q in range(4):
                for a in range(m):
                    last[s, q, a] = out[q, k, a]
            for r in range(rows.shape[0]):
                if st != 0:
                    dest[r, s] = np.nan
                elif rows[r] == CONTROL_ROW:
                    dest[r, s] = U
                else:
                    dest[r, s] = out[rows[r]]
