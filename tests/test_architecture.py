"""The layout shows the design: who may import whom, and no import cycles.

- ``splines`` imports nothing of ``viewer`` and nothing of OpenGL.
- The scene model, the layer model and the SVG exporter import no OpenGL (directly or
  through other ``viewer`` modules) when they are imported.
- ``viewer``'s and ``splines``' modules form no import circle. Every import statement counts,
  wherever it is (module level, inside functions, under ``if TYPE_CHECKING:``): a circle in
  the design is one whether or not Python trips over it at import time. A name a package
  re-exports (``from viewer.scene import Scene``) is an edge to the module that defines it
  (``viewer.scene.model``), so a package's ``__init__`` re-exporting its children is not an
  edge back.
"""

from __future__ import annotations

import ast
import json
import os
import subprocess
import sys
from collections import deque
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
GL_MODULES = ("moderngl", "glfw", "viewer.gl", "viewer.app")

# Import circles tolerated for now, each named, as the set of its modules: none since issue
# 18 removed the four there were. The test fails on any circle not covered here, and on an
# entry that no longer occurs (remove it).
KNOWN_CIRCLES: dict[str, frozenset[str]] = {}


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(ROOT).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _absolute(node: ast.ImportFrom, path: Path) -> str:
    """The module an ``ImportFrom`` names, relative levels resolved."""
    if not node.level:
        return node.module or ""
    name = _module_name(path)
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    base = package.split(".")
    base = base[: len(base) - node.level + 1]
    return ".".join(base + ([node.module] if node.module else []))


def _import_nodes(tree: ast.Module, everywhere: bool) -> list[ast.Import | ast.ImportFrom]:
    nodes = ast.walk(tree) if everywhere else tree.body
    return [n for n in nodes if isinstance(n, (ast.Import, ast.ImportFrom))]


def _imports(path: Path) -> set[str]:
    """Modules imported at the top level of a file (not inside functions)."""
    found: set[str] = set()
    for node in _import_nodes(ast.parse(path.read_text()), everywhere=False):
        if isinstance(node, ast.Import):
            found.update(alias.name for alias in node.names)
        else:
            name = _absolute(node, path)
            found.add(name)
            for alias in node.names:  # `from viewer.gl import batch` imports a module too
                found.add(f"{name}.{alias.name}")
    return found


def _graph(package: str) -> dict[str, set[str]]:
    modules = {_module_name(p): p for p in (ROOT / package).rglob("*.py")}
    return {name: {m for m in _imports(path) if m in modules or m.split(".")[0] not in
                   (package,)} for name, path in modules.items()}


def _reaches(graph: dict[str, set[str]], start: str, forbidden: tuple[str, ...]) -> list[str]:
    """A chain of imports from ``start`` to a forbidden module, or [] if there is none."""
    stack, seen = [(start, [start])], {start}
    while stack:
        module, chain = stack.pop()
        for target in sorted(graph.get(module, ())):
            if target.startswith(forbidden):
                return [*chain, target]
            if target in graph and target not in seen:
                seen.add(target)
                stack.append((target, [*chain, target]))
    return []


# -- import circles -----------------------------------------------------------------------


def import_edges(packages: tuple[str, ...] = ("splines", "viewer")) -> dict[str, list[str]]:
    """Module -> the modules of ``packages`` it imports anywhere, sorted.

    ``import a.b`` and ``from a import b`` (``b`` a module) are edges to ``a.b``; ``from p
    import name`` is an edge to the module ``p`` took ``name`` from when ``p`` is a package
    that re-exports it, else to ``p`` itself.
    """
    files = {_module_name(p): p for pkg in packages for p in sorted((ROOT / pkg).rglob("*.py"))}
    trees = {name: ast.parse(path.read_text()) for name, path in files.items()}

    def reexports(package: str) -> dict[str, str]:
        """Names a package's ``__init__`` imports from modules (its re-exports) -> module."""
        path = files[package]
        names: dict[str, str] = {}
        if path.name != "__init__.py":
            return names
        for node in _import_nodes(trees[package], everywhere=False):
            if isinstance(node, ast.ImportFrom):
                source = _absolute(node, path)
                for alias in node.names:
                    names[alias.asname or alias.name] = source
        return names

    def resolve(module: str, name: str, depth: int = 0) -> str:
        if f"{module}.{name}" in files:
            return f"{module}.{name}"
        source = reexports(module).get(name)
        if source is None or source not in files or depth > len(files):
            return module
        return resolve(source, name, depth + 1)

    edges: dict[str, list[str]] = {}
    for name, path in files.items():
        targets: set[str] = set()
        for node in _import_nodes(trees[name], everywhere=True):
            if isinstance(node, ast.Import):
                targets.update(a.name for a in node.names if a.name in files)
            else:
                source = _absolute(node, path)
                if source in files:
                    targets.update(resolve(source, a.name) for a in node.names)
        targets.discard(name)
        edges[name] = sorted(targets)
    return edges


def import_circles(edges: dict[str, list[str]]) -> list[list[str]]:
    """Every import circle: each strongly connected component of more than one module.

    Each is a sorted list of its modules; the list of them is sorted. Nothing depends on hash
    order: nodes and edges are visited sorted (Tarjan's algorithm, iteratively, so every
    component is found, not only the first cycle a search happens on).
    """
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    on_stack: set[str] = set()
    stack: list[str] = []
    components: list[list[str]] = []
    for root in sorted(edges):
        if root in index:
            continue
        work = [(root, iter(edges[root]))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is None:
                work.pop()
                if work:
                    parent = work[-1][0]
                    low[parent] = min(low[parent], low[node])
                if low[node] == index[node]:
                    component = []
                    while True:
                        member = stack.pop()
                        on_stack.discard(member)
                        component.append(member)
                        if member == node:
                            break
                    if len(component) > 1:
                        components.append(sorted(component))
            elif child not in index:
                index[child] = low[child] = len(index)
                stack.append(child)
                on_stack.add(child)
                work.append((child, iter(edges[child])))
            elif child in on_stack:
                low[node] = min(low[node], index[child])
    return sorted(components)


def shortest_cycle(edges: dict[str, list[str]], circle: list[str]) -> list[str]:
    """A shortest import cycle through a circle's first module, closed (first == last)."""
    members, first = set(circle), circle[0]
    came_from: dict[str, str] = {}
    queue = deque([first])
    while queue:  # breadth first over sorted edges
        node = queue.popleft()
        if first in edges[node]:
            chain = [node]
            while chain[-1] != first:
                chain.append(came_from[chain[-1]])
            return [*reversed(chain), first]
        for child in edges[node]:
            if child in members and child not in came_from and child != first:
                came_from[child] = node
                queue.append(child)
    raise ValueError(f"{circle} is not a circle")


def _describe(edges: dict[str, list[str]], circle: list[str]) -> str:
    return f"{len(circle)} modules {circle}, e.g. " + " -> ".join(shortest_cycle(edges, circle))


def _unexplained(circles: list[list[str]]) -> tuple[list[list[str]], list[str]]:
    """Circles no known entry covers, and known entries that no circle has any more."""
    new = [c for c in circles if not any(set(c) <= known for known in KNOWN_CIRCLES.values())]
    stale = [name for name, known in KNOWN_CIRCLES.items()
             if not any(set(c) & known for c in circles)]
    return new, stale


def test_splines_knows_nothing_of_viewer_or_opengl():
    graph = _graph("splines")
    for module in graph:
        chain = _reaches(graph, module, ("viewer", "moderngl", "glfw", "OpenGL"))
        assert not chain, " -> ".join(chain)


def test_data_layers_and_svg_import_no_opengl():
    graph = {**_graph("viewer"), **_graph("splines")}
    for module in ("viewer.scene", "viewer.scene.model", "viewer.scene.points",
                   "viewer.layers", "viewer.export.svg", "viewer.camera"):
        chain = _reaches(graph, module, GL_MODULES)
        assert not chain, " -> ".join(chain)


def test_viewer_and_splines_have_no_import_circles():
    edges = import_edges()
    new, stale = _unexplained(import_circles(edges))
    assert not new, "import circles:\n" + "\n".join(_describe(edges, c) for c in new)
    assert not stale, f"KNOWN_CIRCLES entries no longer found (remove them): {stale}"


def test_the_circle_finder_finds_every_circle_of_a_known_graph():
    edges = {"a": ["b"], "b": ["c"], "c": ["a", "d"], "d": ["e"], "e": ["d"], "f": ["a"],
             "g": ["h"], "h": ["i"], "i": ["g", "h"]}
    circles = import_circles(edges)
    assert circles == [["a", "b", "c"], ["d", "e"], ["g", "h", "i"]]
    assert [shortest_cycle(edges, c) for c in circles] == [
        ["a", "b", "c", "a"], ["d", "e", "d"], ["g", "h", "i", "g"]]
    assert import_circles({"a": ["b"], "b": []}) == []


def test_function_level_and_reexported_imports_are_edges():
    edges = import_edges()
    # viewer/__init__.py imports the window inside show(); `from viewer.scene import Scene`
    # is an edge to the module that defines Scene, not to the package.
    assert "viewer.app.window" in edges["viewer"]
    assert "viewer.scene.model" in edges["viewer.layers"]
    assert "viewer.scene" not in edges["viewer.layers"]


_VERDICT = """
import json, sys
sys.path.insert(0, {tests!r})
import test_architecture as t
edges = t.import_edges()
print(json.dumps([[c, t.shortest_cycle(edges, c)] for c in t.import_circles(edges)]))
"""


def test_the_circle_verdict_does_not_depend_on_hash_order():
    verdicts = set()
    for seed in ("0", "1", "7", "42", "31337"):
        env = {**os.environ, "PYTHONHASHSEED": seed}
        out = subprocess.run([sys.executable, "-c", _VERDICT.format(tests=str(ROOT / "tests"))],
                             env=env, capture_output=True, text=True, check=True, cwd=ROOT)
        verdicts.add(out.stdout)
    assert len(verdicts) == 1, verdicts
    edges = import_edges()
    assert json.loads(verdicts.pop()) == [[c, shortest_cycle(edges, c)] for c in
                                          import_circles(edges)]
