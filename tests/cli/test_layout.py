"""The package's layout: wings by concern, read from the imports. No top-level module besides the entry points and
the error types, no two wings that import each other (nor any longer cycle), the viewer does not reach into the
report, and the tests mirror the wings."""

import ast
from pathlib import Path

import lookdev

PACKAGE = Path(lookdev.__file__).resolve().parent
TOP_LEVEL = {"__init__.py", "__main__.py", "cli.py", "errors.py"}
ENTRY = {"__init__", "__main__", "cli", "errors"}


def _module(path: Path) -> list[str]:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return parts[:-1] if parts[-1] == "__init__" else parts


def _imports(path: Path) -> set[tuple[str, ...]]:
    """The lookdev modules (as name tuples, attribute names included) a file imports, relative imports resolved."""
    here = _module(path)
    package = here if path.name == "__init__.py" else here[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = package[: len(package) - node.level + 1] + (node.module.split(".") if node.module else [])
            else:
                base = (node.module or "").split(".")
            if base[0] != "lookdev":
                continue
            found.update(tuple(base + [a.name]) for a in node.names)
        elif isinstance(node, ast.Import):
            found.update(tuple(a.name.split(".")) for a in node.names if a.name.split(".")[0] == "lookdev")
    return found


def _wing(name: tuple[str, ...]) -> str | None:
    """The wing a module belongs to; None for the package's entry points, error types and its root."""
    if len(name) < 2 or name[1] in ENTRY or name[1].isupper():
        return None
    return name[1] if (PACKAGE / name[1]).is_dir() else None


def wing_graph() -> dict[str, dict[str, list[str]]]:
    """wing -> {imported wing: [importing module -> imported name, ...]}."""
    graph: dict[str, dict[str, list[str]]] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        name = tuple(_module(path))
        wing = _wing(name)
        if wing is None:
            continue
        for target in _imports(path):
            other = _wing(target)
            if other is not None and other != wing:
                graph.setdefault(wing, {}).setdefault(other, []).append(f"{'.'.join(name)} -> {'.'.join(target)}")
    return graph


def test_only_entry_points_at_the_top_level():
    modules = {p.name for p in PACKAGE.glob("*.py")}
    assert modules == TOP_LEVEL, f"modules outside the wings: {sorted(modules - TOP_LEVEL)}"


def test_no_two_wings_import_each_other():
    graph = wing_graph()
    mutual = [(a, b, graph[a][b] + graph[b][a]) for a in graph for b in graph[a]
              if a < b and a in graph.get(b, {})]
    assert not mutual, "\n".join(f"{a} <-> {b}: {arrows}" for a, b, arrows in mutual)


def test_the_wings_form_no_cycle():
    graph = {a: set(b) for a, b in wing_graph().items()}
    state: dict[str, int] = {}

    def visit(node, path):
        state[node] = 1
        for nxt in graph.get(node, ()):
            if state.get(nxt) == 1:
                raise AssertionError("import cycle between wings: " + " -> ".join(path + [node, nxt]))
            if nxt not in state:
                visit(nxt, path + [node])
        state[node] = 2

    for node in sorted(graph):
        if node not in state:
            visit(node, [])


def test_the_viewer_does_not_import_the_report():
    assert "report" not in wing_graph().get("viewer", {})


def test_the_graph_reader_sees_imports():
    """The checks above are only as good as the reader: it must see a known arrow of each kind."""
    graph = wing_graph()
    assert "registry" in graph["shading"]          # relative imports from a subpackage
    assert "render" in graph["viewer"]
    assert "environment" in graph["render"]


def test_tests_mirror_the_wings():
    tests = Path(__file__).resolve().parents[1]
    stray = sorted(p.name for p in tests.glob("test_*.py"))
    assert not stray, f"tests outside a wing folder: {stray}"
    wings = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    folders = {p.name for p in tests.iterdir() if p.is_dir() and any(p.glob("test_*.py"))}
    assert folders - {"cli"} <= wings, f"test folders that are no wing: {sorted(folders - wings - {'cli'})}"
