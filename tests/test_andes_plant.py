"""AndesPlant: the IEEE 39-bus ANDES case in three areas behind lfc.sim.Plant.

Independent references: the droop law and the aggregated β (steady state without
supplementary control), one uninterrupted ANDES run (against the plant's chunked stepping),
the lossless line-flow formula (tie stiffness by finite differences), and the ACE definition.
Budget: one module-scoped plant and three short runs, about 20 s.
"""

from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import lfc
from lfc.control import PI
from lfc.network import (AndesPlant, GroupingFileError, default_code_cache, equivalent_system,
                         load_grouping, tie_stiffness)

pytest.importorskip("andes")
# andes 2.0.0's xlsx reader uses a pandas keyword that pandas deprecates; not ours to fix.
pytestmark = pytest.mark.filterwarnings("ignore:The inplace keyword")

ROOT = Path(__file__).resolve().parents[1]
GROUPING = ROOT / "data" / "systems" / "ieee39_three_area.toml"


@pytest.fixture(scope="module")
def plant():
    return AndesPlant(GROUPING)


def _grouping_text(**replace):
    text = GROUPING.read_text()
    for old, new in replace.items():
        assert old in text
        text = text.replace(old, new)
    return text


def test_grouping_of_the_issue_and_code_cache_in_build(plant):
    g = plant.grouping
    assert g.n_areas == 3 and set(map(frozenset, g.tie_lines)) == {
        frozenset(p) for p in ((1, 2), (3, 4), (14, 15), (16, 17))}
    assert sorted(b for buses in g.area_buses for b in buses) == list(range(1, 40))
    # 10 machines, each with a governor; 3 + 3 + 4 of them in the three areas
    assert np.bincount(plant.network_data.machine_area).tolist() == [3, 3, 4]
    assert (default_code_cache() / "__init__.py").is_file()
    assert default_code_cache().is_relative_to(ROOT / "build")


def test_pi_drives_every_ace_to_zero_after_a_step(plant):
    step = lfc.disturbance.step([0.8, 0.0, 0.4])
    trace = lfc.simulate(None, PI(3, sample_time=0.1), step, t_end=60.0, plant=plant)
    assert np.max(np.abs(trace.ace[-40:])) < 1e-3          # |ACE| < 0.1 MW over the last 2 s
    assert np.max(np.abs(trace.df[-40:])) < 1e-4
    # ACE recorded = ΔPtie + β Δf (3.11) with the aggregated β
    np.testing.assert_allclose(trace.ace, trace.dPtie + plant.bias * trace.df, atol=1e-12)
    # each area meets its own load (plus its share of the change in losses, < 5 %)
    np.testing.assert_allclose(trace.dPm[-1], [0.8, 0.0, 0.4], atol=0.05)


def test_steady_frequency_matches_the_aggregated_beta(plant):
    load = np.array([0.5, 0.5, 0.5])
    trace = lfc.simulate(None, None, lfc.disturbance.step(load), t_end=40.0, plant=plant)
    df = trace.df[-1]
    np.testing.assert_allclose(df, df.mean(), atol=1e-6)                  # one frequency
    expected = -load.sum() / plant.equivalent.natural_bias.sum()         # (3.22), N areas
    # Tolerance 5 %: the network's losses grow with the load (constant-power loads, no D).
    assert abs(df.mean() / expected - 1) < 0.05
    # the droop law per area, exactly: ΔPm_i = −Δf / R_i with 1/R_i = Σ_k 1/(R_k f0)
    np.testing.assert_allclose(trace.dPm[-1], -df.mean() / plant.equivalent.parameter("droop"),
                               rtol=1e-4)


def test_chunked_advancing_equals_one_long_run(plant, tmp_path, monkeypatch):
    monkeypatch.setenv("HOME", str(tmp_path))          # ANDES must not write to ~
    load = np.array([0.3, -0.2, 0.5])
    plant.reset()
    chunked = plant.advance(np.zeros(3), np.tile(load, (200, 1)))    # 200 one-step chunks
    other = AndesPlant(GROUPING)
    other.apply(control=np.zeros(3), load=load)
    ss = other.andes_system
    ss.TDS.config.tf = 200 * other.dt
    assert ss.TDS.run(no_summary=True)
    once = other.measure()
    np.testing.assert_allclose(chunked[-1, 2], once.df, atol=1e-10)
    np.testing.assert_allclose(chunked[-1, 3], once.dPtie, atol=1e-9)
    np.testing.assert_allclose(chunked[-1, 1], once.dPm, atol=1e-9)
    assert not (tmp_path / ".andes").exists()


def test_reruns_are_bit_identical(plant):
    runs = [lfc.simulate(None, PI(3, sample_time=0.1), lfc.disturbance.step([0.2, 0, 0]),
                         t_end=3.0, plant=plant) for _ in range(2)]
    assert np.array_equal(runs[0].df, runs[1].df) and np.array_equal(runs[0].u, runs[1].u)


def test_bad_arguments_fail_with_one_line(plant):
    with pytest.raises(TypeError, match="'grouping' parameter of AndesPlant"):
        AndesPlant(3)
    data = plant.network_data
    broken = type(data)(**{**data.__dict__, "droop": -data.droop})
    with pytest.raises(ValueError, match="'droop' of machine 0"):
        equivalent_system(broken)


def test_tie_stiffness_is_the_derivative_of_the_line_flow():
    va, vb, ta, tb, x = 1.03, 0.98, 0.21, -0.12, 0.0217
    flow = lambda d: va * vb * np.sin(d) / x                       # noqa: E731
    h = 1e-6
    numeric = (flow(ta - tb + h) - flow(ta - tb - h)) / (2 * h)
    assert tie_stiffness(va, vb, ta, tb, x) == pytest.approx(numeric, rel=1e-8)
    with pytest.raises(ValueError, match="'reactance'"):
        tie_stiffness(1, 1, 0, 0, 0.0)


@pytest.mark.parametrize("replace, field", [
    ({"buses = [2, 3, 17": "buses = [1, 2, 3, 17"}, r"area\[1\]\.buses: bus 1 is also in area\[0\]"),
    ({"[3, 4], [14, 15]": "[3, 4], [3, 18], [14, 15]"}, r"tie_lines\.lines\[2\]: line 3-18 lies"),
    ({"[16, 17]]": "[16, 17], [9, 2]]"}, r"tie_lines\.lines\[4\]"),
    ({"dt = 0.05": "dt = -1.0"}, r"network\.dt"),
])
def test_bad_groupings_are_refused_with_one_line(tmp_path, replace, field):
    path = tmp_path / "bad.toml"
    path.write_text(_grouping_text(**replace))
    with pytest.raises(GroupingFileError, match=field) as info:
        AndesPlant(path)
    message = str(info.value)
    assert "\n" not in message and str(path) in message


def test_groupings_that_do_not_fit_the_case_are_refused(plant, tmp_path):
    ss = plant.andes_system
    buses, lines = ss.Bus.idx.v, list(zip(ss.Line.bus1.v, ss.Line.bus2.v))
    cases = [
        ({"[16, 17]]": "[16, 17], [2, 4]]"}, r"tie_lines\.lines\[4\]: case .* has no line 2-4"),
        ({"[3, 4], ": ""}, r"tie_lines\.lines: line 3-4 joins areas 1 and 2 but is not listed"),
        ({"37, 38]": "37, 38, 40]"}, r"area\[0\]\.buses: bus 40 is not in case"),
        ({"30, 37, 38]": "30, 37]"}, r"area: bus 38 .* is in no area"),
    ]
    for k, (replace, field) in enumerate(cases):
        path = tmp_path / f"bad{k}.toml"
        path.write_text(_grouping_text(**replace))
        try:
            grouping = load_grouping(path)
        except GroupingFileError as exc:      # some are caught by the file check already
            assert "\n" not in str(exc)
            continue
        with pytest.raises(GroupingFileError, match=field) as info:
            grouping.check_against(buses, lines)
        assert "\n" not in str(info.value) and str(path) in str(info.value)


@settings(max_examples=20, deadline=None)
@given(data=st.data())
def test_any_bus_put_in_a_second_area_is_refused(data, tmp_path_factory):
    grouping = load_grouping(GROUPING)
    home = data.draw(st.sampled_from(range(grouping.n_areas)))
    bus = data.draw(st.sampled_from(grouping.area_buses[home]))
    other = data.draw(st.sampled_from([i for i in range(grouping.n_areas) if i != home]))
    text = GROUPING.read_text()
    listed = "buses = [" + ", ".join(map(str, grouping.area_buses[other])) + "]"
    assert listed in text
    path = tmp_path_factory.mktemp("prop") / "two_areas.toml"
    path.write_text(text.replace(listed, listed[:-1] + f", {bus}]"))
    first, second = sorted((home, other))
    with pytest.raises(GroupingFileError, match=rf"area\[{second}\]\.buses: bus {bus} is also "
                                               rf"in area\[{first}\]"):
        load_grouping(path)
