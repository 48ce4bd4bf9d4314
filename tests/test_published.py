"""The one reader of data/published (lfc.study.published) against csv and the files'
own layout."""

import csv
from pathlib import Path

import pytest

from lfc.study.published import read_published

DATA = Path(__file__).resolve().parents[1] / "data" / "published"


@pytest.mark.parametrize("path", sorted(DATA.glob("*.csv")), ids=lambda p: p.name)
def test_reader_matches_csv_module(path):
    table = read_published(path)
    lines = [ln for ln in path.read_text().splitlines() if ln.strip() and not ln.startswith("#")]
    rows = list(csv.reader(lines))
    assert table.header == rows[0] and table.cells == rows[1:]
    assert "source" in table.meta


def test_views():
    t41 = read_published(DATA, "table_4_1.csv")
    cols = t41.columns()
    assert cols["controller"][0] in ("MPC", "IMC-MPC") and isinstance(cols["value"][0], float)
    lookup = t41.lookup()
    assert len(lookup) == 54 and all(isinstance(v, float) for v in lookup.values())
    t45 = read_published(DATA, "table_4_5.csv").lookup(3)
    assert all(len(v) == 3 for v in t45.values())
    with pytest.raises(KeyError, match="no column 'nope'"):
        t41.column("nope")


def test_bad_files_fail_with_one_line(tmp_path):
    with pytest.raises(ValueError, match="not found"):
        read_published(tmp_path / "missing.csv")
    (tmp_path / "bin.csv").write_bytes(b"\xff\xfe\x00")
    with pytest.raises(ValueError, match="cannot be read"):
        read_published(tmp_path / "bin.csv")
    (tmp_path / "ragged.csv").write_text("a,b\n1\n")
    with pytest.raises(ValueError, match="row 2 has 1 cells"):
        read_published(tmp_path / "ragged.csv")
    (tmp_path / "empty.csv").write_text("# only a comment\n")
    with pytest.raises(ValueError, match="no header"):
        read_published(tmp_path / "empty.csv")
