"""The project's layout, checked on its import graph.

The graph is built from the sources' syntax trees (no import is executed): one node per module of
``ompl_exact``, ``planners``, ``scenes``, ``ompl_exact_bench`` and ``scripts/``, one edge per
``import`` statement — at module level and inside functions alike. The floors, bottom to top:

* ``ompl_exact``, the core, imports nothing of the project outside itself; its ``cli`` package
  (the ``ompl-exact`` command) is the one exception, and reaches the upper floors only inside
  functions, so that importing the core never loads them;
* ``planners`` and ``scenes`` stand on the core and do not import each other;
* ``ompl_exact_bench`` (the benchmarks) stands on those; it does not import the CLI (which imports
  it);
* ``scripts/`` are thin wrappers on top; nothing imports them.

No import cycle anywhere. Imports under ``if TYPE_CHECKING:`` are never executed: they count for the
floors (an annotation naming an upper floor is a dependency on it) but cannot make a cycle.
"""

from __future__ import annotations

import ast
import importlib.metadata
import subprocess
import sys
import tomllib
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("ompl_exact", "planners", "scenes", "ompl_exact_bench")
#: Directories of scripts (modules ``scripts.NAME``, not a package).
SCRIPT_DIRS = ("scripts",)
#: Compiled extension modules (C++ sources, no .py): leaves of the graph.
EXTENSIONS = ("ompl_exact._core",)
#: The importable top-level names the installed distribution may add to a user's environment.
INSTALLED = {"ompl_exact", "planners", "scenes", "ompl_exact_bench"}

@dataclass(frozen=True)
class Import:
    """One import statement's edge: ``source`` imports ``target`` (both module names)."""

    source: str
    target: str
    line: int
    in_function: bool
    type_only: bool

    def __str__(self) -> str:
        where = " (inside a function)" if self.in_function else ""
        return f"{self.source}:{self.line} imports {self.target}{where}"


def project_modules(root: Path, packages: Iterable[str], script_dirs: Iterable[str] = (),
                    extensions: Iterable[str] = ()) -> dict[str, Path | None]:
    """Module name -> source file (None for a compiled extension) of every module under ``root``."""
    modules: dict[str, Path | None] = {}
    for package in packages:
        for path in sorted((root / package).rglob("*.py")):
            parts = list(path.relative_to(root).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            modules[".".join(parts)] = path
    for directory in script_dirs:
        for path in sorted((root / directory).glob("*.py")):
            modules[f"{directory}.{path.stem}"] = path
    modules.update({name: None for name in extensions})
    return modules


def _resolve(name: str, modules: Mapping[str, object]) -> str | None:
    """The project module ``name`` denotes (its longest importable prefix), or None (not ours)."""
    while name and name not in modules:
        name = name.rpartition(".")[0]
    return name or None


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def imports(modules: Mapping[str, Path | None]) -> list[Import]:
    """Every edge between project modules, from each module's syntax tree."""
    edges: list[Import] = []
    for name, path in modules.items():
        if path is None:
            continue
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]

        def add(target: str | None, node: ast.stmt, in_function: bool, type_only: bool, name=name) -> None:
            if target is not None and target != name:
                edges.append(Import(name, target, node.lineno, in_function, type_only))

        def visit(node: ast.AST, in_function: bool, type_only: bool, package=package) -> None:
            for child in ast.iter_child_nodes(node):
                func = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
                if isinstance(child, ast.Import):
                    for alias in child.names:
                        add(_resolve(alias.name, modules), child, func, type_only)
                elif isinstance(child, ast.ImportFrom):
                    if child.level:
                        base = package.split(".")
                        base = base[:len(base) - (child.level - 1)] + ([child.module] if child.module else [])
                        base = ".".join(base)
                    else:
                        base = child.module or ""
                    for alias in child.names:
                        sub = f"{base}.{alias.name}"            # ``from pkg import submodule``
                        add(sub if sub in modules else _resolve(base, modules), child, func, type_only)
                elif isinstance(child, ast.If) and _is_type_checking(child.test):
                    for stmt in child.body:
                        visit(ast.Module(body=[stmt], type_ignores=[]), func, True)
                    for stmt in child.orelse:
                        visit(ast.Module(body=[stmt], type_ignores=[]), func, type_only)
                    continue
                visit(child, func, type_only)

        visit(ast.parse(path.read_text(encoding="utf-8"), str(path)), False, False)
    return edges


def cycles(nodes: Iterable[str], edges: Iterable[Import]) -> list[list[str]]:
    """The import cycles: strongly connected components of more than one module (Tarjan, iterative),
    over the edges that execute (not ``if TYPE_CHECKING:``)."""
    graph: dict[str, set[str]] = {n: set() for n in nodes}
    for e in edges:
        if not e.type_only:
            graph[e.source].add(e.target)
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []
    for root in graph:
        if root in index:
            continue
        work = [(root, iter(sorted(graph[root])))]
        index[root] = low[root] = len(index)
        stack.append(root)
        on_stack.add(root)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph[child]))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = []
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.append(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(sorted(component))
    return sorted(found)


def _in(module: str, *packages: str) -> bool:
    return any(module == p or module.startswith(p + ".") for p in packages)


def floor_violations(edges: Iterable[Import]) -> list[str]:
    """Every edge that breaks a floor rule (module docstring), as readable lines."""
    bad = []
    for e in edges:
        src, dst = e.source, e.target
        if _in(src, "ompl_exact.cli"):
            if _in(dst, "planners", "scenes", "ompl_exact_bench") and not e.in_function:
                bad.append(f"{e}: the CLI imports the upper floors only inside functions")
            if _in(dst, "scripts"):
                bad.append(f"{e}: nothing imports the scripts")
            continue
        if _in(src, "ompl_exact") and _in(dst, "planners", "scenes", "ompl_exact_bench", "ompl_exact.cli", "scripts"):
            bad.append(f"{e}: the core imports nothing above it")
        if _in(src, "planners") and _in(dst, "scenes", "ompl_exact_bench", "ompl_exact.cli", "scripts"):
            bad.append(f"{e}: planners imports only the core")
        if _in(src, "scenes") and _in(dst, "planners", "ompl_exact_bench", "ompl_exact.cli", "scripts"):
            bad.append(f"{e}: scenes imports only the core")
        if _in(src, "ompl_exact_bench") and _in(dst, "ompl_exact.cli", "scripts"):
            bad.append(f"{e}: the benchmarks import neither the CLI nor the scripts")
        if _in(src, "scripts") and _in(dst, "scripts"):
            bad.append(f"{e}: nothing imports the scripts")
    return bad


@pytest.fixture(scope="module")
def graph() -> tuple[dict[str, Path | None], list[Import]]:
    modules = project_modules(ROOT, PACKAGES, SCRIPT_DIRS, EXTENSIONS)
    return modules, imports(modules)


def _core(module: str) -> bool:
    return _in(module, "ompl_exact") and not _in(module, "ompl_exact.cli")


# ----------------------------------------------------------------------------- the checks can fail
def test_the_checks_find_a_cycle_and_an_upward_import(tmp_path):
    """A small tree with one circle through a function-level import and one import upwards."""
    for rel, text in {
        "ompl_exact/__init__.py": "from . import a\n",
        "ompl_exact/a.py": "from .b import f\n",
        "ompl_exact/b.py": "def f():\n    from ompl_exact import a\n    import scenes.x\n",
        "ompl_exact/c.py": "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .d import D\n",
        "ompl_exact/d.py": "from .c import C\n",
        "scenes/__init__.py": "", "scenes/x.py": "import planners\n", "planners/__init__.py": "",
        "ompl_exact/cli/__init__.py": "import planners\n",
        "scripts/s.py": "import ompl_exact\n",
    }.items():
        (tmp_path / rel).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / rel).write_text(text)
    modules = project_modules(tmp_path, ("ompl_exact", "planners", "scenes"), ("scripts",))
    edges = imports(modules)
    assert Import("ompl_exact.b", "ompl_exact.a", 2, True, False) in edges
    assert Import("ompl_exact.c", "ompl_exact.d", 3, False, True) in edges
    assert cycles(modules, edges) == [["ompl_exact.a", "ompl_exact.b"]]      # not c <-> d (type only)
    bad = floor_violations(edges)
    assert any("ompl_exact.b:3 imports scenes.x (inside a function): the core" in b for b in bad), bad
    assert any("scenes.x:1 imports planners: scenes imports only the core" in b for b in bad), bad
    assert any("ompl_exact.cli:1 imports planners: the CLI imports the upper floors only inside" in b
               for b in bad), bad
    assert len(bad) == 3, bad


def test_the_graph_covers_the_project(graph):
    modules, edges = graph
    for package in (*PACKAGES, "ompl_exact.cli", "ompl_exact_bench.hpp", "scenes.meshes"):
        assert package in modules
    assert any(m.startswith("scripts.") for m in modules)
    pairs = {(e.source, e.target, e.in_function) for e in edges}
    assert ("ompl_exact.cli.plan", "planners.query", True) in pairs
    assert ("planners.query", "ompl_exact.path", False) in pairs
    assert ("ompl_exact.checker", "ompl_exact._compiled", False) in pairs


# ----------------------------------------------------------------------------- no cycle
def test_no_import_cycle_outside_the_core(graph):
    modules, edges = graph
    outside = [c for c in cycles(modules, edges) if not all(_core(m) for m in c)]
    assert outside == []


def test_no_import_cycle_in_the_core(graph):
    modules, edges = graph
    assert cycles(modules, edges) == []


# ----------------------------------------------------------------------------- the floors
def test_every_floor_imports_only_downwards(graph):
    _, edges = graph
    assert floor_violations(edges) == []


def test_the_cli_reaches_every_upper_floor_lazily(graph):
    _, edges = graph
    lazily = {e.target.split(".")[0] for e in edges if _in(e.source, "ompl_exact.cli") and e.in_function}
    assert {"planners", "scenes", "ompl_exact_bench"} <= lazily


# ----------------------------------------------------------------------------- the scripts
SCRIPTS = sorted((ROOT / "scripts").glob("*.py"))


@pytest.mark.parametrize("script", SCRIPTS, ids=[s.name for s in SCRIPTS])
def test_each_script_is_a_thin_main_that_answers_help(script):
    tree = ast.parse(script.read_text(encoding="utf-8"))
    assert ast.get_docstring(tree), "a script says what it does in its docstring (its --help)"
    assert any(isinstance(n, ast.FunctionDef) and n.name == "main" for n in tree.body)
    parsers = [n for n in ast.walk(tree) if isinstance(n, ast.Call) and getattr(n.func, "attr", "") == "ArgumentParser"]
    assert parsers and all(any(k.arg == "description" and isinstance(k.value, ast.Name) and k.value.id == "__doc__"
                               for k in p.keywords) for p in parsers)
    # Its imports resolve against the installed packages (-P: not this source tree).
    proc = subprocess.run([sys.executable, "-P", str(script), "--help"], capture_output=True, text=True,
                          timeout=300, cwd=script.parent.parent.parent)
    assert proc.returncode == 0 and proc.stdout.startswith("usage:"), proc.stderr[-2000:]


# ----------------------------------------------------------------------------- installed names
def test_the_wheel_ships_only_our_names():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert set(config["tool"]["scikit-build"]["wheel"]["packages"]) == INSTALLED
    assert config["project"]["scripts"] == {"ompl-exact": "ompl_exact.cli:main"}


def test_the_installed_distribution_adds_only_our_top_level_names():
    files = importlib.metadata.distribution("ompl-exact").files or []
    top = {f.parts[0].removesuffix(".py") for f in files if not f.parts[0].endswith(".dist-info")
           and f.parts[0] not in ("..", "__pycache__")}
    assert top == INSTALLED, top
