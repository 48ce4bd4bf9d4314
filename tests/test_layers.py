"""The package's architecture as a tested statement: imports point one way and never cycle.

Layers, from the top: ``lfc.study`` (the thesis) → ``lfc.analysis``, ``lfc.control``,
``lfc.ident``, ``lfc.network`` → ``lfc.sim`` → ``lfc.model``. Every ``import`` of an ``lfc``
module, at module level or inside a function, is read from the source with :mod:`ast`.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "lfc"

#: Subpackages each layer may import (besides itself and the private helpers ``lfc._*``).
ALLOWED = {
    "model": set(),
    "sim": {"model"},
    "control": {"sim", "model"},
    "ident": {"sim", "model"},
    "analysis": {"sim", "model"},
    "network": {"sim", "model"},
    "study": {"analysis", "control", "ident", "network", "sim", "model"},
}


def _module_name(path: Path) -> str:
    parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """Absolute names of the lfc modules imported anywhere in ``path``."""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rsplit(".", 1)[0]
    out = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names if a.name.split(".")[0] == "lfc"}
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")
                base = base[:len(base) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "lfc":
                continue
            out.add(mod)
            # `from . import metrics` imports a submodule
            out |= {f"{mod}.{a.name}" for a in node.names
                    if (PACKAGE.parent / (mod + "." + a.name).replace(".", "/")).with_suffix(".py").exists()
                    or (PACKAGE.parent / (mod + "." + a.name).replace(".", "/")).is_dir()}
    return out


def _layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and not parts[1].startswith("_") and parts[1] in ALLOWED else None


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}
GRAPH = {m: {i for i in _imports(p) if i != m} for m, p in MODULES.items()}


@pytest.mark.parametrize("module", sorted(m for m in MODULES if _layer(m)))
def test_imports_point_down_the_layers(module):
    layer = _layer(module)
    wrong = sorted(i for i in GRAPH[module]
                   if _layer(i) and _layer(i) != layer and _layer(i) not in ALLOWED[layer])
    assert not wrong, f"{module} ({layer}) imports {wrong}; allowed: {sorted(ALLOWED[layer])}"


def test_library_never_imports_the_top_level_package():
    """Inside a layer, `import lfc` / `from lfc import x` would make every layer depend on all."""
    offenders = sorted(m for m in MODULES if _layer(m) and "lfc" in GRAPH[m])
    assert not offenders


def _find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """A cycle of ``graph`` as a list of modules, or None (depth-first search)."""
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for d in sorted(graph.get(m, ())):
            if d.startswith(m + ".") or m.startswith(d + "."):
                continue  # a package and its own submodules
            if state.get(d) == 1:
                return stack[stack.index(d):] + [d]
            if d not in state:
                found = visit(d)
                if found:
                    return found
        stack.pop()
        state[m] = 2
        return None

    for m in sorted(graph):
        if m not in state:
            found = visit(m)
            if found:
                return found
    return None


def test_no_import_cycle():
    """Module-level and local imports alike; an edge to a package counts (it runs __init__)."""
    known = {m: {i for i in deps if i in MODULES} for m, deps in GRAPH.items()}
    cycle = _find_cycle(known)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_checker_is_not_vacuous():
    """The reader finds relative imports in the real files, and the search finds a cycle."""
    assert "lfc.model.system" in GRAPH["lfc.sim.plant"]
    assert "lfc.sim.plant" in GRAPH["lfc.control.base"]
    assert any(i.startswith("lfc.analysis") for i in GRAPH["lfc.study.cases"])
    assert _find_cycle({"a.x": {"b.y"}, "b.y": {"c.z"}, "c.z": {"a.x"}}) == ["a.x", "b.y", "c.z", "a.x"]
    assert _find_cycle({"a.x": {"b.y"}, "b.y": set()}) is None
