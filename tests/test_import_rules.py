"""The package's layering, read from its source: who may import whom, no import circles, one version.

Imports are read with ``ast`` from every module of the installed package,
function-level imports included; imports under ``if TYPE_CHECKING:`` are
left out (they never run: an annotation may name a class of another layer).
"""

from __future__ import annotations

import ast
import functools
import importlib.metadata
from pathlib import Path

import wip_pin

PACKAGE = Path(wip_pin.__file__).parent

#: The package's base modules, usable by every layer: errors, bounded input
#: reads, atomic outputs.
BASE = ("wip_pin.exceptions", "wip_pin.input_files", "wip_pin.atomic")
#: What each layer may import from the package, besides itself. The robot
#: description is below the engine; the engine is below everything else.
ALLOWED = {
    "wip_pin.robot": BASE,
    "wip_pin.engine": ("wip_pin.robot", *BASE),
}
#: Layers the engine must never import.
ABOVE_THE_ENGINE = ("wip_pin.paper", "wip_pin.simulation", "wip_pin.viewer", "wip_pin.cli", "wip_pin.bench")
#: The one simulation module that may use the paper (the paper's corrected
#: Case II equations as a second simulation model).
SIMULATION_PAPER_GATE = "wip_pin.simulation.second_model"

#: The paper's printed side (the paper's symbols, calculus and entries) and its
#: truth side (every true quantity, from Pinocchio and the core).
PAPER_PRINTED = "wip_pin.paper.printed"
PAPER_TRUTH = "wip_pin.paper.truth"
#: What the printed side must never reach, even through other modules: the
#: engine, Pinocchio, the truth side.
NOT_PRINTED = ("wip_pin.engine", "pinocchio", PAPER_TRUTH)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


MODULES = {_module_name(path): path for path in PACKAGE.rglob("*.py")}


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _runtime_nodes(tree: ast.AST):
    """Every node except those under ``if TYPE_CHECKING:``."""
    stack = [tree]
    while stack:
        node = stack.pop()
        yield node
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child.test):
                stack.extend(child.orelse)
                continue
            stack.append(child)


@functools.cache
def _import_nodes(module: str) -> list[ast.Import | ast.ImportFrom]:
    """The import statements of ``module`` that run (parsed once for both readings below)."""
    tree = ast.parse(MODULES[module].read_text())
    return [node for node in _runtime_nodes(tree) if isinstance(node, (ast.Import, ast.ImportFrom))]


def _imports(module: str, third_party: bool = False) -> set[str]:
    """The package modules ``module`` imports at run time (a package's name for ``from pkg import name``).

    With ``third_party``, the top-level names of the other packages it imports instead.
    """
    found = set()
    for node in _import_nodes(module):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and node.module and node.module.startswith("wip_pin"):
            for alias in node.names:
                submodule = f"{node.module}.{alias.name}"
                found.add(submodule if submodule in MODULES else node.module)
        elif isinstance(node, ast.ImportFrom) and node.level > 0:
            found.add(f"<relative import in {module}>")
        elif isinstance(node, ast.ImportFrom) and node.module and third_party:
            found.add(f"<third party> {node.module.split('.')[0]}")
        elif isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names if alias.name.startswith("wip_pin"))
            if third_party:
                found.update(f"<third party> {alias.name.split('.')[0]}" for alias in node.names)
    found.discard(module)
    if third_party:
        return {name.removeprefix("<third party> ") for name in found if name.startswith("<third party> ")}
    return found


GRAPH = {module: _imports(module) for module in MODULES}
THIRD_PARTY = {module: _imports(module, third_party=True) for module in MODULES}


def _reached(module: str) -> set[str]:
    """Every package module and third-party package ``module`` imports, directly or through package modules."""
    seen, stack = set(), [module]
    while stack:
        current = stack.pop()
        for name in GRAPH.get(current, set()) | THIRD_PARTY.get(current, set()):
            if name not in seen:
                seen.add(name)
                stack.append(name)
    return seen


def _in(module: str, layer: str) -> bool:
    return module == layer or module.startswith(layer + ".")


def test_the_graph_is_read():
    assert "wip_pin.engine.dynamics" in GRAPH["wip_pin.simulation.system"]  # the reader sees imports
    assert "wip_pin.engine.dynamics" in GRAPH["wip_pin.engine.model"]  # and function-level ones
    assert "wip_pin.engine.model" not in GRAPH["wip_pin.engine.constraints"]  # but not TYPE_CHECKING ones


def test_no_relative_imports():
    relative = sorted(name for imports in GRAPH.values() for name in imports if name.startswith("<"))
    assert relative == []


def test_each_lower_layer_imports_only_what_is_below_it():
    for layer, allowed in ALLOWED.items():
        for module, imports in GRAPH.items():
            if not _in(module, layer):
                continue
            bad = sorted(name for name in imports if not any(_in(name, ok) for ok in (layer, *allowed)))
            assert bad == [], f"{module} imports {bad}"


def test_the_engine_imports_nothing_above_it():
    for module, imports in GRAPH.items():
        if _in(module, "wip_pin.engine"):
            assert not [name for name in imports if any(_in(name, layer) for layer in ABOVE_THE_ENGINE)], module


def test_the_simulation_uses_the_paper_only_through_the_second_model():
    for module, imports in GRAPH.items():
        if _in(module, "wip_pin.simulation") and module != SIMULATION_PAPER_GATE:
            assert not [name for name in imports if _in(name, "wip_pin.paper")], module
    assert any(_in(name, "wip_pin.paper") for name in GRAPH[SIMULATION_PAPER_GATE])


def test_the_papers_printed_side_reaches_neither_the_engine_nor_pinocchio_nor_the_truth():
    """paper.printed holds pure functions of the paper's symbols (through any chain of imports)."""
    printed = [module for module in GRAPH if _in(module, PAPER_PRINTED)]
    assert len(printed) > 5  # the side exists and is read
    for module in printed:
        bad = sorted(name for name in _reached(module) if any(_in(name, layer) for layer in NOT_PRINTED))
        assert bad == [], f"{module} reaches {bad}"


def test_the_papers_truth_side_never_imports_the_printed_side():
    """paper.truth computes every true quantity without the paper's formulas (through any chain of imports)."""
    truth = [module for module in GRAPH if _in(module, PAPER_TRUTH)]
    assert len(truth) > 5
    assert "pinocchio" in _reached("wip_pin.paper.truth.pinocchio")  # the reader sees third-party imports
    for module in truth:
        bad = sorted(name for name in _reached(module) if _in(name, PAPER_PRINTED))
        assert bad == [], f"{module} reaches {bad}"


def test_entry_modules_import_no_private_name_of_each_other():
    for module, path in MODULES.items():
        if not _in(module, "wip_pin.paper"):
            continue
        for node in _runtime_nodes(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("wip_pin.paper"):
                private = [alias.name for alias in node.names if alias.name.startswith("_")]
                assert private == [], f"{module} imports {private} from {node.module}"


def test_no_module_imports_the_package_root():
    """The root only re-exports (lazily): reaching it from inside would load the whole API."""
    offenders = sorted(module for module, imports in GRAPH.items() if module != "wip_pin" and "wip_pin" in imports)
    assert offenders == []


def _circles(graph: dict[str, set[str]]) -> list[frozenset[str]]:
    """Strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    circles = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        on_stack.add(node)
        for other in graph.get(node, ()):
            if other not in graph:
                continue
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in on_stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = set()
            while True:
                top = stack.pop()
                on_stack.discard(top)
                component.add(top)
                if top == node:
                    break
            if len(component) > 1:
                circles.append(frozenset(component))

    for node in graph:
        if node not in index:
            visit(node)
    return circles


def test_circle_finder_finds_a_circle():
    assert _circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [frozenset("abc")]


def test_no_import_circles():
    graph = {module: imports for module, imports in GRAPH.items() if module != "wip_pin"}
    assert _circles(graph) == []


def test_the_version_is_written_in_one_place():
    version = importlib.metadata.version("wip_pin")
    assert wip_pin.__version__ == version
    pyproject = PACKAGE.parent / "pyproject.toml"
    if pyproject.exists():  # a source checkout (editable install)
        assert f'version = "{version}"' in pyproject.read_text()
    written = sorted(module for module, path in MODULES.items() if f'"{version}"' in path.read_text())
    assert written == []
