"""The import graph of ``src/wallclimb``, read with ``ast`` from the source (nothing is imported).

Between subpackages every ``import`` and ``from ... import`` counts, wherever it stands (module
scope, inside a function, under ``TYPE_CHECKING``): a function-level import hides a cycle from the
interpreter, not from the design. Between modules, the imports that run at import time form no
cycle. The subpackages form layers, and each may import only the layers below it::

    cli
    studio, gym
    optimize
    simulation
    outputs
    control     (the one climbing controller: the laws, and the parts that join them to the state machines)
    routes
    climbing    (the paper's state machines, strategy manager and strategy files)
    model
    foundation: errors, signals, outputs.atomic, outputs.gl, outputs.run_dir, outputs.lock (import only each other)

Subpackages on one line do not import each other. The package root (``wallclimb/__init__.py``) is
the public facade above everything; the other modules may take only ``__version__`` from it.
"""

from __future__ import annotations

import ast
import functools
from collections import defaultdict
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = "wallclimb"

LAYERS: tuple[frozenset[str], ...] = (
    frozenset({"model"}),
    frozenset({"climbing"}),
    frozenset({"routes"}),
    frozenset({"control"}),
    frozenset({"outputs"}),
    frozenset({"simulation"}),
    frozenset({"optimize"}),
    frozenset({"studio", "gym"}),
    frozenset({"cli"}),
)
"""Bottom to top: a subpackage may import any subpackage of a lower layer, none of its own or a higher."""

FOUNDATION = frozenset(
    {
        "wallclimb.errors",
        "wallclimb.signals",
        "wallclimb.outputs.atomic",
        "wallclimb.outputs.gl",
        "wallclimb.outputs.run_dir",
        "wallclimb.outputs.lock",
    }
)
"""Small leaf modules every layer may use: they import nothing from wallclimb but one another."""

KNOWN_VIOLATIONS: dict[tuple[str, str], str] = {}
"""Edges that go up a layer today, each with why; the test fails when one disappears, so the list shrinks."""


def _module_name(path: Path) -> str:
    parts = path.relative_to(SRC).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _modules() -> dict[str, Path]:
    return {_module_name(p): p for p in sorted((SRC / PACKAGE).rglob("*.py"))}


def _resolve(name: str, modules: dict[str, Path]) -> str:
    """The module a dotted import names (``wallclimb.x.y.Name`` -> ``wallclimb.x.y``)."""
    while name not in modules and "." in name:
        name = name.rsplit(".", 1)[0]
    return name


def _is_type_checking(node: ast.AST) -> bool:
    return isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test)


def _nodes(tree: ast.AST, import_time_only: bool) -> list[ast.AST]:
    """Every node, or (``import_time_only``) those that run on import: not in functions, not type-only."""
    if not import_time_only:
        return list(ast.walk(tree))
    found: list[ast.AST] = []
    todo = [tree]
    while todo:
        node = todo.pop()
        found.append(node)
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)) or _is_type_checking(node):
            continue
        todo.extend(ast.iter_child_nodes(node))
    return found


def _imports(modules: dict[str, Path], import_time_only: bool = False) -> dict[str, dict[str, set[str]]]:
    """``{module: {imported module: {names taken from it}}}`` for the wallclimb imports in the source."""
    return _read_imports(tuple(modules.items()), import_time_only)


@functools.cache
def _read_imports(
    modules_items: tuple[tuple[str, Path], ...], import_time_only: bool
) -> dict[str, dict[str, set[str]]]:
    modules = dict(modules_items)
    graph: dict[str, dict[str, set[str]]] = {m: defaultdict(set) for m in modules}
    for module, path in modules.items():
        package = module if path.name == "__init__.py" else module.rsplit(".", 1)[0]
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))
        for node in _nodes(tree, import_time_only):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.split(".")[0] == PACKAGE:
                        graph[module][_resolve(alias.name, modules)].add("*")
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.rsplit(".", node.level - 1)[0] if node.level > 1 else package
                    base = f"{anchor}.{base}" if base else anchor
                if base.split(".")[0] != PACKAGE:
                    continue
                for alias in node.names:
                    target = _resolve(f"{base}.{alias.name}", modules)
                    graph[module][target].add(alias.name if target == base else "*")
    for module in graph:
        graph[module].pop(module, None)
    return graph


def _subpackage(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 2 or (len(parts) == 2 and (SRC / PACKAGE / parts[1]).is_dir()) else ""


def _layer(subpackage: str) -> int:
    for rank, layer in enumerate(LAYERS):
        if subpackage in layer:
            return rank
    raise AssertionError(f"subpackage {subpackage!r} is in no layer of this test: add it to LAYERS")


def _layer_edges() -> list[tuple[str, str]]:
    """Every import between modules of two subpackages, foundation and the root left out."""
    modules = _modules()
    edges = []
    for module, targets in _imports(modules).items():
        if module in FOUNDATION or module == PACKAGE:
            continue
        for target in targets:
            if target in FOUNDATION or target == PACKAGE:
                continue
            a, b = _subpackage(module), _subpackage(target)
            if a and b and a != b:
                edges.append((module, target))
    return edges


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one node (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for nxt in graph.get(node, ()):
            if nxt not in index:
                visit(nxt)
                low[node] = min(low[node], low[nxt])
            elif nxt in on_stack:
                low[node] = min(low[node], index[nxt])
        if low[node] == index[node]:
            component = []
            while True:
                top = stack.pop()
                on_stack.discard(top)
                component.append(top)
                if top == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_graph_is_read_from_the_source() -> None:
    modules = _modules()
    graph = _imports(modules)
    # Spot checks against imports visible in the source, so that a broken reader cannot pass vacuously.
    assert "wallclimb.model.anthropometry" in graph["wallclimb.simulation.config"]
    assert "wallclimb.climbing.strategy" in graph["wallclimb.simulation.config"]
    assert "wallclimb.outputs.gl" in graph["wallclimb"]
    assert len(modules) > 100 and sum(len(t) for t in graph.values()) > 300
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    sample = ast.parse("import a\nif TYPE_CHECKING:\n    import b\ndef f():\n    import c\n")
    seen = {n.names[0].name for n in _nodes(sample, import_time_only=True) if isinstance(n, ast.Import)}
    assert seen == {"a"}


def test_every_subpackage_has_a_layer() -> None:
    subpackages = {p.name for p in (SRC / PACKAGE).iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    assert subpackages == set().union(*LAYERS)


def test_foundation_modules_import_only_each_other() -> None:
    graph = _imports(_modules())
    for module in FOUNDATION:
        assert set(graph[module]) <= FOUNDATION, (module, sorted(graph[module]))


def test_only_the_version_is_taken_from_the_package_root() -> None:
    for module, targets in _imports(_modules()).items():
        if PACKAGE in targets:
            assert targets[PACKAGE] == {"__version__"}, (module, targets[PACKAGE])


def test_no_cycle_between_subpackages() -> None:
    graph: dict[str, set[str]] = defaultdict(set)
    for module, target in _layer_edges():
        if (module, target) not in KNOWN_VIOLATIONS:
            graph[_subpackage(module)].add(_subpackage(target))
    assert _cycles(graph) == []


def test_no_import_time_cycle_between_modules() -> None:
    """Within a subpackage a function-level import may defer an optional or heavy module (``ray``), but
    the imports that run when a module loads form no cycle: each module loads whatever imports it first."""
    graph = {m: set(t) - {PACKAGE} for m, t in _imports(_modules(), import_time_only=True).items() if m != PACKAGE}
    assert _cycles(graph) == []


def test_imports_flow_down_the_layers() -> None:
    upward = sorted(
        (module, target)
        for module, target in _layer_edges()
        if _layer(_subpackage(target)) >= _layer(_subpackage(module))
    )
    unexpected = [edge for edge in upward if edge not in KNOWN_VIOLATIONS]
    assert unexpected == [], "imports against the layering (see this file's docstring):\n" + "\n".join(
        f"{a} -> {b}" for a, b in unexpected
    )
    gone = sorted(set(KNOWN_VIOLATIONS) - set(upward))
    assert gone == [], f"known violations no longer in the source, remove them from KNOWN_VIOLATIONS: {gone}"
