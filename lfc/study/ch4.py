"""Chapter-4 tables (Sec. 4.5): our seed intervals beside the published numbers, the
adaptation history of the IMC runs, and the internal model it ends with."""

from __future__ import annotations

import numpy as np

from ..analysis.stats import claimed_direction
from .artefacts import format_interval as fmt_iv
from .runs import accepted_fraction, model_updates

__all__ = ["imc_table", "IMC_TABLE_HEADER", "paper_rows", "PAPER_HEADER", "adaptation_row",
           "model_parameter_rows", "comparison_lookup"]

IMC_TABLE_HEADER = ["metric", "area", "case", "MPC published", "MPC ours", "IMC-MPC published",
                    "IMC static ours", "IMC adaptive ours", "claimed", "diff static",
                    "verdict static", "diff adaptive", "verdict adaptive"]
PAPER_HEADER = ["metric", "area", "case", "MPC pub.", "MPC", "IMC pub.", "IMC st.", "IMC ad.",
                "claimed", "IMC ad. − MPC [95% CI]", "verdict"]


def comparison_lookup(comparisons: dict) -> dict:
    """``{(case, metric, area, controller): Comparison}`` from
    ``{(case, controller): [Comparison, ...]}``."""
    return {(c.case, c.metric, c.area, kind): c for (_, kind), comps in comparisons.items()
            for c in comps}


def imc_table(published: dict, lookup: dict, signal: str, cases, n_areas: int,
              erratum=lambda metric, case: False) -> list:
    """Rows of Table 4.1 (``signal="df"``) or 4.2 (``"dPm"``): published MPC and IMC-MPC,
    our static and adaptive IMC-MPC, the claimed direction, the paired differences and
    their verdicts (:data:`IMC_TABLE_HEADER`).

    ``published`` is :meth:`~lfc.study.published.PublishedTable.lookup` of the table;
    ``erratum(metric, case)`` marks printed cells that cannot be a claim.
    """
    rows = []
    for metric in ("overshoot", "decay_ratio", "std"):
        for area in range(1, n_areas + 1):
            for label in cases:
                p_mpc = published[metric, str(area), "MPC", label]
                p_imc = published[metric, str(area), "IMC-MPC", label]
                claim, sign = claimed_direction(p_mpc, p_imc, erratum(metric, label))
                key = f"{signal}_{metric}"
                cs = lookup[label, key, area - 1, "IMC static"]
                ca = lookup[label, key, area - 1, "IMC adaptive"]
                vs = cs.verdict(sign) if sign else claim
                va = ca.verdict(sign) if sign else claim
                rows.append([metric, area, label, p_mpc, fmt_iv(cs.baseline), p_imc,
                             fmt_iv(cs.candidate), fmt_iv(ca.candidate), claim,
                             fmt_iv(cs.difference, ".5f"), vs, fmt_iv(ca.difference, ".5f"), va])
    return rows


def paper_rows(rows: list) -> list:
    """The compact version of :func:`imc_table` for the paper: our means only, and the
    adaptive difference with its interval (:data:`PAPER_HEADER`)."""
    return [[r[0], r[1], r[2], r[3], r[4].split(" [")[0], r[5], r[6].split(" [")[0],
             r[7].split(" [")[0], r[8], r[11], r[12]] for r in rows]


def adaptation_row(runs) -> list:
    """[runs, updates per run, accepted fraction, redesigns per run, redesigns per update]
    of the IMC controllers of a :class:`~lfc.study.runs.SeedRuns`."""
    ctrls = runs.controllers
    n_upd = np.array([len(model_updates(c)) for c in ctrls])
    accepted = np.array([accepted_fraction(c) for c in ctrls])
    red = np.array([c.n_redesigns_ for c in ctrls])
    return [len(ctrls), float(n_upd.mean()), float(accepted.mean()), float(red.mean()),
            float((red / n_upd).mean())]


def model_parameter_rows(nominal, final: np.ndarray) -> list:
    """[parameter, nominal, identified] of every entry of A and B (final: the flat
    ``model/parameters`` vector, A then B row by row)."""
    n = nominal.A.shape[0]
    return [[f"{name}[{i + 1},{j + 1}]", float(M[i, j]), float(final[o + n * i + j])]
            for name, M, o in (("A", nominal.A, 0), ("B", nominal.B, n * n))
            for i in range(n) for j in range(n)]
