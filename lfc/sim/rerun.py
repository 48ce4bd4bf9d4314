"""Rerun (``.rrd``) recordings of simulation traces, and reading them back.

:func:`write_rrd` logs every per-area signal of a :class:`lfc.sim.Trace` as a scalar
time series on the ``"time"`` timeline (a duration timeline in seconds), one entity per
area, plus the controller's extra series and the run metadata, with a default blueprint
of one time-series view per signal group. :func:`read_rrd` reads the scalar series of a
recording back into arrays, which is what the tests compare (``.rrd`` bytes are not
deterministic: they contain random row and chunk ids).

Entity paths (``<n>`` is the 1-based area number)::

    frequency/df/area<n>      governor/dPg/area<n>      mechanical/dPm/area<n>
    tie_line/dPtie/area<n>    ace/area<n>               control/u/area<n>
    load/dPL/area<n>          extras/<name>/<label>     metadata (text document, static)

Rerun stores duration timelines as integer nanoseconds, so the times read back are the
written times rounded to the nearest nanosecond. Scalars are stored as float64 and read
back exactly.
"""

from __future__ import annotations

import dataclasses
import json
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from .._validation import require
from .signals import SIGNALS

__all__ = ["write_rrd", "read_rrd", "read_rrd_metadata", "SIGNAL_ENTITIES", "TIMELINE"]

#: Name of the rerun timeline carrying simulation time [s].
TIMELINE = "time"

#: Signal name -> (entity-path prefix, group origin). Areas are appended as ``area<n>``.
SIGNAL_ENTITIES: dict[str, tuple[str, str]] = {
    "df": ("frequency/df", "frequency"),
    "dPg": ("governor/dPg", "governor"),
    "dPm": ("mechanical/dPm", "mechanical"),
    "dPtie": ("tie_line/dPtie", "tie_line"),
    "ace": ("ace", "ace"),
    "u": ("control/u", "control"),
    "dPL": ("load/dPL", "load"),
}

_METADATA_ENTITY = "metadata"
# Metadata keys shown first in the text document, the rest follow in sorted order.
_METADATA_FIRST = ("system", "controller", "disturbance", "seeds")


def _time_column(rr, t: np.ndarray):
    # Round to whole nanoseconds ourselves: rerun's float path truncates (t * 1e9), which
    # would turn 0.3 s = 299999999.99... ns into 299999999 ns.
    ns = np.rint(np.asarray(t, dtype=float) * 1e9).astype(np.int64)
    return rr.TimeColumn(TIMELINE, duration=ns.astype("timedelta64[ns]"))


def _jsonable(value: Any) -> Any:
    """Best-effort conversion of metadata values to JSON-compatible objects."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _jsonable(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Path):
        return str(value)
    if value is None or isinstance(value, (bool, int, float, str)):
        return value
    return repr(value)


def _metadata_markdown(metadata: dict[str, Any]) -> str:
    keys = [k for k in _METADATA_FIRST if k in metadata]
    keys += sorted(k for k in metadata if k not in _METADATA_FIRST)
    ordered = {k: _jsonable(metadata[k]) for k in keys}
    body = json.dumps(ordered, indent=2, ensure_ascii=False, allow_nan=True)
    return f"# Run metadata\n\n```json\n{body}\n```\n"


def _blueprint(rrb, extras: list[str]):
    views = [
        rrb.TimeSeriesView(origin=f"/{origin}", name=f"{SIGNALS[name][0]} [{SIGNALS[name][1]}]")
        for name, (_, origin) in SIGNAL_ENTITIES.items()
    ]
    views += [rrb.TimeSeriesView(origin=f"/extras/{name}", name=f"extras: {name}") for name in extras]
    return rrb.Blueprint(
        rrb.Horizontal(
            rrb.Grid(*views),
            rrb.TextDocumentView(origin=f"/{_METADATA_ENTITY}", name="metadata"),
            column_shares=[4, 1],
        ),
        collapse_panels=False,
    )


def write_rrd(trace, path, *, application_id: str = "lfc") -> None:
    """Write a simulation trace to a rerun ``.rrd`` file with a default blueprint.

    The signals of eqs. (3.10)-(3.17) (Δf, ΔPg, ΔPm, ΔPtie, ACE, ΔPc, ΔPL) are logged
    column-wise (one ``send_columns`` call per area and signal) on the ``"time"``
    duration timeline, the extra series under ``extras/<name>/<label>`` on their own
    time bases, and ``trace.metadata`` as a static markdown text document. The file is
    written to a temporary file in the destination directory and renamed into place,
    so a failure never leaves a partial ``.rrd`` at ``path``.

    Parameters
    ----------
    trace : lfc.sim.Trace
        The trace to write.
    path : str or path-like
        Destination file; its directory must exist. An existing file is replaced.
    application_id : str, default "lfc"
        Rerun application id of the recording.

    Raises
    ------
    TypeError
        If ``trace`` is not a Trace or ``application_id`` is not a string.
    FileNotFoundError
        If the destination directory does not exist.
    """
    import rerun as rr
    import rerun.blueprint as rrb

    # Structural check, so that this module does not import the Trace that calls it.
    if not all(isinstance(getattr(trace, name, None), np.ndarray) for name in ("t", *SIGNALS)):
        raise TypeError(
            f"The 'trace' parameter of write_rrd must be an lfc.sim.Trace. "
            f"Got {type(trace).__name__} instead."
        )
    require(isinstance(application_id, str) and bool(application_id), "application_id",
            "write_rrd", "a non-empty str", application_id)
    path = Path(path)
    directory = path.parent if str(path.parent) else Path(".")
    if not directory.is_dir():
        raise FileNotFoundError(
            f"The 'path' parameter of write_rrd must be in an existing directory. "
            f"Got {str(path)!r}, whose directory does not exist."
        )
    t = np.asarray(trace.t, dtype=float).reshape(-1)
    for name in SIGNALS:
        values = np.asarray(trace.signal(name))
        if values.ndim != 2 or values.shape[0] != len(t):
            raise ValueError(
                f"The '{name}' signal of the trace must have shape (n_steps, n_areas) = "
                f"({len(t)}, n_areas). Got {values.shape} instead."
            )

    fd, tmp_name = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=directory)
    mask = os.umask(0)
    os.umask(mask)
    os.fchmod(fd, 0o666 & ~mask)  # mkstemp creates 0600; the .rrd gets a normal file's mode
    os.close(fd)
    tmp = Path(tmp_name)
    rec = rr.RecordingStream(application_id, send_properties=True)
    try:
        rec.save(tmp, default_blueprint=_blueprint(rrb, list(trace.extras)))
        times = _time_column(rr, t)
        for name, (prefix, _) in SIGNAL_ENTITIES.items():
            values = np.asarray(trace.signal(name), dtype=np.float64)
            for area in range(values.shape[1]):
                rec.send_columns(
                    f"{prefix}/area{area + 1}",
                    indexes=[times],
                    columns=rr.Scalars.columns(scalars=values[:, area]),
                )
        for name, series in trace.extras.items():
            series_times = _time_column(rr, series.t)
            for column, label in enumerate(series.labels):
                rec.send_columns(
                    f"extras/{name}/{rr.escape_entity_path_part(str(label))}",
                    indexes=[series_times],
                    columns=rr.Scalars.columns(scalars=series.values[:, column].astype(np.float64)),
                )
        rec.log(
            _METADATA_ENTITY,
            rr.TextDocument(_metadata_markdown(trace.metadata), media_type=rr.MediaType.MARKDOWN),
            static=True,
        )
        rec.flush()
        rec.disconnect()  # closes the file sink: the footer is written before the rename
        os.replace(tmp, path)
    except BaseException:
        try:
            rec.disconnect()
        finally:
            tmp.unlink(missing_ok=True)
        raise


def _scalar_batches(path):
    """Yield (entity path, times [s], values) for every scalar chunk of the recording."""
    import pyarrow as pa
    from rerun.chunk import RrdReader

    for chunk in RrdReader(path).stream():
        if chunk.is_static or TIMELINE not in chunk.timeline_names:
            continue
        batch = chunk.to_record_batch()
        if "Scalars:scalars" not in batch.schema.names:
            continue
        time_col = batch.column(TIMELINE).cast(pa.int64())
        scalars = batch.column("Scalars:scalars")
        lengths = scalars.value_lengths().to_numpy(zero_copy_only=False)
        if np.any(lengths != 1):
            raise ValueError(
                f"Entity {chunk.entity_path!r} in {str(path)!r} has rows with other than one "
                "scalar; read_rrd only reads one scalar per row."
            )
        values = scalars.flatten().to_numpy(zero_copy_only=False).astype(np.float64)
        times = time_col.to_numpy(zero_copy_only=False).astype(np.int64)
        yield chunk.entity_path.lstrip("/"), times, values


def read_rrd(path) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Read the scalar time series of an ``.rrd`` recording written by :func:`write_rrd`.

    Parameters
    ----------
    path : str or path-like
        The recording.

    Returns
    -------
    dict of str to (ndarray, ndarray)
        Entity path (without leading ``/``, e.g. ``"frequency/df/area1"``) to
        ``(times, values)``: times in seconds (float64, the nanosecond grid of the
        ``"time"`` timeline) and float64 values, both (n_samples,) and sorted by time.
    """
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(
            f"The 'path' parameter of read_rrd must be an existing file. Got {str(path)!r} instead."
        )
    parts: dict[str, list[tuple[np.ndarray, np.ndarray]]] = {}
    for entity, times, values in _scalar_batches(path):
        parts.setdefault(entity, []).append((times, values))
    out = {}
    for entity, pieces in parts.items():
        times = np.concatenate([p[0] for p in pieces])
        values = np.concatenate([p[1] for p in pieces])
        order = np.argsort(times, kind="stable")  # chunks may come in any order
        out[entity] = (times[order] / 1e9, values[order])
    return out


def read_rrd_metadata(path) -> str:
    """The run-metadata text document of a recording written by :func:`write_rrd`.

    Returns
    -------
    str
        The markdown text (a JSON block of ``trace.metadata``); ``""`` if absent.
    """
    from rerun.chunk import RrdReader

    for chunk in RrdReader(Path(path)).stream():
        if chunk.entity_path.lstrip("/") != _METADATA_ENTITY:
            continue
        batch = chunk.to_record_batch()
        if "TextDocument:text" in batch.schema.names:
            texts = batch.column("TextDocument:text").flatten().to_pylist()
            if texts:
                return texts[-1]
    return ""
