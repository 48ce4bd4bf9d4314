"""Many closed-loop scenarios at once: seeds, disturbance amplitudes and perturbed plants.

:func:`simulate_batch` runs ``n_scenarios`` closed loops of the same length and returns a
:class:`BatchTrace` whose signals are ``(n_scenarios, n_steps, n_areas)`` arrays. Each
scenario is the run :func:`~lfc.sim.simulate` makes with the same inputs (tested to
1e-12): the compiled path (:mod:`lfc.sim.compiled`) when the controller is linear, the
generic loop otherwise. :func:`perturbed_systems` draws the perturbed plants of a Monte
Carlo robustness study from one seed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from numbers import Integral, Real

from .._validation import Interval, check_positive, validate_parameters
from ..model.system import PowerSystem
from .plant import LinearPlant, SimulationDiverged
from .signals import SIGNALS
from .simulate import (check_load, check_loop, check_trace_size, compiled_law, one_blas_thread,
                       run_compiled, simulate)
from .trace import Trace

__all__ = ["BatchTrace", "simulate_batch", "perturbed_systems", "PERTURBED_FIELDS"]

#: Area parameters perturbed by :func:`perturbed_systems`: 2H, D, Tg, Tt and R (Table 3.1).
PERTURBED_FIELDS = ("inertia_2h", "damping", "governor_time_constant", "turbine_time_constant",
                    "droop")


@dataclass
class BatchTrace:
    """Signals of ``n_scenarios`` runs on one time grid.

    Attributes
    ----------
    t : ndarray (n_steps,)
        Time [s].
    signals : dict of str to ndarray (n_scenarios, n_steps, n_areas)
        The recorded signals (a subset of :data:`~lfc.sim.signals.SIGNALS`). Rows of a
        diverged scenario after its divergence are NaN (see ``diverged``).
    diverged : ndarray of bool (n_scenarios,)
        True where the scenario raised :class:`SimulationDiverged` (only with
        ``on_divergence="record"``).
    messages : list of str
        Per scenario: the divergence message, or "".
    metadata : list of dict
        Per scenario, as ``Trace.metadata`` (``path``, ``controller``, ``seeds``, ...).
    """

    t: np.ndarray
    signals: dict[str, np.ndarray]
    diverged: np.ndarray
    messages: list[str]
    metadata: list[dict[str, Any]] = field(default_factory=list)

    @property
    def n_scenarios(self) -> int:
        return len(self.diverged)

    def signal(self, name: str) -> np.ndarray:
        """Signal ``name``, shape (n_scenarios, n_steps, n_areas)."""
        if name not in self.signals:
            raise KeyError(f"signal {name!r} was not recorded; recorded: {sorted(self.signals)}")
        return self.signals[name]

    def scenario(self, k: int) -> Trace:
        """Scenario ``k`` as a :class:`Trace` (needs every signal recorded)."""
        missing = [s for s in SIGNALS if s not in self.signals]
        if missing:
            raise KeyError(f"scenario() needs every signal; {missing} were not recorded")
        return Trace(self.t, **{s: self.signals[s][k] for s in SIGNALS},
                     metadata=dict(self.metadata[k]))

    def apply(self, metric: Callable, name: str, **kwargs) -> np.ndarray:
        """A per-area metric of :mod:`lfc.analysis.metrics` on every scenario at once.

        ``metric(t, y, **kwargs)`` is called once on signal ``name`` arranged as
        ``(n_steps, n_scenarios · n_areas)`` (one column per scenario and area), the layout
        the metrics take for ``(n_steps, n_areas)``.

        Returns
        -------
        ndarray (n_scenarios, n_areas)
            The metric; NaN for diverged scenarios (their metric is undefined), every
            other entry computed on finite signals.
        """
        y = self.signal(name)
        n_areas = y.shape[2]
        out = np.full((self.n_scenarios, n_areas), np.nan)
        ok = ~self.diverged
        if np.any(ok):
            cols = np.moveaxis(y[ok], 1, 0).reshape(len(self.t), -1)   # (n_steps, S·N)
            out[ok] = np.asarray(metric(self.t, cols, **kwargs), dtype=float).reshape(-1, n_areas)
        return out


def _items(value):
    """A list for a list or tuple (one item per scenario), else None (one shared item)."""
    return list(value) if isinstance(value, (list, tuple)) else None


def simulate_batch(systems, controllers=None, disturbances=None, t_end: float = 30.0,
                   dt: float = 0.01, *, generation_rate_limit: float | None = None,
                   control_limits: tuple[float, float] | None = None,
                   signals: Sequence[str] = tuple(SIGNALS), on_divergence: str = "raise",
                   path: str = "auto") -> BatchTrace:
    """Simulate many scenarios of eqs. (3.12)-(3.13), as :func:`~lfc.sim.simulate` each.

    Each of ``systems``, ``controllers`` and ``disturbances`` is one item (shared by all
    scenarios) or a sequence with one item per scenario; the sequences must have the same
    length, the number of scenarios. A controller shared by several scenarios is reset
    before each, as ``simulate`` does.

    Parameters
    ----------
    systems : PowerSystem or sequence of PowerSystem
        The plants (e.g. from :func:`perturbed_systems`).
    controllers : Controller, sequence of Controller, or None
    disturbances : Disturbance, sequence of Disturbance, or None
        E.g. one disturbance per seed or amplitude.
    t_end, dt, generation_rate_limit, control_limits, path
        As for :func:`~lfc.sim.simulate`.
    signals : sequence of str, default all of SIGNALS
        Signals to keep; fewer signals fit more scenarios in
        :data:`lfc.sim.MAX_TRACE_BYTES`.
    on_divergence : {"raise", "record"}, default "raise"
        "record" keeps going when a scenario diverges: ``BatchTrace.diverged`` marks it,
        its message is kept and its rows after the divergence are NaN.

    Returns
    -------
    BatchTrace
    """
    lengths = {name: len(items) for name, items in (
        ("systems", _items(systems)), ("controllers", _items(controllers)),
        ("disturbances", _items(disturbances))) if items is not None}
    if len(set(lengths.values())) > 1 or 0 in lengths.values():
        raise ValueError(f"The sequences given to simulate_batch must be non-empty and of one "
                         f"length (one item per scenario). Got lengths {lengths} instead.")
    n_scen = next(iter(lengths.values()), 1)
    if on_divergence not in ("raise", "record"):
        raise ValueError(f"The 'on_divergence' parameter of simulate_batch must be 'raise' or "
                         f"'record'. Got {on_divergence!r} instead.")
    signals = list(signals)
    unknown = [s for s in signals if s not in SIGNALS]
    if unknown or not signals:
        raise ValueError(f"The 'signals' parameter of simulate_batch must name signals of "
                         f"{sorted(SIGNALS)}. Got {signals!r} instead.")
    def pick(value, k):
        return value[k] if isinstance(value, (list, tuple)) else value

    first = pick(systems, 0)
    if not isinstance(first, PowerSystem):
        raise TypeError(f"The 'systems' parameter of simulate_batch must hold lfc.PowerSystem "
                        f"objects. Got {type(first).__name__} instead.")
    n_areas = first.n_areas
    dt = check_positive(dt, "dt", "simulate_batch")
    t_end = check_positive(t_end, "t_end", "simulate_batch")
    n_steps = check_trace_size(t_end, dt, n_areas, "simulate_batch", n_signals=len(signals),
                               n_scenarios=n_scen)
    t = np.arange(n_steps) * dt
    out = {s: np.empty((n_scen, n_steps, n_areas)) for s in signals}
    diverged = np.zeros(n_scen, dtype=bool)
    messages, metadata = [""] * n_scen, [{} for _ in range(n_scen)]
    plants: dict[int, LinearPlant] = {}
    # Thousands of 12x12 products and 18x18 exponentials: BLAS threads only cost here.
    with one_blas_thread():
        for k in range(n_scen):
            system, ctrl = pick(systems, k), pick(controllers, k)
            dist = pick(disturbances, k)
            if not isinstance(system, PowerSystem) or system.n_areas != n_areas:
                raise ValueError(f"systems[{k}] of simulate_batch must be an lfc.PowerSystem "
                                 f"with {n_areas} areas like systems[0].")
            try:
                trace_or_parts = _one(system, ctrl, dist, t, dt, generation_rate_limit,
                                      control_limits, path, plants)
            except SimulationDiverged as exc:
                if on_divergence == "raise":
                    raise SimulationDiverged(f"scenario {k}: {exc}") from None
                diverged[k], messages[k] = True, str(exc)
                for s in signals:
                    out[s][k] = np.nan
                metadata[k] = {"path": "diverged", "controller": ctrl.describe() if ctrl
                               else "none", "seeds": list(dist.seeds) if dist else []}
                continue
            values, metadata[k] = trace_or_parts
            for s in signals:
                out[s][k] = values[s]
    return BatchTrace(t, out, diverged, messages, metadata)


def _one(system, controller, disturbance, t, dt, grc, limits, path, plants):
    """One scenario: its signals by name and its metadata."""
    plant = plants.get(id(system))
    if plant is None:
        plant = LinearPlant(system, dt, generation_rate_limit=grc, control_limits=limits)
        plants.clear()                      # keep only the last plant (shared systems reuse it)
        plants[id(system)] = plant
    law = compiled_law(plant, controller, path)
    if law is None:
        trace = simulate(None, controller, disturbance, t_end=t[-1], plant=plant, path="generic")
        return {s: trace.signal(s) for s in SIGNALS}, trace.metadata
    disturbance, ratio = check_loop(plant, controller, disturbance, "simulate_batch",
                                    names=("controllers", "disturbances"))
    if controller is not None:
        controller.reset()
    load = disturbance.sample(t)
    check_load(load, t, disturbance, plant.n_areas)
    start = time.perf_counter()
    name = controller.describe() if controller is not None else "none"
    sig, u = run_compiled(plant, law, load, ratio, controller is not None, t, name)
    values = dict(zip(("dPg", "dPm", "df", "dPtie", "ace"), sig), u=u, dPL=load)
    meta = {"system": system.name, "plant": plant.describe(),
            "disturbance": disturbance.describe(), "controller": name,
            "seeds": list(disturbance.seeds) + list(controller.seeds),
            "dt": dt, "t_end": float(t[-1]), "wall_time": time.perf_counter() - start,
            "controller_compute_time": float("nan") if controller is not None else 0.0,
            "path": "compiled"}
    return values, meta


# spread < 1 keeps every perturbed parameter positive.
_PERTURBED_CONSTRAINTS = {
    "n_plants": [Interval(Integral, 1, 10**7, closed="both")],
    "spread": [Interval(Real, 0, 1, closed="neither")],
    "seed": [Interval(Integral, 0, None, closed="left")],
}


def perturbed_systems(system: PowerSystem, n_plants: int, spread: float = 0.2, *,
                      seed: int, fields: Sequence[str] = PERTURBED_FIELDS) -> list[PowerSystem]:
    """``n_plants`` copies of ``system`` with every area parameter in ``fields`` scaled by an
    independent factor drawn uniformly from [1 − spread, 1 + spread].

    The ACE bias β stays the system's (an operator setting, not a physical parameter,
    when ``ace_bias = "published"``); ties are unchanged.

    Parameters
    ----------
    system : PowerSystem
    n_plants : int >= 1
    spread : float in (0, 1), default 0.2
        ±20 % by default.
    seed : int
        Seed of the draw (numpy ``default_rng``): the same seed gives the same plants.
    fields : sequence of str
        Area fields to perturb, default 2H, D, Tg, Tt and R.

    Returns
    -------
    list of PowerSystem
        Named ``"<system> perturbed k"``.
    """
    if not isinstance(system, PowerSystem):
        raise TypeError(f"The 'system' parameter of perturbed_systems must be an lfc.PowerSystem. "
                        f"Got {type(system).__name__} instead.")
    v = validate_parameters(_PERTURBED_CONSTRAINTS,
                            {"n_plants": n_plants, "spread": spread, "seed": seed},
                            "perturbed_systems")
    n_plants, spread, seed = v["n_plants"], v["spread"], v["seed"]
    fields = list(fields)
    bad = [f for f in fields if f not in PERTURBED_FIELDS]
    if bad:
        raise ValueError(f"The 'fields' parameter of perturbed_systems must be among "
                         f"{PERTURBED_FIELDS}. Got {bad!r} instead.")
    rng = np.random.default_rng(seed)
    factors = rng.uniform(1 - spread, 1 + spread, size=(n_plants, len(fields), system.n_areas))
    out = []
    for k in range(n_plants):
        changes = {f: list(system.parameter(f) * factors[k, j]) for j, f in enumerate(fields)}
        perturbed = system.with_areas(**changes)
        perturbed.name = f"{system.name} perturbed {k}"
        out.append(perturbed)
    return out
