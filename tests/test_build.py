"""lfc._build collect and pdf, and the paper's typst helpers (paper/lib.typ)."""

import shutil
from pathlib import Path

import pytest

from lfc._build import collect, compile_pdf, main

REPO = Path(__file__).resolve().parents[1]


def _built(build: Path, stem: str, tag: str) -> None:
    for kind, name in (("figures", "f.png"), ("tables", "t.csv")):
        (build / stem / kind).mkdir(parents=True, exist_ok=True)
        (build / stem / kind / name).write_text(f"{stem} {tag}")
    (build / stem / "traces").mkdir(exist_ok=True)
    (build / stem / "traces" / "run.rrd").write_text("not copied")


def test_collect_copies_figures_and_tables_only(tmp_path):
    build, paper = tmp_path / "build", tmp_path / "paper"
    paper.mkdir()
    _built(build, "ch2_a", "v1")
    _built(build, "ch3_b", "v1")
    (build / ".tmp" / "ch4_c").mkdir(parents=True)  # in-progress run: never collected
    assert collect(build, paper) == ["ch2_a", "ch3_b"]
    gen = paper / "generated"
    assert (gen / "ch2_a" / "figures" / "f.png").read_text() == "ch2_a v1"
    assert (gen / "ch3_b" / "tables" / "t.csv").read_text() == "ch3_b v1"
    assert not (gen / "ch2_a" / "traces").exists()
    assert sorted(p.name for p in gen.iterdir()) == ["ch2_a", "ch3_b"]

    # A second collection replaces the whole tree: stale files and stems disappear.
    (gen / "ch2_a" / "figures" / "stale.png").write_text("old")
    _built(build, "ch2_a", "v2")
    assert collect(build, paper, stems=["ch2_a"]) == ["ch2_a"]
    assert sorted(p.name for p in gen.iterdir()) == ["ch2_a"]
    assert sorted(p.name for p in (gen / "ch2_a" / "figures").iterdir()) == ["f.png"]
    assert (gen / "ch2_a" / "figures" / "f.png").read_text() == "ch2_a v2"
    assert sorted(p.name for p in paper.iterdir()) == ["generated"]  # no temp or trash left


def test_collect_unbuilt_stem_fails_and_keeps_previous(tmp_path, capsys):
    build, paper = tmp_path / "build", tmp_path / "paper"
    paper.mkdir()
    _built(build, "ch2_a", "v1")
    collect(build, paper)
    status = main(["collect", "--build-dir", str(build), "--paper-dir", str(paper),
                   "--stems", "ch2_a", "ch9_missing"])
    assert status == 1
    assert "ch9_missing" in capsys.readouterr().err
    assert (paper / "generated" / "ch2_a" / "figures" / "f.png").is_file()
    assert sorted(p.name for p in paper.iterdir()) == ["generated"]


_DOC = """#import "lib.typ": csv-rows, csv-table, side-by-side
#let rows = csv-rows("/data/t.csv")
// comment lines and blank lines are dropped; the header is the first row
#assert.eq(rows, (("area", "x"), ("1", "0.5"), ("2", "")))
#csv-table("/data/t.csv", caption: [A table.])
#side-by-side("/data/t.csv", "/data/t.csv", [Published vs reproduced.])
"""


@pytest.fixture
def typst_project(tmp_path):
    (tmp_path / "paper").mkdir()
    shutil.copy(REPO / "paper" / "lib.typ", tmp_path / "paper" / "lib.typ")
    (tmp_path / "data").mkdir()
    (tmp_path / "data" / "t.csv").write_text("# table: t\n# note: a, b\narea,x\n1,0.5\n\n2,\n")
    (tmp_path / "paper" / "paper.typ").write_text(_DOC)
    return tmp_path


def test_pdf_compiles_csv_helpers(typst_project, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1700000000")
    out = typst_project / "paper" / "paper.pdf"
    compile_pdf(typst_project / "paper" / "paper.typ", out, root=typst_project)
    first = out.read_bytes()
    assert first.startswith(b"%PDF-")
    compile_pdf(typst_project / "paper" / "paper.typ", out, root=typst_project)
    assert out.read_bytes() == first  # fixed SOURCE_DATE_EPOCH: byte-identical PDF
    assert sorted(p.name for p in out.parent.iterdir()) == ["lib.typ", "paper.pdf", "paper.typ"]


def test_pdf_missing_artefact_fails_without_output(typst_project, capsys):
    paper = typst_project / "paper" / "paper.typ"
    paper.write_text(_DOC + '#image("generated/ch9/figures/missing.png")\n')
    out = typst_project / "paper" / "paper.pdf"
    status = main(["pdf", "--paper", str(paper), "--out", str(out), "--root", str(typst_project)])
    assert status == 1
    assert "missing.png" in capsys.readouterr().err
    assert sorted(p.name for p in out.parent.iterdir()) == ["lib.typ", "paper.typ"]


def test_pdf_root_defaults_to_repository(typst_project):
    (typst_project / "pyproject.toml").write_text("")  # marks the repository root
    out = typst_project / "out.pdf"
    compile_pdf(typst_project / "paper" / "paper.typ", out)  # "/data/t.csv" found via the root
    assert out.read_bytes().startswith(b"%PDF-")
