"""Closed-loop simulation of a plant, a controller and a load disturbance.

The controller runs every ``controller.sample_time`` seconds, a multiple of ``dt``; its
output is held in between (zero-order hold). Any object with the
:class:`~lfc.control.Controller` methods (``reset``, ``step``, ``applied``, ``describe``)
will do, so this module does not depend on :mod:`lfc.control`.

Two paths compute the same trace. The *generic* path is the reference: a Python loop that
calls ``controller.step`` at every controller sample and works for any plant and controller.
The *compiled* path fuses a :class:`~lfc.sim.LinearPlant` and a controller whose law is
linear (a :class:`~lfc.sim.compiled.LinearController` that returns a law, e.g. the PI and the
unconstrained MPC and Laguerre MPC) into one numba-compiled recurrence
(:mod:`lfc.sim.compiled`); the two agree to rounding. ``Trace.metadata["path"]`` records
which one ran.
"""

from __future__ import annotations

import time

import numpy as np
from threadpoolctl import ThreadpoolController

from .._validation import check_positive
from .compiled import DIVERGED, CompiledLaw, LinearController, LinearLaw
from .disturbance import Disturbance, Zero
from .plant import (RECORD_SIGNALS, IntervalMean, LinearPlant, Plant, SimulationDiverged,
                    interval_mean)
from .signals import SIGNALS
from .trace import Trace

__all__ = ["simulate", "MAX_TRACE_BYTES", "PATHS", "one_blas_thread"]

#: Largest trace, in bytes, that :func:`simulate` (and ``simulate_batch``) will allocate:
#: 4 GiB. A run needs about (7 n_areas + 1) · n_steps · 8 bytes (states, ΔPc, ΔPL, ACE
#: and time), e.g. 14 MiB for the 300 s three-area run at dt = 0.01 s; ``t_end = 1e9`` at
#: dt = 0.01 s (745 GiB) is refused before anything is allocated.
MAX_TRACE_BYTES = 4 * 2 ** 30

#: Values of the ``path`` parameter of :func:`simulate`.
PATHS = ("auto", "compiled", "generic")


_THREADPOOLS: list[ThreadpoolController] = []


def one_blas_thread():
    """A context that limits BLAS to one thread.

    Simulation works on matrices of a few dozen rows, where BLAS threads only add
    synchronisation: on a shared 2-core machine OpenBLAS threads made the 18x18 exponential
    of the plant discretisation 50 times slower. The controller of the loaded libraries is
    built once (about 15 ms); entering the limit then costs about 30 µs.
    """
    if not _THREADPOOLS:
        _THREADPOOLS.append(ThreadpoolController())
    return _THREADPOOLS[0].limit(limits=1, user_api="blas")


def trace_bytes(n_steps: int, n_areas: int, n_signals: int = 7, n_scenarios: int = 1) -> int:
    """Bytes a trace of ``n_scenarios`` runs of ``n_steps`` steps needs (float64)."""
    return 8 * n_scenarios * n_steps * (n_signals * n_areas + 1)


def check_trace_size(t_end: float, dt: float, n_areas: int, owner: str, *,
                     n_signals: int = 7, n_scenarios: int = 1) -> int:
    """Number of samples ``round(t_end / dt) + 1``, after checking the trace fits
    :data:`MAX_TRACE_BYTES` (one-line ValueError naming ``t_end`` otherwise)."""
    n_steps = int(round(t_end / dt)) + 1
    need = trace_bytes(n_steps, n_areas, n_signals, n_scenarios)
    if need > MAX_TRACE_BYTES:
        raise ValueError(f"The 't_end' parameter of {owner} asks for {n_steps:,} samples "
                         f"(x {n_scenarios} scenario(s)), a {need / 2 ** 30:,.1f} GiB trace; "
                         f"the bound is MAX_TRACE_BYTES = {MAX_TRACE_BYTES / 2 ** 30:g} GiB "
                         f"(shorten t_end, enlarge dt, or split the run).")
    return n_steps


def check_loop(plant, controller, disturbance, owner: str, names=("controller", "disturbance")):
    """Check that controller and disturbance fit the plant; returns (disturbance, ratio).

    ``disturbance`` None becomes :class:`Zero`; ``ratio`` is the number of plant steps per
    controller sample (1 without a controller). One-line ValueErrors name the parameter.
    """
    n_areas, dt = plant.n_areas, plant.dt
    if disturbance is None:
        disturbance = Zero(n_areas)
    if disturbance.n_areas != n_areas:
        raise ValueError(f"The '{names[1]}' parameter of {owner} is for "
                         f"{disturbance.n_areas} areas; the plant has {n_areas}.")
    ratio = 1
    if controller is not None:
        if controller.n_areas != n_areas:
            raise ValueError(f"The '{names[0]}' parameter of {owner} serves "
                             f"{controller.n_areas} areas; the plant has {n_areas}.")
        ratio = int(round(controller.sample_time / dt))
        if ratio < 1 or abs(ratio * dt - controller.sample_time) > 1e-9 * max(1.0, ratio):
            raise ValueError(f"controller sample time {controller.sample_time:g} s is not a "
                             f"multiple of the plant step dt = {dt:g} s")
    return disturbance, ratio


def sample_load(disturbance, t: np.ndarray, n_areas: int) -> np.ndarray:
    """ΔPL of ``disturbance`` at the times ``t``, checked by :func:`check_load`."""
    load = disturbance.sample(t)
    check_load(load, t, disturbance, n_areas)
    return load


def run_metadata(system_name, plant, disturbance, controller, controller_name: str,
                 t: np.ndarray, wall: float, path: str) -> dict:
    """``Trace.metadata`` of one run, the same for :func:`simulate` and ``simulate_batch``.

    ``controller_compute_time`` is the controller's time on the generic path, NaN on a
    compiled path (not separable from the fused loop) and 0 without a controller.
    """
    compute_time = 0.0
    if controller is not None:
        compute_time = (float(np.sum(controller.compute_times_)) if path == "generic"
                        else float("nan"))
    return {
        "system": system_name,
        "plant": plant.describe(),
        "disturbance": disturbance.describe(),
        "controller": controller_name,
        "seeds": list(disturbance.seeds) + (list(controller.seeds) if controller is not None
                                            else []),
        "dt": plant.dt,
        "t_end": float(t[-1]),
        "wall_time": wall,
        "controller_compute_time": compute_time,
        "path": path,
    }


def check_load(load: np.ndarray, t: np.ndarray, disturbance, n_areas: int) -> None:
    """Raise a one-line ValueError naming the disturbance if ΔPL is misshapen or non-finite."""
    if load.shape != (len(t), n_areas):
        raise ValueError(f"The disturbance {disturbance.describe()!r} returned ΔPL of shape "
                         f"{load.shape}; expected ({len(t)}, {n_areas}).")
    bad = ~np.isfinite(load)
    if np.any(bad):
        k, i = np.argwhere(bad)[0]
        raise ValueError(f"The disturbance {disturbance.describe()!r} returned a non-finite "
                         f"load ΔPL = {load[k, i]} in area {i + 1} at t = {t[k]:.4g} s.")


def divergence(plant, block: np.ndarray, t: np.ndarray) -> SimulationDiverged | None:
    """The :class:`SimulationDiverged` for the first recorded signal in ``block``
    (n, 4, n_areas) that is non-finite or too large, or None if there is none.

    A signal beyond the divergence bound is a diverging closed loop; a NaN or inf that
    appears while the previous row was within the bound came from the plant itself.
    """
    bound = plant.divergence_bound
    bad = ~np.isfinite(block) | (np.abs(block) > bound)
    if not np.any(bad):
        return None
    k, s, i = np.argwhere(bad)[0]
    name, value = RECORD_SIGNALS[s], block[k, s, i]
    if np.isfinite(value):
        return SimulationDiverged(
            f"simulation diverged at t = {t[k]:.4g} s: {name} of area {i + 1} reached "
            f"{value:.4g} ({SIGNALS[name][0]}; bound {bound:g})")
    return SimulationDiverged(
        f"the plant ({plant.describe()}) returned a non-finite output at t = "
        f"{t[k]:.4g} s: {name} of area {i + 1} is {value}")


def _check_divergence(plant, block: np.ndarray, t: np.ndarray) -> None:
    """Raise the :func:`divergence` of ``block``, if any."""
    exc = divergence(plant, block, t)
    if exc is not None:
        raise exc


def _check_measurement(plant, measurement, t: float) -> None:
    """Raise SimulationDiverged naming the field if the plant's measurement is non-finite."""
    for name, value in measurement._asdict().items():
        value = np.asarray(value, dtype=float)
        if not np.all(np.isfinite(value)):
            i = int(np.flatnonzero(~np.isfinite(value))[0])
            raise SimulationDiverged(
                f"the plant ({plant.describe()}) measured a non-finite {name} = {value[i]} "
                f"in area {i + 1} at t = {t:.4g} s")


def compiled_law(plant, controller, path: str = "auto",
                 owner: str = "simulate") -> CompiledLaw | None:
    """The :class:`CompiledLaw` the compiled path runs, or None for the generic loop.

    The compiled path needs the exact :class:`LinearPlant` (not a subclass or another
    :class:`Plant`) and a :class:`LinearController` whose current configuration is LTI
    (for example an MPC without constraints). ``path="generic"`` always returns None;
    ``path="compiled"`` raises when the compiled path cannot run. Errors name ``owner``'s
    ``path`` parameter.
    """
    if path not in PATHS:
        raise ValueError(f"The 'path' parameter of {owner} must be one of {PATHS}. "
                         f"Got {path!r} instead.")
    if path == "generic":
        return None
    law, why = None, None
    if type(plant) is not LinearPlant:
        why = f"the plant is a {type(plant).__name__}, not an lfc.sim.LinearPlant"
    elif controller is None:
        law = LinearLaw.none(plant.n_areas)
    elif not isinstance(controller, LinearController):
        why = f"{controller.describe()} is not an lfc.sim.LinearController"
    else:
        law = controller.linear_law()
        if law is None:
            why = f"{controller.describe()} has no compiled law in this configuration"
    if law is None and path == "compiled":
        raise ValueError(f"The 'path' parameter of {owner} is 'compiled' but {why}; "
                         f"use path='auto' or 'generic'.")
    return law


def compiled_bounds(plant: LinearPlant, has_controller: bool):
    """The plant's nonlinearities as the compiled loops take them: (low, high) limits on
    ΔPc (n_areas,) (±inf when absent or without a controller), the GRC step limit
    ``generation_rate_limit · dt`` (−1: none) and the divergence bound."""
    n = plant.n_areas
    low, high = np.full(n, -np.inf), np.full(n, np.inf)
    if plant.control_limits is not None and has_controller:
        low[:], high[:] = plant.control_limits
    limit = plant.generation_rate_limit
    grc_step = -1.0 if limit is None else float(limit * plant.dt)
    return low, high, grc_step, float(plant.divergence_bound)


def nonfinite_control(controller_name: str, t: float) -> FloatingPointError:
    """The error of a compiled law whose ΔPc at time ``t`` is not finite."""
    return FloatingPointError(f"{controller_name} (compiled law) returned a non-finite "
                              f"control at t = {t:g} s")


def run_compiled(plant: LinearPlant, law: CompiledLaw, load: np.ndarray, ratio: int,
                 has_controller: bool, t: np.ndarray, controller_name: str = "the controller"):
    """Run :func:`~lfc.sim.compiled.fused_loop`; returns the signals ΔPg, ΔPm, Δf, ΔPtie,
    ACE stacked (5, n_steps, n_areas) and the applied ΔPc (n_steps, n_areas).

    Raises
    ------
    SimulationDiverged
        At the first step whose state is non-finite or beyond the divergence bound.
    FloatingPointError
        If the control law produced a non-finite ΔPc.
    """
    Ad, Bc, Bl = plant.discrete_matrices()
    n, n_steps = plant.n_areas, len(t)
    low, high, grc_step, bound = compiled_bounds(plant, has_controller)
    out = np.empty((5, n_steps, n))
    U = np.empty((n_steps, n))
    ratio = int(ratio) if has_controller else n_steps
    status, k = law.run(Ad, Bc, Bl, plant.system.bias, load, ratio, low, high, grc_step, bound,
                        out, U)
    if status == DIVERGED:
        _check_divergence(plant, out[None, :4, k], t[k:k + 1])
    elif status != 0:
        raise nonfinite_control(controller_name, t[k])
    if has_controller:
        law.finish(len(range(0, n_steps, ratio)))
    return out, U


def simulate(system, controller=None,
             disturbance: Disturbance | None = None, t_end: float = 30.0,
             dt: float | None = None, *, plant: Plant | None = None,
             generation_rate_limit: float | None = None,
             control_limits: tuple[float, float] | None = None,
             metadata: dict | None = None, path: str = "auto") -> Trace:
    """Simulate ``system`` under ``controller`` and a load ``disturbance``, eqs. (3.12)-(3.13).

    The plant is the state-space model (3.12) with ΔPc = w and ΔPL = u of the thesis's
    notation, advanced exactly between samples; the controller closes the loop on the
    measurements of (3.13) (ACE (3.11), Δf, ΔPtie, ΔPm, ΔPg).

    Two paths give the same trace to rounding. When the plant is a :class:`LinearPlant`
    and the controller a linear time-invariant law (:class:`~lfc.sim.compiled.LinearController`
    with a law: PI, unconstrained and constrained MPC and Laguerre MPC, and an IMC around
    one of the linear ones, which leaves the compiled loop only for its re-identifications),
    plant and controller run in compiled code (:mod:`lfc.sim.compiled`); otherwise (any
    other controller or plant) the generic Python loop calls the controller at every sample.
    ``Trace.metadata["path"]`` says which ran.

    Parameters
    ----------
    system : PowerSystem or None
        The system; a :class:`LinearPlant` is built from it unless ``plant`` is given.
    controller : Controller or None
        None simulates the uncontrolled system (ΔPc = 0, Fig. 3.11).
    disturbance : Disturbance or None
        Load change ΔPL(t); None means no disturbance.
    t_end : float
        Final time [s]. The trace has ``round(t_end / dt) + 1`` samples from t = 0; it must
        fit :data:`MAX_TRACE_BYTES`.
    dt : float, default 0.01
        Plant step [s]; the controller's sample time must be a multiple of it.
    plant : Plant, optional
        Any plant implementing :class:`Plant`, used instead of ``system``'s linear plant;
        ``dt``, ``generation_rate_limit`` and ``control_limits`` are then the plant's own
        (passing them too is an error).
    generation_rate_limit, control_limits
        Passed to :class:`LinearPlant`.
    metadata : dict, optional
        Extra entries for ``Trace.metadata`` (e.g. the case name).
    path : {"auto", "compiled", "generic"}, default "auto"
        "auto" takes the compiled path when it applies; "generic" forces the Python loop
        (the reference); "compiled" raises if the compiled path does not apply.

    Returns
    -------
    Trace
        Row k holds the state at ``t[k]`` and the control and load applied over
        ``[t[k], t[k] + dt)``. ``metadata["path"]`` is "compiled" or "generic". On the
        compiled path the controller is not called (it is left reset, its
        ``compute_times_`` empty) and ``metadata["controller_compute_time"]`` is NaN: the
        controller's share of the fused loop is not separable.

    Raises
    ------
    SimulationDiverged
        At the first step where a state is non-finite or exceeds the plant's divergence
        bound (the message names the time and the signal), or where the plant returns or
        measures a non-finite value (the message names the plant).
    ValueError
        If the disturbance returns a non-finite load (the message names it and the time),
        or the trace would exceed :data:`MAX_TRACE_BYTES`.
    """
    with one_blas_thread():
        return _simulate(system, controller, disturbance, t_end, dt, plant,
                         generation_rate_limit, control_limits, metadata, path)


def _simulate(system, controller, disturbance, t_end, dt, plant, generation_rate_limit,
              control_limits, metadata, path, owner="simulate",
              names=("controller", "disturbance")) -> Trace:
    """:func:`simulate`; ``simulate_batch`` runs its non-batched scenarios through it, with
    its own name and parameter names in the errors."""
    if plant is None:
        plant = LinearPlant(system, 0.01 if dt is None else dt,
                            generation_rate_limit=generation_rate_limit,
                            control_limits=control_limits)
    else:
        given = [name for name, value in (("dt", dt), ("generation_rate_limit",
                 generation_rate_limit), ("control_limits", control_limits)) if value is not None]
        if given:
            raise ValueError(f"The '{given[0]}' parameter of {owner} belongs to the plant; "
                             f"with plant=... set it on the plant instead.")
    dt = plant.dt
    t_end = check_positive(t_end, "t_end", owner)
    n_areas = plant.n_areas
    disturbance, ratio = check_loop(plant, controller, disturbance, owner, names)
    n_steps = check_trace_size(t_end, dt, n_areas, owner)
    law = compiled_law(plant, controller, path, owner)
    if controller is not None:
        controller.reset()
    t = np.arange(n_steps) * dt
    load = sample_load(disturbance, t, n_areas)
    name = controller.describe() if controller is not None else "none"
    start = time.perf_counter()
    if law is not None:
        out, u_applied = run_compiled(plant, law, load, ratio, controller is not None, t, name)
        dpg, dpm, df, dptie, ace = out
    else:
        record, u_applied = _generic_loop(plant, controller, load, ratio, t)
        dpg, dpm, df, dptie = (record[:, s, :] for s in range(4))
        ace = plant.area_control_error(df, dptie)
    wall = time.perf_counter() - start
    meta = run_metadata(system.name if system is not None else None, plant, disturbance,
                        controller, name, t, wall, "compiled" if law is not None else "generic")
    meta.update(metadata or {})
    extras = controller.extras() if controller is not None else {}
    return Trace(t, df, dpg, dpm, dptie, ace, u_applied, load, extras=extras, metadata=meta)


def _with_interval_mean(plant, measurement, rows: np.ndarray):
    """``measurement`` with the means of the signals over the sample that just ended
    (``rows``: the recorded (ΔPg, ΔPm, Δf, ΔPtie) from its start to its end), for models
    that want anti-aliased inputs (:class:`~lfc.sim.plant.IntervalMean`)."""
    dpg, dpm, df, dptie = interval_mean(rows)
    return measurement._replace(interval_mean=IntervalMean(
        df=df, dPtie=dptie, ace=plant.area_control_error(df, dptie), dPm=dpm, dPg=dpg))


def _generic_loop(plant, controller, load: np.ndarray, ratio: int, t: np.ndarray):
    """The reference loop: the controller is called at each sample, the plant advances the
    held control over the steps in between; every block is checked for divergence before
    the next controller call."""
    n_steps, n_areas = load.shape
    record = np.empty((n_steps, 4, n_areas))
    u_applied = np.zeros((n_steps, n_areas))
    u = np.zeros(n_areas)
    bound = plant.divergence_bound
    plant.reset()
    first = plant.measure()
    record[0] = np.stack([getattr(first, s) for s in RECORD_SIGNALS])
    _check_divergence(plant, record[:1], t[:1])
    # Between controller samples the held control lets the plant advance a block of steps.
    stride = ratio if controller is not None else n_steps
    means = controller is not None and controller.uses_interval_mean
    for k0 in range(0, n_steps, stride):
        k1 = min(k0 + stride, n_steps)
        if controller is not None:
            measurement = plant.measure()
            if means and k0 > 0:
                measurement = _with_interval_mean(plant, measurement, record[k0 - stride:k0 + 1])
            try:
                request = controller.step(t[k0], measurement)
            except FloatingPointError:
                _check_measurement(plant, measurement, t[k0])   # blame the plant if it is
                raise
            u = plant.limit_control(request)
            controller.applied(u)
        u_applied[k0:k1] = u
        k_end = min(k1, n_steps - 1)
        if k_end > k0:
            block = plant.advance(u, load[k0:k_end])
            record[k0 + 1:k_end + 1] = block
            if not float(np.abs(block).max()) <= bound:          # NaN fails the test too
                _check_divergence(plant, block, t[k0 + 1:k_end + 1])
    return record, u_applied
