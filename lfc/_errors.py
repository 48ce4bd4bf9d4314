"""Exceptions shared across layers (a private helper every layer may import).

:class:`PoorExcitation` is raised by the identifiers (:mod:`lfc.ident`) and caught by the
adaptive IMC (:mod:`lfc.control.imc`); it lives here because control and ident are
layers side by side and import neither each other.
"""

from __future__ import annotations

__all__ = ["PoorExcitation"]


class PoorExcitation(ValueError):
    """The data are too poor to identify from (excitation measure above ``max_condition``).

    The only error an online user (the adaptive IMC) may treat as "freeze this update";
    every other ``ValueError`` is a bug or a misconfiguration and must propagate.
    """
