"""The package's imports form no circle, and the loop imports no private names.

The graph is read from the source with :mod:`ast`, so it counts every ``import`` the
interpreter can execute: at module level and inside functions and methods alike. Only
imports under ``if TYPE_CHECKING:`` are left out: they never run (they exist for the
type checker, and PEP 484 names them as the way to annotate across layers), so they
cannot make a module wait for another. Cycles are found as strongly connected
components (networkx), and the first tests check that the reader finds a circle that
hides in a function, so that the package's test can fail.
"""

from __future__ import annotations

import ast
from pathlib import Path

import networkx as nx
import pytest

SRC = Path(__file__).resolve().parents[1] / "src"


def _module_names(root: Path, package: str) -> dict[str, Path]:
    mods = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = list(path.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        mods[".".join(parts)] = path
    return mods


def _is_type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _imports(tree: ast.AST, module: str, is_package: bool) -> list[tuple[str, int, list[str]]]:
    """``(imported module, line, imported names)`` of every executable import."""
    base = module if is_package else module.rpartition(".")[0]
    found = []
    stack: list[ast.AST] = [tree]
    while stack:
        node = stack.pop()
        if isinstance(node, ast.If) and _is_type_checking(node):
            stack.extend(node.orelse)
            continue
        stack.extend(ast.iter_child_nodes(node))
        if isinstance(node, ast.Import):
            found += [(alias.name, node.lineno, []) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parts = base.split(".")
                parts = parts[: len(parts) - node.level + 1]
                target = ".".join(parts + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            found.append((target, node.lineno, [alias.name for alias in node.names]))
    return found


def import_graph(root: Path, package: str) -> nx.DiGraph:
    """Module -> module edges of ``package`` under ``root``: ``import a.b`` and ``from a.b
    import name`` are edges to ``a.b``; ``from a import b`` is an edge to module ``a.b``
    when there is one (Python runs ``a/__init__.py`` first either way, as for every
    import of a submodule, which this leaves out), else to ``a``."""
    mods = _module_names(root, package)
    graph = nx.DiGraph()
    graph.add_nodes_from(mods)
    for name, path in mods.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for target, line, names in _imports(tree, name, path.name == "__init__.py"):
            # `from a import b`: module a.b if there is one, else a name of module a
            subs = [f"{target}.{n}" for n in names if f"{target}.{n}" in mods]
            deps = subs + ([target] if len(subs) < len(names) or not names else [])
            for dep in deps:
                if dep in mods and dep != name:
                    graph.add_edge(name, dep, line=line)
    return graph


def circles(graph: nx.DiGraph) -> list[list[str]]:
    """Every group of modules that import each other, directly or through others."""
    return sorted(sorted(c) for c in nx.strongly_connected_components(graph) if len(c) > 1)


def _describe(graph: nx.DiGraph, group: list[str]) -> str:
    edges = graph.subgraph(group).edges(data="line")
    return "; ".join(f"{a} -> {b} (line {line})" for a, b, line in sorted(edges))


def _write(root: Path, files: dict[str, str]) -> None:
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")


def test_the_reader_finds_a_circle_hidden_in_a_function(tmp_path: Path) -> None:
    _write(
        tmp_path,
        {
            "pkg/__init__.py": "",
            "pkg/low.py": "def f():\n    from pkg.high import g\n    return g\n",
            "pkg/high.py": "from pkg import low\n\ndef g():\n    return low\n",
            "pkg/sub/__init__.py": "",
            "pkg/sub/leaf.py": "from ..low import f\n",
        },
    )
    graph = import_graph(tmp_path, "pkg")
    assert circles(graph) == [["pkg.high", "pkg.low"]]
    assert graph.has_edge("pkg.sub.leaf", "pkg.low")  # relative imports are resolved


def test_the_reader_leaves_out_only_type_checking_imports(tmp_path: Path) -> None:
    _write(
        tmp_path,
        {
            "pkg/__init__.py": "",
            "pkg/a.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
            "    from pkg.b import B\nelse:\n    import pkg.c\n",
            "pkg/b.py": "import pkg.a\n",
            "pkg/c.py": "import pkg.a\n",
        },
    )
    graph = import_graph(tmp_path, "pkg")
    assert not graph.has_edge("pkg.a", "pkg.b")
    assert circles(graph) == [["pkg.a", "pkg.c"]]  # the else branch runs


def test_fuzzynav_has_no_import_circle() -> None:
    graph = import_graph(SRC, "fuzzynav")
    assert graph.number_of_nodes() > 40  # the package was read
    found = circles(graph)
    assert not found, "import circles: " + " | ".join(_describe(graph, g) for g in found)


@pytest.mark.parametrize(
    "module", ["fuzzynav.simulate", "fuzzynav.sim.simulator", "fuzzynav.sim.batch"]
)
def test_the_loop_imports_no_private_name_of_another_module(module: str) -> None:
    path = _module_names(SRC, "fuzzynav")[module]
    tree = ast.parse(path.read_text(encoding="utf-8"))
    private = [
        f"{node.module}.{alias.name} (line {node.lineno})"
        for node in ast.walk(tree)
        if isinstance(node, ast.ImportFrom)
        for alias in node.names
        if alias.name.startswith("_") and alias.name != "__version__"
    ]
    assert not private, f"{module} imports private names: {private}"
