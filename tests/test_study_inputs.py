"""Malformed study files and notebook parameters: an explicit table of the cases users hit,
and a hypothesis test that perturbs any field of the real files.

Each bad input must give one line (ExperimentFileError / NotebookParameterError) that names
the file and the field, or the parameter and the notebook; a good one must load. Nothing is
written by the readers, and nothing may hang (hypothesis deadline).
"""

import json
import math
import tomllib
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from lfc.study.config import (NOTEBOOK_PARAMETERS, ExperimentFileError, NotebookParameterError,
                              load_experiment, load_study, notebook_parameters)
from toml_text import toml_value

DATA = Path(__file__).resolve().parents[1] / "data" / "experiments"
CH3, CH4 = DATA / "ch3.toml", DATA / "ch4.toml"


_toml_value = toml_value


def dump_toml(data: dict, prefix: str = "") -> str:
    """A small TOML writer for the test (scalars first, then sub-tables)."""
    lines = [f"{json.dumps(k)} = {_toml_value(v)}" for k, v in data.items()
             if not isinstance(v, dict)]
    for k, v in data.items():
        if isinstance(v, dict):
            name = f"{prefix}.{json.dumps(k)}" if prefix else json.dumps(k)
            lines += ["", f"[{name}]", dump_toml(v, name)]
    return "\n".join(lines)


def _set(data, path, value):
    out = json.loads(json.dumps(data))
    d = out
    for key in path[:-1]:
        d = d[key]
    if value is _DELETE:
        del d[path[-1]]
    else:
        d[path[-1]] = value
    return out


_DELETE = object()
CH3_DATA = tomllib.loads(CH3.read_text())
CH4_DATA = tomllib.loads(CH4.read_text())


def _load(kind, data, tmp_path, name="bad.toml"):
    path = tmp_path / name
    path.write_text(dump_toml(data))
    before = sorted(tmp_path.iterdir())
    try:
        return (load_experiment if kind == "ch3" else load_study)(path)
    finally:
        assert sorted(tmp_path.iterdir()) == before     # a reader writes nothing


# (file, field path, bad value, field named in the message, words of the message)
CASES = [
    ("ch3", ("simulation", "dt"), -0.01, "simulation.dt", "must be > 0"),
    ("ch3", ("simulation", "dt"), "0.01", "simulation.dt", "must be a finite number"),
    ("ch3", ("simulation", "dt"), float("nan"), "simulation.dt", "finite"),
    ("ch3", ("simulation", "dt"), 10**400, "simulation.dt", "finite number"),
    ("ch3", ("simulation", "t_end_step"), _DELETE, "simulation.t_end_step", "missing field"),
    ("ch3", ("simulation", "colour"), 1.0, "simulation.colour", "unknown field"),
    ("ch3", ("controllers", "pi", "integral_gain"), "-0.3", "controllers.pi.integral_gain", ""),
    ("ch3", ("controllers", "pi", "integral_gain"), [-0.3, "x"], "controllers.pi.integral_gain", ""),
    ("ch3", ("controllers", "pi", "proportional_gain"), True, "controllers.pi.proportional_gain", ""),
    ("ch3", ("controllers", "pi", "kind"), "lqr", "controllers.pi", ""),
    ("ch3", ("controllers", "laguerre", "a"), 1.0, "controllers.laguerre.a", "must be < 1"),
    ("ch3", ("controllers", "laguerre", "N"), 4.0, "controllers.laguerre.N", "must be an integer"),
    ("ch3", ("controllers", "laguerre", "prediction_horizon"), 10**6,
     "controllers.laguerre.prediction_horizon", "must be <= 10000"),
    ("ch3", ("controllers", "laguerre", "prediction_horizon"), 2, "controllers.laguerre",
     "must be >= N = 4"),
    ("ch3", ("controllers", "mpc", "control_horizon"), 100, "controllers.mpc",
     "must be >= control_horizon"),
    ("ch3", ("controllers", "mpc", "augmentation"), "position", "controllers.mpc.augmentation", ""),
    ("ch3", ("controllers", "mpc", "rate_weight"), 0.0, "controllers.mpc.rate_weight", "> 0"),
    ("ch3", ("controllers", "laguerre_constrained", "constraints", "u_min"), 0.01,
     "controllers.laguerre_constrained.constraints", "must include 0"),
    ("ch3", ("controllers", "laguerre_constrained", "constraints", "du_min"), 1.0,
     "controllers.laguerre_constrained.constraints", "du_min"),
    ("ch3", ("plant", "grc"), 1, "plant.grc", "true or false"),
    ("ch3", ("plant", "grc"), True, "plant", "generation_rate_limit is required"),
    ("ch4", ("simulation", "seeds"), 0, "simulation.seeds", ">= 1"),
    ("ch4", ("simulation", "seeds"), 10**9, "simulation.seeds", "<= 10000"),
    ("ch4", ("simulation", "noise_distribution"), "cauchy", "simulation.noise_distribution", ""),
    ("ch4", ("cases", "pem_I", "noise"), -0.1, "cases.pem_I.noise", ">= 0"),
    ("ch4", ("cases", "pem_III", "governor_time_constant_change"), 0.01,
     "cases.pem_III.governor_time_constant_change", ""),
    ("ch4", ("imc", "window"), 30.0, "imc.window", "unknown field"),
    ("ch4", ("imc", "update_period"), -1.0, "imc.update_period", "> 0"),
    ("ch4", ("imc", "model_input"), "power", "imc.model_input", ""),
    ("ch4", ("identifiers", "ls", "window"), 1, "identifiers.ls.window", "regressors"),
    ("ch4", ("identifiers", "pem", "window"), 3, "identifiers.pem.window", "regressors"),
    ("ch4", ("identifiers", "ls", "regularisation"), -1.0, "identifiers.ls.regularisation", ">= 0"),
    ("ch4", ("identifiers", "rls", "forgetting"), 1.5, "identifiers.rls.forgetting", "<= 1"),
    ("ch4", ("identifiers", "elm", "n_hidden"), 0, "identifiers.elm.n_hidden", ">= 1"),
    ("ch4", ("identifiers", "kalman", "process_noise"), -1e-6,
     "identifiers.kalman.process_noise", ">= 0"),
    ("ch4", ("identifiers", "ls", "kind"), "arx", "identifiers.ls", ""),
    ("ch4", ("controllers",), _DELETE, "controllers", "missing field"),
]


@pytest.mark.parametrize("kind, path, value, field, words", CASES,
                         ids=[f"{c[0]}:{'.'.join(c[1])}={c[2]!r}"[:60] for c in CASES])
def test_malformed_study_file(tmp_path, kind, path, value, field, words):
    data = _set(CH3_DATA if kind == "ch3" else CH4_DATA, path, value)
    with pytest.raises(ExperimentFileError) as info:
        _load(kind, data, tmp_path)
    message = str(info.value)
    assert "\n" not in message
    assert message.startswith(f"{tmp_path / 'bad.toml'}: ") and field in message, message
    assert words in message, message


@pytest.mark.parametrize("content, words", [
    (b"\xff\xfe binary", "not a UTF-8 text file"),
    (b"[simulation\n", "not valid TOML"),
    (b"", "simulation: missing field"),
])
def test_unreadable_study_file(tmp_path, content, words):
    path = tmp_path / "bad.toml"
    path.write_bytes(content)
    with pytest.raises(ExperimentFileError, match=words):
        load_experiment(path)
    with pytest.raises(ExperimentFileError, match="is a directory"):
        load_study(tmp_path)
    with pytest.raises(ExperimentFileError, match="path-like"):
        load_study(0)            # a file descriptor is refused, stdin is not read


def test_real_files_load(tmp_path):
    assert _load("ch3", CH3_DATA, tmp_path).controller("pi").kind == "pi"
    assert _load("ch4", CH4_DATA, tmp_path).identifier("ls").window == 300


# -- notebook parameters --------------------------------------------------------------------

DEFAULTS = {
    "ch4_imc_pem": dict(output_dir="x", fast=True, system_file="s", study_file="c",
                        published_dir="p", n_seeds=20, controller_name="mpc_pem",
                        identifier_name="pem", filter_time_constants=[0.2, 0.5],
                        n_sensitivity_seeds=6),
    "ch3_load_frequency_control": dict(output_dir="x", system_file="s", experiment_file="e",
                                       published_dir="p", step_pu=0.6, spec_limit=0.5,
                                       cp_thesis_numerator=2.0, crossing_threshold=0.005,
                                       sweep_rate_weights=[1.0], sweep_sample_times=[0.1]),
    "ch4_adaptation": dict(output_dir="x", fast=True, system_file="s", study_file="c", n_seeds=10,
                           controller_name="mpc_pem", case_names=["pem_I", "pem_III"],
                           identifier_names=["ls", "grey_box"], scenarios=["static", "adaptive"],
                           horizon=15.0, identifiability_lengths=[10.0, 30.0]),
    # Every other parameter of these two takes the schema's default (the notebook's).
    "network": dict(output_dir="x", fast=True),
    "robustness": dict(output_dir="x", fast=True),
}

PARAMETER_CASES = [
    ("ch4_imc_pem", "n_seed", 3, "'n_seed': unknown parameter"),
    ("ch4_imc_pem", "n_seeds", 1, "n_seeds: must be >= 2"),
    ("ch4_imc_pem", "n_seeds", 10**12, "n_seeds: must be <= 10000"),
    ("ch4_imc_pem", "controller_name", 3, "controller_name: must be a string"),
    ("ch4_imc_pem", "filter_time_constants", [-0.1], "filter_time_constants[0]: must be >= 0"),
    ("ch4_imc_pem", "filter_time_constants", 0.5, "filter_time_constants"),
    ("ch3_load_frequency_control", "step_pu", float("inf"), "step_pu: must be a finite number"),
    ("ch3_load_frequency_control", "spec_limit", 0, "spec_limit: must be > 0"),
    ("ch3_load_frequency_control", "sweep_sample_times", [], "sweep_sample_times"),
    ("ch3_load_frequency_control", "fast", "True", "fast: must be true or false"),
    ("ch3_load_frequency_control", "experiment_fil", "e.toml", "'experiment_fil': unknown"),
    ("ch4_adaptation", "scenario", ["static"], "'scenario': unknown parameter"),
    ("ch4_adaptation", "scenarios", ["dynamic"], "scenarios[0]: must be one of"),
    ("ch4_adaptation", "scenarios", [], "scenarios"),
    ("ch4_adaptation", "case_names", "pem_I", "case_names"),
    ("ch4_adaptation", "identifier_names", [""], "identifier_names[0]"),
    ("ch4_adaptation", "horizon", 0.0, "horizon: must be > 0"),
    ("ch4_adaptation", "horizon", float("nan"), "horizon: must be a finite number"),
    ("ch4_adaptation", "identifiability_lengths", [5.0], "identifiability_lengths[0]: must be > 5"),
    ("ch4_adaptation", "n_seeds", 1, "n_seeds: must be >= 2"),
    ("network", "identfier", "rls", "'identfier': unknown parameter"),
    ("network", "identifier", "pem", "identifier: must be one of 'rls' or 'ls'"),
    ("network", "imc_scenario", "dynamic", "imc_scenario: must be one of"),
    ("network", "equivalence_step_pu", 0.0, "equivalence_step_pu: must be non-zero"),
    ("network", "mpc_rate_weights", [1.0, 0.0], "mpc_rate_weights[1]: must be > 0"),
    ("network", "mpc_rate_weights", [], "mpc_rate_weights"),
    ("network", "noise_pu", -0.2, "noise_pu: must be >= 0"),
    ("network", "pi_sample_time", "0.1", "pi_sample_time: must be a finite number"),
    ("network", "t_step", float("nan"), "t_step: must be a finite number"),
    ("network", "renewable_seed", 1.5, "renewable_seed: must be an integer"),
    ("network", "renewable_seed", 2**32 - 1, "renewable_seed: must be <="),
    ("robustness", "n_plant", 10, "'n_plant': unknown parameter"),
    ("robustness", "n_plants", 1, "n_plants: must be >= 2"),
    ("robustness", "n_imc", 2000, "n_imc: must be <= n_plants = 1000"),
    ("robustness", "n_imc", 0, "n_imc: must be >= 1"),
    ("robustness", "spread", 1.0, "spread: must be < 1"),
    ("robustness", "step_pu", 0.0, "step_pu: must be non-zero"),
    ("robustness", "settling_band", 0.0, "settling_band: must be > 0"),
    ("robustness", "plant_seed", -1, "plant_seed: must be >= 0"),
    ("robustness", "t_end", True, "t_end"),
]


@pytest.mark.parametrize("notebook, name, value, words", PARAMETER_CASES,
                         ids=[f"{c[0][:8]}:{c[1]}={c[2]!r}"[:50] for c in PARAMETER_CASES])
def test_malformed_notebook_parameter(notebook, name, value, words):
    namespace = {**DEFAULTS[notebook], name: value}
    with pytest.raises(NotebookParameterError) as info:
        notebook_parameters(namespace, notebook)
    message = str(info.value)
    assert "\n" not in message and message.startswith(notebook) and words in message, message


NOTEBOOK_DIR = Path(__file__).resolve().parents[1] / "notebooks"


@pytest.mark.parametrize("notebook", ["network", "robustness"])
def test_schema_defaults_are_the_notebook_defaults(notebook):
    """The schema's defaults are the literal values of the notebook's ``parameters`` cell
    (read with ast, independently of the schema), and every parameter is declared."""
    import ast

    import nbformat
    cells = nbformat.read(NOTEBOOK_DIR / f"{notebook}.ipynb", as_version=4).cells
    source = next(c.source for c in cells if "parameters" in c.metadata.get("tags", []))
    cell = {node.target.id: ast.literal_eval(node.value) for node in ast.parse(source).body
            if isinstance(node, ast.AnnAssign)}
    schema = NOTEBOOK_PARAMETERS[notebook]
    assert set(cell) == set(schema.model_fields)
    assert {name: field.default for name, field in schema.model_fields.items()} == cell
    notebook_parameters(cell, notebook)          # the defaults validate


def test_network_names_a_missing_study_table_before_loading_the_network():
    """A controller the study file lacks fails with one line naming the parameter, before
    any other file is read (none exists at the paths given) or the ANDES case is loaded."""
    from lfc.study.network import network_study
    params = notebook_parameters(dict(output_dir="x", experiment_file=str(CH3),
                                      study_file=str(CH4), imc_controller="mpc_pm",
                                      thesis_system_file="no/such/system.toml",
                                      grouping_file="no/such/grouping.toml"), "network")
    with pytest.raises(NotebookParameterError) as info:
        network_study(params)
    message = str(info.value)
    assert "\n" not in message and message.startswith("network parameter 'imc_controller'")
    assert "mpc_pm" in message and "controllers.mpc_pm: no such controller" in message, message


# -- properties -----------------------------------------------------------------------------

def _leaves(d, path=()):
    for k, v in d.items():
        if isinstance(v, dict):
            yield from _leaves(v, path + (k,))
        else:
            yield path + (k,)


FIELDS = [("ch3", p) for p in _leaves(CH3_DATA)] + [("ch4", p) for p in _leaves(CH4_DATA)]
VALUES = st.just(_DELETE) | st.recursive(
    st.booleans() | st.integers()
    | st.integers(min_value=-10**500, max_value=10**500) | st.floats()
    | st.text(st.characters(codec="utf-8", categories=("L", "N", "P", "Zs")), max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(
        st.text("abcdefgh_", min_size=1, max_size=6), inner, max_size=3),
    max_leaves=6)


@settings(max_examples=150, deadline=2000, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(field=st.sampled_from(FIELDS), value=VALUES)
def test_any_field_any_value_loads_or_names_the_field(tmp_path, field, value):
    kind, path = field
    data = _set(CH3_DATA if kind == "ch3" else CH4_DATA, path, value)
    try:
        _load(kind, data, tmp_path)
    except ExperimentFileError as exc:
        message = str(exc)
        assert "\n" not in message and message.startswith(str(tmp_path / "bad.toml") + ": ")
        # The message names the table or field that was changed (or, for a cross-field
        # check, the table holding it).
        assert any(part in message for part in path), (path, message)


PARAM_VALUES = (st.booleans() | st.integers(min_value=-10**30, max_value=10**30) | st.floats()
                | st.text(max_size=5) | st.lists(st.floats() | st.integers(), max_size=3))


@settings(max_examples=150, deadline=1000)
@given(notebook=st.sampled_from(sorted(DEFAULTS)), data=st.data())
def test_any_parameter_value_validates_or_names_the_parameter(notebook, data):
    schema = NOTEBOOK_PARAMETERS[notebook]
    name = data.draw(st.sampled_from(sorted(schema.model_fields) + ["typo_parameter"]))
    value = data.draw(PARAM_VALUES)
    try:
        params = notebook_parameters({**DEFAULTS[notebook], name: value}, notebook)
    except NotebookParameterError as exc:
        assert "\n" not in str(exc) and name in str(exc), str(exc)
    else:
        assert name in schema.model_fields
        got = getattr(params, name)
        assert not isinstance(got, float) or math.isfinite(got)
