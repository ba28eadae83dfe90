"""The package's layering, checked on its source: each layer imports only the layers
below it (function-level imports included), declarations import only the model layer,
only the application (and the top-level facade) imports the registry, analyses neither
write files nor draw, and every exception class lives in ``pardesign.errors``."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

import pardesign

PACKAGE = Path(pardesign.__file__).resolve().parent
MECHANISMS = Path(pardesign.mechanisms.__file__).resolve().parent if hasattr(pardesign, "mechanisms") else None

BASE = {"pardesign.errors", "pardesign.caching", "pardesign.codegen", "pardesign.provenance"}
ALLOWED = {  # layer -> the pardesign modules (prefixes) it may import
    "model": BASE | {"pardesign.model"},
    "kinematics": BASE | {"pardesign.model", "pardesign.kinematics"},
    "analysis": BASE | {"pardesign.model", "pardesign.kinematics", "pardesign.analysis"},
    "synthesis": BASE | {"pardesign.model", "pardesign.kinematics", "pardesign.analysis", "pardesign.synthesis", "pardesign.io.atomic"},
    # io reads files into declarations: the MJCF import closes the file's home (kinematics) and
    # resolves the registered mechanism whose task coordinates a file borrows (mechanisms)
    "io": BASE | {"pardesign.model", "pardesign.kinematics", "pardesign.analysis", "pardesign.io", "pardesign.mechanisms"},
    "viz": BASE | {"pardesign.model", "pardesign.kinematics", "pardesign.analysis", "pardesign.synthesis", "pardesign.io", "pardesign.viz"},
    "mechanisms": {"pardesign.errors", "pardesign.model", "pardesign.mechanisms"},
}


def _modules() -> list[tuple[str, Path]]:
    from pardesign import mechanisms

    out = [(f"pardesign.{'.'.join(p.relative_to(PACKAGE).with_suffix('').parts)}", p) for p in PACKAGE.rglob("*.py")]
    mech_dir = Path(mechanisms.__file__).resolve().parent
    out += [(f"pardesign.mechanisms.{p.stem}", p) for p in mech_dir.glob("*.py")]
    return [(m.removesuffix(".__init__"), p) for m, p in out]


def _all_imports(path: Path) -> set[str]:
    names = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            names |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
            names |= {f"{node.module}.{a.name}" for a in node.names}  # "from pardesign import mechanisms"
    return names


def _imports(path: Path) -> set[str]:
    """The project modules ``path`` imports (and the old top-level names, if any)."""
    return {n for n in _all_imports(path) if n.split(".")[0] in ("pardesign", "design", "mechanisms", "optimize")}


def _layer(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 2 or (len(parts) == 2 and parts[1] in ALLOWED) else None


MODULES = _modules()


@pytest.mark.parametrize("module, path", MODULES, ids=[m for m, _ in MODULES])
def test_imports_follow_the_layers(module, path):
    imported = _imports(path)
    assert not {n for n in imported if n.split(".")[0] != "pardesign"}, "import through the old top-level names"
    layer = _layer(module)
    if layer not in ALLOWED:
        return  # app, the facade, testing: may use everything
    allowed = ALLOWED[layer]
    bad = sorted(n for n in imported if n != "pardesign" and not any(n == a or n.startswith(a + ".") for a in allowed)
                 and not (n.startswith("pardesign.") and n.count(".") == 1 and f"pardesign.{n.split('.')[1]}" in allowed))
    assert bad == [], f"{module} ({layer} layer) imports {bad}"


def test_the_layers_have_no_import_cycle():
    graph: dict[str, set[str]] = {}
    known = {m for m, _ in MODULES}
    for module, path in MODULES:
        graph[module] = {n for n in _imports(path) if n in known and n != module}
    state: dict[str, int] = {}

    def visit(node: str, stack: list[str]) -> None:
        state[node] = 1
        for nxt in graph[node]:
            if state.get(nxt) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(nxt):] + [nxt]) if nxt in stack else nxt)
            if nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = 2

    # the facade (pardesign/__init__) imports the layers for the API; cycles among modules only
    for module in graph:
        if module != "pardesign" and module not in state:
            visit(module, [module])


def test_analyses_neither_write_files_nor_draw():
    for module, path in MODULES:
        if _layer(module) not in ("model", "kinematics", "analysis"):
            continue
        source = path.read_text()
        tree = ast.parse(source)
        calls = {n.func.attr for n in ast.walk(tree) if isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute)}
        assert not calls & {"savefig", "to_netcdf", "to_zarr", "write_text", "write_bytes", "to_csv"}, module
        assert not {n for n in _all_imports(path) if n.split(".")[0] in ("matplotlib", "tqdm")}, module
        assert not any(isinstance(n, ast.Call) and isinstance(n.func, ast.Name) and n.func.id == "open" for n in ast.walk(tree)), module


def test_every_exception_class_is_in_the_errors_module():
    for module, path in MODULES:
        if module == "pardesign.errors":
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ClassDef):
                bases = {b.id if isinstance(b, ast.Name) else getattr(b, "attr", "") for b in node.bases}
                assert not any(b.endswith(("Error", "Exception")) for b in bases), f"{module}.{node.name}"
