"""Equivalent LFC-model parameters of a grouped network, by the usual aggregation.

The N-area model (3.10)-(3.17) (:class:`lfc.model.PowerSystem`) has per area 2H, D, R, Tg, Tt
and β, and tie synchronising coefficients T_ij. For a network they follow from the machine,
governor and line data on one common base (the system base S_b, frequency f0), with Δf in Hz
and powers in pu of S_b, the units of Table 3.1:

- inertia: 2H_i = Σ_k M_k / f0 [pu s/Hz], M_k = 2 H_k S_k / S_b the machine's starting time
  on the system base; the area's machines swing together (centre of inertia);
- damping: D_i = Σ_k D_k / f0 [pu/Hz] (machine damping on the system base; constant-power
  loads add none);
- droop: 1/R_i = Σ_k 1/(R_k f0) [pu/Hz], R_k on the system base [pu/pu]; the governors act
  in parallel, so their gains add;
- governor and turbine: Tg_i = Σ_k w_k T1_k and Tt_i = Σ_k w_k τ_k, weighted by the droop
  shares w_k = (1/R_k) / Σ_l (1/R_l), the share of the area's primary response each unit
  carries; τ_k = T3_k − T2_k (``"mean_delay"``: the lag with the mean delay of the lead-lag
  (1 + s T2)/(1 + s T3)) or τ_k = T3_k (``"lag"``);
- bias: β_i = D_i + 1/R_i, eq. (3.22);
- ties: T_ij = Σ_{lines l between i and j} V_a V_b cos(θ_a − θ_b) / x_l [pu/rad], the
  linearised flow ∂P_l/∂(θ_a − θ_b) at the operating point; with Δθ = 2π ∫Δf dt this is
  (3.10) with the factor 2π in front of T_ij.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..model.system import Area, PowerSystem

__all__ = ["NetworkData", "equivalent_system"]


@dataclass(frozen=True)
class NetworkData:
    """Machine, governor and tie-line data of a grouped network, on the system base.

    Attributes
    ----------
    machine_area : ndarray (n_machines,) of int
        Area index of every machine.
    starting_time : ndarray (n_machines,)
        M_k = 2 H_k S_k / S_b [pu s].
    damping : ndarray (n_machines,)
        Machine damping D_k [pu power / pu speed], system base.
    droop : ndarray (n_machines,)
        Governor droop R_k [pu speed / pu power], system base.
    governor_time_constant : ndarray (n_machines,)
        T1_k [s].
    turbine_lead, turbine_lag : ndarray (n_machines,)
        T2_k, T3_k of the turbine lead-lag [s].
    tie_areas : ndarray (n_ties, 2) of int
        Areas at the two ends of every tie line.
    tie_stiffness : ndarray (n_ties,)
        V_a V_b cos(θ_a − θ_b) / x_l at the operating point [pu/rad].
    nominal_frequency : float
        f0 [Hz].
    area_names : tuple of str
    """

    machine_area: np.ndarray
    starting_time: np.ndarray
    damping: np.ndarray
    droop: np.ndarray
    governor_time_constant: np.ndarray
    turbine_lead: np.ndarray
    turbine_lag: np.ndarray
    tie_areas: np.ndarray
    tie_stiffness: np.ndarray
    nominal_frequency: float
    area_names: tuple


def tie_stiffness(v_from, v_to, angle_from, angle_to, reactance) -> np.ndarray:
    """Synchronising power coefficient of a line, V_a V_b cos(θ_a − θ_b) / x [pu/rad].

    The derivative of the lossless flow P = V_a V_b sin(θ_a − θ_b) / x with respect to the
    angle difference at the operating point; the T_ij of (3.10) is the sum over the lines
    between two areas.
    """
    reactance = np.asarray(reactance, dtype=float)
    if np.any(reactance <= 0):
        raise ValueError("The 'reactance' parameter of tie_stiffness must be > 0 for every "
                         f"line. Got {reactance} instead.")
    return (np.asarray(v_from) * np.asarray(v_to)
            * np.cos(np.asarray(angle_from) - np.asarray(angle_to)) / reactance)


def equivalent_system(data: NetworkData, turbine_rule: str = "mean_delay",
                      name: str = "network equivalent") -> PowerSystem:
    """The N-area LFC model (3.10)-(3.17) equivalent to a grouped network.

    Formulas in the module docstring. The ACE bias is the natural one, β_i = D_i + 1/R_i.

    Parameters
    ----------
    data : NetworkData
    turbine_rule : {"mean_delay", "lag"}
        τ_k = T3_k − T2_k or T3_k.
    name : str

    Returns
    -------
    PowerSystem
        With ``tie_line_scale = 2π`` and ``ace_bias = "natural"``.
    """
    if turbine_rule not in ("mean_delay", "lag"):
        raise ValueError("The 'turbine_rule' parameter of equivalent_system must be "
                         f"'mean_delay' or 'lag'. Got {turbine_rule!r} instead.")
    f0 = float(data.nominal_frequency)
    n = len(data.area_names)
    for field in ("starting_time", "droop", "governor_time_constant", "turbine_lag"):
        values = getattr(data, field)
        if not np.all(np.isfinite(values)) or np.any(values <= 0):
            k = int(np.flatnonzero(~(values > 0))[0])
            raise ValueError(f"The '{field}' of machine {k} in the NetworkData of "
                             f"equivalent_system must be > 0. Got {values[k]!r} instead.")
    tau = data.turbine_lag - data.turbine_lead if turbine_rule == "mean_delay" else data.turbine_lag
    if np.any(tau <= 0):
        k = int(np.flatnonzero(tau <= 0)[0])
        raise ValueError(f"machine {k}: turbine lag T3 = {data.turbine_lag[k]:g} s does not "
                         f"exceed the lead T2 = {data.turbine_lead[k]:g} s; the mean-delay "
                         f"rule needs T3 > T2")
    areas = []
    for i in range(n):
        k = data.machine_area == i
        if not np.any(k):
            raise ValueError(f"area {data.area_names[i]!r} has no machine")
        gain = 1.0 / data.droop[k]                   # governors in parallel
        share = gain / gain.sum()
        areas.append(Area(
            damping=float(data.damping[k].sum() / f0),
            inertia_2h=float(data.starting_time[k].sum() / f0),
            droop=float(f0 / gain.sum()),
            governor_time_constant=float(share @ data.governor_time_constant[k]),
            turbine_time_constant=float(share @ tau[k]),
            name=data.area_names[i],
        ))
    ties = np.zeros((n, n))
    for (a, b), stiffness in zip(data.tie_areas, data.tie_stiffness):
        ties[a, b] += stiffness
        ties[b, a] += stiffness
    return PowerSystem(areas, ties, tie_line_scale=2 * np.pi, ace_bias="natural",
                       nominal_frequency=f0, name=name, source=name)
