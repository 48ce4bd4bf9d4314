"""Deterministic writers and the output folders of a notebook."""

import hashlib

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from lfc.study.artefacts import read_csv, save_figure, setup_outputs, write_csv  # noqa: E402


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


def test_outputs_create_folders_and_write(tmp_path):
    out = setup_outputs(tmp_path / "nb")
    assert sorted(p.name for p in (tmp_path / "nb").iterdir()) == [
        "figures", "tables", "timings", "traces"]
    out.table("t.csv", ["a"], [[1.5]], show=False)
    out.table("w.csv", ["a"], [[2]], show=False, timing=True)
    assert (out.tables / "t.csv").read_text() == "a\n1.5000\n"
    assert (out.timings / "w.csv").read_text() == "a\n2\n"


def test_markdown_table():
    from lfc.study.artefacts import markdown_table
    assert markdown_table(["a", "b"], [["x", 0.123456], [1, np.float64(2.0)]]) == (
        "| a | b |\n|---|---|\n| x | 0.1235 |\n| 1 | 2 |")
