"""btsmc's modules import each other one way only: no import circles.

The graph is read from the source with `ast`: every `import` and `from ... import` of a btsmc
module, at module level and inside functions and methods alike (a function-level import that
closes a circle is still a circle, only a later one), but not those under
`if TYPE_CHECKING:` (never run). `from a.b import c` is an edge to the module `a.b.c` when there
is one, else to `a.b`; an edge to a module also reaches every package above it that is not above
the importer too (importing `btsmc.batch.api` runs `btsmc/batch/__init__.py` first). Imports by
name at run time (`importlib.import_module`, the lazy names of `btsmc/__init__.py`, the engine
plugins of btsmc/sweep/engines.py) are not in the graph.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from tests.helpers import ROOT

PACKAGE = ROOT / "btsmc"


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(PACKAGE.rglob("*.py"))}


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imported(tree: ast.AST, importer: str) -> set[str]:
    """The btsmc modules `tree` imports (see the module docstring)."""
    package = importer if MODULES[importer].name == "__init__.py" else importer.rpartition(".")[0]
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _is_type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                module = ".".join(base + ([node.module] if node.module else []))
            else:
                module = node.module or ""
            for a in node.names:
                full = f"{module}.{a.name}"
                found.add(full if full in MODULES else module)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    out = set()
    for name in found:
        while name and name not in MODULES:  # `import btsmc.x.y` of a name inside a module
            name = name.rpartition(".")[0]
        if not name or name == importer:
            continue
        out.add(name)
        parts = name.split(".")
        for k in range(1, len(parts)):  # the packages above it, unless above the importer too
            parent = ".".join(parts[:k])
            if not (importer == parent or importer.startswith(parent + ".")):
                out.add(parent)
    return out


def import_graph() -> dict[str, set[str]]:
    return {
        name: _imported(ast.parse(path.read_text(encoding="utf-8")), name)
        for name, path in MODULES.items()
    }


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Every strongly connected set of more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            part = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                part.append(w)
                if w == v:
                    break
            if len(part) > 1:
                out.append(sorted(part))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return out


def test_the_walker_sees_a_circle() -> None:
    """The check can fail: a made-up pair that imports each other is found."""
    graph = {"btsmc.a": {"btsmc.b"}, "btsmc.b": {"btsmc.a"}, "btsmc.c": {"btsmc.a"}}
    assert cycles(graph) == [["btsmc.a", "btsmc.b"]]


def test_the_walker_reads_function_level_imports() -> None:
    graph = import_graph()
    # btsmc/simulation.py imports the MCAP recorder inside `simulate` only
    assert "btsmc.recorders.mcap" in graph["btsmc.simulation"]
    assert "btsmc.batch.api" in graph["btsmc.sweep.batch_engine"]


@pytest.mark.parametrize(
    ("a", "b"),
    [
        ("btsmc.batch.api", "btsmc.sweep"),
        ("btsmc.compare.effects", "btsmc.compare.figures"),
        ("btsmc.scenario.core", "btsmc.scenario.load"),
    ],
)
def test_the_named_pairs_go_one_way(a: str, b: str) -> None:
    graph = import_graph()
    assert not (b in graph[a] and a in graph[b])


def test_no_import_circles() -> None:
    found = cycles(import_graph())
    assert found == [], "import circles among btsmc's modules:\n" + "\n".join(
        " <-> ".join(c) for c in found
    )
