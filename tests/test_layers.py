"""The floors of ``src/scarapid``: every import points down or across, never up, and no import circles.

The package is a house of floors (README, "How data flows"). A module may import modules of its own
floor or of a lower one; an import of a higher floor, at the top of a file, inside a function or under
``TYPE_CHECKING``, fails this test, and so does any circle of imports. The one exemption is the load
of the compiled extension in ``_build.py`` (``scarapid._core`` is not a Python module).
"""

from __future__ import annotations

import ast
import textwrap
from dataclasses import dataclass
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parent.parent / "src"

#: the floors, lowest first; a module belongs to the first floor with a prefix that matches it
FLOORS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("leaves", ("scarapid.errors", "scarapid._typing", "scarapid._validate", "scarapid._optional",
                "scarapid._progress", "scarapid._io", "scarapid.config", "scarapid._version",
                "scarapid._deprecated", "scarapid._cliargs", "scarapid._sigint")),
    ("views", ("scarapid.views",)),
    ("compiled core", ("scarapid._build", "scarapid.kernels", "scarapid.simulate", "scarapid._runtime")),
    ("mechanics", ("scarapid.model", "scarapid.trajectory", "scarapid.arms")),
    ("design", ("scarapid.design",)),
    ("scenario", ("scarapid.scenario",)),
    ("studies, sweeps, export", ("scarapid.studies", "scarapid.sweeps", "scarapid.export")),
    ("papers", ("scarapid.zhang", "scarapid.ngamsom")),
    ("robust chain", ("scarapid.robust",)),
    ("faces", ("scarapid.cli", "scarapid.report", "scarapid.sections", "scarapid.control", "scarapid.controllers",
               "scarapid")),
)

#: imports that leave the floor rule: (importing module, imported name)
EXEMPT = {("scarapid._build", "scarapid._core")}


@dataclass(frozen=True)
class Edge:
    """One import: the importing module, the imported module, where it stands, and its line."""

    src: str
    dst: str
    where: str  # "top", "function" or "TYPE_CHECKING"
    line: int


def modules(root: Path, package: str) -> dict[str, Path]:
    """Every module of ``package`` under ``root``, by dotted name."""
    out = {}
    for path in sorted((root / package).rglob("*.py")):
        parts = path.relative_to(root).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = path
    return out


def imports(root: Path, package: str) -> list[Edge]:
    """Every import of a module of ``package`` by a module of ``package``, wherever it stands."""
    mods = modules(root, package)
    edges = []
    for name, path in mods.items():
        is_pkg = path.name == "__init__.py"
        tree = ast.parse(path.read_text(encoding="utf-8"), str(path))

        def visit(node: ast.AST, where: str, name: str = name, is_pkg: bool = is_pkg) -> None:
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and where == "top":
                where = "function"
            if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                for child in node.body:
                    visit(child, "TYPE_CHECKING")
                for child in node.orelse:
                    visit(child, where)
                return
            targets: list[str] = []
            if isinstance(node, ast.ImportFrom):
                if node.level:
                    parts = name.split(".") if is_pkg else name.split(".")[:-1]
                    base = ".".join(parts[: len(parts) - node.level + 1] + ([node.module] if node.module else []))
                else:
                    base = node.module or ""
                for alias in node.names:
                    sub = f"{base}.{alias.name}"
                    targets.append(sub if sub in mods or base == package and alias.name.startswith("_") else base)
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            for t in targets:
                if t == package or t.startswith(package + "."):
                    edges.append(Edge(name, t, where, node.lineno))
            for child in ast.iter_child_nodes(node):
                visit(child, where)

        visit(tree, "top")
    return edges


def floor_of(module: str, floors: tuple[tuple[str, tuple[str, ...]], ...] = FLOORS) -> int:
    """The index of the floor a module stands on (the longest matching prefix wins)."""
    best, best_len = None, -1
    for i, (_, prefixes) in enumerate(floors):
        for p in prefixes:
            if (module == p or module.startswith(p + ".")) and len(p) > best_len:
                best, best_len = i, len(p)
    if best is None:
        raise AssertionError(f"module {module} stands on no floor: add it to FLOORS")
    return best


def upward(edges: list[Edge], floors: tuple[tuple[str, tuple[str, ...]], ...] = FLOORS) -> list[str]:
    """The imports that point to a higher floor, one line each."""
    out = []
    for e in edges:
        if (e.src, e.dst) in EXEMPT or e.src == e.dst:
            continue
        a, b = floor_of(e.src, floors), floor_of(e.dst, floors)
        if b > a:
            out.append(f"{e.src}:{e.line} ({floors[a][0]}) imports {e.dst} ({floors[b][0]}) [{e.where}]")
    return out


def cycles(edges: list[Edge]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan), each sorted."""
    graph: dict[str, set[str]] = {}
    for e in edges:
        # a package's __init__ is not a dependency of its own submodules (Python runs it first anyway)
        if (e.src, e.dst) in EXEMPT or e.src == e.dst or e.src.startswith(e.dst + "."):
            continue
        graph.setdefault(e.src, set()).add(e.dst)
        graph.setdefault(e.dst, set())
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def strong(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                strong(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            strong(v)
    return out


def test_every_module_stands_on_a_floor():
    for name in modules(SRC, "scarapid"):
        floor_of(name)


def test_no_import_points_to_a_higher_floor():
    bad = upward(imports(SRC, "scarapid"))
    assert not bad, "imports that point up a floor:\n" + "\n".join(bad)


def test_no_import_circle():
    found = cycles(imports(SRC, "scarapid"))
    assert not found, "import circles:\n" + "\n".join(" <-> ".join(c) for c in found)


def test_the_readme_lists_the_floors():
    text = (SRC.parent / "README.md").read_text()
    section = text[text.index("## How data flows") :]
    section = section[: section.index("\n## ", 3)]
    for floor, _ in FLOORS:
        assert f"**{floor}**" in section, f"the README's 'How data flows' does not name the floor {floor!r}"


# ---- the test of the test: a small package with one import of each kind ---------------------------


@pytest.fixture
def house(tmp_path: Path) -> Path:
    files = {
        "pkg/__init__.py": "",
        "pkg/low.py": "import math\n",
        "pkg/mid.py": "from pkg import low\n",
        "pkg/high.py": "from pkg.mid import thing\n",
    }
    for rel, text in files.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    return tmp_path


FLOORS3 = (("low", ("pkg.low",)), ("mid", ("pkg.mid",)), ("high", ("pkg.high", "pkg")))


def test_a_clean_house_passes(house: Path):
    edges = imports(house, "pkg")
    assert {(e.src, e.dst) for e in edges} == {("pkg.mid", "pkg.low"), ("pkg.high", "pkg.mid")}
    assert upward(edges, FLOORS3) == [] and cycles(edges) == []


@pytest.mark.parametrize(
    ("code", "where"),
    [
        ("from pkg import mid\n", "top"),
        ("def f():\n    from pkg.mid import x\n", "function"),
        ("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from pkg.high import y\n", "TYPE_CHECKING"),
        ("import pkg.high\n", "top"),
    ],
)
def test_an_upward_import_fails_wherever_it_stands(house: Path, code: str, where: str):
    (house / "pkg/low.py").write_text(textwrap.dedent(code))
    edges = imports(house, "pkg")
    bad = upward(edges, FLOORS3)
    assert len(bad) == 1 and bad[0].startswith("pkg.low:") and f"[{where}]" in bad[0]
    assert cycles(edges), "the upward import closes a circle through mid (and high)"


def test_a_circle_on_one_floor_fails(house: Path):
    (house / "pkg/a.py").write_text("from pkg import b\n")
    (house / "pkg/b.py").write_text("def f():\n    from pkg.a import g\n")
    floors = (("one", ("pkg.a", "pkg.b")), *FLOORS3)
    edges = imports(house, "pkg")
    assert upward(edges, floors) == []
    assert cycles(edges) == [["pkg.a", "pkg.b"]]
