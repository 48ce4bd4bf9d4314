"""Controllers, identifiers and the IMC-MPC of the thesis, built from validated study files.

Every builder takes a table of :mod:`lfc.study.config` (already checked field by field), so
a misconfiguration fails when the file is read, never later as a frozen model update. A
value the library refuses in combination with the system (e.g. three integral gains for a
two-area system) raises :class:`~lfc.study.config.ExperimentFileError` naming the file and
the table.
"""

from __future__ import annotations

from ..analysis.closed_loop import closed_loop_radius
from ..analysis.imc_loop import imc_loop_radius
from ..control import MPC, PI, Constraints, LaguerreMPC
from ..control.imc import IMC, filter_gain, nominal_internal_model, swing_parameters
from ..control.mpc import discretise_area_models
from ..ident import (ExtremeLearningMachine, GreyBoxAreaModel, KalmanIdentifier, LeastSquares,
                     PredictionErrorSS, RecursiveLeastSquares)
from .._validation import validate_file
from .config import ExperimentFileError

__all__ = ["IDENTIFIERS", "CONTROLLERS", "build_controller", "build_identifier", "build_imc",
           "swing_redesign", "area_redesign", "controller_factory", "SCENARIOS"]

#: Identifier class of each ``kind`` of an ``[identifiers.NAME]`` table.
IDENTIFIERS = {
    "least_squares": LeastSquares,
    "recursive_least_squares": RecursiveLeastSquares,
    "pem": PredictionErrorSS,
    "elm": ExtremeLearningMachine,
    "kalman": KalmanIdentifier,
    "grey_box": GreyBoxAreaModel,
}
#: Controller class of each ``kind`` of a ``[controllers.NAME]`` table.
CONTROLLERS = {"pi": PI, "mpc": MPC, "laguerre": LaguerreMPC}
#: IMC scenarios of Sec. 4.5: fixed inner MPC, or an MPC redesigned from every new model.
SCENARIOS = ("static", "adaptive")


def build_controller(system, file, name: str, **overrides):
    """The controller of table ``[controllers.NAME]`` of a study file, for ``system``.

    Parameters
    ----------
    system : PowerSystem
        The system the controller serves (predictive controllers use its area models).
    file : ExperimentFile or StudyFile
    name : str
        A table of ``[controllers]``; an unknown name raises one line naming it.
    **overrides
        Fields replaced before building, validated like the file's (e.g. ``sample_time``).

    Returns
    -------
    PI, MPC or LaguerreMPC
    """
    spec = _with_overrides(file, "controllers", name, file.controller(name), overrides)
    params = spec.options()
    if spec.kind != "pi" and spec.constraints is not None:
        params["constraints"] = Constraints(**spec.constraints.options())
    try:
        return CONTROLLERS[spec.kind](system, **params)
    except (TypeError, ValueError) as exc:
        raise ExperimentFileError(f"{file.path}: controllers.{name}: {exc}") from None


def build_identifier(study, name: str, *, seed_offset: int = 0, system=None,
                     sample_time: float | None = None, **overrides):
    """An unfitted identifier from table ``[identifiers.NAME]`` of a study file.

    ``seed_offset`` shifts an ELM's seed so that each simulation seed draws its own network;
    the grey-box model (``kind = "grey_box"``) also needs the nominal ``system`` and the
    ``sample_time`` of its data;
    ``overrides`` replace fields (e.g. ``n_hidden`` for the model-size table) and are
    validated by the same schema as the file, so a misconfigured identifier raises here and
    never reaches the IMC (which would record every update as frozen).
    """
    spec = _with_overrides(study, "identifiers", name, study.identifier(name), overrides)
    params = spec.options()
    if spec.kind == "elm":
        params["seed"] = params.get("seed", 0) + seed_offset
    if spec.kind == "grey_box":
        if system is None or sample_time is None:
            raise ValueError(f"{study.path}: identifiers.{name}: a grey-box identifier needs "
                             f"the 'system' and 'sample_time' parameters of build_identifier")
        params.update(system=system, sample_time=sample_time)
    try:
        return IDENTIFIERS[spec.kind](**params)
    except (TypeError, ValueError) as exc:
        raise ExperimentFileError(f"{study.path}: identifiers.{name}: {exc}") from None


def _with_overrides(file, table: str, name: str | None, spec, overrides: dict):
    """``spec`` with ``overrides`` applied and validated by the same schema as the file."""
    if not overrides:
        return spec
    where = f"{file.path}: {table}" + (f".{name}" if name else "") + " (override)"
    return validate_file(type(spec), {**spec.model_dump(exclude_unset=True), **overrides},
                         where, ExperimentFileError)


def swing_redesign(system):
    """Scenario 2: rebuild the inner MPC from each identified first-order model.

    The identified diagonal (4.32) gives each area's inertia 2H and damping D
    (:func:`lfc.control.imc.swing_parameters`); the area models (3.14)-(3.17) are rebuilt with
    them (governor, turbine and ties nominal) and the MPC gains recomputed by ``set_models``.
    A non-physical identification, or a design that does not stabilise the nominal plant,
    keeps the current design; the redesign then returns the reason.
    """
    def redesign(controller, model):
        params = swing_parameters(model)
        if params is None:
            return "non-physical: a diagonal of A outside (0, 1) or of B <= 0"
        inertia_2h, damping = params
        updated = system.with_areas(inertia_2h=list(inertia_2h), damping=list(damping))
        # Safety: never deploy a design that does not stabilise the nominal plant.
        return _deploy_if_stabilising(controller, updated, system, "nominal")
    return redesign


def _deploy_if_stabilising(controller, design_system, check_system, label):
    """Rebuild the MPC's area models from ``design_system``; keep the previous design (and
    return why) unless the new one stabilises ``check_system``."""
    previous = controller.models_
    controller.set_models(discretise_area_models(design_system, controller.sample_time))
    radius = closed_loop_radius(check_system, controller)
    if radius >= 1.0 - 1e-9:
        controller.set_models(previous)
        return f"unsafe: closed-loop radius {radius:.4g} on the {label} plant"
    return True


def area_redesign(system, identifier):
    """Scenario 2 for the grey-box model: rebuild the inner MPC from every area parameter
    the identifier estimated (2H, D, R, Tg, Tt, :class:`lfc.ident.GreyBoxAreaModel`).

    The design is deployed only when it stabilises the identified plant (the best knowledge
    of the plant at that time); otherwise the current design is kept.
    """
    def redesign(controller, model):
        values = identifier.parameters_
        updated = system.with_areas(**{k: list(v) for k, v in values.items()})
        return _deploy_if_stabilising(controller, updated, updated, "identified")
    return redesign


def build_imc(study, system, controller_name: str, identifier_name: str | None, *,
              scenario: str = "static", seed: int = 0, **overrides) -> IMC:
    """The IMC-MPC (4.29)-(4.31) of the study around a fresh controller ``controller_name``.

    Parameters
    ----------
    study : StudyFile
    system : PowerSystem
    controller_name, identifier_name : str
        Tables of the study; ``identifier_name=None`` keeps the nominal internal model.
    scenario : {"static", "adaptive"}
        Fixed inner MPC, or the MPC redesigned from every accepted model
        (:func:`swing_redesign`).
    seed : int
        Simulation seed (shifts the ELM's network seed).
    **overrides
        Fields of ``[imc]`` replaced, validated like the file's (e.g.
        ``filter_time_constant``).
    """
    if scenario not in SCENARIOS:
        raise ValueError(f"The 'scenario' parameter of build_imc must be one of {SCENARIOS}. "
                         f"Got {scenario!r} instead.")
    options = _with_overrides(study, "imc", None, study.imc, overrides)
    inner = build_controller(system, study, controller_name)
    model = nominal_internal_model(system, inner.sample_time, options.model_input)
    identifier, intercept = None, options.intercept
    if identifier_name is not None:
        if study.identifier(identifier_name).kind == "grey_box" and options.model_input != "control":
            raise ExperimentFileError(
                f"{study.path}: imc.model_input: the grey-box identifier "
                f"'{identifier_name}' models ΔPc -> Δf and needs model_input = \"control\", "
                f"got {options.model_input!r}")
        identifier = build_identifier(study, identifier_name, seed_offset=seed, system=system,
                                      sample_time=inner.sample_time)
        intercept = intercept and study.uses_intercept(identifier_name)
    check = None
    if options.loop_check and options.filter_time_constant > 0:
        check = imc_loop_check(system, filter_gain(options.filter_time_constant,
                                                   inner.sample_time),
                               "control" if options.model_input == "control"
                               else options.measurement, study.simulation.dt)
    redesign = None
    if scenario == "adaptive":
        redesign = (area_redesign(system, identifier) if isinstance(identifier, GreyBoxAreaModel)
                    else swing_redesign(system))
        if check is not None:
            redesign = _checked_redesign(redesign, check)
    return IMC(inner, model, system.bias, model_input=options.model_input,
               identifier=identifier, intercept=intercept,
               update_period=options.update_period, warmup=options.warmup,
               filter_time_constant=options.filter_time_constant,
               redesign=redesign, measurement=options.measurement,
               switching=options.switching, loop_check=check)


def imc_loop_check(system, gain: float, loop_input: str, dt: float):
    """The IMC's ``loop_check``: refuse an internal model whose IMC loop (inner controller,
    filter gain ``gain``, model input ``loop_input``) is unstable on the nominal ``system``
    (:func:`lfc.analysis.imc_loop.imc_loop_radius`), the plant the designer knows."""
    def check(controller, model):
        radius = imc_loop_radius(system, controller, model, filter_gain=gain,
                                 model_input=loop_input, dt=dt)
        if radius >= 1.0 - 1e-9:
            return f"unsafe IMC loop: radius {radius:.4g} on the nominal plant"
        return None
    return check


def _checked_redesign(redesign, check):
    """``redesign`` whose deployed design must also keep the IMC loop stable (``check``
    with the new controller and model); otherwise the previous design is restored."""
    def checked(controller, model):
        previous = controller.models_
        outcome = redesign(controller, model)
        if outcome is True:
            reason = check(controller, model)
            if reason is not None:
                controller.set_models(previous)
                return reason.replace("unsafe IMC loop", "unsafe: IMC loop", 1)
        return outcome
    return checked


def controller_factory(study, system, controller_name: str, identifier_name: str | None = None,
                       scenario: str | None = None, **overrides):
    """A callable ``seed -> Controller``: the plain controller ``controller_name`` when
    ``scenario`` is None, else :func:`build_imc` around it. Names are checked now, not at the
    first call."""
    study.controller(controller_name)
    if identifier_name is not None:
        study.identifier(identifier_name)
    if scenario is None:
        return lambda seed: build_controller(system, study, controller_name)
    return lambda seed: build_imc(study, system, controller_name, identifier_name,
                                  scenario=scenario, seed=seed, **overrides)
