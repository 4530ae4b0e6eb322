"""The import contract: d2gc's packages are the pipeline's stages and imports flow one way.

Every ``import`` of a d2gc module inside d2gc (module level or inside a function: both are
dependencies) is read from the source. A module may import its own package, any lower layer
and the ``allowed`` extras of its layer; never a higher layer, never in a cycle, and never a
name starting with ``_`` from another package.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[2] / "d2gc"

# Lowest first. A layer may import every layer before it; "sim" sits beside the pipeline's
# top and reads patterns only.
LAYERS = ("files", "diagnostics", "inputs", "lang", "runtime", "pattern", "pipeline", "tools", "agents", "cli")
BESIDE = {"sim": ("files", "diagnostics", "pattern")}
# The command line drives everything, the drape included; the agents' comparison loop pictures
# drapes (d2gc.sim.pictures) and the physics-based edit reads them.
EXTRA = {"cli": ("sim",), "agents": ("sim",)}


def module_name(path: Path) -> str:
    parts = list(path.relative_to(PACKAGE.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def layer_of(module: str) -> str | None:
    """The stage a module belongs to; None for the package root (``d2gc``: its version, the
    public API), which every stage may read and which may call every stage."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 and parts[1] != "__main__" else None


def target_of(module: str, name: str) -> str:
    """``from d2gc import cli`` imports the module d2gc.cli; ``from d2gc import __version__``
    and ``import d2gc`` the root."""
    return f"d2gc.{name}" if module == "d2gc" and name and (PACKAGE / name).is_dir() else module


def imports_of(path: Path) -> list[tuple[str, str, int]]:
    """(imported module, imported name or "", line) for every d2gc import in the file."""
    found = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.ImportFrom) and node.module and node.level == 0 and node.module.startswith("d2gc"):
            found += [(node.module, alias.name, node.lineno) for alias in node.names]
        elif isinstance(node, ast.Import):
            found += [(alias.name, "", node.lineno) for alias in node.names if alias.name.startswith("d2gc")]
    return found


def graph() -> dict[str, list[tuple[str, str, int]]]:
    return {module_name(p): imports_of(p) for p in sorted(PACKAGE.rglob("*.py"))}


def allowed_layers(layer: str) -> tuple[str, ...]:
    if layer in BESIDE:
        return (layer, *BESIDE[layer])
    return (*LAYERS[: LAYERS.index(layer) + 1], *EXTRA.get(layer, ()))


def upward_imports(modules: dict) -> list[str]:
    problems = []
    for module, imports in modules.items():
        own = layer_of(module)
        if own is None:
            continue
        allowed = allowed_layers(own)
        for target, name, line in imports:
            to = layer_of(target_of(target, name))
            if to is not None and to != own and to not in allowed:
                problems.append(f"{module}:{line} imports {target} ({own} may not import {to})")
    return problems


def private_imports(modules: dict) -> list[str]:
    return [f"{module}:{line} imports the private {target}.{name}"
            for module, imports in modules.items() for target, name, line in imports
            if name.startswith("_") and not name.startswith("__") and layer_of(target) != layer_of(module)]


def package_cycles(modules: dict) -> list[list[str]]:
    """Cycles between layers (packages), found by a depth-first search."""
    edges: dict[str, set[str]] = {}
    for module, imports in modules.items():
        for target, name, _ in imports:
            a, b = layer_of(module), layer_of(target_of(target, name))
            if a and b and a != b:
                edges.setdefault(a, set()).add(b)
    return _cycles(edges)


def module_cycles(modules: dict) -> list[list[str]]:
    """Cycles between modules through imports made when a module is loaded (top level)."""
    edges: dict[str, set[str]] = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        module = module_name(path)
        for node in ast.parse(path.read_text(encoding="utf-8")).body:
            targets = []
            if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("d2gc"):
                targets = [f"{node.module}.{a.name}" if f"{node.module}.{a.name}" in modules else node.module
                           for a in node.names]
            elif isinstance(node, ast.Import):
                targets = [a.name for a in node.names if a.name.startswith("d2gc")]
            edges.setdefault(module, set()).update(t for t in targets if t in modules and t != module)
    return _cycles(edges)


def _cycles(edges: dict[str, set[str]]) -> list[list[str]]:
    found, state = [], {}

    def visit(node: str, path: list[str]) -> None:
        state[node] = "open"
        for nxt in sorted(edges.get(node, ())):
            if state.get(nxt) == "open":
                found.append(path[path.index(nxt):] + [nxt] if nxt in path else [node, nxt])
            elif nxt not in state:
                visit(nxt, path + [nxt])
        state[node] = "done"

    for start in sorted(edges):
        if start not in state:
            visit(start, [start])
    return found


def test_every_package_is_a_known_layer():
    packages = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    modules = {p.stem for p in PACKAGE.glob("*.py")} - {"__init__", "__main__"}
    assert packages | modules <= set(LAYERS) | set(BESIDE), sorted(packages | modules)


def test_no_layer_imports_a_higher_one():
    assert upward_imports(graph()) == []


def test_no_cycle_between_packages():
    assert package_cycles(graph()) == []


def test_no_cycle_between_modules_at_load_time():
    assert module_cycles(graph()) == []


def test_no_private_name_is_imported_from_another_package():
    assert private_imports(graph()) == []


def test_no_two_modules_share_a_name():
    stems = [p.stem for p in PACKAGE.rglob("*.py") if p.stem not in ("__init__", "__main__")]
    assert sorted({s for s in stems if stems.count(s) > 1}) == []


@pytest.mark.parametrize("source, problem", [
    ({"d2gc.inputs.design": [("d2gc.tools.space", "classify", 3)]}, upward_imports),
    ({"d2gc.sim.mesh": [("d2gc.runtime.geometry", "edge_point", 3)]}, upward_imports),
    ({"d2gc.cli.app": [("d2gc.tools.lint", "_helper", 3)]}, private_imports),
    ({"d2gc.pattern.ir": [("d2gc.runtime.values", "Edge", 1)],
      "d2gc.runtime.values": [("d2gc.pattern.ir", "Pattern", 1)]}, package_cycles),
])
def test_the_contract_catches_what_it_forbids(source, problem):
    assert problem(source)
