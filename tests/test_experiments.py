"""Experiment files: validation messages and the controllers they build."""

from pathlib import Path

import numpy as np
import pytest

from lfc.control import PI, LaguerreMPC, MPC
from lfc.study.experiments import ExperimentFileError, build_controller, load_experiment, plant_options

CH3 = Path(__file__).resolve().parents[1] / "data" / "experiments" / "ch3.toml"


def test_ch3_file_builds_every_controller(three_area):
    exp = load_experiment(CH3)
    kinds = {"pi": PI, "mpc": MPC, "laguerre": LaguerreMPC}
    for name, spec in exp["controllers"].items():
        ctrl = build_controller(three_area, spec)
        assert isinstance(ctrl, kinds[spec["kind"]]), name
    pi = build_controller(three_area, exp["controllers"]["pi"])
    np.testing.assert_array_equal(pi.integral_gain, [-0.3, -0.2, -0.4])
    lag = build_controller(three_area, exp["controllers"]["laguerre"])
    assert (lag.a, lag.N, lag.sample_time) == (0.3, 4, 0.1)
    cons = build_controller(three_area, exp["controllers"]["laguerre_constrained"]).constraints
    assert cons.du_max == 1.67e-4 and cons.u_min == -0.05
    assert plant_options(exp) == {"generation_rate_limit": None, "dt": 0.01}


BASE = """
[simulation]
dt = 0.01
[controllers.m]
kind = "mpc"
sample_time = 0.1
prediction_horizon = 20
control_horizon = 4
"""


@pytest.mark.parametrize("extra, field", [
    ("colour = 'red'\n", "controllers.m.colour"),
    ("rate_weight = 'one'\n", "controllers.m.rate_weight"),
    ("rate_weight = -1.0\n", "controllers.m.rate_weight"),
    ("output_weight = true\n", "controllers.m.output_weight"),
    ("augmentation = 'position'\n", "controllers.m.augmentation"),
    ("constraints = {u_min = 0.5, u_max = 0.1}\n", "controllers.m.constraints"),
    ("constraints = {speed = 1.0}\n", "controllers.m.constraints.speed"),
])
def test_bad_controller_fields(tmp_path, extra, field):
    path = tmp_path / "bad.toml"
    path.write_text(BASE + extra)
    with pytest.raises(ExperimentFileError) as info:
        load_experiment(path)
    message = str(info.value)
    assert str(path) in message and field in message and "\n" not in message


@pytest.mark.parametrize("text, field", [
    (BASE.replace("control_horizon = 4", "control_horizon = 40"), "prediction_horizon"),
    (BASE.replace("kind = \"mpc\"", "kind = \"lqr\""), "controllers.m.kind"),
    (BASE.replace("dt = 0.01", "dt = -0.01"), "simulation.dt"),
    (BASE + "[plant]\ngrc = true\n", "plant.generation_rate_limit"),
    (BASE + "[other]\nx = 1\n", "other"),
    ("[controllers.l]\nkind = 'laguerre'\na = 1.5\nsample_time = 0.1\nprediction_horizon = 9\n",
     "controllers.l.a"),
    ("[controllers.p]\nkind = 'pi'\nsample_time = 0.01\n", "controllers.p.integral_gain"),
])
def test_bad_files(tmp_path, text, field):
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ExperimentFileError, match=field) as info:
        load_experiment(path)
    assert str(path) in str(info.value)


def test_controller_error_names_the_table(tmp_path, three_area):
    path = tmp_path / "pi.toml"
    path.write_text("[controllers.p]\nkind = 'pi'\nintegral_gain = [-0.3, -0.2]\n")
    spec = load_experiment(path)["controllers"]["p"]
    with pytest.raises(ExperimentFileError, match=r"controllers\.p: .*integral_gain"):
        build_controller(three_area, spec)
