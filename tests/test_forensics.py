"""Chapter-3 forensics: the cell error, the columns against direct formulas, the readings
searched, and the search recovering a planted reading exactly."""

import csv
import math
import shutil

import numpy as np
import pytest

import lfc
from lfc.study import forensics as fz
from lfc.study.experiments import build_controller

from conftest import ROOT

FILE = ROOT / "data/experiments/ch3_forensics.toml"


@pytest.fixture(scope="module")
def config():
    return fz.load_forensics(FILE)


def test_cell_error_is_the_symmetric_relative_error():
    assert fz.cell_error(1.0, 1.0) == 0.0
    assert fz.cell_error(0.0, 0.0) == 0.0
    assert fz.cell_error(1.1, 1.0) == pytest.approx(0.1 / 1.05)
    assert fz.cell_error(1.0, 1.1) == pytest.approx(0.1 / 1.05)       # symmetric
    assert fz.cell_error(0.7, 0.0) == pytest.approx(2.0)               # a printed zero
    assert fz.cell_error(float("nan"), 0.5) == 2.0                      # undefined = worst


def test_columns_against_direct_formulas(config):
    system = config["system"]
    spec = config["experiment"]["controllers"]["pi"]
    trace = lfc.simulate(system, build_controller(system, spec), lfc.disturbance.step([0.6] * 3), 5.0)
    signals = config["axes"]["signal"]["values"]
    hz = fz.table_columns(trace, signals["df_hz"], 0.02, 0.0, 0.5, 50.0)
    pu = fz.table_columns(trace, signals["df_pu"], 0.02, 2.0, 0.5, 50.0)
    sigma = np.std(trace.df, axis=0, ddof=1)
    np.testing.assert_allclose(hz["sigma"], sigma, rtol=1e-12)
    np.testing.assert_allclose(hz["Cp"], 1.0 / (6 * sigma), rtol=1e-12)     # (0.5 + 0.5)/(6σ)
    np.testing.assert_allclose(hz["POR"], 1 + hz["F_B"] / 50.0, rtol=1e-12)
    np.testing.assert_allclose(hz["DR"], hz["F_C"] / hz["F_B"], rtol=1e-12)  # (3.32)
    np.testing.assert_allclose(hz["F_B"], np.max(np.abs(trace.df), axis=0), rtol=1e-12)
    np.testing.assert_allclose(pu["F_B"], 0.02 * hz["F_B"], rtol=1e-12)      # Hz -> pu of 50 Hz
    np.testing.assert_allclose(pu["Cp"], 2.0 / (6 * 0.02 * sigma), rtol=1e-12)


def test_readings_are_the_full_product_or_one_at_a_time(config):
    axes = config["axes"]
    names = ("signal", "step_split", "tie_scale")
    full = fz._readings(axes, names, fast=False)
    sizes = [len(axes[a]["values"]) for a in names]
    assert len(full) == math.prod(sizes)
    assert len({tuple(sorted(r.items())) for r in full}) == len(full)
    fast = fz._readings(axes, names, fast=True)
    assert len(fast) == 1 + sum(s - 1 for s in sizes)
    assert fast[0] == {a: next(iter(axes[a]["values"])) for a in names}


def test_search_recovers_a_planted_reading(config, tmp_path):
    first = fz.search(config, ROOT / "data/published", fast=True, tables=("3.3",))["3.3"]
    planted = next(r for r in first.ranking if r[1]["signal"] == "df_pu"
                   and r[1]["step_split"] == "each" and r[1]["capability"] == "limits"
                   and r[1]["proportional_gain"] == "0" and r[1]["tie_scale"] == "two_pi"
                   and r[1]["inertia"] == "two_h")
    published = tmp_path / "published"
    published.mkdir()
    with open(published / "table_3_3.csv", "w", newline="") as fh:
        writer = csv.writer(fh)
        writer.writerow(["area", "POR", "DR", "USL", "LSL", "sigma", "Cp"])
        for i in range(3):
            writer.writerow([i + 1, *(repr(float(planted[2][c][i])) for c in ("POR", "DR")),
                             0.5, -0.5, *(repr(float(planted[2][c][i])) for c in ("sigma", "Cp"))])
    found = fz.search(config, published, fast=True, tables=("3.3",))["3.3"]
    assert found.best[0] == 0.0
    assert found.best[1] == planted[1]
    assert [r[0] for r in found.ranking] == sorted(r[0] for r in found.ranking)
    assert found.primary[0] >= found.best[0]
    tables = fz.forensics_tables({"3.3": found}, config)
    (summary,) = tables["forensics_summary.csv"][1]
    assert summary[6] == 12 and "reproduces every cell" in summary[-1]


def test_bad_forensics_files_fail_with_one_line(tmp_path):
    text = FILE.read_text()
    bad = tmp_path / "bad.toml"
    shutil.copy(ROOT / "data/experiments/ch3.toml", tmp_path / "ch3.toml")
    (tmp_path / "systems").mkdir()
    bad.write_text(text.replace('system_file = "../systems/three_area.toml"',
                                f'system_file = "{ROOT / "data/systems/three_area.toml"}"')
                   .replace("band = 0.05", "band = 5"))
    with pytest.raises(fz.ForensicsFileError, match=r"axes\.settling_band\.values\.5%\.band: must be < 1") as info:
        fz.load_forensics(bad)
    assert "\n" not in str(info.value)
    with pytest.raises(ValueError, match="'tables' parameter of search"):
        fz.search(fz.load_forensics(FILE), ROOT / "data/published", tables=("3.9",))
