"""Deterministic writers for notebook artefacts: CSV tables and figures.

Running ``make paper`` twice must give identical tables, so numbers are written with a fixed
format, rows in a given order, and files are replaced atomically (temporary file + rename)
so a failure never leaves a half-written artefact.
"""

from __future__ import annotations

import csv
import io
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import numpy as np

__all__ = ["write_csv", "read_csv", "save_figure", "format_value", "show_table",
           "markdown_table", "format_interval", "Outputs", "setup_outputs"]


def format_value(value, fmt: str = ".4f") -> str:
    """Format one cell: floats with ``fmt``, ints and strings as they are, NaN refused."""
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not np.isfinite(value):
            if np.isinf(value):
                return "inf" if value > 0 else "-inf"
            raise ValueError("refusing to write NaN to a results table")
        text = format(float(value), fmt)
        return "0" + text[2:] if text.startswith("-0") and float(text) == 0 else text
    return str(value)


def _atomic_write(path: Path, data: bytes) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def write_csv(path, header, rows, fmt: str = ".4f", comments=()) -> Path:
    """Write a table as CSV with fixed number formatting, atomically.

    Parameters
    ----------
    path : path-like
    header : sequence of str
    rows : iterable of sequences
        Cell values; floats are written with ``fmt``.
    fmt : str or dict
        Format spec for floats, or a dict column name -> spec (default ".4f").
    comments : sequence of str
        Lines written first, each prefixed with ``# ``.
    """
    path = Path(path)
    header = list(header)
    buf = io.StringIO()
    for line in comments:
        buf.write(f"# {line}\n")
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        row = list(row)
        if len(row) != len(header):
            raise ValueError(f"{path.name}: row has {len(row)} cells, header has {len(header)}")
        cells = []
        for name, value in zip(header, row):
            spec = fmt.get(name, ".4f") if isinstance(fmt, dict) else fmt
            cells.append(format_value(value, spec))
        writer.writerow(cells)
    _atomic_write(path, buf.getvalue().encode("utf-8"))
    return path


def read_csv(path) -> tuple[list[str], list[list[str]]]:
    """Read a CSV written by :func:`write_csv` or in ``data/published``: (header, rows).

    Lines starting with ``#`` are comments and skipped.
    """
    with open(path, newline="", encoding="utf-8") as fh:
        lines = [ln for ln in fh if not ln.startswith("#") and ln.strip()]
    rows = list(csv.reader(lines))
    if not rows:
        raise ValueError(f"{path}: no header row")
    return rows[0], rows[1:]


def markdown_table(header, rows, fmt: str = ".4g") -> str:
    """A small table as markdown; floats formatted with ``fmt``, everything else with str."""
    def cell(v):
        return format(v, fmt) if isinstance(v, (float, np.floating)) else str(v)
    lines = ["| " + " | ".join(map(str, header)) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in rows]
    return "\n".join(lines)


def show_table(header, rows, fmt: str = ".4g") -> None:
    """Display :func:`markdown_table` in a notebook (printed outside Jupyter)."""
    text = markdown_table(header, rows, fmt)
    try:
        from IPython.display import Markdown, display
    except ImportError:  # pragma: no cover - IPython is part of the environment
        print(text)
        return
    display(Markdown(text))


def save_figure(fig, path, dpi: int = 150) -> Path:
    """Save a matplotlib figure deterministically (PNG without timestamps), atomically."""
    path = Path(path)
    buf = io.BytesIO()
    fmt = path.suffix.lstrip(".").lower() or "png"
    metadata = {"Software": None} if fmt == "png" else {"Date": None} if fmt in ("svg", "pdf") else None
    fig.savefig(buf, format=fmt, dpi=dpi, metadata=metadata, bbox_inches="tight")
    _atomic_write(path, buf.getvalue())
    return path


@dataclass(frozen=True)
class Outputs:
    """The output folders of one notebook run: ``figures/``, ``tables/``, ``traces/`` and
    ``timings/`` (wall times: machine-dependent, kept out of ``tables/``)."""

    root: Path
    figures: Path
    tables: Path
    traces: Path
    timings: Path

    def figure(self, fig, name: str) -> Path:
        """Save ``fig`` as ``figures/name`` (:func:`save_figure`)."""
        return save_figure(fig, self.figures / name)

    def table(self, name: str, header, rows, fmt=".4f", comments=(), *, show: bool = True,
              timing: bool = False):
        """Write ``tables/name`` (``timings/name`` when ``timing``) with :func:`write_csv`
        and display it; returns ``(header, rows)``."""
        write_csv((self.timings if timing else self.tables) / name, header, rows, fmt,
                  comments)
        if show:
            show_table(header, rows)
        return header, rows


def setup_outputs(output_dir) -> Outputs:
    """Create the output folders of a notebook under ``output_dir``."""
    root = Path(output_dir)
    out = Outputs(root, root / "figures", root / "tables", root / "traces", root / "timings")
    for d in (out.figures, out.tables, out.traces, out.timings):
        d.mkdir(parents=True, exist_ok=True)
    return out


def format_interval(interval, spec: str = ".4f") -> str:
    """Table cell ``"mean [low, high]"`` of an :class:`lfc.analysis.stats.Interval` (just
    the mean for one deterministic run)."""
    f = lambda x: format_value(float(x), spec)
    if interval.n == 1:
        return f(interval.mean)
    return f"{f(interval.mean)} [{f(interval.low)}, {f(interval.high)}]"
