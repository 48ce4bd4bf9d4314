"""Oracle bounds of the chapter-4 claims: what perfect knowledge of the plant could buy.

An adaptive IMC can at best learn the true plant. Two controllers that are *given* the true
(mismatched) plant therefore bound what any identifier could achieve:

- :func:`oracle_mpc`: the MPC redesigned on the true plant from t = 0 (the best case of
  scenario 2, the redesign, eqs. (4.11)-(4.23) on the true area models (3.14)-(3.17));
- :func:`oracle_imc`: the IMC (4.29)-(4.31) around the nominal MPC with the true plant as its
  internal model (input ΔPc, the whole interconnected system, exact ZOH), over the
  documented range of the filter F = 1/(λ s + 1) (the best case of scenario 1).

With F = 1 the IMC equals its inner MPC whatever the model (Garcia and Morari 1982), and with
no mismatch the oracle MPC is the nominal MPC; both are tested.

:func:`cell_bound` compares, for one cell of Tables 4.1, 4.2, 4.4 or 4.5, the thesis's
published improvement of IMC over MPC with the largest improvement in the claimed direction
that any oracle controller achieves (the optimistic end of its paired 95 % interval, as a
fraction of the MPC value). :func:`claim_bound` decides a claim: "refuted by the oracle
bound" when fewer cells than the claim needs have a published improvement within the bound.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..analysis.stats import Interval, paired_difference
from ..control.imc import IMC, nominal_internal_model
from .cases import case_plant
from .experiments import build_controller

__all__ = ["oracle_mpc", "oracle_imc", "CellBound", "cell_bound", "claim_bound",
           "BOUND_VERDICTS"]

BOUND_VERDICTS = ("within the bound", "refuted by the oracle bound")


def oracle_mpc(study: dict, system, case_name: str, controller_name: str):
    """The MPC ``controller_name`` designed on the true plant of ``case_name`` from t = 0.

    The true plant is :func:`lfc.study.cases.case_plant` (case III: the changed governor
    time constants); the design (area models (3.14)-(3.17), gains (4.11)-(4.23)) is the one
    an adaptive MPC would reach if it identified the plant exactly before the first sample.
    For a case without mismatch it is the nominal MPC.
    """
    case = _case(study, case_name)
    return build_controller(case_plant(system, case), _controller_spec(study, controller_name))


def oracle_imc(study: dict, system, case_name: str, controller_name: str,
               filter_time_constant: float) -> IMC:
    """The IMC (4.29)-(4.31) around the nominal MPC with the true plant as internal model.

    The internal model is the whole interconnected true plant from ΔPc to Δf
    (:func:`lfc.control.imc.nominal_internal_model` of the case plant, ``"control"`` input,
    exact ZOH at the controller's sample time), so that d̂ = y − ŷ is exactly the load's
    effect; the filter F = 1/(λ s + 1) with λ = ``filter_time_constant`` [s] (0: F = 1).
    """
    case = _case(study, case_name)
    inner = build_controller(system, _controller_spec(study, controller_name))
    model = nominal_internal_model(case_plant(system, case), inner.sample_time, "control")
    return IMC(inner, model, system.bias, model_input="control",
               filter_time_constant=filter_time_constant)


def _case(study, case_name):
    if case_name not in study["cases"]:
        raise ValueError(f"The 'case_name' parameter of the oracle must be one of "
                         f"{sorted(study['cases'])}. Got {case_name!r} instead.")
    return study["cases"][case_name]


def _controller_spec(study, controller_name):
    if controller_name not in study["controllers"]:
        raise ValueError(f"The 'controller_name' parameter of the oracle must be one of "
                         f"{sorted(study['controllers'])}. Got {controller_name!r} instead.")
    return study["controllers"][controller_name]


@dataclass(frozen=True)
class CellBound:
    """The oracle bound of one cell (case, metric, area) of a claim.

    Attributes
    ----------
    published_change : float
        Published IMC − MPC (Tables 4.1-4.5, as printed).
    published_improvement : float
        ``sign`` × published change, less the rounding allowance, over |published MPC|
        (a fraction; > 0 means the thesis reports an improvement in the claimed direction).
    oracle : str
        The oracle controller with the largest improvement.
    oracle_change : Interval
        Its paired 95 % interval of oracle − MPC over seeds (our runs).
    oracle_improvement : float
        The optimistic end of that interval in the claimed direction, over |our MPC mean|.
    exceeds : bool
        The published improvement exceeds the bound (no adaptation could achieve it).
    """

    published_change: float
    published_improvement: float
    oracle: str
    oracle_change: Interval
    oracle_improvement: float
    exceeds: bool


def cell_bound(baseline, oracles: dict, published_mpc: float, published_imc: float,
               sign: int, rounding: float = 1e-4) -> CellBound:
    """The oracle bound of one cell.

    Parameters
    ----------
    baseline : array_like (n_seeds,)
        The cell's metric for the nominal MPC, per seed.
    oracles : dict str -> array_like (n_seeds,)
        The same metric for each oracle controller, same seeds (paired).
    published_mpc, published_imc : float
        The thesis's printed values of the cell.
    sign : {-1, +1}
        Claimed sign of IMC − MPC.
    rounding : float
        Allowance for the 4-decimal printing, subtracted from the published improvement.

    Returns
    -------
    CellBound

    Raises
    ------
    ValueError
        A non-finite metric (e.g. an undefined decay ratio), named, before any comparison.
    """
    if sign not in (-1, 1):
        raise ValueError(f"The 'sign' parameter of cell_bound must be -1 or +1. Got {sign!r}.")
    if not oracles:
        raise ValueError("The 'oracles' parameter of cell_bound must name at least one oracle.")
    base = np.asarray(baseline, dtype=float)
    if not np.all(np.isfinite(base)):
        raise ValueError("cell_bound: the baseline metric is not finite for every seed")
    scale = abs(float(np.mean(base)))
    if scale == 0:
        raise ValueError("cell_bound: the baseline metric is zero; no relative bound exists")
    best = None
    for name in sorted(oracles):
        values = np.asarray(oracles[name], dtype=float)
        if not np.all(np.isfinite(values)):
            raise ValueError(f"cell_bound: oracle {name!r} has a non-finite metric")
        diff = paired_difference(values, base)
        optimistic = -diff.low if sign < 0 else diff.high
        improvement = optimistic / scale
        if best is None or improvement > best[2]:
            best = (name, diff, improvement)
    change = float(published_imc) - float(published_mpc)
    pub_mpc = abs(float(published_mpc))
    if pub_mpc == 0:
        raise ValueError("cell_bound: the published MPC value is zero; no relative change")
    published = (sign * change - rounding) / pub_mpc
    name, diff, improvement = best
    return CellBound(change, published, name, diff, improvement,
                     bool(published > max(improvement, 0.0)))


def claim_bound(bounds: list[CellBound], at_least: int | None = None) -> tuple[str, int, int]:
    """Oracle verdict on a claim over its cells.

    The claim needs ``at_least`` cells (default all) to hold. It is "refuted by the oracle
    bound" when fewer cells than that have a published improvement within what perfect
    knowledge achieves; else "within the bound".

    Returns
    -------
    (verdict, n_exceeding, n_cells)
    """
    n = len(bounds)
    if n == 0:
        raise ValueError("claim_bound needs at least one cell")
    need = n if at_least is None else int(at_least)
    exceeding = sum(b.exceeds for b in bounds)
    verdict = BOUND_VERDICTS[1] if n - exceeding < need else BOUND_VERDICTS[0]
    return verdict, exceeding, n
