"""Study files (data/experiments/*.toml) and notebook parameters: the pydantic schemas of
lfc.study.config, their one-line messages, and the controllers and identifiers they build."""

from pathlib import Path

import numpy as np
import pytest

from lfc.control import MPC, PI, LaguerreMPC
from lfc.ident import ExtremeLearningMachine, LeastSquares
from lfc.study.build import build_controller, build_identifier, build_imc
from lfc.study.config import (ExperimentFileError, NotebookParameterError, identifier_regressors,
                              load_experiment, load_study, notebook_parameters)

DATA = Path(__file__).resolve().parents[1] / "data" / "experiments"
CH3, CH4 = DATA / "ch3.toml", DATA / "ch4.toml"


def test_ch3_file_builds_every_controller(three_area):
    exp = load_experiment(CH3)
    kinds = {"pi": PI, "mpc": MPC, "laguerre": LaguerreMPC}
    for name, spec in exp.controllers.items():
        assert isinstance(build_controller(three_area, exp, name), kinds[spec.kind]), name
    pi = build_controller(three_area, exp, "pi")
    np.testing.assert_array_equal(pi.integral_gain, [-0.3, -0.2, -0.4])
    lag = build_controller(three_area, exp, "laguerre")
    assert (lag.a, lag.N, lag.sample_time) == (0.3, 4, 0.1)
    cons = build_controller(three_area, exp, "laguerre_constrained").constraints
    assert cons.du_max == 1.67e-4 and cons.u_min == -0.05
    assert exp.plant_options() == {"generation_rate_limit": None, "dt": 0.01}


def test_ch4_file_builds_every_identifier(three_area):
    study = load_study(CH4, n_areas=three_area.n_areas)
    for name in study.identifiers:
        build_identifier(study, name, system=three_area, sample_time=0.1)
    with pytest.raises(ValueError, match="identifiers.grey_box: a grey-box identifier needs"):
        build_identifier(study, "grey_box")
    with pytest.raises(ExperimentFileError, match='imc.model_input: .* needs model_input = "control"'):
        build_imc(study, three_area, "mpc_pem", "grey_box")
    assert build_imc(study, three_area, "mpc_pem", "grey_box", model_input="control").identifier
    assert isinstance(build_identifier(study, "ls"), LeastSquares)
    elm = build_identifier(study, "elm", seed_offset=3)
    assert isinstance(elm, ExtremeLearningMachine) and elm.seed == 3
    assert study.case_seeds("pem_I", range(5)) == [0, 1, 2, 3, 4]
    assert study.case_seeds("pem_III", range(5)) == [0]        # deterministic case
    assert study.uses_intercept("ls") and not study.uses_intercept("elm")
    assert not build_imc(study, three_area, "mpc_elm", "elm").intercept
    assert build_imc(study, three_area, "mpc_pem", "ls").intercept


def test_overrides_are_validated_like_the_file(three_area):
    study = load_study(CH4)
    with pytest.raises(ExperimentFileError, match=r"identifiers\.elm \(override\): n_hidden: "
                                                  r"must be >= 1, got 0"):
        build_identifier(study, "elm", n_hidden=0)
    with pytest.raises(ExperimentFileError, match=r"imc \(override\): filter_time_constant"):
        build_imc(study, three_area, "mpc_pem", "ls", filter_time_constant=-1.0)
    with pytest.raises(ExperimentFileError, match=r"controllers\.mpc_pem \(override\): a: "):
        build_controller(three_area, study, "mpc_pem", a=1.0)


def test_unknown_names_name_the_table(three_area):
    study = load_study(CH4)
    with pytest.raises(ExperimentFileError, match=r"ch4\.toml: controllers\.nope: no such "
                                                  r"controller"):
        build_controller(three_area, study, "nope")
    with pytest.raises(ExperimentFileError, match=r"identifiers\.nope: no such identifier"):
        build_identifier(study, "nope")
    with pytest.raises(ExperimentFileError, match=r"cases\.nope: no such case"):
        study.case("nope")


def test_controller_error_names_the_table(tmp_path, three_area):
    path = tmp_path / "pi.toml"
    path.write_text("[simulation]\ndt = 0.01\nt_end_step = 1.0\nt_end_sequence = 1.0\n"
                    "sequence_period = 1.0\n"
                    "[controllers.p]\nkind = 'pi'\nintegral_gain = [-0.3, -0.2]\n")
    exp = load_experiment(path)
    with pytest.raises(ExperimentFileError, match=r"controllers\.p: .*integral_gain"):
        build_controller(three_area, exp, "p")


def test_window_smaller_than_the_regressors_is_refused_when_read(tmp_path):
    assert identifier_regressors(3) == 7 and identifier_regressors(3, intercept=False) == 6
    text = CH4.read_text().replace("window = 300", "window = 6", 1)
    path = tmp_path / "ch4.toml"
    path.write_text(text)
    with pytest.raises(ExperimentFileError) as info:
        load_study(path, n_areas=3)
    assert str(info.value) == (f"{path}: identifiers.ls.window: must be >= 7 regressors of a "
                               "3-area model, got 6")
    path.write_text(CH4.read_text().replace("window = 300", "window = 7", 1))
    assert load_study(path, n_areas=3).identifier("ls").window == 7   # the smallest window


def test_imc_window_is_not_a_field(tmp_path):
    # [imc].window was validated but never used; the identifiers' own windows are the data
    # windows, so the field is refused rather than silently ignored.
    path = tmp_path / "ch4.toml"
    path.write_text(CH4.read_text().replace("[imc]\n", "[imc]\nwindow = 30.0\n"))
    with pytest.raises(ExperimentFileError, match=r"imc\.window: unknown field, got 30\.0"):
        load_study(path)


def _namespace(**values):
    ns = {"__annotations__": {}, "In": [""], "Out": {}, "_i1": "x", "get_ipython": print,
          "output_dir": "x", "fast": True, "system_file": "s.toml", "study_file": "c.toml",
          "n_seeds": 20, "controller_name": "mpc_pem", "identifier_names": ["ls"],
          "train_seed": 0, "validation_seed": 1, "chunk": 10}
    ns.update(values)
    return ns


def test_notebook_parameters_ok():
    p = notebook_parameters(_namespace(), "ch4_kalman_identifier")
    assert p.n_seeds == 20 and p.identifier_names == ["ls"]


@pytest.mark.parametrize("values, message", [
    ({"n_seed": 3}, "ch4_kalman_identifier parameter 'n_seed': unknown parameter"),
    ({"n_seeds": 1}, "ch4_kalman_identifier parameter: n_seeds: must be >= 2, got 1"),
    ({"n_seeds": 2.0}, "n_seeds: must be an integer, got 2.0"),
    ({"fast": "yes"}, "fast: must be true or false, got 'yes'"),
    ({"chunk": True}, "chunk: must be an integer, got True"),
    ({"identifier_names": []}, "identifier_names: "),
])
def test_bad_notebook_parameters_name_the_parameter(values, message):
    with pytest.raises(NotebookParameterError) as info:
        notebook_parameters(_namespace(**values), "ch4_kalman_identifier")
    assert message in str(info.value) and "\n" not in str(info.value)


def test_open_notebook_sets_up_outputs_and_checks_names(tmp_path):
    from lfc.study.session import FAST_SEEDS, open_notebook

    root = DATA.parents[1]
    ns = _namespace(output_dir=str(tmp_path / "out"), system_file=str(root / "data/systems/three_area.toml"),
                    study_file=str(CH4), identifier_names=["ls", "kalman"])
    nb = open_notebook(ns, "ch4_kalman_identifier")
    assert nb.seeds == list(range(FAST_SEEDS)) and nb.t_end == 8.0
    assert nb.study.identifier("kalman").kind == "kalman" and nb.system.n_areas == 3
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "figures", "tables", "timings", "traces"]
    with pytest.raises(NotebookParameterError, match=r"^ch4_kalman_identifier parameter "
                                                     r"'identifier_names' = 'kalmann': .*"
                                                     r"identifiers\.kalmann: no such"):
        open_notebook({**ns, "identifier_names": ["ls", "kalmann"]}, "ch4_kalman_identifier")
    with pytest.raises(NotebookParameterError, match="'controller_name' = 'mpc'"):
        open_notebook({**ns, "controller_name": "mpc"}, "ch4_kalman_identifier")


def test_filtered_imc_guards_its_loop_and_switches_bumplessly(three_area):
    """[imc] switching and loop_check reach the IMC; the guard exists only when F != 1,
    and on case-I data a filtered adaptive IMC no longer nearly diverges at its model
    switches (Δf stays near the MPC's ~0.5 Hz instead of growing to several hertz)."""
    import lfc
    from lfc.study.runs import run_case
    study = load_study(CH4)
    assert build_imc(study, three_area, "mpc_pem", "pem").loop_check is None       # F = 1
    peaks = {}
    for switching, check in (("plain", False), ("bumpless", True)):
        imc = build_imc(study, three_area, "mpc_pem", "pem", scenario="adaptive", seed=1,
                        filter_time_constant=0.2, switching=switching, loop_check=check)
        assert (imc.loop_check is not None) == check and imc.switching == switching
        peaks[switching] = float(np.max(np.abs(run_case(study, three_area, "pem_I", imc,
                                                        seed=1).df)))
    mpc = run_case(study, three_area, "pem_I", build_controller(three_area, study, "mpc_pem"),
                   seed=1)
    assert peaks["plain"] > 5.0
    assert peaks["bumpless"] < 1.5 * np.max(np.abs(mpc.df))
    with pytest.raises(ExperimentFileError, match=r"imc \(override\): switching"):
        build_imc(study, three_area, "mpc_pem", "ls", switching="smooth")
