"""The library's import graph: no cycle, no upward import, no over-long room (docs/architecture.md).

The graph is read from the source with `ast` (every ``import`` and ``from ... import``, module-level or
inside functions, so lazy imports count), not from what Python happens to have imported. The floors
are the ones docs/architecture.md draws:

    floor 0  quantities                 declared constraints (validation), imports nothing of ours
    floor 1  contact, track_models      physics on the ground: numpy/scipy/numba only
    floor 2  vehicle_models             the Exudyn car (the only package that builds Exudyn items)
    floor 3  cosim                      scenario, assembly, time loop, log, post, check, CLI

An import from a package to one on the same or a higher floor (other than itself) is an upward import
(contact and track_models share floor 1 and must not import each other).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
FLOORS = {"quantities": 0, "contact": 1, "track_models": 1, "vehicle_models": 2, "cosim": 3}
#: The longest module the architecture allows (issue 9: "no library module over ~900 lines").
MAX_LINES = 900


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def library_modules() -> dict[str, Path]:
    """Every module of the four packages and the validation package, by dotted name."""
    found = {}
    for package in FLOORS:
        for path in sorted((ROOT / package).rglob("*.py")):
            if "__pycache__" not in path.parts:
                found[_module_name(path)] = path
    return found


def _resolve(module: str, node: ast.ImportFrom, is_package: bool) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".")
    if not is_package:
        base = base[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def import_graph() -> dict[str, set[str]]:
    """module -> the library modules it imports (a ``from pkg import name`` of a submodule counts)."""
    modules = library_modules()
    graph: dict[str, set[str]] = {}
    for name, path in modules.items():
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        targets: set[str] = set()
        for node in ast.walk(tree):
            if isinstance(node, ast.Import):
                targets.update(alias.name for alias in node.names)
            elif isinstance(node, ast.ImportFrom):
                base = _resolve(name, node, path.name == "__init__.py")
                targets.add(base)
                targets.update(f"{base}.{alias.name}" for alias in node.names)
        edges = set()
        for target in targets:
            # the longest library module that the import names (a package, a submodule, or an object
            # inside a module: `from contact.hertz import ellipse` is an edge to contact.hertz)
            parts = target.split(".")
            for n in range(len(parts), 0, -1):
                candidate = ".".join(parts[:n])
                if candidate in modules:
                    if candidate != name:
                        edges.add(candidate)
                    break
        graph[name] = edges
    return graph


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                out.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def _package(module: str) -> str:
    return module.split(".")[0]


def test_the_graph_reader_sees_known_edges():
    # guards the test itself: if the reader stopped seeing imports, the checks below would pass vacuously
    graph = import_graph()
    assert "cosim.scenario" in graph and len(graph) > 40
    assert any(_package(t) == "contact" for t in graph["vehicle_models.contact_adapter"])
    assert "cosim.errors" in graph["cosim.cli"]


def test_cycle_finder_finds_a_planted_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_no_import_cycles_in_the_library():
    cycles = _cycles(import_graph())
    assert cycles == [], f"import cycles: {cycles}"


def test_no_upward_imports():
    upward = []
    for module, targets in import_graph().items():
        here = _package(module)
        for target in targets:
            there = _package(target)
            if there != here and FLOORS[there] >= FLOORS[here]:
                upward.append(f"{module} -> {target}")
    assert upward == [], "imports against the floors: " + ", ".join(sorted(upward))


def _external_imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(alias.name.split(".")[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.split(".")[0])
    return names


@pytest.mark.parametrize("package", ["quantities", "contact", "track_models"])
def test_only_vehicle_models_and_cosim_import_exudyn(package):
    users = [name for name, path in library_modules().items()
             if _package(name) == package and "exudyn" in _external_imports(path)]
    assert users == [], f"Exudyn imported below vehicle_models: {users}"


def test_no_module_over_the_room_limit():
    long = {name: n for name, path in library_modules().items()
            if (n := len(path.read_text(encoding="utf-8").splitlines())) > MAX_LINES}
    assert long == {}, f"modules over {MAX_LINES} lines: {long}"


def test_every_module_says_what_it_owns():
    missing = [name for name, path in library_modules().items()
               if path.stat().st_size > 0
               and not ast.get_docstring(ast.parse(path.read_text(encoding="utf-8")))]
    assert missing == [], f"modules without a docstring: {missing}"


def test_no_module_shares_a_name_with_a_function_it_defines():
    clashes = []
    for name, path in library_modules().items():
        stem = name.split(".")[-1]
        tree = ast.parse(path.read_text(encoding="utf-8"))
        if any(isinstance(node, ast.FunctionDef) and node.name == stem for node in tree.body):
            clashes.append(name)
    assert clashes == [], f"modules that define a function of their own name: {clashes}"


def test_architecture_doc_names_every_room():
    doc = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    missing = [name for name, path in library_modules().items()
               if path.name != "__init__.py" and str(path.relative_to(ROOT)) not in doc]
    assert missing == [], f"docs/architecture.md does not name: {missing}"
