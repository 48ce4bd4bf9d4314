"""The one reader of ``data/published``: the thesis's tables, transcribed verbatim as CSV.

Each file has ``# key: value`` comment lines (source, notes), a header row and one row per
printed cell group. :func:`read_published` returns a :class:`PublishedTable`; its views give
the forms the notebooks compare against: :meth:`~PublishedTable.columns` (column -> values),
:meth:`~PublishedTable.lookup` (key columns -> number) and :meth:`~PublishedTable.rows`.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from pathlib import Path

__all__ = ["PublishedTable", "read_published", "published_path"]


def _number(text: str):
    try:
        return float(text)
    except ValueError:
        return text


@dataclass(frozen=True)
class PublishedTable:
    """A transcribed thesis table.

    Attributes
    ----------
    path : str
    header : list of str
    cells : list of list of str
        The rows as printed (strings; blank where the thesis prints nothing).
    meta : dict
        ``# key: value`` comment lines.
    """

    path: str
    header: list
    cells: list
    meta: dict

    def rows(self) -> list:
        """The rows, numbers as float and labels as str."""
        return [[_number(c) for c in row] for row in self.cells]

    def columns(self) -> dict:
        """``{column: [values]}``, numbers as float and labels as str."""
        return {h: [_number(r[i]) for r in self.cells] for i, h in enumerate(self.header)}

    def column(self, name: str) -> list:
        """One column (numbers as float); an unknown name raises naming the file."""
        if name not in self.header:
            raise KeyError(f"{self.path}: no column {name!r}; columns {self.header}")
        return self.columns()[name]

    def lookup(self, n_keys: int | None = None) -> dict:
        """``{(label, ...): value}``: the first ``n_keys`` columns (as printed) index the
        rest, one float when one column remains, else a list of floats. ``n_keys`` defaults
        to all columns but the last."""
        n = len(self.header) - 1 if n_keys is None else int(n_keys)
        out = {}
        for row in self.cells:
            values = [float(v) for v in row[n:]]
            out[tuple(row[:n])] = values[0] if len(values) == 1 else values
        return out


def published_path(published_dir, name: str) -> Path:
    """``published_dir/name``."""
    return Path(published_dir) / name


def read_published(path, name: str | None = None) -> PublishedTable:
    """Read one transcribed table: ``read_published(file)`` or
    ``read_published(directory, "table_4_1.csv")``.

    Raises
    ------
    ValueError
        One line naming the file when it is missing, not UTF-8, or has no header row.
    """
    path = Path(path) if name is None else published_path(path, name)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ValueError(f"{path}: published table not found") from None
    except (IsADirectoryError, UnicodeDecodeError) as exc:
        raise ValueError(f"{path}: cannot be read as a CSV table ({type(exc).__name__})") from None
    meta, body = {}, []
    for line in text.splitlines():
        if line.startswith("#"):
            key, _, value = line.lstrip("# ").partition(": ")
            meta.setdefault(key, []).append(value)
        elif line.strip():
            body.append(line)
    rows = [r for r in csv.reader(io.StringIO("\n".join(body) + "\n")) if r]
    if not rows:
        raise ValueError(f"{path}: no header row")
    width = len(rows[0])
    for k, row in enumerate(rows[1:], start=2):
        if len(row) != width:
            raise ValueError(f"{path}: row {k} has {len(row)} cells, the header {width}")
    return PublishedTable(str(path), rows[0], rows[1:], meta)
