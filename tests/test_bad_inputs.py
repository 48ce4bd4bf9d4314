"""The malformed inputs of issue 7, one row each: the input, the exception type and a fragment
of the one-line message that names the file and field, or the parameter and its owner.

Rows for the library only (system and machine files, the model, disturbances, controllers,
constraints, metrics); study files and notebook parameters are tested with the study layer.
"""

import math
import os
import time
from pathlib import Path

import numpy as np
import pytest

import lfc
from lfc._validation import InvalidParameterError, ParameterFileError
from lfc.analysis import metrics, stats
from lfc.control import PI, MPC, Constraints, LaguerreMPC
from lfc.model import Area, PowerSystem, SystemFileError, load_system
from lfc.model.machine import generator_load_model, load_machine
from lfc.sim import LinearPlant
from lfc.sim import disturbance as ld

ROOT = Path(__file__).resolve().parents[1]
SYSTEM = (ROOT / "data" / "systems" / "three_area.toml").read_text()
MACHINE = (ROOT / "data" / "machines" / "typical_machine.toml").read_text()
AREA = dict(damping=0.015, inertia_2h=0.1667, droop=3.0, governor_time_constant=0.08,
            turbine_time_constant=0.4, bias=0.3483)
TIES = [[0, 0.2, 0.25], [0.2, 0, 0.12], [0.25, 0.12, 0]]


def _edit(text, old, new):
    assert old in text, old
    return text.replace(old, new, 1)


# ---------------------------------------------------------------- parameter files
# (file text or bytes, exception, fragment after "<file>: ")
SYSTEM_FILES = {
    "binary file": (b"\x89PNG\r\n\x1a\n\x00\x00", SystemFileError, "not a UTF-8 text file"),
    "latin-1 text": ("name = 'caf\xe9'".encode("latin-1"), SystemFileError,
                     "not a UTF-8 text file"),
    "not TOML": ("name = ", SystemFileError, "not valid TOML"),
    "400-digit integer": (_edit(SYSTEM, "damping = 0.015", "damping = " + "9" * 400),
                          SystemFileError, "area[0].damping: must be a finite number"),
    "frequency as a string": (_edit(SYSTEM, "nominal_frequency = 50.0", 'nominal_frequency = "50"'),
                              SystemFileError, "nominal_frequency: must be a finite number, got '50'"),
    "tie coefficient as a string": (_edit(SYSTEM, "[0.00, 0.20, 0.25],", '[0.00, "0.20", 0.25],'),
                                    SystemFileError,
                                    "tie_lines.coefficients[0][1]: must be a finite number"),
    "duplicate area names": (_edit(SYSTEM, 'name = "area2"', 'name = "area1"'), SystemFileError,
                             "area[1].name 'area1' is used twice"),
    "damping = 1e300": (_edit(SYSTEM, "damping = 0.015", "damping = 1e300"), SystemFileError,
                        "area[0].damping: must be <= 10000.0, got 1e+300"),
    "governor_time_constant = 1e-300": (
        _edit(SYSTEM, "governor_time_constant = 0.08", "governor_time_constant = 1e-300"),
        SystemFileError, "area[0].governor_time_constant: must be >= 0.0001, got 1e-300"),
    "bias = nan": (_edit(SYSTEM, "bias = 0.3483", "bias = nan"), SystemFileError,
                   "area[0].bias: must be a finite number"),
    "bias as a bool": (_edit(SYSTEM, "bias = 0.3483", "bias = true"), SystemFileError,
                       "area[0].bias: must be a finite number, got True"),
    "published bias missing": (_edit(SYSTEM, "bias = 0.3483\n", ""), SystemFileError,
                               "area[0].bias: missing field, needed because ace_bias = 'published'"),
    "no areas": (_edit(SYSTEM[:SYSTEM.index("[[area]]")] + SYSTEM[SYSTEM.index("[tie_lines]"):],
                       'name = "three_area"', 'name = "three_area"\narea = []'),
                 SystemFileError, "area: list should have at least 1 item"),
    "tie_line_scale as text": (_edit(SYSTEM, 'tie_line_scale = "2pi"', 'tie_line_scale = "2*pi"'),
                               SystemFileError, "tie_line_scale"),
    "unknown key": (_edit(SYSTEM, 'name = "three_area"', 'name = "three_area"\nareas = 3'),
                    SystemFileError, "areas: unknown field"),
}

MACHINE_FILES = {
    "binary file": (bytes(range(256)), ParameterFileError, "not a UTF-8 text file"),
    "inertia_h = 1e300": (_edit(MACHINE, "inertia_h = 5.0", "inertia_h = 1e300"),
                          ParameterFileError, "machine.inertia_h: must be <= 10000.0"),
    "power factor as a string": (_edit(MACHINE, "rated_power_factor = 0.9", 'rated_power_factor = "0.9"'),
                                 ParameterFileError, "machine.rated_power_factor: must be a finite number"),
    "power factor > 1": (_edit(MACHINE, "rated_power_factor = 0.9", "rated_power_factor = 1.5"),
                         ParameterFileError, "machine.rated_power_factor: must be <= 1"),
    "unknown key": (_edit(MACHINE, "inertia_h = 5.0", "inertia_h = 5.0\ninertia = 5.0"),
                    ParameterFileError, "machine.inertia: unknown field"),
    "no [machine] table": ("name = 'x'\n", ParameterFileError, "machine: missing field"),
}


def _check_one_line(exc_info, fragment):
    message = str(exc_info.value)
    assert fragment in message, message
    assert "\n" not in message


FILES = [(load_system, name, row) for name, row in SYSTEM_FILES.items()] + \
        [(load_machine, name, row) for name, row in MACHINE_FILES.items()]


@pytest.mark.parametrize("loader, name, row", FILES,
                         ids=[f"{loader.__name__}: {name}" for loader, name, _ in FILES])
def test_bad_parameter_file(tmp_path, loader, name, row):
    content, error, fragment = row
    path = tmp_path / "parameters.toml"
    path.write_bytes(content if isinstance(content, bytes) else content.encode())
    with pytest.raises(error) as info:
        loader(path)
    _check_one_line(info, f"{path}: {fragment}")


@pytest.mark.parametrize("loader", [load_system, load_machine])
def test_file_descriptor_is_refused_and_stdin_stays_open(loader):
    with pytest.raises(ParameterFileError) as info:
        loader(0)
    _check_one_line(info, "parameter file path must be a str or path-like; got 0")
    os.fstat(0)                        # fd 0 was neither read nor closed


@pytest.mark.parametrize("loader", [load_system, load_machine])
def test_directory_missing_file_and_nul_path(tmp_path, loader):
    with pytest.raises(ParameterFileError) as info:
        loader(tmp_path)
    _check_one_line(info, f"{tmp_path}: is a directory")
    with pytest.raises(ParameterFileError) as info:
        loader(tmp_path / "none.toml")
    _check_one_line(info, "none.toml: file not found")
    with pytest.raises(ParameterFileError) as info:
        loader("bad\x00name.toml")
    _check_one_line(info, "cannot be read")


# ---------------------------------------------------------------- API arguments
def _system(**changes):
    areas = [Area(**{**AREA, "name": f"a{i}"}) for i in range(3)]
    kwargs = dict(tie_coefficients=TIES)
    kwargs.update(changes)
    return PowerSystem(kwargs.pop("areas", areas), **kwargs)


THREE = _system()

# (call, exception, fragment)
API = {
    "negative droop": (lambda: Area(**{**AREA, "droop": -3}), InvalidParameterError,
                       "The 'droop' parameter of Area must be a float in [0.0001, 10000]. "
                       "Got -3 instead."),
    "damping as a string": (lambda: Area(**{**AREA, "damping": "0.015"}), TypeError,
                            "The 'damping' parameter of Area"),
    "damping = 1e300": (lambda: Area(**{**AREA, "damping": 1e300}), ValueError,
                        "The 'damping' parameter of Area must be a float in [0, 10000]"),
    "Tg = 1e-300": (lambda: Area(**{**AREA, "governor_time_constant": 1e-300}), ValueError,
                    "The 'governor_time_constant' parameter of Area"),
    "bias = inf": (lambda: Area(**{**AREA, "bias": math.inf}), ValueError,
                   "The 'bias' parameter of Area"),
    "bias = nan": (lambda: Area(**{**AREA, "bias": math.nan}), ValueError,
                   "The 'bias' parameter of Area"),
    "tie coefficients as strings": (
        lambda: _system(tie_coefficients=[["0", "0.2", "0.25"], ["0.2", "0", "0.12"],
                                          ["0.25", "0.12", "0"]]),
        TypeError, "The 'tie_coefficients' parameter of PowerSystem"),
    "tie coefficient nan": (lambda: _system(tie_coefficients=np.where(np.eye(3) > 0, 0, np.nan)),
                            ValueError, "contains NaN or inf"),
    "asymmetric ties": (lambda: _system(tie_coefficients=[[0, 0.2, 0.25], [0.3, 0, 0.12],
                                                          [0.25, 0.12, 0]]),
                        ValueError, "entry [0][1] must equal [1][0]"),
    "duplicate area names": (lambda: _system(areas=[Area(**{**AREA, "name": "x"})] * 3),
                             ValueError, "'areas' parameter of PowerSystem must be areas with "
                                         "distinct names"),
    "ace_bias unknown": (lambda: _system(ace_bias="both"), ValueError,
                         "The 'ace_bias' parameter of PowerSystem must be one of"),
    "nominal_frequency as a string": (lambda: _system(nominal_frequency="50"), TypeError,
                                      "The 'nominal_frequency' parameter of PowerSystem"),
    "generator_load_model damping 1e300": (
        lambda: generator_load_model(0.1667, 1e300, 3.0, 0.08, 0.4), ValueError,
        "The 'damping' parameter of generator_load_model"),
    "PI gain as a string": (lambda: PI(THREE, integral_gain="-0.3"), TypeError,
                            "The 'integral_gain' parameter of PI"),
    "PI gains as strings": (lambda: PI(THREE, proportional_gain=["1", "2", "3"]), TypeError,
                            "The 'proportional_gain' parameter of PI"),
    "PI gain as a bool": (lambda: PI(THREE, integral_gain=True), TypeError,
                          "The 'integral_gain' parameter of PI"),
    "PI n_areas as a float": (lambda: PI(3.0), TypeError, "The 'n_areas' parameter of PI"),
    "MPC horizon 10**6": (lambda: MPC(THREE, sample_time=0.1, prediction_horizon=10**6,
                                      control_horizon=3),
                          ValueError, "The 'prediction_horizon' parameter of MPC must be an "
                                      "int in [1, 1000]. Got 1000000 instead."),
    "Laguerre horizon 10**6": (lambda: LaguerreMPC(THREE, sample_time=0.1,
                                                   prediction_horizon=10**6),
                               ValueError, "The 'prediction_horizon' parameter of LaguerreMPC"),
    "MPC weight as a string": (lambda: MPC(THREE, sample_time=0.1, prediction_horizon=10,
                                           control_horizon=3, rate_weight="1"),
                               TypeError, "The 'rate_weight' parameter of MPC"),
    "MPC weight 1e300": (lambda: MPC(THREE, sample_time=0.1, prediction_horizon=10,
                                     control_horizon=3, output_weight=1e300),
                         ValueError, "The 'output_weight' parameter of MPC"),
    "Constraints u_min > 0": (lambda: Constraints(u_min=0.1), ValueError,
                              "The 'u_min' parameter of Constraints must be a float <= 0"),
    "Constraints bound as a string": (lambda: Constraints(du_max="0.1"), TypeError,
                                      "The 'du_max' parameter of Constraints"),
    "Constraints nan bound": (lambda: Constraints(y_max=math.nan), ValueError,
                              "The 'y_max' parameter of Constraints"),
    "control limits exclude 0": (lambda: LinearPlant(THREE, control_limits=(0.1, 0.2)),
                                 ValueError, "The 'control_limits' parameter of LinearPlant "
                                             "must be (low, high) with low <= high and low <= 0 <= high"),
    "step amplitude inf": (lambda: ld.step([0.1, np.inf, 0.0]), ValueError,
                           "The 'amplitudes' parameter of step"),
    "step amplitude as a string": (lambda: ld.step("0.1"), TypeError,
                                   "The 'amplitudes' parameter of step"),
    "sequence with nan": (lambda: ld.sequence([[0.1, np.nan]], period=60), ValueError,
                          "The 'table' parameter of sequence"),
    "noise amplitude nan": (lambda: ld.noise(np.nan, seed=0, n_areas=3), ValueError,
                            "The 'max_amplitude' parameter of noise"),
    "noise seed as a float": (lambda: ld.noise(0.1, seed=1.5, n_areas=3), TypeError,
                              "The 'seed' parameter of noise"),
    "noise sampled 10^15 intervals": (
        lambda: ld.noise(0.1, seed=0, n_areas=3, hold_time=1e-6).sample([1e9]), ValueError,
        "The 't' parameter of noise.sample must be at most 10000000 hold intervals"),
    "disturbance sampled at nan": (lambda: ld.step([0.1]).sample([np.nan]), ValueError,
                                   "The 't' parameter of step.sample"),
    "metric on NaN": (lambda: metrics.peaks([0, 1, 2], [0.0, np.nan, 0.0]), ValueError,
                      "The 'y' parameter of peaks"),
    "metric on strings": (lambda: metrics.iae(["0", "1"], [0.0, 1.0]), TypeError,
                          "The 't' parameter of iae"),
    "stats level 95": (lambda: stats.mean_interval([1.0, 2.0], level=95), ValueError,
                       "The 'level' parameter of mean_interval must be a float in (0, 1)"),
    "verdict sign 0": (lambda: stats.verdict(stats.mean_interval([1.0]), 0), ValueError,
                       "The 'claimed_sign' parameter of verdict"),
}


@pytest.mark.parametrize("name", API)
def test_bad_api_argument(name):
    call, error, fragment = API[name]
    start = time.perf_counter()
    with pytest.raises(error) as info:
        call()
    assert time.perf_counter() - start < 1.0      # refused before any large computation
    _check_one_line(info, fragment)


def test_horizon_bound_is_refused_before_allocation():
    """10**6 would allocate a (3·10**6 × 3) F and a 10**12-entry Φ; refused in microseconds."""
    start = time.perf_counter()
    with pytest.raises(ValueError, match="'prediction_horizon' parameter of MPC"):
        MPC(THREE, sample_time=0.1, prediction_horizon=10**6, control_horizon=10**6)
    assert time.perf_counter() - start < 0.05


def test_largest_allowed_horizon_designs():
    ctrl = MPC(THREE, sample_time=0.1, prediction_horizon=1000, control_horizon=2)
    assert all(np.all(np.isfinite(k)) for k in ctrl.gains_)


def test_in_range_edge_values_are_accepted():
    area = Area(**{**AREA, "damping": 0, "governor_time_constant": 1e-4,
                   "turbine_time_constant": 1e4})
    assert area.damping == 0.0 and isinstance(area.damping, float)
    A, Bc, Bl, C = PowerSystem([area, Area(**AREA)], [[0, 0.1], [0.1, 0]]).matrices()
    assert np.all(np.isfinite(A))
    assert lfc.PowerSystem([Area(**AREA)], [[0]]).areas[0].name == "area1"
