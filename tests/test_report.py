"""Deterministic writers and papermill parameter validation."""

import hashlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from lfc.study.artefacts import check_parameters, read_csv, save_figure, write_csv  # noqa: E402


def test_csv_round_trip_fixed_format(tmp_path):
    path = write_csv(tmp_path / "t.csv", ["name", "value"], [["a", 0.123456], ["b", -1e-9]],
                     comments=["made by a test"])
    assert path.read_text() == "# made by a test\nname,value\na,0.1235\nb,0.0000\n"
    assert read_csv(path) == (["name", "value"], [["a", "0.1235"], ["b", "0.0000"]])


def test_csv_refuses_nan_and_leaves_no_file(tmp_path):
    with pytest.raises(ValueError, match="NaN"):
        write_csv(tmp_path / "t.csv", ["v"], [[np.nan]])
    assert list(tmp_path.iterdir()) == []


def test_figures_are_byte_identical(tmp_path):
    fig, ax = plt.subplots()
    ax.plot([0, 1, 2], [1, 0, 1])
    a = save_figure(fig, tmp_path / "a.png").read_bytes()
    b = save_figure(fig, tmp_path / "b.png").read_bytes()
    plt.close(fig)
    assert hashlib.sha256(a).digest() == hashlib.sha256(b).digest()


def _namespace(**values):
    ns = {"__annotations__": {"step_pu": float, "n_seeds": int, "fast": bool, "output_dir": str}}
    ns.update(step_pu=0.6, n_seeds=20, fast=False, output_dir="x")
    ns.update(values)
    return ns


def test_parameters_ok_and_int_for_float():
    check_parameters(_namespace(step_pu=1), {"n_seeds": (lambda v: v >= 1, ">= 1")})


@pytest.mark.parametrize("values,message", [
    ({"step_pu": "abc"}, "'step_pu' must be a finite number"),
    ({"step_pu": float("nan")}, "'step_pu' must be a finite number"),
    ({"n_seeds": 2.5}, "'n_seeds' must be an integer"),
    ({"fast": "yes"}, "'fast' must be true or false"),
    ({"n_seeds": True}, "'n_seeds' must be an integer"),
    ({"n_seeds": 0}, "'n_seeds' must be >= 1"),
])
def test_bad_parameters_name_the_parameter(values, message):
    with pytest.raises(ValueError, match=message):
        check_parameters(_namespace(**values), {"n_seeds": (lambda v: v >= 1, ">= 1")})


def test_markdown_table():
    from lfc.study.artefacts import markdown_table
    assert markdown_table(["a", "b"], [["x", 0.123456], [1, np.float64(2.0)]]) == (
        "| a | b |\n|---|---|\n| x | 0.1235 |\n| 1 | 2 |")
