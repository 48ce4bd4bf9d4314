"""Monte Carlo robustness of a controller over perturbed plants.

A controller designed on the nominal system runs unchanged against many perturbed plants
(:func:`lfc.sim.perturbed_systems`); for each plant we record the frequency nadir, the ACE
settling time and whether the closed loop is unstable. Linear controllers run batched on
the compiled path (:func:`lfc.sim.simulate_batch`); any other controller (the adaptive IMC)
runs plant by plant in the generic loop.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..sim import simulate_batch
from ..sim.compiled import LinearController, LinearLaw
from ..sim.simulate import one_blas_thread
from . import metrics
from .closed_loop import closed_loop_radius

__all__ = ["RobustnessResult", "monte_carlo", "summary_table", "ecdf"]


@dataclass(frozen=True)
class RobustnessResult:
    """Per-plant outcome of :func:`monte_carlo` for one controller.

    Attributes
    ----------
    controller : str
        ``describe()`` of the controller.
    nadir : ndarray (n_plants,)
        Frequency nadir: the largest |Δf_i(t)| over areas and time [Hz] (the deepest
        excursion, :func:`lfc.analysis.metrics.peak_deviation`); NaN for unstable plants.
    settling_time : ndarray (n_plants,)
        Largest ACE settling time over the areas [s]
        (:func:`lfc.analysis.metrics.settling_time` with final value 0, band relative to the
        largest deviation); inf when still outside at ``t_end``, NaN for unstable plants.
    unstable : ndarray of bool (n_plants,)
        Spectral radius of the closed loop (4.21) above 1 (linear controllers), or a
        simulation that diverged (any controller).
    radius : ndarray (n_plants,)
        Closed-loop spectral radius without the tie-line invariant (NaN when the controller
        is not linear).
    path : str
        "compiled" or "generic" (how the runs were simulated).
    """

    controller: str
    nadir: np.ndarray
    settling_time: np.ndarray
    unstable: np.ndarray
    radius: np.ndarray
    path: str

    @property
    def n_plants(self) -> int:
        return len(self.nadir)

    def take(self, n: int) -> "RobustnessResult":
        """The result on the first ``n`` plants (e.g. the subset another controller ran on)."""
        if not 1 <= n <= self.n_plants:
            raise ValueError(f"The 'n' parameter of RobustnessResult.take must be in "
                             f"[1, {self.n_plants}]. Got {n!r} instead.")
        return RobustnessResult(self.controller, self.nadir[:n], self.settling_time[:n],
                                self.unstable[:n], self.radius[:n], self.path)


def monte_carlo(plants, controller, disturbance, t_end: float, dt: float = 0.01, *,
                settling_band: float = 0.02) -> RobustnessResult:
    """Run ``controller`` (designed on the nominal system) against every plant.

    Parameters
    ----------
    plants : sequence of PowerSystem
        Perturbed plants, e.g. :func:`lfc.sim.perturbed_systems`.
    controller : Controller
        Reset before each plant. Controllers with a compiled law (PI, MPC) run compiled;
        others (the adaptive IMC) in the generic loop. The spectral radius is computed for
        LTI laws only (not for a constrained MPC).
    disturbance : Disturbance
        The same load for every plant.
    t_end, dt : float
        Simulation length and plant step [s].
    settling_band : float in (0, 1), default 0.02
        Band of the ACE settling time, relative to the largest deviation.

    Returns
    -------
    RobustnessResult
    """
    plants = list(plants)
    batch = simulate_batch(plants, controller, disturbance, t_end, dt, signals=("df", "ace"),
                           on_divergence="record")
    nadir = np.max(batch.apply(metrics.peak_deviation, "df"), axis=1)
    settle = np.max(batch.apply(metrics.settling_time, "ace", final=0.0, band=settling_band),
                    axis=1)
    radius = np.full(len(plants), np.nan)
    linear = isinstance(controller, LinearController) and \
        isinstance(controller.linear_law(), LinearLaw)          # an LTI law: (4.21) applies
    if linear:
        with one_blas_thread():
            radius = np.array([closed_loop_radius(p, controller) for p in plants])
    unstable = batch.diverged | (radius > 1.0 + 1e-9)
    nadir[unstable], settle[unstable] = np.nan, np.nan
    paths = {m.get("path") for m in batch.metadata} - {"diverged"}
    return RobustnessResult(controller.describe(), nadir, settle, unstable, radius,
                            "compiled" if paths and paths <= {"compiled", "compiled-batch"}
                            else "generic")


def ecdf(values: np.ndarray):
    """Empirical CDF of the finite entries of ``values``: sorted values and F in (0, 1]."""
    v = np.sort(np.asarray(values, dtype=float)[np.isfinite(values)])
    return v, np.arange(1, len(v) + 1) / max(len(v), 1)


def summary_table(results: dict) -> tuple[list[str], list[list]]:
    """One row per controller: plants, unstable fraction, nadir and settling quantiles.

    Parameters
    ----------
    results : dict of str to RobustnessResult
        Keyed by the label shown in the table.

    Returns
    -------
    (header, rows)
        Quantiles (5 %, 50 %, 95 %) over the stable plants; ``not_settled`` is the fraction
        of stable plants whose ACE is still outside the band at ``t_end``. A quantile over
        no plant (all unstable, or none settled) is the string "none", never NaN.
    """
    header = ["controller", "plants", "unstable_fraction", "nadir_p5_Hz", "nadir_median_Hz",
              "nadir_p95_Hz", "settling_p5_s", "settling_median_s", "settling_p95_s",
              "not_settled_fraction"]
    rows = []
    for label, r in results.items():
        stable = ~r.unstable
        nad = r.nadir[stable]
        settle = r.settling_time[stable]
        finite = settle[np.isfinite(settle)]
        q = (lambda v, p: float(np.percentile(v, p)) if len(v) else "none")
        rows.append([label, r.n_plants, float(np.mean(r.unstable)),
                     q(nad, 5), q(nad, 50), q(nad, 95), q(finite, 5), q(finite, 50),
                     q(finite, 95), float(np.mean(~np.isfinite(settle))) if len(settle) else
                     "none"])
    return header, rows
