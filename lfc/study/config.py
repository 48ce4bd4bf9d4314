"""One declarative schema for every study parameter file and every notebook's parameters.

Each table of ``data/experiments/ch3.toml`` (:class:`ExperimentFile`) and
``data/experiments/ch4.toml`` (:class:`StudyFile`), and the ``parameters`` cell of each
notebook (:data:`NOTEBOOK_PARAMETERS`), is a pydantic v2 model. The models are strict (no
string for a number, no bool for a number, no float for an integer), refuse unknown fields
and non-finite numbers, and carry every bound as data (``Field(gt=0)``); the few checks that
relate two fields are model validators. :func:`lfc._validation.validate_file` turns the
first error into one line naming the file and the field, e.g.
``ch4.toml: identifiers.ls.window: must be >= 7 regressors of a 3-area model, got 1``.

Readers: :func:`load_experiment`, :func:`load_study`, :func:`notebook_parameters`.
"""

from __future__ import annotations

from typing import Annotated, Literal, Union

from pydantic import (BaseModel, ConfigDict, Field, PrivateAttr, ValidationError,
                      ValidationInfo, model_validator)

from .._validation import ParameterFileError, _location, _message, read_toml, validate_file

__all__ = [
    "ExperimentFileError", "NotebookParameterError",
    "PIConfig", "MPCConfig", "LaguerreConfig", "ConstraintsConfig", "ControllerConfig",
    "ExperimentFile", "StudyFile", "CaseConfig", "IMCConfig", "IdentifierConfig",
    "load_experiment", "load_study", "identifier_regressors", "notebook_parameters",
    "Ch2Parameters", "Ch3Parameters", "PemParameters", "ElmParameters", "KalmanParameters",
    "Ch4Parameters", "NetworkParameters", "RobustnessParameters",
    "NOTEBOOK_PARAMETERS", "MAX_PREDICTION_HORIZON", "MAX_SEEDS",
    "AdaptationParameters",
]

#: Largest accepted prediction horizon [samples]: the prediction matrices grow as Np², and
#: 10 000 samples (1000 s at 0.1 s) is far beyond any load-frequency-control horizon.
MAX_PREDICTION_HORIZON = 10_000
#: Largest accepted number of seeds of a study (each seed is a full closed-loop run).
MAX_SEEDS = 10_000


class ExperimentFileError(ParameterFileError):
    """A study file (``data/experiments/*.toml``) is unreadable or malformed; the one-line
    message names the file and the field."""


class NotebookParameterError(ValueError):
    """A notebook parameter is unknown, misspelt or out of range; the one-line message names
    the parameter and the notebook."""


Finite = Annotated[float, Field(allow_inf_nan=False)]
Positive = Annotated[float, Field(gt=0, allow_inf_nan=False)]
NonNegative = Annotated[float, Field(ge=0, allow_inf_nan=False)]
Count = Annotated[int, Field(ge=1, le=1_000_000)]
Seed = Annotated[int, Field(ge=0, le=2**32 - 1)]
Forgetting = Annotated[float, Field(gt=0, le=1, allow_inf_nan=False)]
Horizon = Annotated[int, Field(ge=1, le=MAX_PREDICTION_HORIZON)]


class _Table(BaseModel):
    """A strict table: unknown fields, strings for numbers and non-finite values refused."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)

    def options(self) -> dict:
        """The fields set in the file (library defaults apply to the others)."""
        return self.model_dump(exclude_unset=True, exclude={"kind"})


# -- controllers ------------------------------------------------------------------------------


class ConstraintsConfig(_Table):
    """``[controllers.NAME.constraints]``: fields of :class:`lfc.control.Constraints`."""

    du_min: Finite | None = None
    du_max: Finite | None = None
    u_min: Finite | None = None
    u_max: Finite | None = None
    y_min: Finite | None = None
    y_max: Finite | None = None
    slack_weight: Positive = 100.0
    input_horizon: Horizon = 1
    output_horizon: Horizon | None = None

    @model_validator(mode="after")
    def _ordered(self):
        for low, high in (("du_min", "du_max"), ("u_min", "u_max"), ("y_min", "y_max")):
            lo, hi = getattr(self, low), getattr(self, high)
            if lo is not None and hi is not None and lo > hi:
                raise ValueError(f"{low} = {lo:g} must be <= {high} = {hi:g}")
        if self.u_min is not None and self.u_min > 0 or self.u_max is not None and self.u_max < 0:
            raise ValueError("the amplitude bounds [u_min, u_max] must include 0 (the "
                             "operating point)")
        return self


class PIConfig(_Table):
    """``kind = "pi"``: integral gain(s), optional proportional gain(s), sample time [s]."""

    kind: Literal["pi"]
    integral_gain: Finite | list[Finite]
    proportional_gain: Finite | list[Finite] = 0.0
    sample_time: Positive = 0.01


class _Predictive(_Table):
    sample_time: Positive
    prediction_horizon: Horizon
    output_weight: NonNegative = 1.0
    rate_weight: Positive = 1.0
    augmentation: Literal["velocity", "input"] = "velocity"
    decentralised: bool = True
    constraints: ConstraintsConfig | None = None


class MPCConfig(_Predictive):
    """``kind = "mpc"``: classical MPC (4.2)-(4.10); Np >= Nc."""

    kind: Literal["mpc"]
    control_horizon: Horizon

    @model_validator(mode="after")
    def _horizons(self):
        if self.prediction_horizon < self.control_horizon:
            raise ValueError(f"prediction_horizon = {self.prediction_horizon} must be >= "
                             f"control_horizon = {self.control_horizon}")
        return self


class LaguerreConfig(_Predictive):
    """``kind = "laguerre"``: Laguerre MPC (4.11)-(4.23), pole a in [0, 1), N functions."""

    kind: Literal["laguerre"]
    a: Annotated[float, Field(ge=0, lt=1, allow_inf_nan=False)] = 0.3
    N: Annotated[int, Field(ge=1, le=1000)] = 4

    @model_validator(mode="after")
    def _horizons(self):
        if self.prediction_horizon < self.N:
            raise ValueError(f"prediction_horizon = {self.prediction_horizon} must be >= "
                             f"N = {self.N}")
        return self


ControllerConfig = Annotated[Union[PIConfig, MPCConfig, LaguerreConfig],
                             Field(discriminator="kind")]


class PlantConfig(_Table):
    """``[plant]``: generation-rate constraint (GRC) on or off, and its limit [pu/s]."""

    grc: bool = False
    generation_rate_limit: Positive | None = None

    @model_validator(mode="after")
    def _limit(self):
        if self.grc and self.generation_rate_limit is None:
            raise ValueError("generation_rate_limit is required when grc = true")
        return self


class _File(_Table):
    _path: str = PrivateAttr(default="")

    @property
    def path(self) -> str:
        """The file this was read from (for error messages)."""
        return self._path

    def controller(self, name: str):
        """The ``[controllers.NAME]`` table; an unknown name raises one line naming it."""
        if name not in self.controllers:
            raise ExperimentFileError(f"{self.path}: controllers.{name}: no such controller; "
                                      f"the file has {sorted(self.controllers)}")
        return self.controllers[name]


# -- chapter 3 ------------------------------------------------------------------------------


class Ch3Simulation(_Table):
    """``[simulation]`` of ch3.toml: plant step and run lengths [s]."""

    dt: Positive
    t_end_step: Positive
    t_end_sequence: Positive
    sequence_period: Positive


class ExperimentFile(_File):
    """``data/experiments/ch3.toml``: the open choices of the chapter-3 case studies."""

    simulation: Ch3Simulation
    plant: PlantConfig = PlantConfig()
    controllers: dict[str, ControllerConfig]

    def plant_options(self) -> dict:
        """Keyword arguments of :func:`lfc.simulate`: ``dt`` and ``generation_rate_limit``."""
        limit = self.plant.generation_rate_limit if self.plant.grc else None
        return {"generation_rate_limit": limit, "dt": self.simulation.dt}


# -- chapter 4 ------------------------------------------------------------------------------


class Ch4Simulation(_Table):
    """``[simulation]`` of ch4.toml: plant step, run length, seeds and the noise model."""

    dt: Positive
    t_end: Positive
    seeds: Annotated[int, Field(ge=1, le=MAX_SEEDS)]
    first_seed: Seed = 0
    noise_distribution: Literal["uniform", "gaussian"] = "uniform"
    noise_hold_time: Positive = 0.1
    step_time: NonNegative = 0.0


class CaseConfig(_Table):
    """``[cases.NAME]``: load step and noise bound [pu] per area, plant changes (case III)."""

    description: str = ""
    step: Finite = 0.0
    noise: NonNegative = 0.0
    governor_time_constant_change: list[Finite] | None = None


class IMCConfig(_Table):
    """``[imc]``: options of :class:`lfc.control.IMC` (the sliding window of the data is the
    identifier's own ``window``, or its forgetting factor)."""

    update_period: Positive = 1.0
    warmup: NonNegative = 5.0
    model_input: Literal["net_power", "control"] = "net_power"
    intercept: bool = True
    filter_time_constant: NonNegative = 0.0
    measurement: Literal["interval_mean", "sample"] = "interval_mean"
    switching: Literal["bumpless", "plain"] = "bumpless"
    loop_check: bool = True


class LeastSquaresConfig(_Table):
    kind: Literal["least_squares"]
    regularisation: NonNegative = 0.0
    window: Annotated[int, Field(ge=1, le=1_000_000)] | None = None


class RLSConfig(_Table):
    kind: Literal["recursive_least_squares"]
    forgetting: Forgetting = 0.99
    p0: Positive = 1e6


class PEMConfig(_Table):
    kind: Literal["pem"]
    n_states: Annotated[int, Field(ge=1, le=100)] | None = None
    window: Annotated[int, Field(ge=1, le=1_000_000)] | None = None
    max_nfev: Count = 200
    max_nfev_update: Count = 20


class ELMConfig(_Table):
    kind: Literal["elm"]
    n_hidden: Annotated[int, Field(ge=1, le=10_000)] = 100
    regularisation: Positive = 1e-6
    forgetting: Forgetting = 0.99
    seed: Seed = 0


class KalmanConfig(_Table):
    kind: Literal["kalman"]
    forgetting: Forgetting = 0.99
    process_noise: NonNegative = 0.0


class GreyBoxConfig(_Table):
    """The interconnected areas from ΔPc to Δf in their physical parameters
    (:class:`lfc.ident.GreyBoxAreaModel`); the IMC must use ``model_input = "control"``."""

    kind: Literal["grey_box"]
    window: Annotated[int, Field(ge=1, le=1_000_000)] | None = None
    max_nfev: Count = 30
    max_nfev_update: Count = 4


IdentifierConfig = Annotated[
    Union[LeastSquaresConfig, RLSConfig, PEMConfig, ELMConfig, KalmanConfig, GreyBoxConfig],
    Field(discriminator="kind")]


#: Identifier tables with a sliding ``window`` [samples].
_WINDOWED = (LeastSquaresConfig, PEMConfig)


def identifier_regressors(n_areas: int, intercept: bool = True) -> int:
    """Regressors of the first-order area model (4.33): Δf(k) and ΔP(k) of every area, plus
    the constant of the IMC's ``intercept``; a window needs at least this many samples."""
    return 2 * n_areas + int(intercept)


class StudyFile(_File):
    """``data/experiments/ch4.toml``: the open choices of the chapter-4 case studies."""

    simulation: Ch4Simulation
    cases: dict[str, CaseConfig]
    controllers: dict[str, ControllerConfig]
    imc: IMCConfig
    identifiers: dict[str, IdentifierConfig]

    @model_validator(mode="after")
    def _consistent(self, info: ValidationInfo):
        n = (info.context or {}).get("n_areas")
        counts = {len(c.governor_time_constant_change) for c in self.cases.values()
                  if c.governor_time_constant_change is not None}
        for name, case in self.cases.items():
            change = case.governor_time_constant_change
            if change is not None and n is not None and len(change) != n:
                raise _FieldError(("cases", name, "governor_time_constant_change"),
                                  f"needs one value per area ({n})", change)
        n_ref = n if n is not None else (counts.pop() if len(counts) == 1 else 1)
        for name, ident in self.identifiers.items():
            window = ident.window if isinstance(ident, _WINDOWED) else None
            intercept = self.imc.intercept and ident.kind != "elm"
            need = identifier_regressors(n_ref, intercept)
            if window is not None and window < need:
                raise _FieldError(("identifiers", name, "window"),
                                  f"must be >= {need} regressors of a {n_ref}-area model",
                                  window)
        return self

    def case(self, name: str) -> CaseConfig:
        """The ``[cases.NAME]`` table; an unknown name raises one line naming it."""
        if name not in self.cases:
            raise ExperimentFileError(f"{self.path}: cases.{name}: no such case; the file has "
                                      f"{sorted(self.cases)}")
        return self.cases[name]

    def identifier(self, name: str):
        """The ``[identifiers.NAME]`` table; an unknown name raises one line naming it."""
        if name not in self.identifiers:
            raise ExperimentFileError(f"{self.path}: identifiers.{name}: no such identifier; "
                                      f"the file has {sorted(self.identifiers)}")
        return self.identifiers[name]

    def uses_intercept(self, identifier_name: str) -> bool:
        """Whether the IMC identifies with a constant regressor for this identifier: not for
        the ELM, whose hidden biases already represent a constant load."""
        return self.imc.intercept and self.identifier(identifier_name).kind != "elm"

    def case_seeds(self, case_name: str, seeds) -> list:
        """All ``seeds`` for a noisy case, the first only for a deterministic one (no noise:
        every seed gives the same trace)."""
        seeds = list(seeds)
        return seeds if self.case(case_name).noise > 0 else seeds[:1]


class _FieldError(ValueError):
    """A cross-field error raised from a model validator with its own location."""

    def __init__(self, loc, message, value):
        super().__init__(message)
        self.loc, self.message, self.value = loc, message, value


def _read(schema, path, context: dict | None = None):
    """Parse and validate one study file; the first error becomes one line."""
    data, src = read_toml(path, ExperimentFileError)
    try:
        model = schema.model_validate(data, context=context)
    except ValidationError as exc:
        err = exc.errors(include_url=False)[0]
        cause = err.get("ctx", {}).get("error")
        if isinstance(cause, _FieldError):      # a cross-field check with its own location
            loc, message, got = cause.loc, cause.message, f", got {cause.value!r}"
        else:
            # Drop the discriminator tag pydantic inserts after a controller/identifier name.
            loc = list(err["loc"])
            if len(loc) > 2 and loc[0] in ("controllers", "identifiers") and loc[2] in _KINDS:
                del loc[2]
            message = _message(err)
            got = "" if err["type"] == "missing" else f", got {err.get('input')!r}"
        if len(got) > 80:
            got = got[:77] + "..."
        where = _location(loc)
        raise ExperimentFileError(f"{src}: {where}: {message}{got}" if where
                                  else f"{src}: {message}{got}") from None
    model._path = src
    return model


def load_experiment(path) -> ExperimentFile:
    """Read and validate a chapter-3 experiment file (``data/experiments/ch3.toml``).

    Raises
    ------
    ExperimentFileError
        One line naming the file and the field: unreadable file, unknown field, wrong type,
        out-of-range value, missing field, or inconsistent values (Np < Nc, u_min > u_max).
    """
    return _read(ExperimentFile, path)


def load_study(path, *, n_areas: int | None = None) -> StudyFile:
    """Read and validate a chapter-4 study file (``data/experiments/ch4.toml``).

    Parameters
    ----------
    path : path-like
    n_areas : int, optional
        Areas of the system the study runs on: the per-area lists must have this length and
        every identifier window at least :func:`identifier_regressors` samples. Without it,
        the area count is that of the per-area lists of the file (1 if there are none).

    Raises
    ------
    ExperimentFileError
        One line naming the file and the field.
    """
    return _read(StudyFile, path, {"n_areas": n_areas})


#: The ``kind`` tags of controller and identifier tables.
_KINDS = {"pi", "mpc", "laguerre", "least_squares", "recursive_least_squares", "pem", "elm",
          "kalman"}


# -- notebook parameters --------------------------------------------------------------------


class _Parameters(BaseModel):
    """A notebook's ``parameters`` cell: strict types, bounds as data, unknown names refused."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)

    output_dir: str
    fast: bool = False


PathStr = Annotated[str, Field(min_length=1)]


class Ch2Parameters(_Parameters):
    """``ch2_power_system_stability``: the single-area and machine models of chapter 2."""

    machine_file: PathStr
    table_2_1_file: PathStr
    table_3_1_file: PathStr
    inertia_2h: Positive
    damping: NonNegative
    droop: Positive
    governor_time_constant: Positive
    turbine_time_constant: Positive
    load_step: Finite
    t_end: Annotated[float, Field(gt=0, le=1e4, allow_inf_nan=False)]
    loading: Annotated[float, Field(gt=0, le=1.5, allow_inf_nan=False)]
    mechanical_step: Finite
    omega0: Positive
    load_angles_deg: Annotated[list[Annotated[float, Field(gt=0, lt=180,
                                                             allow_inf_nan=False)]],
                               Field(min_length=1)]


class Ch3Parameters(_Parameters):
    """``ch3_load_frequency_control``: the case studies of Sec. 3.5."""

    system_file: PathStr
    experiment_file: PathStr
    published_dir: PathStr
    step_pu: Finite
    spec_limit: Positive
    cp_thesis_numerator: Positive
    crossing_threshold: Positive
    sweep_rate_weights: Annotated[list[Positive], Field(min_length=1)]
    sweep_sample_times: Annotated[list[Positive], Field(min_length=1)]


class Ch4Parameters(_Parameters):
    """Parameters shared by the chapter-4 notebooks."""

    system_file: PathStr
    study_file: PathStr
    n_seeds: Annotated[int, Field(ge=2, le=MAX_SEEDS)]
    controller_name: PathStr

    def identifiers_used(self) -> list:
        """(parameter, name) of each ``[identifiers]`` table of the study file the notebook
        uses."""
        return []


class _OneIdentifier(Ch4Parameters):
    """A chapter-4 notebook around one identifier, beside the published tables."""

    published_dir: PathStr
    identifier_name: PathStr

    def identifiers_used(self) -> list:
        return [("identifier_name", self.identifier_name)]


class PemParameters(_OneIdentifier):
    """``ch4_imc_pem``: Sec. 4.5.1, with the IMC filter sensitivity."""

    filter_time_constants: Annotated[list[NonNegative], Field(min_length=1)]
    n_sensitivity_seeds: Annotated[int, Field(ge=2, le=MAX_SEEDS)]


class ElmParameters(_OneIdentifier):
    """``ch4_imc_elm``: Sec. 4.5.2, with the ELM model-size table."""

    hidden_sizes: Annotated[list[Annotated[int, Field(ge=1, le=10_000)]], Field(min_length=1)]
    cpu_ratio_band: Annotated[list[Positive], Field(min_length=2, max_length=2)]

    @model_validator(mode="after")
    def _band(self):
        lo, hi = self.cpu_ratio_band
        if not lo < hi:
            raise ValueError(f"cpu_ratio_band: must be [low, high] with low < high, got "
                             f"{self.cpu_ratio_band}")
        return self


class KalmanParameters(Ch4Parameters):
    """``ch4_kalman_identifier``: every identifier side by side."""

    identifier_names: Annotated[list[PathStr], Field(min_length=1)]
    train_seed: Seed
    validation_seed: Seed
    chunk: Annotated[int, Field(ge=1, le=10_000)]

    def identifiers_used(self) -> list:
        return [("identifier_names", name) for name in self.identifier_names]


class NetworkParameters(_Parameters):
    """``network``: the chapter-3/4 controllers on the ANDES IEEE 39-bus network (our
    extension). Defaults are the notebook's."""

    output_dir: str = "../build/network"
    grouping_file: PathStr = "../data/systems/ieee39_three_area.toml"
    thesis_system_file: PathStr = "../data/systems/three_area.toml"
    experiment_file: PathStr = "../data/experiments/ch3.toml"
    study_file: PathStr = "../data/experiments/ch4.toml"
    published_dir: PathStr = "../data/published"
    identifier: Literal["rls", "ls"] = "rls"
    imc_controller: PathStr = "mpc_pem"
    imc_scenario: Literal["static", "adaptive"] = "static"
    pi_sample_time: Positive = 0.1
    equivalence_step_pu: Finite = 0.1
    step_pu: Finite = 0.5
    noise_pu: NonNegative = 0.2
    noise_seed: Seed = 0
    mpc_rate_weights: Annotated[list[Positive], Field(min_length=1)] = [1.0, 10.0]
    t_step: Annotated[float, Field(gt=0, le=1e4, allow_inf_nan=False)] = 30.0
    sequence_period: Annotated[float, Field(gt=0, le=1e4, allow_inf_nan=False)] = 8.0
    renewable_seed: Annotated[int, Field(ge=0, le=2**32 - 2)] = 1  # the wind uses seed + 1
    pv_capacity_pu: NonNegative = 3.0
    wind_capacity_pu: NonNegative = 3.0
    t_renewable: Annotated[float, Field(gt=0, le=1e4, allow_inf_nan=False)] = 60.0

    @model_validator(mode="after")
    def _nonzero_step(self):
        if self.equivalence_step_pu == 0:
            raise ValueError("equivalence_step_pu: must be non-zero (the model comparison "
                             "divides by it), got 0")
        return self


class RobustnessParameters(_Parameters):
    """``robustness``: Monte Carlo over perturbed plants (our extension). Defaults are the
    notebook's."""

    output_dir: str = "../build/robustness"
    system_file: PathStr = "../data/systems/three_area.toml"
    experiment_file: PathStr = "../data/experiments/ch3.toml"
    study_file: PathStr = "../data/experiments/ch4.toml"
    n_plants: Annotated[int, Field(ge=2, le=1_000_000)] = 1000
    spread: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 0.2
    plant_seed: Seed = 2026
    n_imc: Annotated[int, Field(ge=1, le=1_000_000)] = 50
    step_pu: Finite = 0.2
    t_end: Annotated[float, Field(gt=0, le=1e4, allow_inf_nan=False)] = 60.0
    settling_band: Annotated[float, Field(gt=0, lt=1, allow_inf_nan=False)] = 0.02
    imc_seed: Seed = 0

    @model_validator(mode="after")
    def _consistent(self):
        if self.step_pu == 0:
            raise ValueError("step_pu: must be non-zero (the settling band is relative to "
                             "the response), got 0")
        if self.n_imc > self.n_plants:
            raise ValueError(f"n_imc: must be <= n_plants = {self.n_plants} (the IMC runs on "
                             f"the first plants of the draw), got {self.n_imc}")
        return self


#: The parameters schema of each notebook, by notebook stem.
NOTEBOOK_PARAMETERS = {
    "ch2_power_system_stability": Ch2Parameters,
    "ch3_load_frequency_control": Ch3Parameters,
    "ch4_imc_pem": PemParameters,
    "ch4_imc_elm": ElmParameters,
    "ch4_kalman_identifier": KalmanParameters,
    "network": NetworkParameters,
    "robustness": RobustnessParameters,
}


class AdaptationParameters(Ch4Parameters):
    """``ch4_adaptation``: what every re-identification did, per case × identifier ×
    scenario, and each model's error to the true plant."""

    case_names: Annotated[list[PathStr], Field(min_length=1)]
    identifier_names: Annotated[list[PathStr], Field(min_length=1)]
    scenarios: Annotated[list[Literal["static", "adaptive"]], Field(min_length=1)]
    horizon: Annotated[float, Field(gt=0, le=1e4, allow_inf_nan=False)]
    # A grey-box batch fit needs more than the 5-s warm-up of data.
    identifiability_lengths: Annotated[list[Annotated[float, Field(gt=5, le=1e4,
                                                                   allow_inf_nan=False)]],
                                       Field(min_length=1)]
    # Seeds of the grey-box fits, and the longer run lengths at which only its Cramér-Rao
    # bound (no fit) is computed.
    identifiability_seeds: Annotated[int, Field(ge=1, le=MAX_SEEDS)] = 3
    bound_lengths: Annotated[list[Annotated[float, Field(gt=5, le=1e5, allow_inf_nan=False)]],
                             Field(min_length=1)] = [1800.0]

    def identifiers_used(self) -> list:
        return [("identifier_names", name) for name in self.identifier_names]


NOTEBOOK_PARAMETERS["ch4_adaptation"] = AdaptationParameters

# Names an IPython kernel defines itself; everything else that is a plain value in the
# notebook's namespace before the setup call came from the parameters cell or papermill.
_KERNEL_NAMES = {"In", "Out", "exit", "quit", "get_ipython", "open"}
_LITERALS = (bool, int, float, complex, str, bytes, list, tuple, dict, set, type(None))


def notebook_parameters(namespace: dict, notebook: str):
    """Validate a notebook's parameters (the ``parameters`` cell plus papermill's overrides).

    Called first thing after the ``parameters`` cell with ``globals()``, before any other
    import (an imported constant would be taken for a parameter). The parameters are
    the plain values of the namespace (names without a leading underscore, excluding
    IPython's own); a name the notebook's schema does not declare is an unknown or misspelt
    papermill parameter and fails the run.

    Parameters
    ----------
    namespace : dict
        The notebook's ``globals()``.
    notebook : str
        The notebook's stem, a key of :data:`NOTEBOOK_PARAMETERS`.

    Returns
    -------
    pydantic model
        The validated parameters, as attributes.

    Raises
    ------
    NotebookParameterError
        One line naming the parameter and the notebook, e.g.
        ``ch4_imc_pem parameter 'n_seed': unknown parameter; expected one of [...]``.
    """
    if notebook not in NOTEBOOK_PARAMETERS:
        raise NotebookParameterError(f"The 'notebook' parameter of notebook_parameters must be "
                                     f"one of {sorted(NOTEBOOK_PARAMETERS)}. Got {notebook!r}.")
    schema = NOTEBOOK_PARAMETERS[notebook]
    values = {name: value for name, value in namespace.items()
              if not name.startswith("_") and name not in _KERNEL_NAMES
              and isinstance(value, _LITERALS)}
    declared = set(schema.model_fields)
    for name in sorted(values):
        if name not in declared:
            raise NotebookParameterError(
                f"{notebook} parameter '{name}': unknown parameter; expected one of "
                f"{sorted(declared)}")
    return validate_file(schema, values, f"{notebook} parameter", NotebookParameterError)


# -- notebook parameters: the chapter-4 verdicts and the chapter-3 forensics ------------------

#: Modes of the chapter-4 interpretation sweep (:func:`lfc.study.sweep.plan`).
SWEEP_MODES = ("default", "fast", "full", "factorial")


class VerdictsParameters(_Parameters):
    """``ch4_verdicts``: oracle bounds, the interpretation sweep and a verdict per claim."""

    sweep_file: PathStr
    published_dir: PathStr
    cache_dir: str = ""
    mode: Literal[SWEEP_MODES] = "default"  # type: ignore[valid-type]
    scheduler: str = ""
    n_workers: Annotated[int, Field(ge=0, le=1024)] = 0
    force: bool = False


class ForensicsParameters(_Parameters):
    """``ch3_forensics``: the documented reading of Tables 3.2-3.5 closest to the print."""

    forensics_file: PathStr
    published_dir: PathStr
    top: Annotated[int, Field(ge=1, le=10_000)] = 5


NOTEBOOK_PARAMETERS["ch4_verdicts"] = VerdictsParameters
NOTEBOOK_PARAMETERS["ch3_forensics"] = ForensicsParameters
__all__ += ["SWEEP_MODES", "VerdictsParameters", "ForensicsParameters"]
