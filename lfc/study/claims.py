"""The thesis's claims as data, turned into verdict tables.

A :class:`Claim` names the cells it covers (``(case, metric, area)`` of paired
comparisons), the claimed direction of candidate − baseline, how many cells must hold
(``"all"``, ``"most"`` = more than half, ``"some"`` = at least one, or a number) and its
source in the thesis. :func:`claim_verdict` applies :func:`lfc.analysis.stats.verdict` to
each cell; :func:`published_support` counts the cells where the printed tables agree.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Claim", "claim_verdict", "required_cells", "published_support", "verdict_row"]


def required_cells(quantifier, n_cells: int) -> int:
    """Cells that must be confirmed: ``"all"``, ``"most"`` (more than half), ``"some"`` (one)
    or an int."""
    if quantifier in (None, "all"):
        return n_cells
    if quantifier == "most":
        return n_cells // 2 + 1
    if quantifier == "some":
        return 1
    if isinstance(quantifier, int) and not isinstance(quantifier, bool) and 1 <= quantifier:
        return quantifier
    raise ValueError(f"The 'quantifier' of a claim must be 'all', 'most', 'some' or an int "
                     f">= 1. Got {quantifier!r} instead.")


@dataclass(frozen=True)
class Claim:
    """One claim of the thesis.

    Attributes
    ----------
    text : str
    source : str
        Section and table of the thesis.
    cells : tuple of (case, metric, area)
        The cells of the paired comparisons it covers (area 0-based).
    sign : {-1, +1}
        Claimed sign of candidate − baseline.
    quantifier : "all", "most", "some" or int
        How many cells must be confirmed.
    """

    text: str
    source: str
    cells: tuple
    sign: int
    quantifier: object = "all"


def _key(c):
    return (c.case, c.metric, c.area) if c.case is not None else (c.metric, c.area)


def claim_verdict(comparisons, cells, claimed_sign: int, *, at_least=None) -> tuple:
    """Verdict on a claim over several cells of paired comparisons.

    Parameters
    ----------
    comparisons : list of lfc.study.runs.Comparison
        Looked up as ``(case, metric, area)`` (``(metric, area)`` when ``case`` is None).
    cells : list of tuple
    claimed_sign : {-1, +1}
    at_least : "all", "most", "some", int or None
        Cells that must be confirmed (:func:`required_cells`); None means all.

    Returns
    -------
    (str, int, int)
        "confirmed" or "not confirmed", confirmed count, number of cells.
    """
    lookup = {_key(c): c for c in comparisons}
    missing = [cell for cell in cells if tuple(cell) not in lookup]
    if missing:
        raise ValueError(f"claim_verdict: no comparison for cells {missing}")
    n_ok = sum(lookup[tuple(cell)].verdict(claimed_sign) == "confirmed" for cell in cells)
    need = required_cells(at_least, len(cells))
    return ("confirmed" if n_ok >= need else "not confirmed"), n_ok, len(cells)


def published_support(claim: Claim, published: dict, *, baseline: str = "MPC",
                      candidate: str = "IMC-MPC") -> str:
    """``"k/n"``: cells whose printed candidate − baseline has the claimed sign.

    ``published`` maps a signal (``"df"``, ``"dPm"``) to a lookup
    ``{(metric, area 1-based, controller, case): value}``
    (:meth:`lfc.study.published.PublishedTable.lookup`); a cell's metric is
    ``<signal>_<metric>``.
    """
    ok = 0
    for case, metric, area in claim.cells:
        signal, name = metric.split("_", 1)
        table = published[signal]
        d = table[name, str(area + 1), candidate, case] - table[name, str(area + 1), baseline, case]
        ok += np.sign(d) == claim.sign
    return f"{ok}/{len(claim.cells)}"


def verdict_row(claim: Claim, comparisons) -> list:
    """``[evidence, verdict]`` of a claim: confirmed cells and the range of the mean paired
    differences, then :func:`claim_verdict`."""
    v, k_ok, n_cells = claim_verdict(comparisons, claim.cells, claim.sign,
                                     at_least=claim.quantifier)
    lookup = {_key(c): c for c in comparisons}
    diffs = [lookup[tuple(cell)].difference.mean for cell in claim.cells]
    lo_d, hi_d = (float(np.round(x, 4)) + 0.0 for x in (min(diffs), max(diffs)))
    return [f"{k_ok}/{n_cells} cells confirmed; mean diff {lo_d:+.4f} to {hi_d:+.4f}", v]
