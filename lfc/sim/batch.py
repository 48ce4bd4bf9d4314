"""Many closed-loop scenarios at once: seeds, disturbance amplitudes and perturbed plants.

:func:`simulate_batch` runs ``n_scenarios`` closed loops of the same length and returns a
:class:`BatchTrace` whose signals are ``(n_scenarios, n_steps, n_areas)`` arrays. Each
scenario is the run :func:`~lfc.sim.simulate` makes with the same inputs (tested to the
last bit on the compiled paths, to 1e-12 against the generic loop): one batched compiled
call for all scenarios (:func:`~lfc.sim.compiled.batch_loop`) when their laws are linear
and alike, each scenario on ``simulate``'s own path otherwise. :func:`perturbed_systems`
draws the perturbed plants of a Monte Carlo robustness study from one seed.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from numbers import Integral, Real
from typing import Any, Callable, Sequence

import numba
import numpy as np

from .._validation import Interval, check_positive, validate_parameters
from ..model.system import PowerSystem
from .compiled import CONTROL_ROW, DIVERGED, NONFINITE_CONTROL, LinearLaw, batch_loop
from .plant import LinearPlant, SimulationDiverged
from .signals import SIGNALS
from .simulate import (_simulate, check_loop, check_trace_size, compiled_bounds, compiled_law,
                       divergence, nonfinite_control, one_blas_thread, run_metadata,
                       sample_load)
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
        The recorded signals (a subset of :data:`~lfc.sim.signals.SIGNALS`). Every row of
        a diverged scenario is NaN (see ``diverged``).
    diverged : ndarray of bool (n_scenarios,)
        True where the scenario raised :class:`SimulationDiverged` (only with
        ``on_divergence="record"``).
    messages : list of str
        Per scenario: the divergence message, or "".
    metadata : list of dict
        Per scenario, as ``Trace.metadata`` (``path``, ``controller``, ``seeds``, ...).
        ``path`` is "compiled-batch" when one batched compiled call ran all scenarios
        (:func:`~lfc.sim.compiled.batch_loop`; ``wall_time`` is then the scenario's share
        of it), "compiled" or "generic" when each ran on :func:`~lfc.sim.simulate`'s own
        path, and "diverged" for a diverged scenario.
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
            y_ok = y if ok.all() else y[ok]          # no copy of the batch when none diverged
            cols = np.moveaxis(y_ok, 1, 0).reshape(len(self.t), -1)   # (n_steps, S·N)
            out[ok] = np.asarray(metric(self.t, cols, **kwargs), dtype=float).reshape(-1, n_areas)
        return out


def _items(value):
    """A list for a list or tuple (one item per scenario), else None (one shared item)."""
    return list(value) if isinstance(value, (list, tuple)) else None


def _pick(value, k):
    """Item ``k`` of a per-scenario sequence, or the shared item."""
    return value[k] if isinstance(value, (list, tuple)) else value


#: Scenarios per call of the batched kernel: bounds the stacked plants and the per-scenario
#: loads held at once (128 x 30,001 x 3 x 8 B = 92 MB for the 300 s three-area run).
BATCH_CHUNK = 128

#: Row of each signal in :func:`~lfc.sim.compiled.batch_loop`'s ``rows`` (ΔPL is the input).
_ROWS = {"dPg": 0, "dPm": 1, "df": 2, "dPtie": 3, "ace": 4, "u": CONTROL_ROW}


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

    When every scenario's controller has a :class:`~lfc.sim.compiled.LinearLaw` of one kind
    and sample time (the PI, the unconstrained MPC and Laguerre MPC, or no controller), one
    compiled call runs all scenarios in parallel (:func:`~lfc.sim.compiled.batch_loop`,
    ``metadata[k]["path"] == "compiled-batch"``); scenario k is computed exactly as
    ``simulate`` computes it. Otherwise (constrained MPC, IMC, any other controller) each
    scenario runs through ``simulate``'s own path ("compiled" or "generic").

    Parameters
    ----------
    systems : PowerSystem or sequence of PowerSystem
        The plants (e.g. from :func:`perturbed_systems`).
    controllers : Controller, sequence of Controller, or None
    disturbances : Disturbance, sequence of Disturbance, or None
        E.g. one disturbance per seed or amplitude; a shared one is sampled once.
    t_end, dt, generation_rate_limit, control_limits
        As for :func:`~lfc.sim.simulate`.
    signals : sequence of str, default all of SIGNALS
        Signals to keep; fewer signals fit more scenarios in
        :data:`lfc.sim.MAX_TRACE_BYTES` (the batched path writes only these).
    on_divergence : {"raise", "record"}, default "raise"
        "record" keeps going when a scenario diverges: ``BatchTrace.diverged`` marks it,
        its message is kept and its rows are NaN.
    path : {"auto", "compiled", "generic"}, default "auto"
        As for :func:`~lfc.sim.simulate`; "auto" and "compiled" take the batched path when
        it applies, "generic" runs every scenario in the generic loop.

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
    first = _pick(systems, 0)
    if not isinstance(first, PowerSystem):
        raise TypeError(f"The 'systems' parameter of simulate_batch must hold lfc.PowerSystem "
                        f"objects. Got {type(first).__name__} instead.")
    n_areas = first.n_areas
    for k in range(n_scen):
        system = _pick(systems, k)
        if not isinstance(system, PowerSystem) or system.n_areas != n_areas:
            raise ValueError(f"systems[{k}] of simulate_batch must be an lfc.PowerSystem "
                             f"with {n_areas} areas like systems[0].")
    dt = check_positive(dt, "dt", "simulate_batch")
    t_end = check_positive(t_end, "t_end", "simulate_batch")
    n_steps = check_trace_size(t_end, dt, n_areas, "simulate_batch", n_signals=len(signals),
                               n_scenarios=n_scen)
    t = np.arange(n_steps) * dt
    # Thousands of 12x12 products and 18x18 exponentials: BLAS threads only cost here.
    with one_blas_thread():
        def plant_of(system):
            return LinearPlant(system, dt, generation_rate_limit=generation_rate_limit,
                               control_limits=control_limits)

        plant0 = plant_of(first)
        runs = _Scenarios(systems, controllers, disturbances, n_scen, plant0, path)
        if runs.batched:
            kept = [s for s in signals if s in _ROWS]
            rows = np.array([_ROWS[s] for s in kept], dtype=np.int64)
            traces = np.empty((len(rows), n_scen, n_steps, n_areas))
            out = {s: np.empty((n_scen, n_steps, n_areas)) for s in signals if s not in _ROWS}
            outcome = _run_batched(runs, plant0, plant_of, t, rows, traces, out, on_divergence)
            out.update(zip(kept, traces))
        else:
            out = {s: np.empty((n_scen, n_steps, n_areas)) for s in signals}
            outcome = _run_each(runs, plant0, plant_of, t_end, out, on_divergence)
    return BatchTrace(t, {s: out[s] for s in signals}, *outcome)


class _Scenarios:
    """The checked scenarios: (system, controller, disturbance, ratio) of each, their laws
    (one per distinct controller) and whether one batched kernel call can run them all."""

    def __init__(self, systems, controllers, disturbances, n_scen, plant0, path):
        self.n, self.path = n_scen, path
        self.systems, self.controllers, self.disturbances = systems, controllers, disturbances
        self.shared_system = _items(systems) is None
        self.shared_load = _items(disturbances) is None
        self.checked, laws = [], {}
        for k in range(n_scen):
            ctrl = _pick(controllers, k)
            dist, ratio = check_loop(plant0, ctrl, _pick(disturbances, k), "simulate_batch",
                                     names=("controllers", "disturbances"))
            if id(ctrl) not in laws:
                laws[id(ctrl)] = compiled_law(plant0, ctrl, path, "simulate_batch")
            self.checked.append((ctrl, dist, ratio, laws[id(ctrl)]))
        self.distinct_controllers = {id(c): c for c, *_ in self.checked if c is not None}
        signature = {(type(law), law.kind if type(law) is LinearLaw else None,
                      law.velocity if type(law) is LinearLaw else None, ratio, ctrl is None)
                     for ctrl, _, ratio, law in self.checked}
        only = next(iter(signature))
        # One kind, one sample time, all with or all without a controller: one kernel.
        self.batched = len(signature) == 1 and only[0] is LinearLaw

    def system(self, k):
        return _pick(self.systems, k)


def _run_each(runs, plant0, plant_of, t_end, out, on_divergence):
    """Every scenario through :func:`~lfc.sim.simulate`'s own path, into ``out``; returns
    (diverged, messages, metadata)."""
    diverged = np.zeros(runs.n, dtype=bool)
    messages, metadata = [""] * runs.n, [{} for _ in range(runs.n)]
    for k in range(runs.n):
        ctrl, dist, _, _ = runs.checked[k]
        plant = plant0 if runs.shared_system or k == 0 else plant_of(runs.system(k))
        try:
            trace = _simulate(runs.system(k), ctrl, dist, t_end, None, plant, None, None, None,
                              runs.path, owner="simulate_batch",
                              names=("controllers", "disturbances"))
        except SimulationDiverged as exc:
            if on_divergence == "raise":
                raise SimulationDiverged(f"scenario {k}: {exc}") from None
            diverged[k], messages[k] = True, str(exc)
            for s in out:
                out[s][k] = np.nan
            metadata[k] = _diverged_metadata(ctrl, dist)
            continue
        metadata[k] = trace.metadata
        for s in out:
            out[s][k] = trace.signal(s)
    return diverged, messages, metadata


def _diverged_metadata(controller, disturbance) -> dict:
    return {"path": "diverged",
            "controller": controller.describe() if controller is not None else "none",
            "seeds": list(disturbance.seeds)}


def _run_batched(runs, plant0, plant_of, t, rows, traces, out, on_divergence):
    """All scenarios through :func:`~lfc.sim.compiled.batch_loop`, :data:`BATCH_CHUNK` at a
    time; ``traces`` receives the signals of ``rows``, ``out`` the load ΔPL if requested.
    Returns (diverged, messages, metadata)."""
    n_scen, n_steps, n_areas = runs.n, len(t), plant0.n_areas
    ctrl0, dist0, ratio, law0 = runs.checked[0]
    has_controller = ctrl0 is not None
    for ctrl in runs.distinct_controllers.values():
        ctrl.reset()                    # the compiled path does not call it: reset once
    shared_load = sample_load(dist0, t, n_areas)[None] if runs.shared_load else None
    low, high, grc_step, bound = compiled_bounds(plant0, has_controller)   # shared by all
    status = np.empty(n_scen, dtype=np.int64)
    step = np.empty(n_scen, dtype=np.int64)
    last = np.empty((n_scen, 4, n_areas))
    names = {i: c.describe() for i, c in runs.distinct_controllers.items()}
    diverged = np.zeros(n_scen, dtype=bool)
    messages, metadata = [""] * n_scen, [{} for _ in range(n_scen)]
    for c0 in range(0, n_scen, BATCH_CHUNK):
        chunk = range(c0, min(c0 + BATCH_CHUNK, n_scen))
        plants = [plant0 if runs.shared_system or k == 0 else plant_of(runs.system(k))
                  for k in chunk]
        Ad, Bc, Bl = (np.stack(m) for m in zip(*(p.discrete_matrices() for p in plants)))
        laws = [runs.checked[k][3] for k in chunk]
        load = shared_load if shared_load is not None else \
            np.stack([sample_load(runs.checked[k][1], t, n_areas) for k in chunk])
        start = time.perf_counter()
        batch_loop(Ad, Bc, Bl, np.stack([p.system.bias for p in plants]), load,
                   ratio if has_controller else n_steps, law0.kind == "pi",
                   np.stack([w.proportional_gain for w in laws]),
                   np.stack([w.integral_gain for w in laws]),
                   np.array([w.sample_time for w in laws]),
                   np.stack([w.state_gain for w in laws]),
                   np.stack([w.output_gain for w in laws]), law0.velocity,
                   np.tile(low, (len(chunk), 1)), np.tile(high, (len(chunk), 1)), grc_step,
                   bound, rows, numba.get_num_threads(),
                   traces[:, c0:chunk.stop],
                   status[c0:chunk.stop], step[c0:chunk.stop], last[c0:chunk.stop])
        share = (time.perf_counter() - start) / len(chunk)
        if "dPL" in out:
            out["dPL"][c0:chunk.stop] = load
        for j, k in enumerate(chunk):
            ctrl, dist, _, _ = runs.checked[k]
            name = names[id(ctrl)] if ctrl is not None else "none"
            if status[k] == NONFINITE_CONTROL:
                raise nonfinite_control(f"scenario {k}: {name}", t[step[k]])
            if status[k] == DIVERGED:
                exc = divergence(plants[j], last[k][None], t[step[k]:step[k] + 1])
                if on_divergence == "raise":
                    raise SimulationDiverged(f"scenario {k}: {exc}") from None
                diverged[k], messages[k] = True, str(exc)
                if "dPL" in out:
                    out["dPL"][k] = np.nan
                metadata[k] = _diverged_metadata(ctrl, dist)
                continue
            metadata[k] = run_metadata(runs.system(k).name, plants[j], dist, ctrl, name, t,
                                       share, "compiled-batch")
    return diverged, messages, metadata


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
