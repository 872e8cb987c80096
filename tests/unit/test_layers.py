"""The import layering of ``src/bcaco``, read from the source with :mod:`ast`.

Intended, each layer using only those below it: cli → bench / viz / ros → api / results → smoothing →
planners → maps → geometry → errors. The rules:

* geometry imports none of maps, planners, smoothing, bench, viz, cli, ros;
* maps imports none of planners, smoothing, bench, viz, cli, ros, api;
* planners imports none of smoothing, bench, viz, cli, ros, api, results; errors imports none of them;
* smoothing imports none of api, results, bench, viz, cli, ros; api and results none of bench, viz, cli, ros;
* no library package (everything but ``cli``) imports ``cli``;
* viz imports bench only for type annotations (under ``if TYPE_CHECKING:``); matplotlib only in viz;
* no import circle between packages, nor between modules (run-time imports, wherever they sit), and no
  module imports the package root (which imports the subpackages, some on first use);
* an import inside a function is of an optional or heavy dependency (:data:`LAZY_OK`) or says why in a
  comment on its own line or the line before.
"""

from __future__ import annotations

import ast
import io
import tokenize
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[2] / "src" / "bcaco"

#: layer -> layers it must not import.
FORBIDDEN: dict[str, frozenset[str]] = {
    "geometry": frozenset({"maps", "planners", "smoothing", "bench", "viz", "cli", "ros"}),
    "maps": frozenset({"planners", "smoothing", "bench", "viz", "cli", "ros", "api"}),
    "planners": frozenset({"smoothing", "bench", "viz", "cli", "ros", "api", "results"}),
    "smoothing": frozenset({"bench", "viz", "cli", "ros", "api", "results"}),
    "api": frozenset({"bench", "viz", "cli", "ros"}),
    "results": frozenset({"bench", "viz", "cli", "ros"}),
    "errors": frozenset({"geometry", "maps", "planners", "smoothing", "bench", "viz", "cli", "ros", "api"}),
}
#: layer -> layers it may import only under ``if TYPE_CHECKING:``.
TYPES_ONLY: dict[str, frozenset[str]] = {"viz": frozenset({"bench"})}
#: The command line; every other layer is library code and must not import it.
CLI = "cli"
#: Top-level packages an import inside a function may name without a comment: optional extras or heavy
#: dependencies that cost cold start.
LAZY_OK = (
    "matplotlib",
    "distributed",
    "rclpy",
    "nav_msgs",
    "geometry_msgs",
    "std_msgs",
    "rcl_interfaces",
    "builtin_interfaces",
    "rosbags",
    "scipy.interpolate",
    "yaml",
    "PIL",
    "selenium",
    "tracemalloc",
    "multiprocessing",
)


@dataclass(frozen=True)
class Import:
    """One imported module as the source names it."""

    module: str  # the importing module, e.g. "bcaco.maps.grid"
    target: str  # the imported module, e.g. "bcaco.geometry.segment" or "numpy"
    line: int
    in_function: bool
    type_checking: bool
    commented: bool

    def where(self) -> str:
        return f"{self.module}:{self.line}"


def module_names(package: Path = PACKAGE) -> dict[str, Path]:
    """``{"bcaco.maps.grid": path, "bcaco.maps": path/__init__.py, ...}``."""
    out = {}
    for path in sorted(package.rglob("*.py")):
        parts = list(path.relative_to(package.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join(parts)] = path
    return out


def layer(module: str) -> str:
    """``"maps"`` for ``bcaco.maps.grid``, ``"api"`` for ``bcaco.api``, ``"bcaco"`` for the package itself;
    ``bcaco.__main__`` belongs to the command line."""
    parts = module.split(".")
    if len(parts) == 1:
        return parts[0]
    return CLI if parts[1] == "__main__" else parts[1]


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING"
    )


def _comment_lines(source: str) -> set[int]:
    tokens = tokenize.generate_tokens(io.StringIO(source).readline)
    return {tok.start[0] for tok in tokens if tok.type == tokenize.COMMENT}


def imports(module: str, source: str, is_package: bool, modules: Iterable[str]) -> list[Import]:
    """Every import in ``source`` (of ``module``), each imported name resolved to the module it comes from."""
    known = set(modules)
    comments = _comment_lines(source)
    here = module.split(".") if is_package else module.split(".")[:-1]
    out: list[Import] = []

    def add(node: ast.Import | ast.ImportFrom, target: str, in_function: bool, type_checking: bool) -> None:
        end = node.end_lineno or node.lineno
        commented = any(k in comments for k in range(node.lineno - 1, end + 1))
        out.append(Import(module, target, node.lineno, in_function, type_checking, commented))

    def visit(node: ast.AST, in_function: bool, type_checking: bool) -> None:
        if isinstance(node, ast.Import):
            for alias in node.names:
                add(node, alias.name, in_function, type_checking)
            return
        if isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - node.level + 1]
                source_module = ".".join(base + ([node.module] if node.module else []))
            else:
                source_module = node.module or ""
            for alias in node.names:
                sub = f"{source_module}.{alias.name}"
                add(node, sub if sub in known else source_module, in_function, type_checking)
            return
        if isinstance(node, ast.If) and _is_type_checking(node.test):
            for child in node.body:
                visit(child, in_function, True)
            for child in node.orelse:
                visit(child, in_function, type_checking)
            return
        inner = in_function or isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
        for child in ast.iter_child_nodes(node):
            visit(child, inner, type_checking)

    visit(ast.parse(source), False, False)
    return out


def all_imports(package: Path = PACKAGE) -> list[Import]:
    modules = module_names(package)
    out = []
    for name, path in modules.items():
        out += imports(name, path.read_text(encoding="utf-8"), path.name == "__init__.py", modules)
    return out


def internal(imps: Iterable[Import], root: str = "bcaco") -> list[Import]:
    return [i for i in imps if i.target == root or i.target.startswith(root + ".")]


def layer_violations(imps: Iterable[Import]) -> list[str]:
    """Imports that break :data:`FORBIDDEN`, :data:`TYPES_ONLY` or the "nothing imports cli" rule."""
    bad = []
    for i in internal(imps):
        src, dst = layer(i.module), layer(i.target)
        if dst in FORBIDDEN.get(src, ()):
            bad.append(f"{i.where()}: {src} imports {dst} ({i.target})")
        elif dst == CLI and src != CLI:
            bad.append(f"{i.where()}: library package {src} imports the command line ({i.target})")
        elif dst in TYPES_ONLY.get(src, ()) and not i.type_checking:
            bad.append(f"{i.where()}: {src} imports {dst} at run time ({i.target}); only under TYPE_CHECKING")
    return bad


def layer_graph(imps: Iterable[Import]) -> dict[str, set[str]]:
    """Layer → layers it imports at run time (imports inside functions included)."""
    graph: dict[str, set[str]] = {}
    for i in internal(imps):
        src, dst = layer(i.module), layer(i.target)
        if src != dst and not i.type_checking:
            graph.setdefault(src, set()).add(dst)
    return graph


def cycles(graph: Mapping[str, Iterable[str]]) -> list[list[str]]:
    """The strongly connected components of more than one node (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out = []

    def connect(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph.get(v, ()):
            if w not in index:
                connect(w)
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
            connect(v)
    return sorted(out)


def module_graph(imps: Iterable[Import]) -> dict[str, set[str]]:
    """Module → modules it imports at run time (imports inside functions included, ``TYPE_CHECKING``
    blocks left out); a module's import of its own package's ``__init__`` counts too."""
    graph: dict[str, set[str]] = {}
    for i in internal(imps):
        if i.module != i.target and not i.type_checking:
            graph.setdefault(i.module, set()).add(i.target)
    return graph


def unexplained_lazy_imports(imps: Iterable[Import]) -> list[str]:
    """Imports inside functions neither of :data:`LAZY_OK` nor commented."""
    return [
        f"{i.where()}: {i.target} imported inside a function without a comment saying why"
        for i in imps
        if i.in_function
        and not i.commented
        and not any(i.target == ok or i.target.startswith(ok + ".") for ok in LAZY_OK)
    ]


# ---------------------------------------------------------------------------------------------------
# the checker itself, on small made-up modules
# ---------------------------------------------------------------------------------------------------

TOY_MODULES = (
    *("bcaco", "bcaco.api", "bcaco.cli", "bcaco.maps", "bcaco.maps.grid", "bcaco.geometry"),
    *("bcaco.geometry.segment", "bcaco.viz", "bcaco.viz.plot", "bcaco.bench", "bcaco.bench.summary"),
)


def toy(module: str, source: str, is_package: bool = False) -> list[Import]:
    return imports(module, source, is_package, TOY_MODULES)


def test_relative_imports_resolve_to_modules() -> None:
    imps = toy(
        "bcaco.viz.plot", "from .. import api\nfrom ..maps import grid\nfrom ..maps.grid import GridMap\n"
    )
    assert [i.target for i in imps] == ["bcaco.api", "bcaco.maps.grid", "bcaco.maps.grid"]
    imps = toy("bcaco.maps", "from .grid import GridMap\nfrom . import grid\n", is_package=True)
    assert [i.target for i in imps] == ["bcaco.maps.grid", "bcaco.maps.grid"]


def test_checker_flags_each_rule() -> None:
    assert layer_violations(toy("bcaco.geometry.segment", "from ..maps.grid import GridMap\n")) == [
        "bcaco.geometry.segment:1: geometry imports maps (bcaco.maps.grid)"
    ]
    assert layer_violations(toy("bcaco.maps.grid", "def f():\n    from .. import api  # lazy\n")) == [
        "bcaco.maps.grid:2: maps imports api (bcaco.api)"
    ]
    assert layer_violations(toy("bcaco.bench.summary", "import bcaco.cli\n")) == [
        "bcaco.bench.summary:1: library package bench imports the command line (bcaco.cli)"
    ]
    viz = "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..bench.summary import Row\n"
    assert layer_violations(toy("bcaco.viz.plot", viz)) == []
    assert layer_violations(toy("bcaco.viz.plot", "from ..bench.summary import Row\n")) == [
        "bcaco.viz.plot:1: viz imports bench at run time (bcaco.bench.summary); only under TYPE_CHECKING"
    ]
    assert layer_violations(toy("bcaco.cli", "from ..bench import summary\n", is_package=True)) == []


def test_checker_finds_cycles() -> None:
    assert cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert cycles({"a": {"b"}, "b": {"c"}}) == []
    imps = toy("bcaco.maps.grid", "from ..geometry import segment\n") + toy(
        "bcaco.geometry.segment", "def f():\n    from ..maps.grid import GridMap  # why\n"
    )
    assert cycles(layer_graph(imps)) == [["geometry", "maps"]]
    typed = "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..maps.grid import GridMap\n"
    assert cycles(layer_graph(toy("bcaco.maps.grid", "from ..geometry import segment\n") + toy(
        "bcaco.geometry.segment", typed
    ))) == []  # fmt: skip


def test_checker_finds_module_cycles_through_functions_but_not_type_checking() -> None:
    lazy = toy("bcaco.maps.grid", "def f():\n    from ..bench import summary  # why\n") + toy(
        "bcaco.bench.summary", "from ..maps import grid\n"
    )
    assert cycles(module_graph(lazy)) == [["bcaco.bench.summary", "bcaco.maps.grid"]]
    typed = "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from ..bench import summary\n"
    back = toy("bcaco.bench.summary", "from ..maps import grid\n")
    assert cycles(module_graph(toy("bcaco.maps.grid", typed) + back)) == []


def test_checker_wants_a_reason_for_function_level_imports() -> None:
    src = (
        "def f():\n"
        "    import numpy as np\n"
        "    import matplotlib.pyplot as plt\n"
        "    # here: the grid module imports this one\n"
        "    from ..maps import grid\n"
        "    from scipy.interpolate import BSpline\n"
        "    from scipy.optimize import minimize\n"
        "    import json  # here: only the report needs it\n"
    )
    assert unexplained_lazy_imports(toy("bcaco.viz.plot", src)) == [
        "bcaco.viz.plot:2: numpy imported inside a function without a comment saying why",
        "bcaco.viz.plot:7: scipy.optimize imported inside a function without a comment saying why",
    ]
    assert unexplained_lazy_imports(toy("bcaco.viz.plot", "import numpy as np\n")) == []


# ---------------------------------------------------------------------------------------------------
# the package
# ---------------------------------------------------------------------------------------------------


def test_the_package_is_read() -> None:
    imps = all_imports()
    layers = {layer(m) for m in module_names()}
    assert {
        "cli",
        "bench",
        "viz",
        "ros",
        "api",
        "planners",
        "smoothing",
        "maps",
        "geometry",
        "errors",
    } <= layers
    assert any(i.module == "bcaco.maps.grid" and i.target == "bcaco.errors" for i in imps)


def test_layers_are_respected() -> None:
    assert layer_violations(all_imports()) == []


def test_matplotlib_only_in_viz() -> None:
    outside = [
        i.where()
        for i in all_imports()
        if i.target.split(".")[0] == "matplotlib" and layer(i.module) != "viz"
    ]
    assert outside == []


def test_no_import_circle_between_packages() -> None:
    assert cycles(layer_graph(all_imports())) == []


def test_no_import_circle_between_modules() -> None:
    """No module reaches itself through imports, counting imports inside functions (``TYPE_CHECKING``
    blocks aside): every module can be read, tested and changed with only the ones below it in mind."""
    assert cycles(module_graph(all_imports())) == []


def test_no_module_imports_the_package_root() -> None:
    """``bcaco/__init__.py`` imports its subpackages, some on first use (``bcaco.viz``, ``bcaco.bench``,
    ... by :func:`importlib.import_module`, which the graph above cannot see): a module that imported the
    root back (say, for ``__version__``) would close a circle through it. Only ``bcaco.__main__`` may."""
    assert [
        i.where() for i in internal(all_imports()) if i.target == "bcaco" and i.module != "bcaco.__main__"
    ] == []


#: Known exceptions waiting for a comment in a file being edited elsewhere (module, imported module);
#: an entry that no longer applies fails the test, so the list only shrinks.
PENDING_COMMENT: set[tuple[str, str]] = set()


def test_function_level_imports_are_optional_heavy_or_explained() -> None:
    imps = all_imports()
    unexplained = {i.where(): (i.module, i.target) for i in imps if unexplained_lazy_imports([i])}
    assert [w for w, key in unexplained.items() if key not in PENDING_COMMENT] == []
    assert PENDING_COMMENT <= set(unexplained.values()), "an entry of PENDING_COMMENT is fixed: remove it"
