"""The layers contract: imports go one way, from the command line down to the foundation.

Every module of the package is read with ``ast`` (nothing is imported), and every reference
to another package module is collected: ``import`` and ``from … import`` statements at any
depth (the lazy ones inside functions too) and string literals that name a package module
(``importlib.import_module("dualarm_cli.x")``, ``"dualarm_cli.x:attr"`` specs of the
registry and of the config tables). Each module belongs to a unit (a top-level module or
subpackage; :data:`SPLIT` packages are split one level further), each unit to a layer of
:data:`LAYERS`. The contract fails on

* a *back-edge*: a unit importing a unit of a higher layer, or a peer of its own layer
  (the parts of one :data:`SPLIT` package may import each other);
* a *cycle* between units (a strongly connected component of more than one unit).

Imports inside one unit are free (a unit's modules are one concept).
"""

from __future__ import annotations

import ast
import re
from collections import defaultdict
from pathlib import Path

PACKAGE = "dualarm_cli"
ROOT = Path(__file__).resolve().parents[2] / PACKAGE

#: The layers, lowest first. A unit may import units of lower layers only; the units of
#: one layer are peers that do not import each other. ``dualarm_cli`` itself is the public
#: API: its names load their modules lazily (strings), so it sits on top.
LAYERS: list[tuple[str, ...]] = [
    ("_version", "paper", "errors", "numerics"),  # foundation: no package imports
    ("runtime",),  # files, run folders, cache, worker processes, MuJoCo import, switches
    ("robot",),  # the numeric domain, from the arms up to the simulation
    ("trajectory",),
    ("planning", "optimize", "control"),
    ("sim",),
    ("plugins",),  # the registry of methods and the checked optimizer call
    ("config",),  # pydantic models (they convert into the domain's dataclasses)
    ("report", "compare"),  # read results (arrays or files); import no stage
    ("stages",),  # config -> library -> outputs, and reproduce
    ("cli",),  # the command line
    ("",),  # dualarm_cli/__init__.py: the lazy public API
    ("examples",),  # the shipped examples: user code over the public API
]
#: Packages whose direct children (modules or subpackages) are units of their own: their
#: parts must not form cycles either (a stage does not import the stage that uses it).
SPLIT = ("stages", "report")
#: A string that names a package module (what ``importlib.import_module`` would be given).
SPEC = re.compile(rf"^{PACKAGE}(\.\w+)+(:\w+)?$")


def module_names() -> dict[str, Path]:
    """Dotted name of every module of the package → its file."""
    out = {}
    for path in ROOT.rglob("*.py"):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


def _resolve(name: str, modules: dict[str, Path]) -> str | None:
    """The package module ``name`` refers to (``a.b.attr`` → ``a.b``), or ``None``."""
    name = name.partition(":")[0]
    while name:
        if name in modules:
            return name
        name = name.rpartition(".")[0]
    return None


def imports_of(name: str, path: Path, modules: dict[str, Path]) -> set[str]:
    """Package modules one module refers to: imports at any depth and module strings."""
    package = name if path.name == "__init__.py" else name.rpartition(".")[0]
    found: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = package.split(".")[: len(package.split(".")) - node.level + 1]
                mod = ".".join([*base, node.module] if node.module else base)
            else:
                mod = node.module or ""
            for alias in node.names:  # a submodule imported by name, else the module itself
                sub = f"{mod}.{alias.name}"
                found.add(sub if sub in modules else mod)
        elif isinstance(node, ast.Constant) and isinstance(node.value, str):
            target = _named_module(node.value, modules)
            if target:
                found.add(target)
    out = {_resolve(m, modules) for m in found if m.split(".")[0] == PACKAGE}
    return {m for m in out if m is not None and m != name}


def _named_module(text: str, modules: dict[str, Path]) -> str | None:
    """The module a string names: ``"pkg.mod"``, ``"pkg.mod:attr"`` or ``"pkg.mod.attr"``."""
    if not SPEC.match(text):
        return None
    module, colon, _ = text.partition(":")
    if module in modules:
        return module
    parent = module.rpartition(".")[0]
    return parent if not colon and parent in modules and parent != PACKAGE else None


def unit_of(module: str) -> str:
    """``dualarm_cli.stages.control.run`` → ``stages.control``; ``dualarm_cli.sim.loop`` →
    ``sim``; ``dualarm_cli`` → ``""``."""
    parts = module.split(".")[1:]
    if not parts:
        return ""
    return ".".join(parts[:2]) if parts[0] in SPLIT and len(parts) > 1 else parts[0]


def layer_of(unit: str) -> int:
    top = unit.split(".")[0]
    for i, names in enumerate(LAYERS):
        if top in names:
            return i
    raise AssertionError(f"{PACKAGE}.{unit} is in no layer of tests/project/test_layers.py LAYERS")


def unit_graph() -> dict[tuple[str, str], list[tuple[str, str]]]:
    """(importing unit, imported unit) → the module edges behind it."""
    modules = module_names()
    edges: dict[tuple[str, str], list[tuple[str, str]]] = defaultdict(list)
    for name, path in modules.items():
        for target in imports_of(name, path, modules):
            a, b = unit_of(name), unit_of(target)
            if a != b:
                edges[a, b].append((name, target))
    return edges


def strongly_connected(nodes: set[str], succ: dict[str, set[str]]) -> list[list[str]]:
    """Tarjan's strongly connected components."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in sorted(succ.get(v, ())):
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
            out.append(sorted(comp))

    for v in sorted(nodes):
        if v not in index:
            visit(v)
    return out


def _show(unit: str) -> str:
    return f"{PACKAGE}.{unit}" if unit else PACKAGE


def test_every_module_is_read():
    modules = module_names()
    assert f"{PACKAGE}.stages.control.run" in modules and f"{PACKAGE}.cli" in modules
    for name in modules:
        layer_of(unit_of(name))  # each is in a layer


def test_no_import_goes_up_or_across_a_layer():
    bad = []
    for (a, b), why in sorted(unit_graph().items()):
        same_package = a.split(".")[0] == b.split(".")[0]
        if layer_of(b) > layer_of(a) or (layer_of(b) == layer_of(a) and not same_package):
            src, dst = why[0]
            more = f" (and {len(why) - 1} more)" if len(why) > 1 else ""
            bad.append(f"{_show(a)} -> {_show(b)}: {src} imports {dst}{more}")
    assert not bad, (
        "imports against the layers (tests/project/test_layers.py LAYERS):\n" + "\n".join(bad)
    )


def test_no_cycle_between_units():
    edges = unit_graph()
    succ: dict[str, set[str]] = defaultdict(set)
    nodes: set[str] = set()
    for a, b in edges:
        succ[a].add(b)
        nodes |= {a, b}
    cycles = [c for c in strongly_connected(nodes, succ) if len(c) > 1]
    text = []
    for comp in cycles:
        inner = [
            f"  {s} -> {d}"
            for (a, b), why in sorted(edges.items())
            for s, d in why[:1]
            if a in comp and b in comp
        ]
        text.append(" <-> ".join(_show(u) for u in comp) + "\n" + "\n".join(inner))
    assert not cycles, "cycles between units:\n" + "\n".join(text)
