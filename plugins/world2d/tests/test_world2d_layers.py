"""world2d's floor plan: no import runs back down-to-up, and no module imports a test helper.

The simulation holds bodies, shapes and time; sensing (the sensors, their plan and kernels)
and drawing sit above it and read it; the world scenes use is on top. The graph below is
read from the sources (every ``import``, at module level or inside a function, except under
``if TYPE_CHECKING:``, which never runs), so a lazy import that closes a circle fails too.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import ethogram_world2d

PACKAGE = Path(ethogram_world2d.__file__).parent
NAME = "ethogram_world2d"
MODULES = sorted(p.stem for p in PACKAGE.glob("*.py"))
#: what reads the simulation: none of it may be imported by the simulation or below it
ABOVE_SIMULATION = {"sensors", "raycast", "_observe", "_broadphase", "render", "drawing",
                    "world", "probe", "testing", "gallery", "bench", "scaling", "swarm"}


def _type_checking(node: ast.If) -> bool:
    test = node.test
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(tree: ast.AST, modules: set[str]) -> set[str]:
    """The package's modules imported anywhere in ``tree`` (``__init__`` for the package)."""
    found: set[str] = set()

    def visit(node: ast.AST) -> None:
        if isinstance(node, ast.If) and _type_checking(node):
            for child in node.orelse:
                visit(child)
            return
        if isinstance(node, ast.Import):
            for alias in node.names:
                parts = alias.name.split(".")
                if parts[0] == NAME:
                    found.add(parts[1] if len(parts) > 1 else "__init__")
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            parts = node.module.split(".")
            if parts[0] == NAME:
                if len(parts) > 1:
                    found.add(parts[1])
                else:  # from ethogram_world2d import X: a module, or a name of __init__
                    found.update(a.name if a.name in modules else "__init__"
                                 for a in node.names)
        for child in ast.iter_child_nodes(node):
            visit(child)

    visit(tree)
    return found


def graph(sources: dict[str, str]) -> dict[str, set[str]]:
    """Module -> the package's modules it imports."""
    return {name: _imports(ast.parse(text), set(sources)) - {name}
            for name, text in sources.items()}


def package_graph() -> dict[str, set[str]]:
    return graph({m: (PACKAGE / f"{m}.py").read_text(encoding="utf-8") for m in MODULES})


def find_cycle(edges: dict[str, set[str]]) -> list[str] | None:
    """One import circle (its modules, the first repeated at the end), or ``None``."""
    state: dict[str, int] = {}
    path: list[str] = []

    def walk(m: str) -> list[str] | None:
        state[m] = 1
        path.append(m)
        for n in sorted(edges.get(m, ())):
            if state.get(n) == 1:
                return path[path.index(n):] + [n]
            if n not in state and (found := walk(n)):
                return found
        state[m] = 2
        path.pop()
        return None

    for m in sorted(edges):
        if m not in state and (found := walk(m)):
            return found
    return None


def reachable(edges: dict[str, set[str]], start: str) -> set[str]:
    seen, todo = set(), [start]
    while todo:
        for n in edges.get(todo.pop(), ()):
            if n not in seen:
                seen.add(n)
                todo.append(n)
    return seen


def test_the_package_has_no_import_circle():
    assert find_cycle(package_graph()) is None


def test_the_simulation_knows_no_sensor_plan_and_no_renderer():
    below = reachable(package_graph(), "simulation")
    assert below & ABOVE_SIMULATION == set()
    assert "simulation" in reachable(package_graph(), "world")  # the world is built on it


def test_no_module_imports_the_test_helpers():
    edges = package_graph()
    assert [m for m, deps in edges.items() if "testing" in deps] == []


@pytest.mark.parametrize("sources, circle", [
    ({"a": "from ethogram_world2d import b",
      "b": "def f():\n    from ethogram_world2d.a import x"}, ["a", "b", "a"]),
    ({"a": "import ethogram_world2d.b", "b": "from ethogram_world2d import World"},
     None),
    ({"a": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    import ethogram_world2d.b",
      "b": "from ethogram_world2d.a import x"}, None),
])
def test_the_check_finds_a_circle_also_through_a_lazy_import(sources, circle):
    assert find_cycle(graph(sources)) == circle
