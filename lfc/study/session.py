"""One call that sets up a notebook: its parameters validated, its output folders created,
and the system and study files it names read and checked.

``nb = open_notebook(globals(), "ch4_imc_pem")`` replaces the setup block the chapter
notebooks used to repeat: every bad parameter, unknown name or misnamed table fails here,
with one line, before any computation.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..model import load_system
from .artefacts import Outputs, setup_outputs
from .config import (Ch3Parameters, Ch4Parameters, ExperimentFileError, NotebookParameterError,
                     load_experiment, load_study, notebook_parameters)

__all__ = ["Session", "open_notebook", "FAST_SEEDS", "FAST_T_END"]

#: Seeds and run length [s] of the chapter-4 notebooks in fast mode (the test suite).
FAST_SEEDS = 2
FAST_T_END = 8.0


@dataclass
class Session:
    """What a notebook works with after :func:`open_notebook`.

    Attributes
    ----------
    params : pydantic model
        The validated parameters (:data:`lfc.study.config.NOTEBOOK_PARAMETERS`).
    out : Outputs
        Output folders and the table/figure writers.
    system : PowerSystem or None
    experiment : ExperimentFile or None
        Chapter 3.
    study : StudyFile or None
        Chapter 4.
    seeds : list of int or None
        Chapter 4: ``n_seeds`` seeds from the study's ``first_seed`` (2 in fast mode).
    t_end : float or None
        Chapter 4 run length [s]: None (the study's) or 8 s in fast mode.
    """

    params: object
    out: Outputs
    system: object = None
    experiment: object = None
    study: object = None
    seeds: list | None = None
    t_end: float | None = None


def _named(notebook: str, parameter: str, check, name: str) -> None:
    try:
        check(name)
    except ExperimentFileError as exc:
        raise NotebookParameterError(f"{notebook} parameter '{parameter}' = {name!r}: "
                                     f"{exc}") from None


def open_notebook(namespace: dict, notebook: str) -> Session:
    """Validate the parameters of ``notebook`` (its ``globals()``), create its outputs and
    read the files it names.

    Raises
    ------
    NotebookParameterError
        An unknown, misspelt or out-of-range parameter, or a ``controller_name`` /
        ``identifier_name`` that the study file does not define.
    ExperimentFileError, lfc.model.SystemFileError
        A named file that is malformed (one line naming the file and the field).
    """
    params = notebook_parameters(namespace, notebook)
    session = Session(params, setup_outputs(params.output_dir))
    if isinstance(params, Ch3Parameters):
        session.system = load_system(params.system_file)
        session.experiment = load_experiment(params.experiment_file)
    elif isinstance(params, Ch4Parameters):
        session.system = load_system(params.system_file)
        study = load_study(params.study_file, n_areas=session.system.n_areas)
        session.study = study
        _named(notebook, "controller_name", study.controller, params.controller_name)
        for parameter, name in params.identifiers_used():
            _named(notebook, parameter, study.identifier, name)
        n = FAST_SEEDS if params.fast else params.n_seeds
        first = study.simulation.first_seed
        session.seeds = list(range(first, first + n))
        session.t_end = FAST_T_END if params.fast else None
    return session
