"""Notebooks: committed files are clean, each runs in fast mode, outputs are deterministic;
plus the `python -m lfc._build run` machinery (atomic replace, failure clean-up) on a tiny
notebook generated here."""

import filecmp
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest
from jupyter_client.kernelspec import KernelSpecManager

from lfc._build import main, parse_value, run_notebook

REPO = Path(__file__).resolve().parents[1]
NOTEBOOKS = sorted((REPO / "notebooks").glob("*.ipynb"))
# The Makefile registers `lfc`; a bare checkout (or an IDE) may only have `python3`.
KERNEL = "lfc" if "lfc" in KernelSpecManager().find_kernel_specs() else "python3"


def _tagged_parameters(nb):
    return [c for c in nb.cells if "parameters" in c.get("metadata", {}).get("tags", [])]


def _files(directory: Path, pattern: str):
    return sorted(p for p in directory.glob(pattern) if p.is_file())


# --- committed notebooks ------------------------------------------------------------------


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_committed_notebook_is_clean(path):
    nb = nbformat.read(path, as_version=4)
    assert len(_tagged_parameters(nb)) == 1, "needs exactly one cell tagged 'parameters'"
    params = _tagged_parameters(nb)[0].source
    assert re.search(r"^output_dir\s*(:[^=]*)?=", params, re.M), "parameters must define output_dir"
    assert re.search(r"^fast\s*(:[^=]*)?=", params, re.M), "parameters must define fast"
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            assert cell.get("outputs", []) == [], f"cell {i} has stored outputs"
            assert cell.get("execution_count") is None, f"cell {i} has an execution count"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_notebook_runs_fast_and_deterministically(path, tmp_path):
    first, second = tmp_path / "a", tmp_path / "b"
    assert run_notebook(path, first, fast=True, kernel_name=KERNEL, quiet=True)
    out = first / path.stem
    assert _files(out / "figures", "*"), "the notebook wrote no figure"
    tables = _files(out / "tables", "*.csv")
    assert tables, "the notebook wrote no table"

    assert run_notebook(path, second, fast=True, kernel_name=KERNEL, quiet=True)
    again = _files(second / path.stem / "tables", "*.csv")
    assert [p.name for p in again] == [p.name for p in tables]
    for a, b in zip(tables, again):
        assert a.read_bytes() == b.read_bytes(), f"{a.name} differs between two runs"


# --- the run machinery on a throwaway notebook ----------------------------------------------

_BODY = '''
import pathlib
out = pathlib.Path(output_dir)
(out / "figures").mkdir(parents=True, exist_ok=True)
(out / "tables").mkdir(parents=True, exist_ok=True)
(out / "figures" / "fig.png").write_bytes(b"\\x89PNG fake " + str(value).encode())
rows = [f"{k},{(k * value) ** 0.5:.6f}" for k in range(5)]
(out / "tables" / "table.csv").write_text("# comment\\nk,root\\n" + "\\n".join(rows) + "\\n")
(out / "tables" / "fast.csv").write_text(f"fast\\n{fast}\\n")
if fail:
    raise RuntimeError("requested failure")
'''


@pytest.fixture
def tiny(tmp_path):
    """A throwaway notebook in tmp_path/notebooks/ with parameters output_dir, fast, value, fail."""
    nb = nbformat.v4.new_notebook()
    params = nbformat.v4.new_code_cell(
        'output_dir: str = "."\nfast: bool = False\nvalue: int = 1\nfail: bool = False'
    )
    params.metadata["tags"] = ["parameters"]
    nb.cells = [params, nbformat.v4.new_code_cell(_BODY)]
    nb.metadata["kernelspec"] = {"name": KERNEL, "display_name": KERNEL, "language": "python"}
    path = tmp_path / "notebooks" / "tiny.ipynb"
    path.parent.mkdir()
    nbformat.write(nb, path)
    return path


def _cli(*args, cwd):
    return subprocess.run(
        [sys.executable, "-m", "lfc._build", *args], cwd=cwd, capture_output=True, text=True
    )


def test_parse_value():
    assert parse_value("True") is True and parse_value("false") is False
    assert parse_value("3") == 3 and parse_value("0.5") == 0.5
    assert parse_value("[1, 2]") == [1, 2] and parse_value("two_area") == "two_area"


def test_run_success_replaces_build_dir(tiny, tmp_path, monkeypatch, capsys):
    build = tmp_path / "build"
    result = _cli("run", str(tiny), "--build-dir", str(build), "--kernel", KERNEL, cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert re.fullmatch(r"ok  notebooks/tiny\.ipynb  \d+\.\d s\n", result.stdout), result.stdout
    out = build / "tiny"
    assert (out / "figures" / "fig.png").read_bytes().endswith(b" 1")
    assert (out / "tiny.ipynb").is_file()  # the executed notebook
    assert (build / "tiny.stamp").is_file()
    executed = nbformat.read(out / "tiny.ipynb", as_version=4)
    assert any("injected-parameters" in c.metadata.get("tags", []) for c in executed.cells)

    (out / "stale.txt").write_text("from an older run")
    monkeypatch.chdir(tmp_path)
    status = main(["run", "notebooks/tiny.ipynb", "--build-dir", "build", "--fast",
                   "-p", "value", "4", "--kernel", KERNEL])
    assert status == 0, capsys.readouterr().err
    assert (out / "figures" / "fig.png").read_bytes().endswith(b" 4")
    assert (out / "tables" / "fast.csv").read_text() == "fast\nTrue\n"
    assert not (out / "stale.txt").exists()  # replaced whole, not merged
    assert sorted(p.name for p in build.iterdir()) == [".tmp", "tiny", "tiny.stamp"]
    assert list((build / ".tmp").iterdir()) == []  # no temp or trash directory left


def test_run_failure_leaves_no_output(tiny, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    build = tmp_path / "build"
    assert run_notebook(tiny, build, kernel_name=KERNEL, quiet=True)
    assert (build / "tiny").is_dir() and (build / "tiny.stamp").is_file()

    status = main(["run", "notebooks/tiny.ipynb", "--build-dir", "build", "-p", "fail", "True",
                   "--kernel", KERNEL])
    captured = capsys.readouterr()
    assert status != 0
    failed = [line for line in captured.err.splitlines() if line.startswith("FAILED")]
    assert len(failed) == 1, captured.err
    assert re.match(r"FAILED notebooks/tiny\.ipynb after \d+\.\d s: RuntimeError: requested failure",
                    failed[0])
    assert captured.out == ""
    assert not (build / "tiny").exists()  # the stale result is gone too
    assert not (build / "tiny.stamp").exists()
    assert list((build / ".tmp").iterdir()) == []
    assert (build / ".failed" / "tiny.ipynb").is_file()  # kept for inspection only


def test_run_missing_notebook_fails(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["run", "nope", "--build-dir", "build"]) == 1
    assert "FAILED nope" in capsys.readouterr().err
    assert not (tmp_path / "build").exists()


def test_run_twice_gives_identical_tables(tiny, tmp_path):
    assert run_notebook(tiny, tmp_path / "one", kernel_name=KERNEL, quiet=True)
    assert run_notebook(tiny, tmp_path / "two", kernel_name=KERNEL, quiet=True)
    cmp = filecmp.dircmp(tmp_path / "one" / "tiny" / "tables", tmp_path / "two" / "tiny" / "tables")
    assert cmp.left_only == cmp.right_only == [] and len(cmp.common_files) == 2
    _, mismatch, errors = filecmp.cmpfiles(cmp.left, cmp.right, cmp.common_files, shallow=False)
    assert mismatch == errors == []


def _run_real(args, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(REPO)
    build = tmp_path / "build"
    status = main(["run", *args, "--build-dir", str(build), "--fast", "--kernel", KERNEL])
    failed = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("FAILED")]
    assert status != 0 and len(failed) == 1
    assert not (build / Path(args[0]).stem).exists()  # nothing left for the paper
    return failed[0]


def test_bad_papermill_parameter_fails_before_computing(tmp_path, monkeypatch, capsys):
    # A negative droop is refused by the notebook's setup call, with one line that names the
    # parameter and the notebook.
    line = _run_real(["notebooks/ch2_power_system_stability.ipynb", "-p", "droop", "-3.0"],
                     tmp_path, monkeypatch, capsys)
    assert ("NotebookParameterError: ch2_power_system_stability parameter: droop: must be > 0.0, "
            "got -3.0") in line


def test_unknown_papermill_parameter_fails_the_build(tmp_path, monkeypatch, capsys):
    line = _run_real(["notebooks/ch4_imc_pem.ipynb", "-p", "n_seed", "3"],
                     tmp_path, monkeypatch, capsys)
    assert "unknown notebook parameter 'n_seed' of ch4_imc_pem" in line


def test_unknown_parameter_fails_under_plain_papermill(tmp_path):
    # papermill itself only warns about an undeclared parameter; the notebook's setup call
    # refuses it.
    import papermill
    from papermill.exceptions import PapermillExecutionError

    nb = REPO / "notebooks" / "ch2_power_system_stability.ipynb"
    with pytest.raises(PapermillExecutionError) as info:
        papermill.execute_notebook(str(nb), str(tmp_path / "out.ipynb"), kernel_name=KERNEL,
                                   parameters={"output_dir": str(tmp_path / "o"), "fast": True,
                                               "dropp": 3.0},
                                   cwd=str(nb.parent), progress_bar=False)
    assert info.value.ename == "NotebookParameterError"
    assert "ch2_power_system_stability parameter 'dropp': unknown parameter" in info.value.evalue


def test_missing_controller_name_fails_with_one_line(tmp_path, monkeypatch, capsys):
    line = _run_real(["notebooks/ch4_kalman_identifier.ipynb", "-p", "controller_name",
                      "mpc_pemm"], tmp_path, monkeypatch, capsys)
    assert ("NotebookParameterError: ch4_kalman_identifier parameter 'controller_name' = "
            "'mpc_pemm': ") in line and "controllers.mpc_pemm: no such controller" in line
