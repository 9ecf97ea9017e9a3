"""The package's layering (dsac/__init__.py's docstring) holds: every module imports only from its
own layer or the layers before it, and there is no import cycle.

Imports are read from the source (``ast``), lazy ones inside functions included, so a module
cannot hide an upward import behind a function call.
"""

from __future__ import annotations

import ast
import re
from pathlib import Path

import pytest

import dsac

PACKAGE = Path(dsac.__file__).resolve().parent

def _layers() -> tuple[str, ...]:
    """dsac's layers in order, as dsac/__init__.py's docstring numbers them (stated only there)."""
    return tuple(re.findall(r"^\d+\. :mod:`dsac\.(\w+)`", dsac.__doc__, flags=re.M))


#: a module may import its own layer and those before it. ``reference`` stands apart: the
#: oracle shares no code with the kernels.
LAYERS = _layers()
APART = {"reference": set()}


def _modules() -> dict[str, Path]:
    out = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        rel = path.relative_to(PACKAGE).with_suffix("")
        parts = ["dsac", *rel.parts]
        if parts[-1] == "__init__":
            parts.pop()
        out[".".join(parts)] = path
    return out


MODULES = _modules()


def _imports(name: str, path: Path) -> set[str]:
    """The dsac modules ``name`` imports (absolute and relative, anywhere in the file)."""
    tree = ast.parse(path.read_text(), str(path))
    is_pkg = path.name == "__init__.py"
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    found: set[str] = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.split(".")[0] == "dsac")
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                parent = base[: len(base) - node.level + 1]
                mod = ".".join(parent + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if mod.split(".")[0] != "dsac":
                continue
            for a in node.names:  # `from . import kernels` imports a module
                if mod == "dsac" and a.name == "__version__":
                    continue  # the version is read from the installed metadata, not a layer
                sub = f"{mod}.{a.name}"
                found.add(sub if sub in MODULES else mod)
    return {m for m in found if m != name}


def _group(module: str) -> str | None:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else None  # None: the package facade dsac/__init__


def test_every_module_is_in_a_layer():
    groups = {_group(m) for m in MODULES} - {None, "__main__"}
    assert groups <= set(LAYERS) | set(APART), groups - set(LAYERS) - set(APART)


@pytest.mark.parametrize("module",
                         sorted(m for m in MODULES if _group(m) not in (None, "__main__")))
def test_imports_point_up_the_layers(module):
    group = _group(module)
    bad = []
    for imp in sorted(_imports(module, MODULES[module])):
        g = _group(imp)
        if g is None:
            bad.append(f"{imp} (the package facade: import the module itself)")
        elif group in APART:
            if g != group and g not in APART[group]:
                bad.append(imp)
        elif g in APART or LAYERS.index(g) > LAYERS.index(group):
            bad.append(imp)
    assert not bad, f"{module} imports above its layer: {bad}"


def test_no_import_cycle():
    graph = {m: _imports(m, p) & set(MODULES) for m, p in MODULES.items()}
    # a package's __init__ re-exporting its modules is not a cycle with them
    for m in graph:
        graph[m] = {i for i in graph[m] if not m.startswith(i + ".")}
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m):
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                raise AssertionError("import cycle: " + " -> ".join(stack[stack.index(n):] + [n]))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


def test_no_module_is_too_long():
    generated = {"dsac.kernels.dop853"}
    long = {m: n for m, p in MODULES.items()
            if m not in generated and (n := len(p.read_text().splitlines())) > 520}
    assert not long, long


@pytest.mark.parametrize("group", [*LAYERS, *APART])
def test_importing_a_layer_loads_nothing_above_it(group):
    """The same rule at run time: in a fresh interpreter, importing every module of a layer
    loads no dsac module of a later layer (the package facade loads its names lazily)."""
    import json
    import subprocess
    import sys

    mods = sorted(m for m in MODULES if _group(m) == group and not m.endswith("__main__"))
    code = ("import json, sys\n" + "".join(f"import {m}\n" for m in mods)
            + "print(json.dumps(sorted(m for m in sys.modules if m.startswith('dsac.'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = {_group(m) for m in json.loads(out.stdout)} - {None}
    allowed = ({group} | APART[group]) if group in APART else set(LAYERS[: LAYERS.index(group) + 1])
    assert loaded <= allowed, f"importing dsac.{group} loads {sorted(loaded - allowed)}"
