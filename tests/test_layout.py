"""The package's layout: imports run one way, from the CLI down to the model, and never in a cycle.

Every import statement of every module is read from its source (module level and inside
functions alike), so a lazy import cannot hide an upward dependency.
"""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "aeroelastic_jsbsim"

# Layers, lowest first. A module may import from its own subpackage and from any lower layer;
# two subpackages of one layer do not import each other.
LAYERS = [
    {"errors"},  # the one base class of bad input: every layer's errors derive from it
    {"units", "outputs", "_lazy"},
    {"model"},
    {"sources", "method"},
    {"gusts", "jsbsim_io"},
    {"aircraft"},
    {"coupling"},
    {"ase"},
    {"campaigns"},
    {"cli"},
    {"__main__"},
]
TOP_MODULES = {"__init__", "__main__", "_lazy", "cli", "units", "outputs", "errors"}
SUBPACKAGES = {"model", "sources", "method", "gusts", "jsbsim_io", "aircraft", "coupling", "ase", "campaigns"}
RANK = {name: i for i, layer in enumerate(LAYERS) for name in layer}


def _modules() -> dict[str, Path]:
    out = {}
    for p in sorted(PACKAGE.rglob("*.py")):
        rel = p.relative_to(PACKAGE).with_suffix("").parts
        name = ".".join(("aeroelastic_jsbsim", *rel))
        out[name.removesuffix(".__init__")] = p
    return out


def _imports(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """Package modules that ``name`` imports (a name imported from a package that is itself a
    module counts as that module)."""
    is_pkg = path.name == "__init__.py"
    here = name if is_pkg else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            targets = [(a.name, []) for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here.split(".")
                base = base[: len(base) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            targets = [(mod, [a.name for a in node.names])]
        else:
            continue
        for mod, names in targets:
            if not mod.startswith("aeroelastic_jsbsim"):
                continue
            subs = [f"{mod}.{n}" for n in names if f"{mod}.{n}" in modules]
            found.update(subs or ([mod] if mod in modules else []))
    found.discard(name)
    return found


def _graph() -> dict[str, set[str]]:
    modules = _modules()
    return {n: _imports(n, p, modules) for n, p in modules.items()}


def _unit(module: str) -> str:
    """The layer unit of a module: its subpackage, or the top-level module's own name."""
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "__init__"


def test_every_module_belongs_to_a_layer():
    units = {_unit(m) for m in _modules()}
    assert units - {"__init__"} <= set(RANK), f"modules outside the layers: {sorted(units - set(RANK))}"
    tops = {p.stem for p in PACKAGE.glob("*.py")}
    assert tops <= TOP_MODULES, f"modules at the package top beyond the few: {sorted(tops - TOP_MODULES)}"
    subs = {p.parent.name for p in PACKAGE.glob("*/__init__.py")}
    assert subs == SUBPACKAGES


def test_no_upward_or_sideways_import():
    bad = []
    for mod, deps in _graph().items():
        u = _unit(mod)
        if u == "__init__":
            continue
        for d in deps:
            v = _unit(d)
            if v == u or v == "__init__" and d == "aeroelastic_jsbsim":
                continue
            if RANK[v] >= RANK[u]:
                bad.append(f"{mod} -> {d}")
    assert not bad, "imports that do not go down a layer:\n" + "\n".join(sorted(bad))


def test_no_import_cycle():
    graph = _graph()
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    cycles: list[list[str]] = []
    counter = [0]

    def visit(v: str) -> None:  # Tarjan's strongly connected components
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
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
                cycles.append(sorted(comp))

    for v in graph:
        if v not in index:
            visit(v)
    assert not cycles, f"import cycles: {cycles}"


def test_the_checker_sees_an_upward_import(tmp_path):
    """The reader finds relative, absolute and function-level imports (a planted upward one)."""
    src = tmp_path / "x.py"
    src.write_text("def f():\n    from aeroelastic_jsbsim.coupling.simulation import FlexibleSimulation\n")
    modules = _modules()
    deps = _imports("aeroelastic_jsbsim.method.x", src, modules)
    assert deps == {"aeroelastic_jsbsim.coupling.simulation"}
    src.write_text("from ..coupling import simulation\n")
    assert _imports("aeroelastic_jsbsim.method.x", src, modules) == {"aeroelastic_jsbsim.coupling.simulation"}
