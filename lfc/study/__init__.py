"""The study layer: everything that knows about the thesis, on top of the thesis-agnostic
library (imports point one way: study -> analysis, control, ident -> sim -> model).

``config``
    One declarative (pydantic v2) schema for every study file (``data/experiments/*.toml``)
    and every notebook's parameters; one-line errors naming the file and field or the
    parameter and notebook.
``session``
    ``open_notebook(globals(), stem)``: the one setup call of a notebook.
``build``
    Controllers, identifiers and the IMC-MPC from the validated files.
``runs``
    Cases and seeds: runs, metrics, paired comparisons and the IMC update history, as
    dataclasses.
``published``
    The one reader of ``data/published``.
``claims``
    Claims as data (cells, direction, all/most/some, source) and their verdicts.
``artefacts``
    Output folders, deterministic tables and figures, one atomic writer.
``figures``
    Figures that take more than a few plotting calls.
``ch2``, ``ch3``, ``ch4``
    The chapter definitions and tables.
"""
