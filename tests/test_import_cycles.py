"""No import circles among the modules of rtgp_lab, found by static analysis (ast).

What counts as an edge A -> B (B a module of rtgp_lab):
    * every ``import B`` / ``from B import x`` / ``from P import B`` in A, wherever it is: at
      module level, inside a function (a lazy import still makes A depend on B, and a lazy
      import that only dodges a circle is still a circle) and under ``if TYPE_CHECKING:``
      (the type checker follows it; a circle there means the two modules cannot be
      understood one without the other);
    * ``from P import x`` where x is not a module: an edge to P, or, when P is a lazy
      facade (a package ``__init__`` with an ``_EXPORTS`` table of name -> module, as
      ``rtgp_lab`` and ``rtgp_lab.scene`` are), to the module ``_EXPORTS[x]`` that the facade
      imports on first access. A facade itself has no edges: at run time it imports only
      through ``_EXPORTS``, and its TYPE_CHECKING imports repeat that table for the type
      checker.
What does not: the implicit import of a module's parent packages (``import a.b.c`` runs
``a/__init__`` and ``a/b/__init__`` first; a package that re-exports its submodules would
otherwise make every one of them circular), and imports of names computed at run time.

No circle is allowed (the trace replays frames through the replay function the pipeline
hands it, so it does not import the frame runner that builds traces).
"""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent.parent / "rtgp_lab"

#: Edges (importer, imported) allowed to form a circle: none.
ALLOWED: frozenset[tuple[str, str]] = frozenset()


@dataclass(frozen=True)
class Edge:
    source: str
    target: str
    line: int
    kind: str  # "module", "function" or "TYPE_CHECKING"


def modules() -> dict[str, Path]:
    """Module name -> file, for every .py file of the package."""
    found = {}
    for path in PACKAGE.rglob("*.py"):
        parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        found[".".join(parts)] = path
    return found


def facade_exports(path: Path) -> dict[str, str] | None:
    """The ``_EXPORTS`` table of a lazy package ``__init__``, or None."""
    if path.name != "__init__.py":
        return None
    for node in ast.parse(path.read_text()).body:
        targets = node.targets if isinstance(node, ast.Assign) else []
        if isinstance(node, ast.AnnAssign):
            targets = [node.target]
        if any(isinstance(t, ast.Name) and t.id == "_EXPORTS" for t in targets):
            assert node.value is not None
            return dict(ast.literal_eval(node.value))
    return None


def is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


class _Imports(ast.NodeVisitor):
    """Collects (imported module or module.name, line, kind) of one file."""

    def __init__(self, package: str) -> None:
        self.package = package  # for relative imports
        self.found: list[tuple[str, str | None, int, str]] = []
        self.functions = 0
        self.type_checking = 0

    def _kind(self) -> str:
        if self.type_checking:
            return "TYPE_CHECKING"
        return "function" if self.functions else "module"

    def visit_FunctionDef(self, node: ast.FunctionDef | ast.AsyncFunctionDef) -> None:
        self.functions += 1
        self.generic_visit(node)
        self.functions -= 1

    visit_AsyncFunctionDef = visit_FunctionDef

    def visit_If(self, node: ast.If) -> None:
        if is_type_checking(node.test):
            self.type_checking += 1
            for child in node.body:
                self.visit(child)
            self.type_checking -= 1
            for child in node.orelse:
                self.visit(child)
        else:
            self.generic_visit(node)

    def visit_Import(self, node: ast.Import) -> None:
        for alias in node.names:
            self.found.append((alias.name, None, node.lineno, self._kind()))

    def visit_ImportFrom(self, node: ast.ImportFrom) -> None:
        base = node.module or ""
        if node.level:
            parts = self.package.split(".")[: len(self.package.split(".")) - node.level + 1]
            base = ".".join([*parts, base] if base else parts)
        for alias in node.names:
            self.found.append((base, alias.name, node.lineno, self._kind()))


def import_edges() -> list[Edge]:
    mods = modules()
    facades = {name: facade_exports(path) for name, path in mods.items()}
    edges = []
    for name, path in mods.items():
        if facades[name] is not None:
            continue  # a facade imports only through _EXPORTS (see the module docstring)
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        visitor = _Imports(package)
        visitor.visit(ast.parse(path.read_text(), filename=str(path)))
        for base, attr, line, kind in visitor.found:
            if not base.startswith("rtgp_lab"):
                continue
            if attr is not None and f"{base}.{attr}" in mods:
                target = f"{base}.{attr}"
            elif attr is not None and (facades.get(base) or {}).get(attr):
                target = facades[base][attr]  # type: ignore[index]
            else:
                target = base
                while target not in mods:  # ``import a.b.c`` names the module a.b.c
                    target = target.rpartition(".")[0]
            if target != name:
                edges.append(Edge(name, target, line, kind))
    return edges


def circles(edges: list[Edge]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    graph: dict[str, set[str]] = {}
    for e in edges:
        graph.setdefault(e.source, set()).add(e.target)
        graph.setdefault(e.target, set())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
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
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def describe(component: list[str], edges: list[Edge]) -> str:
    inside = set(component)
    lines = [
        f"  {e.source} -> {e.target} (line {e.line}, {e.kind})"
        for e in edges
        if e.source in inside and e.target in inside
    ]
    return "\n".join([" <-> ".join(component), *lines])


def test_the_analysis_sees_every_kind_of_import() -> None:
    """The edges the analysis must find: module level, in a function, under TYPE_CHECKING,
    through a lazy facade, and a circle when there is one (else the test below proves
    nothing)."""
    edges = {(e.source, e.target, e.kind) for e in import_edges()}
    assert ("rtgp_lab.cli", "rtgp_lab.commands.args", "module") in edges
    assert ("rtgp_lab.cli", "rtgp_lab.commands.render_cmd", "function") in edges
    assert ("rtgp_lab.pipeline.vertex", "rtgp_lab.scene.model", "module") in edges
    assert ("rtgp_lab.tui.texture_formulas", "rtgp_lab.tui.model", "TYPE_CHECKING") in edges
    # ``from rtgp_lab.scene import load_scene``: the facade's table says scene.load.
    assert ("rtgp_lab.tui.source", "rtgp_lab.scene.load", "function") in edges
    assert ("rtgp_lab.tui.source", "rtgp_lab.scene", "function") not in edges
    assert ("rtgp_lab.pipeline.frame", "rtgp_lab.trace.trace", "module") in edges
    made_up = [Edge("p.a", "p.b", 1, "module"), Edge("p.b", "p.c", 1, "function"),
               Edge("p.c", "p.a", 1, "module"), Edge("p.c", "p.d", 1, "module")]  # fmt: skip
    assert circles(made_up) == [["p.a", "p.b", "p.c"]]


def test_no_import_circles_but_the_allowed_one() -> None:
    edges = import_edges()
    remaining = [e for e in edges if (e.source, e.target) not in ALLOWED]
    found = circles(remaining)
    assert not found, "import circles:\n" + "\n".join(describe(c, edges) for c in found)
