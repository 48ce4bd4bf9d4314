"""Closed-loop simulation of a plant, a controller and a load disturbance.

The controller runs every ``controller.sample_time`` seconds, a multiple of ``dt``; its
output is held in between (zero-order hold). Any object with the
:class:`~lfc.control.Controller` methods (``reset``, ``step``, ``applied``, ``describe``)
will do, so this module does not depend on :mod:`lfc.control`.
"""

from __future__ import annotations

import time

import numpy as np

from .._validation import check_positive
from .disturbance import Disturbance, Zero
from .plant import (RECORD_SIGNALS, IntervalMean, LinearPlant, Plant, SimulationDiverged,
                    interval_mean)
from .signals import SIGNALS
from .trace import Trace

__all__ = ["simulate"]


def _check_divergence(plant, block: np.ndarray, t: np.ndarray) -> None:
    """Raise if any recorded signal in ``block`` (n, 4, n_areas) is non-finite or too large."""
    bound = getattr(plant, "divergence_bound", 1e6)
    bad = ~np.isfinite(block) | (np.abs(block) > bound)
    if np.any(bad):
        k, s, i = np.argwhere(bad)[0]
        name = RECORD_SIGNALS[s]
        raise SimulationDiverged(
            f"simulation diverged at t = {t[k]:.4g} s: {name} of area {i + 1} reached "
            f"{block[k, s, i]:.4g} ({SIGNALS[name][0]}; bound {bound:g})"
        )


def simulate(system, controller=None,
             disturbance: Disturbance | None = None, t_end: float = 30.0,
             dt: float | None = None, *, plant: Plant | None = None,
             generation_rate_limit: float | None = None,
             control_limits: tuple[float, float] | None = None,
             metadata: dict | None = None) -> Trace:
    """Simulate ``system`` under ``controller`` and a load ``disturbance``, eqs. (3.12)-(3.13).

    The plant is the state-space model (3.12) with ΔPc = w and ΔPL = u of the thesis's
    notation, advanced exactly between samples; the controller closes the loop on the
    measurements of (3.13) (ACE (3.11), Δf, ΔPtie, ΔPm, ΔPg).

    Parameters
    ----------
    system : PowerSystem or None
        The system; a :class:`LinearPlant` is built from it unless ``plant`` is given.
    controller : Controller or None
        None simulates the uncontrolled system (ΔPc = 0, Fig. 3.11).
    disturbance : Disturbance or None
        Load change ΔPL(t); None means no disturbance.
    t_end : float
        Final time [s]. The trace has ``round(t_end / dt) + 1`` samples from t = 0.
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

    Returns
    -------
    Trace
        Row k holds the state at ``t[k]`` and the control and load applied over
        ``[t[k], t[k] + dt)``.

    Raises
    ------
    SimulationDiverged
        If a state becomes non-finite or exceeds the plant's divergence bound; the message
        names the time and the signal.
    """
    if plant is None:
        plant = LinearPlant(system, 0.01 if dt is None else dt,
                            generation_rate_limit=generation_rate_limit,
                            control_limits=control_limits)
    else:
        given = [name for name, value in (("dt", dt), ("generation_rate_limit",
                 generation_rate_limit), ("control_limits", control_limits)) if value is not None]
        if given:
            raise ValueError(f"The '{given[0]}' parameter of simulate belongs to the plant; "
                             f"with plant=... set it on the plant instead.")
    dt = plant.dt
    t_end = check_positive(t_end, "t_end", "simulate")
    n_areas = plant.n_areas
    if disturbance is None:
        disturbance = Zero(n_areas)
    if disturbance.n_areas != n_areas:
        raise ValueError(f"The 'disturbance' parameter of simulate is for "
                         f"{disturbance.n_areas} areas; the plant has {n_areas}.")
    ratio = 1
    if controller is not None:
        if controller.n_areas != n_areas:
            raise ValueError(f"The 'controller' parameter of simulate serves "
                             f"{controller.n_areas} areas; the plant has {n_areas}.")
        ratio = int(round(controller.sample_time / dt))
        if ratio < 1 or abs(ratio * dt - controller.sample_time) > 1e-9 * max(1.0, ratio):
            raise ValueError(f"controller sample time {controller.sample_time:g} s is not a "
                             f"multiple of the plant step dt = {dt:g} s")
        controller.reset()
    n_steps = int(round(t_end / dt)) + 1
    t = np.arange(n_steps) * dt
    load = disturbance.sample(t)
    record = np.empty((n_steps, 4, n_areas))
    u_applied = np.zeros((n_steps, n_areas))
    u = np.zeros(n_areas)
    start = time.perf_counter()
    plant.reset()
    record[0] = np.stack([getattr(plant.measure(), s) for s in RECORD_SIGNALS])
    # Between controller samples the held control lets the plant advance a block of steps.
    stride = ratio if controller is not None else n_steps
    # Divergence is checked on the recorded rows every `check_every` steps (and at the end),
    # so the check costs little even when the controller runs at every plant step.
    check_every = max(stride, 100)
    checked = 1
    for k0 in range(0, n_steps, stride):
        k1 = min(k0 + stride, n_steps)
        if controller is not None:
            measurement = plant.measure()
            # --- interval-mean hook (lfc.sim.plant.IntervalMean), owned by lfc.ident/IMC ---
            if k0 > 0:
                means = interval_mean(record[k0 - stride:k0 + 1])   # (4, n_areas)
                dpg, dpm, df_mean, dptie = means
                measurement = measurement._replace(interval_mean=IntervalMean(
                    df=df_mean, dPtie=dptie, ace=plant.area_control_error(df_mean, dptie),
                    dPm=dpm, dPg=dpg))
            # --- end of the interval-mean hook ---
            u = plant.limit_control(controller.step(t[k0], measurement))
            controller.applied(u)
        u_applied[k0:k1] = u
        k_end = min(k1, n_steps - 1)
        if k_end > k0:
            record[k0 + 1:k_end + 1] = plant.advance(u, load[k0:k_end])
            if k_end + 1 - checked >= check_every or k_end == n_steps - 1:
                _check_divergence(plant, record[checked:k_end + 1], t[checked:k_end + 1])
                checked = k_end + 1
    wall = time.perf_counter() - start
    meta = {
        "system": getattr(system, "name", None) if system is not None else None,
        "plant": plant.describe(),
        "disturbance": disturbance.describe(),
        "controller": controller.describe() if controller is not None else "none",
        "seeds": list(disturbance.seeds) + list(getattr(controller, "seeds", [])),
        "dt": dt,
        "t_end": float(t[-1]),
        "wall_time": wall,
        "controller_compute_time": float(np.sum(controller.compute_times_)) if controller else 0.0,
    }
    meta.update(metadata or {})
    extras = controller.extras() if controller is not None and hasattr(controller, "extras") else {}
    dpg, dpm, df, dptie = (record[:, s, :] for s in range(4))
    ace = plant.area_control_error(df, dptie)
    return Trace(t, df, dpg, dpm, dptie, ace, u_applied, load, extras=extras, metadata=meta)
