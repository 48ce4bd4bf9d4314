"""Build pipeline behind the Makefile: notebooks -> build/<stem>/ -> paper/generated -> paper.pdf.

Run as ``python -m lfc._build <command>``:

``run NOTEBOOK --build-dir build [--fast] [-p key value ...] [--kernel lfc]``
    Execute one notebook with papermill in ``notebooks/`` (its own directory), with the
    parameter ``output_dir`` set to a fresh ``build/.tmp/<stem>``. On success that
    directory (figures/, tables/, traces/ as the notebook writes them, plus the executed
    ``<stem>.ipynb``) atomically replaces ``build/<stem>/`` and ``build/<stem>.stamp`` is
    written. On failure nothing of the notebook is left in ``build/`` (a stale
    ``build/<stem>/`` and its stamp are removed too, so the paper cannot pick up old
    results); the executed notebook, with the traceback, is kept as
    ``build/.failed/<stem>.ipynb`` for inspection, and the exit status is 1.
``collect --build-dir build --paper-dir paper``
    Copy ``build/<stem>/figures``, ``tables`` and ``timings`` (wall times, machine-dependent) of every built notebook into
    ``paper/generated/<stem>/``, replacing ``paper/generated`` atomically.
``pdf --paper paper/paper.typ --out paper/paper.pdf [--root .]``
    Compile the paper with the typst compiler (Python package), with the repository root
    as typst root so the paper can read ``/data/published/*.csv``. The PDF is written to a
    temporary file and renamed into place. ``SOURCE_DATE_EPOCH``, if set, fixes the PDF
    creation date (the Makefile sets it to the last commit time).
"""

from __future__ import annotations

import argparse
import ast
import os
import shutil
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

__all__ = ["run_notebook", "collect", "compile_pdf", "parse_value", "main"]

#: Kernel registered by the Makefile (``ipykernel install --sys-prefix --name lfc``).
DEFAULT_KERNEL = "lfc"
TMP_DIR = ".tmp"
FAILED_DIR = ".failed"


def parse_value(text: str) -> Any:
    """Parse a ``-p key value`` value like papermill's CLI: Python literal, else the string.

    ``True``/``true`` -> True, ``3`` -> 3, ``0.5`` -> 0.5, ``[1, 2]`` -> [1, 2], ``abc`` -> "abc".
    """
    lowered = text.strip().lower()
    if lowered in ("true", "false"):
        return lowered == "true"
    if lowered in ("none", "null"):
        return None
    try:
        return ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return text


def _display(path: Path) -> str:
    """Path relative to the working directory when below it, for short messages."""
    try:
        return str(Path(path).resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return str(path)


def _rmtree(path: Path) -> None:
    if path.is_dir() and not path.is_symlink():
        shutil.rmtree(path)
    elif path.exists() or path.is_symlink():
        path.unlink()


def _replace_dir(new: Path, final: Path, trash_parent: Path) -> None:
    """Move directory ``new`` to ``final``, replacing any old ``final`` with two renames.

    The old directory is first renamed to a trash name (same filesystem), then ``new`` is
    renamed into place, then the trash is deleted: ``final`` is at every moment either the
    complete old or the complete new directory (absent only between the two renames).
    """
    trash_parent.mkdir(parents=True, exist_ok=True)
    trash = Path(tempfile.mkdtemp(prefix=f"{final.name}.trash-", dir=trash_parent))
    trash.rmdir()  # only the unique name is needed
    if final.exists():
        os.rename(final, trash)
    try:
        os.rename(new, final)
    except BaseException:
        if trash.exists() and not final.exists():
            os.rename(trash, final)  # put the old one back
        raise
    _rmtree(trash)


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _write_atomic(path: Path, data: bytes) -> None:
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        os.fchmod(fd, 0o666 & ~_umask())  # mkstemp creates 0600; give a normal file's mode
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _summary(exc: BaseException) -> str:
    """One line describing a notebook failure."""
    from papermill.exceptions import PapermillExecutionError

    if isinstance(exc, PapermillExecutionError):
        text = f"{exc.ename}: {exc.evalue} (cell In [{exc.exec_count}])"
    else:
        text = f"{type(exc).__name__}: {exc}"
    return " ".join(text.split())


def _resolve_notebook(notebook: str | Path) -> Path:
    path = Path(notebook)
    if path.suffix != ".ipynb" and not path.exists():
        path = Path("notebooks") / f"{path.name}.ipynb"
    if not path.is_file():
        raise FileNotFoundError(
            f"The 'notebook' argument of run must be an existing .ipynb file or the stem of "
            f"one in notebooks/. Got {str(notebook)!r} instead."
        )
    return path


def _check_parameters(notebook: Path, params: dict) -> None:
    """Refuse a parameter the notebook's ``parameters`` cell does not declare (papermill
    itself only warns), with one line naming it, before a kernel is started."""
    import papermill

    declared = list(papermill.inspect_notebook(str(notebook)))
    unknown = sorted(set(params) - set(declared))
    if unknown:
        raise ValueError(f"unknown notebook parameter {unknown[0]!r} of {notebook.stem}; it "
                         f"declares {sorted(declared)}")


def run_notebook(
    notebook: str | Path,
    build_dir: str | Path = "build",
    *,
    parameters: dict[str, Any] | None = None,
    fast: bool = False,
    kernel_name: str = DEFAULT_KERNEL,
    quiet: bool = False,
) -> bool:
    """Execute a notebook into ``build_dir/<stem>/`` atomically (the ``run`` command).

    Parameters
    ----------
    notebook : str or path-like
        The ``.ipynb`` file, or the stem of one in ``notebooks/``.
    build_dir : str or path-like, default "build"
        Build directory; created if missing.
    parameters : dict, optional
        Extra papermill parameters; ``output_dir`` is always set by this function.
    fast : bool, default False
        Pass ``fast=True`` to the notebook (shorter simulations, for tests).
    kernel_name : str, default "lfc"
        Jupyter kernel to run the notebook in.
    quiet : bool, default False
        Do not print the one-line ``ok``/``FAILED`` message.

    Returns
    -------
    bool
        True on success, False if the notebook raised (the failure is reported on stderr).
    """
    notebook = _resolve_notebook(notebook)  # before the slow papermill import

    import papermill

    stem = notebook.stem
    build_dir = Path(build_dir).resolve()
    tmp_root = build_dir / TMP_DIR
    tmp = tmp_root / stem
    final = build_dir / stem
    stamp = build_dir / f"{stem}.stamp"
    failed = build_dir / FAILED_DIR / f"{stem}.ipynb"

    _rmtree(tmp)
    tmp.mkdir(parents=True)
    failed.unlink(missing_ok=True)
    params = dict(parameters or {})
    if fast:
        params["fast"] = True
    params["output_dir"] = str(tmp)
    executed = tmp / f"{stem}.ipynb"

    # The kernel inherits this environment: a non-interactive matplotlib backend and a
    # fixed hash seed keep figure and table bytes independent of the machine's session.
    os.environ.setdefault("MPLBACKEND", "Agg")
    os.environ.setdefault("PYTHONHASHSEED", "0")
    # Find the venv's own `lfc` kernel before any same-named one in ~/.local/share/jupyter.
    os.environ.setdefault("JUPYTER_PREFER_ENV_PATH", "1")

    start = time.perf_counter()
    try:
        _check_parameters(notebook, params)
        papermill.execute_notebook(
            str(notebook.resolve()),
            str(executed),
            parameters=params,
            kernel_name=kernel_name,
            language="python",  # notebooks without kernelspec metadata still parameterise
            cwd=str(notebook.resolve().parent),
            progress_bar=False,
            log_output=False,
            request_save_on_cell_execute=False,
            # Quiet kernel start-up: one console line per notebook.
            extra_arguments=["--IPKernelApp.log_level=ERROR"],
        )
    except Exception as exc:  # any failure of the notebook or of papermill itself
        elapsed = time.perf_counter() - start
        kept = ""
        if executed.is_file():
            failed.parent.mkdir(parents=True, exist_ok=True)
            os.replace(executed, failed)
            kept = f" [executed notebook: {_display(failed)}]"
        _rmtree(tmp)
        _rmtree(final)  # never let the paper pick up a stale result
        stamp.unlink(missing_ok=True)
        if not quiet:
            print(
                f"FAILED {_display(notebook)} after {elapsed:.1f} s: {_summary(exc)}{kept}",
                file=sys.stderr,
                flush=True,
            )
        return False
    except BaseException:  # KeyboardInterrupt: clean up, keep the previous result
        _rmtree(tmp)
        raise
    elapsed = time.perf_counter() - start
    _replace_dir(tmp, final, tmp_root)
    _write_atomic(stamp, f"{_display(notebook)}\n".encode())
    if not quiet:
        print(f"ok  {_display(notebook)}  {elapsed:.1f} s", flush=True)
    return True


def collect(
    build_dir: str | Path = "build",
    paper_dir: str | Path = "paper",
    *,
    stems: list[str] | None = None,
) -> list[str]:
    """Copy figures/ and tables/ of built notebooks into ``paper_dir/generated/<stem>/``.

    ``paper_dir/generated`` is rebuilt in a temporary directory and swapped in with
    renames, so it always holds one complete collection.

    Parameters
    ----------
    build_dir, paper_dir : str or path-like
        Build directory and paper directory (which must exist).
    stems : list of str, optional
        Notebooks to collect (the Makefile passes those in notebooks/, so results of a
        deleted notebook are not carried on); each must have been built. Default: every
        ``build_dir/<stem>/`` directory.

    Returns
    -------
    list of str
        The stems collected, sorted.
    """
    build_dir = Path(build_dir)
    paper_dir = Path(paper_dir)
    if not paper_dir.is_dir():
        raise FileNotFoundError(
            f"The 'paper_dir' argument of collect must be an existing directory. "
            f"Got {str(paper_dir)!r} instead."
        )
    if stems is None:
        stems = [] if not build_dir.is_dir() else [
            d.name for d in build_dir.iterdir() if d.is_dir() and not d.name.startswith(".")
        ]
    stems = sorted(set(stems))
    missing = [s for s in stems if not (build_dir / s).is_dir()]
    if missing:
        raise FileNotFoundError(
            f"collect: notebook(s) not built (no {build_dir}/<stem>/): {', '.join(missing)}"
        )
    final = paper_dir / "generated"
    tmp = Path(tempfile.mkdtemp(prefix=".generated.", suffix=".tmp", dir=paper_dir))
    try:
        for stem in stems:
            src = build_dir / stem
            for kind in ("figures", "tables", "timings"):
                dst = tmp / stem / kind
                if (src / kind).is_dir():
                    shutil.copytree(src / kind, dst)
                else:
                    dst.mkdir(parents=True)
        os.chmod(tmp, 0o777 & ~_umask())  # mkdtemp makes it 0700
        _replace_dir(tmp, final, paper_dir)
    except BaseException:
        _rmtree(tmp)
        raise
    return stems


def _repo_root(start: Path) -> Path:
    for candidate in [start, *start.parents]:
        if (candidate / "pyproject.toml").is_file():
            return candidate
    return Path.cwd().resolve()


def compile_pdf(paper: str | Path, out: str | Path, *, root: str | Path | None = None) -> Path:
    """Compile the typst paper to PDF atomically; ``root`` defaults to the repository root.

    Raises
    ------
    typst.TypstError
        If the paper does not compile (e.g. a referenced figure or table is missing).
    """
    import typst

    paper = Path(paper).resolve()
    out = Path(out).resolve()
    if not paper.is_file():
        raise FileNotFoundError(
            f"The 'paper' argument of pdf must be an existing .typ file. Got {str(paper)!r} instead."
        )
    root = Path(root).resolve() if root is not None else _repo_root(paper.parent)
    epoch = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    timestamp = int(epoch) if epoch else None
    pdf = typst.compile(str(paper), root=str(root), format="pdf", timestamp=timestamp)
    _write_atomic(out, pdf)
    return out


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="python -m lfc._build", description=__doc__.split("\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="execute one notebook into build/<stem>/")
    run.add_argument("notebook", help="notebooks/<stem>.ipynb or <stem>")
    run.add_argument("--build-dir", default="build")
    run.add_argument("--fast", action="store_true", help="pass fast=True to the notebook")
    run.add_argument("-p", "--parameter", nargs=2, action="append", default=[],
                     metavar=("KEY", "VALUE"), help="notebook parameter (Python literal or string)")
    run.add_argument("--kernel", default=DEFAULT_KERNEL, help="Jupyter kernel name (default: lfc)")

    col = sub.add_parser("collect", help="copy built figures/tables into paper/generated/")
    col.add_argument("--build-dir", default="build")
    col.add_argument("--paper-dir", default="paper")
    col.add_argument("--stems", nargs="*", default=None,
                     help="notebook stems to collect (default: every build/<stem>/)")

    pdf = sub.add_parser("pdf", help="compile the typst paper")
    pdf.add_argument("--paper", default="paper/paper.typ")
    pdf.add_argument("--out", default="paper/paper.pdf")
    pdf.add_argument("--root", default=None, help="typst root (default: the repository root)")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Command-line entry point; returns the exit status."""
    args = _parser().parse_args(argv)
    if args.command == "run":
        params = {key: parse_value(value) for key, value in args.parameter}
        if "output_dir" in params:
            print("FAILED: the output_dir parameter is set by the build, not by -p", file=sys.stderr)
            return 2
        try:
            ok = run_notebook(args.notebook, args.build_dir, parameters=params,
                              fast=args.fast, kernel_name=args.kernel)
        except FileNotFoundError as exc:
            print(f"FAILED {args.notebook}: {exc}", file=sys.stderr)
            return 1
        return 0 if ok else 1
    if args.command == "collect":
        try:
            stems = collect(args.build_dir, args.paper_dir, stems=args.stems)
        except FileNotFoundError as exc:
            print(f"FAILED collect: {exc}", file=sys.stderr)
            return 1
        print(f"ok  collected {len(stems)} notebook(s) into {_display(Path(args.paper_dir) / 'generated')}")
        return 0
    if args.command == "pdf":
        start = time.perf_counter()
        try:
            out = compile_pdf(args.paper, args.out, root=args.root)
        except Exception as exc:  # typst.TypstError carries the diagnostics
            message = " ".join(str(getattr(exc, "message", exc)).split())
            print(f"FAILED {args.paper}: {type(exc).__name__}: {message}", file=sys.stderr)
            diagnostic = getattr(exc, "diagnostic", "")
            if diagnostic:  # where in the .typ sources, as typst prints it
                print(diagnostic.rstrip(), file=sys.stderr)
            return 1
        print(f"ok  {_display(out)}  {time.perf_counter() - start:.1f} s")
        return 0
    return 2  # pragma: no cover - argparse rejects unknown commands


if __name__ == "__main__":
    sys.exit(main())
