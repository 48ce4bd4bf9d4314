"""Round trip of traces through rerun .rrd files (lfc._rerun)."""

import json
import os

import numpy as np
import pytest

import lfc
from lfc.control import PI
from lfc.sim.rerun import SIGNAL_ENTITIES, read_rrd, read_rrd_metadata, write_rrd
from lfc.sim import SIGNALS, Series, Trace


def _trace(seed=0, n_steps=401, n_areas=2, dt=0.05):
    rng = np.random.default_rng(seed)
    t = np.arange(n_steps) * dt  # 0.05 * k is mostly not a whole number of ns in binary
    signals = {name: rng.normal(size=(n_steps, n_areas)) for name in SIGNALS}
    extras = {
        "model/theta": Series(
            t=np.arange(0, n_steps * dt, 1.0),
            values=rng.normal(size=(int(np.ceil(n_steps * dt)), 3)),
            labels=["a1", "b1", "gain K"],
            unit="pu",
        )
    }
    metadata = {
        "system": "two_area",
        "controller": {"kind": "PI", "kp": np.float64(0.1), "ki": np.array([0.2, 0.3])},
        "disturbance": "step 0.01 pu in area 1 at t = 1 s",
        "seeds": {"noise": 7},
        "dt": dt,
    }
    return Trace(t, **signals, extras=extras, metadata=metadata)


def _ns_grid(t):
    # Rerun's duration timeline is integer nanoseconds: expected times are t rounded to 1 ns.
    return np.rint(np.asarray(t) * 1e9).astype(np.int64) / 1e9


def test_round_trip_signals_and_extras(tmp_path):
    trace = _trace()
    path = tmp_path / "run.rrd"
    write_rrd(trace, path)
    data = read_rrd(path)

    expected_paths = {
        f"{prefix}/area{a + 1}" for prefix, _ in SIGNAL_ENTITIES.values() for a in range(2)
    } | {"extras/model/theta/a1", "extras/model/theta/b1", r"extras/model/theta/gain\ K"}
    assert set(data) == expected_paths
    assert "frequency/df/area1" in data and "ace/area2" in data and "tie_line/dPtie/area1" in data

    for name, (prefix, _) in SIGNAL_ENTITIES.items():
        for a in range(2):
            times, values = data[f"{prefix}/area{a + 1}"]
            assert values.dtype == np.float64
            np.testing.assert_array_equal(values, trace.signal(name)[:, a])  # float64 stored: exact
            np.testing.assert_array_equal(times, _ns_grid(trace.t))
            assert np.max(np.abs(times - trace.t)) <= 1e-9

    series = trace.extras["model/theta"]
    times, values = data["extras/model/theta/b1"]
    np.testing.assert_array_equal(values, series.values[:, 1])
    np.testing.assert_array_equal(times, _ns_grid(series.t))
    np.testing.assert_array_equal(data[r"extras/model/theta/gain\ K"][1], series.values[:, 2])


def test_default_blueprint_is_stored(tmp_path):
    from rerun.chunk import RrdReader

    path = tmp_path / "run.rrd"
    write_rrd(_trace(), path, application_id="lfc-test")
    reader = RrdReader(path)
    assert [r.application_id for r in reader.recordings()] == ["lfc-test"]
    assert len(reader.blueprints()) == 1
    entities = {c.entity_path for c in reader.stream(store=reader.blueprints()[0])}
    views = {e for e in entities if e.startswith("/view/") and e.count("/") == 2}
    # one time-series view per signal group, one per extra, one text view for the metadata
    assert len(views) == len(SIGNAL_ENTITIES) + 1 + 1


def test_metadata_document(tmp_path):
    path = tmp_path / "run.rrd"
    write_rrd(_trace(), path, application_id="lfc-test")
    text = read_rrd_metadata(path)
    body = json.loads(text.split("```json\n", 1)[1].rsplit("```", 1)[0])
    assert list(body)[:4] == ["system", "controller", "disturbance", "seeds"]
    assert body["controller"] == {"kind": "PI", "kp": 0.1, "ki": [0.2, 0.3]}
    assert body["seeds"] == {"noise": 7}


def test_overwrite_replaces_contents(tmp_path):
    path = tmp_path / "run.rrd"
    write_rrd(_trace(seed=1), path)
    second = _trace(seed=2, n_steps=11, n_areas=1)
    write_rrd(second, path)
    data = read_rrd(path)
    assert len(data["frequency/df/area1"][0]) == 11
    assert "frequency/df/area2" not in data
    np.testing.assert_array_equal(data["load/dPL/area1"][1], second.dPL[:, 0])
    assert sorted(os.listdir(tmp_path)) == ["run.rrd"]


def test_missing_directory_raises_and_leaves_nothing(tmp_path):
    target = tmp_path / "missing" / "run.rrd"
    with pytest.raises(FileNotFoundError, match="'path' parameter of write_rrd"):
        write_rrd(_trace(), target)
    assert list(tmp_path.iterdir()) == []


def test_failure_midway_leaves_no_partial_file(tmp_path):
    trace = _trace()
    trace.extras["bad"] = Series(t=[0.0, 1.0], values=[[1.0], [2.0]], labels=["x"])
    trace.extras["bad"].values = np.array([["not", "numbers"]], dtype=object)  # fails on logging
    path = tmp_path / "run.rrd"
    path.write_bytes(b"previous")
    with pytest.raises(Exception):
        write_rrd(trace, path)
    assert sorted(os.listdir(tmp_path)) == ["run.rrd"]
    assert path.read_bytes() == b"previous"  # the old file is untouched


def test_rejects_non_trace(tmp_path):
    with pytest.raises(TypeError, match="'trace' parameter of write_rrd"):
        write_rrd({"t": [0.0]}, tmp_path / "x.rrd")
    with pytest.raises(ValueError, match="'df' signal"):
        bad = _trace()
        bad.df = bad.df[:-1]
        write_rrd(bad, tmp_path / "x.rrd")
    assert list(tmp_path.iterdir()) == []


def test_every_trace_signal_has_a_rerun_entity():
    # A signal added to Trace must also be recorded; the two tables must not drift apart.
    assert set(SIGNAL_ENTITIES) == set(SIGNALS)


def test_trace_repr_is_a_short_summary(three_area):
    trace = lfc.simulate(three_area, PI(three_area), lfc.disturbance.step([0.1, 0, 0]),
                         t_end=2.0)
    text = repr(trace)
    assert text == ("Trace(3 areas, 201 steps, t = 0..2 s, "
                    f"controller={trace.metadata['controller']!r})")
    assert "array" not in text and "\n" not in text
