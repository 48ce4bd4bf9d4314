"""The IMC loop (4.29)-(4.31) compiled: plant, internal model, filter and inner linear law.

Between two re-identifications the IMC of :mod:`lfc.control.imc` is a linear
time-invariant law around its inner controller: the parallel internal model
x̂ ← A x̂ + B p (p = ΔP or ΔPc of the previous sample), the estimate d̂ = y − C x̂, the
first-order filter F d̂, and the inner controller's :class:`~lfc.sim.compiled.LinearLaw`
applied to the corrected measurement Δf_seen = ŷ + F d̂, ACE_seen = ΔPtie + β Δf_seen
(3.11). :func:`imc_loop` runs that recurrence fused with the exact plant in machine code
(numba, cached on disk), in segments: it returns to Python at every re-identification
instant, where :class:`IMCLaw` calls the IMC's own identifier and redesign code, re-reads
the internal model and the inner law (a redesign changes its gains) and continues.

The arithmetic follows the order of the generic path (``IMC._compute`` and the inner
controller's ``step``/``applied``), including the interval means of
:func:`lfc.sim.plant.interval_mean` computed from the recorded plant steps, so the traces
agree with ``simulate(..., path="generic")`` to rounding, with the same adaptation
decisions. The plant step sums in another order than the generic path's BLAS products
(1e-15 in the data); a well-conditioned identification keeps the traces within 1e-12,
an ill-conditioned one (a 50-sample first fit, RLS, Kalman, grey box) amplifies that
rounding exactly as it amplifies a one-ulp change of the load on the generic path itself
(measured on the chapter-4 cases, 30 s, seeds 0-9: up to 6e-11 in the traces, no
decision changed; tested in ``tests/test_imc_compiled.py``).
"""

from __future__ import annotations

import numba
import numpy as np

from ..sim.compiled import NONFINITE_CONTROL, CompiledLaw, LinearLaw, hold_and_step

__all__ = ["IMCLaw", "imc_loop", "replay_state", "REIDENTIFY"]

#: Status of :func:`imc_loop`: stopped at a re-identification instant (not an error).
REIDENTIFY = 3

# Per-area vectors of the loop's state, rows of the ``memory`` array (n_rows, n_areas).
_U_MODEL, _D_FILTERED, _INTEGRAL, _U_LAW, _U_REQUEST, _INCREMENT = range(6)
_N_MEMORY = 6
# Counters, entries of the ``counters`` int array.
_SAMPLE, _PHASE, _PENDING = range(3)


@numba.njit(cache=True, nogil=True)
def _model_step(A, B, x, u, x_new):  # pragma: no cover - compiled
    """x ← A x + B u (4.32)-(4.33) in place (BLAS products, as the generic path's numpy);
    ``x_new`` a scratch vector."""
    x_new[:] = A @ x + B @ u
    x[:] = x_new


@numba.njit(cache=True, nogil=True)
def replay_state(A, B, x, inputs):  # pragma: no cover - compiled
    """x ← A x + B u over the rows u of ``inputs`` (n_rows, n_inputs), in place on x."""
    x_new = np.empty(x.shape[0])
    for k in range(inputs.shape[0]):
        _model_step(A, B, x, inputs[k], x_new)
    return x


@numba.njit(cache=True, nogil=True)
def imc_loop(Ad, Bc, Bl, bias, load, ratio, low, high, grc_step, bound, out, U,
             Am, Bm, Cm, pi_law, Kp, Ki, Ts, Kx, Kz, velocity,
             gain, interval_mean, control_input, adaptive, per_update, first_update,
             x, x_model, x_seen, x_prev, memory, counters,
             inputs, outputs, estimates):  # pragma: no cover - compiled
    """Run the IMC closed loop from the sample in ``counters`` until the end or the next
    re-identification; write the signals into ``out`` and the applied ΔPc into ``U``.

    Parameters
    ----------
    Ad, Bc, Bl, bias, load, ratio, low, high, grc_step, bound, out, U
        As :func:`lfc.sim.compiled.fused_loop`.
    Am, Bm, Cm : ndarray
        Internal model x̂(k+1) = Am x̂(k) + Bm p(k), ŷ = Cm x̂ at the controller sample.
    pi_law, Kp, Ki, Ts, Kx, Kz, velocity
        The inner :class:`~lfc.sim.compiled.LinearLaw` (as ``fused_loop``).
    gain : float
        Filter gain g of F: d̂_F ← d̂_F + g (d̂ − d̂_F) (g = 1: F = 1).
    interval_mean : bool
        The model input is the mean of ΔP = ΔPm − ΔPtie over the sample that just ended,
        known one sample late (``measurement="interval_mean"`` with ``"net_power"``).
    control_input : bool
        The model input is the applied ΔPc (``model_input="control"``), else ΔP.
    adaptive : bool
        Record the identification data and stop at the re-identification instants.
    per_update, first_update : int
        Samples per update period; first sample index at which an update may happen (the
        warm-up).
    x, x_model : ndarray, in/out
        Plant state (4 N) and internal-model state.
    x_seen, x_prev : ndarray (4 N), in/out
        The state the inner law sees (Δf replaced by Δf_seen) and its previous value.
    memory : ndarray (6, N), in/out
        Model input of the previous sample, F d̂, PI integral, inner law's u(k−1), requested
        ΔPc and PI increment of the current sample.
    counters : int ndarray (3,), in/out
        Next controller sample, phase (1: the sample's control is computed but not yet
        applied, after a re-identification stop) and samples since the last update.
    inputs, outputs : ndarray (n_samples, N), out
        Identification rows: the model input p (provisional until complete) and Δf.
    estimates : ndarray (n_samples, N), out
        The disturbance estimate d̂ at every sample.

    Returns
    -------
    (status, k)
        0 completed (k the last row), :data:`~lfc.sim.compiled.DIVERGED` at step k,
        :data:`~lfc.sim.compiled.NONFINITE_CONTROL` at step k, or :data:`REIDENTIFY` at
        controller sample k (its control computed, not applied).
    """
    n_steps, n, m = load.shape[0], Ad.shape[0], Bc.shape[1]
    nm = Am.shape[0]
    x_new = np.empty(n)
    xm_new = np.empty(nm)
    y_model = np.empty(m)
    ace = np.empty(m)
    u = np.empty(m)
    u_model, d_f = memory[_U_MODEL], memory[_D_FILTERED]
    integral, u_law = memory[_INTEGRAL], memory[_U_LAW]
    u_req, inc = memory[_U_REQUEST], memory[_INCREMENT]
    n_samples = (n_steps + ratio - 1) // ratio
    j = counters[_SAMPLE]
    while j < n_samples:
        k0 = j * ratio
        if counters[_PHASE] == 0:
            if interval_mean and j > 0:
                # mean of ΔP over [t_j-1, t_j] (trapezoid, as lfc.sim.plant.interval_mean)
                for i in range(m):
                    pm, pt = 0.0, 0.0
                    for r in range(k0 - ratio + 1, k0):
                        pm += out[1, r, i]
                        pt += out[3, r, i]
                    mean_pm = (pm + 0.5 * (out[1, k0 - ratio, i] + out[1, k0, i])) / ratio
                    mean_pt = (pt + 0.5 * (out[3, k0 - ratio, i] + out[3, k0, i])) / ratio
                    u_model[i] = mean_pm - mean_pt
                    if adaptive:
                        inputs[j - 1, i] = u_model[i]
            if j > 0:                                            # x̂ ← A x̂ + B p
                _model_step(Am, Bm, x_model, u_model, xm_new)
            for i in range(m):
                s = 0.0
                for c in range(nm):
                    s += Cm[i, c] * x_model[c]
                y_model[i] = s
                d_hat = x[4 * i + 2] - s                          # d̂ = y − G u
                estimates[j, i] = d_hat
                d_f[i] = d_f[i] + gain * (d_hat - d_f[i])         # F d̂
            for r in range(n):
                x_seen[r] = x[r]
            for i in range(m):
                df_seen = y_model[i] + d_f[i]
                x_seen[4 * i + 2] = df_seen
                ace[i] = x[4 * i + 3] + bias[i] * df_seen         # ACE_seen (3.11)
            if j == 0:
                for r in range(n):
                    x_prev[r] = x_seen[r]                         # bumpless start
            for i in range(m):                                    # the inner law
                if pi_law:
                    u_req[i] = Kp[i] * ace[i] + Ki[i] * integral[i]
                    inc[i] = Ts * ace[i]
                    integral[i] = integral[i] + inc[i]
                else:
                    s = 0.0
                    for c in range(n):
                        s += Kx[i, c] * (x_seen[c] - x_prev[c] if velocity else x_seen[c])
                    for c in range(m):
                        s += Kz[i, c] * (ace[c] if velocity else u_law[c])
                    u_req[i] = u_law[i] - s
                if not np.isfinite(u_req[i]):
                    return NONFINITE_CONTROL, k0
            if adaptive:
                for i in range(m):
                    inputs[j, i] = u_req[i] if control_input else x[4 * i + 1] - x[4 * i + 3]
                    outputs[j, i] = x[4 * i + 2]
                counters[_PENDING] += 1
                if counters[_PENDING] >= per_update and j >= first_update:
                    counters[_PHASE] = 1
                    return REIDENTIFY, j
        counters[_PHASE] = 0
        for i in range(m):                                        # limits, anti-windup
            applied = min(max(u_req[i], low[i]), high[i])
            if pi_law:
                excess = u_req[i] - applied
                if abs(excess) > 1e-12 and Ki[i] * inc[i] * excess > 0.0:
                    integral[i] = integral[i] - inc[i]
            u[i] = applied
            u_law[i] = applied
            if control_input:
                u_model[i] = applied
                if adaptive:
                    inputs[j, i] = applied
            else:
                u_model[i] = x[4 * i + 1] - x[4 * i + 3]         # ΔP at t_j (sample)
        for r in range(n):
            x_prev[r] = x_seen[r]
        for k in range(k0, min(k0 + ratio, n_steps)):
            done = hold_and_step(Ad, Bc, Bl, bias, x, x_new, u, load, k, grc_step, bound,
                                 out, U)
            if done[0] >= 0:
                counters[_SAMPLE] = j + 1
                return done
        j += 1
        counters[_SAMPLE] = j
    return 0, n_steps - 1


class IMCLaw(CompiledLaw):
    """The compiled law of an :class:`~lfc.control.imc.IMC` whose inner controller has a
    :class:`~lfc.sim.compiled.LinearLaw`; built by ``IMC.linear_law``.

    :meth:`run` runs :func:`imc_loop` segment by segment; at each re-identification it
    hands the recorded rows to the IMC (``IMC._reidentify``), then re-reads the
    internal model, its state and the inner controller's law. :meth:`finish` writes the
    loop's state and the disturbance-estimate log back into the IMC.
    """

    def __init__(self, imc):
        self.imc = imc
        self._result = None

    @staticmethod
    def _inner_law(imc):
        law = imc.controller.linear_law()
        if not isinstance(law, LinearLaw):
            raise RuntimeError(f"{imc.controller.describe()} lost its linear law during the "
                               "run (after a redesign); the compiled IMC cannot continue.")
        return law

    def run(self, Ad, Bc, Bl, bias, load, ratio, low, high, grc_step, bound, out, U):
        imc = self.imc
        n_steps, n = load.shape
        n_samples = (n_steps + ratio - 1) // ratio
        adaptive = imc.identifier is not None
        dt = imc.sample_time / ratio
        # The trace's time t_k = k dt, with dt = Ts / ratio (the law is not given the plant's
        # dt; the two agree to an ulp, far inside the 1e-9 s of the warm-up comparison).
        times = np.arange(n_steps) * dt
        first_update = n_samples
        if adaptive:
            ready = np.flatnonzero(times[::ratio] + 1e-9 >= imc.warmup)
            first_update = int(ready[0]) if len(ready) else n_samples
        x, x_seen, x_prev = np.zeros(Ad.shape[0]), np.zeros(Ad.shape[0]), np.zeros(Ad.shape[0])
        memory = np.zeros((_N_MEMORY, n))
        counters = np.zeros(3, dtype=np.int64)
        rows = n_samples if adaptive else 0
        inputs, outputs = np.zeros((rows, n)), np.zeros((rows, n))
        estimates = np.zeros((n_samples, n))
        out[:, 0, :] = 0.0
        interval_mean = imc._lag_samples == 1
        control_input = imc.model_input == "control"
        start = 0                                          # first row the IMC still keeps
        law = self._inner_law(imc)
        while True:
            model = imc.model
            Am, Bm, Cm = (np.ascontiguousarray(M, dtype=float)
                          for M in (model.A, model.B, model.C))
            x_model = np.array(imc._x, dtype=float)
            status, k = imc_loop(
                Ad, Bc, Bl, bias, load, ratio, low, high, grc_step, bound, out, U,
                Am, Bm, Cm, law.kind == "pi", law.proportional_gain, law.integral_gain,
                law.sample_time, law.state_gain, law.output_gain, law.velocity,
                imc._gain, interval_mean, control_input, adaptive, imc._per_update,
                first_update, x, x_model, x_seen, x_prev, memory, counters,
                inputs, outputs, estimates)
            imc._x = x_model
            if status != REIDENTIFY:
                break
            imc._pending = int(counters[_PENDING])
            counters[_PENDING] = 0
            imc._d_filtered = memory[_D_FILTERED].copy()   # a bumpless switch changes it
            end = k + 1 - imc._lag_samples
            imc._reidentify(float(times[k * ratio]), inputs[start:end].copy(),
                            outputs[start:end].copy())
            memory[_D_FILTERED] = imc._d_filtered
            if imc.model_updates_[-1].redesign is not None:
                law = self._inner_law(imc)                 # the redesign may change gains
            keep = imc._history_kept()
            if imc._fitted and k + 1 - start > keep:
                start = k + 1 - keep
        self._result = (times[::ratio], estimates, memory[_U_MODEL].copy(),
                        memory[_D_FILTERED].copy())
        return status, k

    def finish(self, n_samples: int) -> None:
        imc = self.imc
        t, estimates, u_model, d_filtered = self._result
        imc._d_hat_log = list(zip(t[:n_samples].tolist(), estimates[:n_samples]))
        imc._u_prev, imc._d_filtered = u_model, d_filtered
        imc._k = n_samples
