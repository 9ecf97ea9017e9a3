"""The code map stays true: package docstrings name their modules, docs/ARCHITECTURE.md names
files and code that exist, and the source states what the code does, not its history.

* Every package of dsac (subpackages too) names each of its modules and subpackages in its
  docstring as ``:mod:`.name``` (or the full dotted name): a newcomer reads the package's list.
* docs/ARCHITECTURE.md: every path it cites exists, every dotted name (``dsac.study.run_shard``,
  ``Model.leap``, ``kernels/newton.newton_first_kernel``) resolves, every other backticked
  identifier is defined somewhere in dsac (or is a workflow rule or a name the code spells),
  each row of its phase table names a function defined in the file of that row, and the line
  cap it states is the one tests/docs/test_layering.py enforces.
* No source file under dsac/ or workflow/ carries history ("issue #", "used to be", "today's"):
  history belongs in commit messages.
"""

from __future__ import annotations

import ast
import builtins
import importlib
import re
from pathlib import Path

import pytest

import dsac

PACKAGE = Path(dsac.__file__).resolve().parent
ROOT = PACKAGE.parent
ARCHITECTURE = ROOT / "docs" / "ARCHITECTURE.md"
#: the folders a path in the docs is written relative to
BASES = (ROOT, PACKAGE, ROOT / "docs")
EXTENSIONS = (".py", ".md", ".smk", ".yaml", ".yml", ".rst", ".toml", ".sh", ".json")
#: phrases of history, never of what the code does (case-insensitive)
HISTORY = ("issue #", "used to be", "today's")
#: the usual abbreviations of modules outside dsac
ALIASES = {"xr": "xarray", "np": "numpy"}


def _packages() -> list[Path]:
    return sorted(p.parent for p in PACKAGE.rglob("__init__.py") if "__pycache__" not in p.parts)


def _members(pkg: Path) -> list[str]:
    """The modules and subpackages of the package at ``pkg``, by name."""
    mods = [p.stem for p in pkg.glob("*.py") if p.stem != "__init__"]
    subs = [p.name for p in pkg.iterdir() if (p / "__init__.py").is_file()]
    return sorted(mods + subs)


def _dotted(pkg: Path) -> str:
    return ".".join(pkg.relative_to(ROOT).parts)


@pytest.mark.parametrize("pkg", _packages(), ids=_dotted)
def test_package_docstring_names_every_module(pkg):
    doc = ast.get_docstring(ast.parse((pkg / "__init__.py").read_text(encoding="utf-8"))) or ""
    name = _dotted(pkg)
    missing = [m for m in _members(pkg)
               if not re.search(rf":mod:`~?(\.|{re.escape(name)}\.){re.escape(m)}`", doc)]
    assert not missing, f"{name}'s docstring names no :mod: for {missing}"


def _source_files() -> list[Path]:
    out = []
    for top in (PACKAGE, ROOT / "workflow"):
        out += [p for p in top.rglob("*") if p.is_file() and "__pycache__" not in p.parts
                and (p.suffix in EXTENSIONS or p.name == "Snakefile")]
    return sorted(out)


def test_source_states_no_history():
    found = []
    for p in _source_files():
        for n, line in enumerate(p.read_text(encoding="utf-8").splitlines(), 1):
            low = line.lower()
            found += [f"{p.relative_to(ROOT)}:{n}: {h!r}" for h in HISTORY if h in low]
    assert not found, found


def test_the_history_check_finds_what_it_looks_for():
    """The check above is not vacuous: it reads the files it names and matches the phrases."""
    files = _source_files()
    assert PACKAGE / "model" / "__init__.py" in files and ROOT / "workflow" / "Snakefile" in files
    assert ROOT / "workflow" / "rules" / "common.smk" in files
    assert [h for h in HISTORY if h in "see Issue #3; it used to be TODAY'S".lower()] == list(
        HISTORY)


# -- docs/ARCHITECTURE.md ----------------------------------------------------------------------
def _doc() -> str:
    return ARCHITECTURE.read_text(encoding="utf-8")


def _ticked() -> list[str]:
    return sorted(set(re.findall(r"`([^`\n]+)`", _doc())))


def _is_path(tok: str) -> bool:
    return ("/" in tok or tok.endswith(EXTENSIONS)) and not re.search(r"[<>\s:]", tok) \
        and not tok.startswith("/") and not tok.startswith("DIR/")


def _exists(path: str) -> bool:
    if "*" in path:
        return any(any(b.glob(path)) for b in BASES)
    if any((b / path).exists() for b in BASES):
        return True
    return "/" not in path and any(PACKAGE.rglob(path))  # a module named inside its package


def _cited_paths() -> list[str]:
    text = _doc()
    ticked = [t for t in _ticked() if _is_path(t) and not _module_attr(t)]
    bare = re.findall(r"(?<![\w/`.])((?:dsac|workflow|tests|tools|benchmarks|config|docs|profiles)"
                      r"/[\w./*-]*[\w*/])", text)
    return sorted(set(ticked + bare))


def _module_attr(tok: str) -> tuple[str, str] | None:
    """``kernels/newton.newton_first_kernel`` -> (``kernels/newton.py``,
    ``newton_first_kernel``)."""
    m = re.fullmatch(r"((?:\w+/)+\w+)\.(\w+)", tok)
    if m and "." + m.group(2) not in EXTENSIONS:
        return m.group(1) + ".py", m.group(2)
    return None


def test_architecture_cites_paths_that_exist():
    paths = _cited_paths()
    assert len(paths) > 40, paths  # the page cites its files; the check is not vacuous
    missing = [p for p in paths if not _exists(p)]
    assert not missing, missing


def test_architecture_module_attributes_exist():
    pairs = [a for t in _ticked() if (a := _module_attr(t))]
    assert pairs, "no path.attribute citation found"
    for path, attr in pairs:
        file = next(b / path for b in BASES if (b / path).is_file())
        assert attr in _defined(file), f"{path} defines no {attr}"


def _defined(file: Path) -> set[str]:
    """The names a module defines or imports: functions, classes (nested too), assigned names,
    fields, names imported from other modules."""
    names = set()
    for node in ast.walk(ast.parse(file.read_text(encoding="utf-8"))):
        if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.ClassDef):
            names.add(node.name)
        elif isinstance(node, ast.Assign):
            names |= {t.id for tg in node.targets for t in ast.walk(tg) if isinstance(t, ast.Name)}
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            names.add(node.target.id)
        elif isinstance(node, ast.ImportFrom):  # e.g. numba's njit, as the module spells it
            names |= {a.asname or a.name for a in node.names}
    return names


def _known_names() -> set[str]:
    """Every name the code defines or spells (statuses, presets, keys), every module, every
    workflow rule and script, and the builtins."""
    names = set(dir(builtins)) | {"dsac"}
    for p in PACKAGE.rglob("*.py"):
        if "__pycache__" in p.parts:
            continue
        names |= _defined(p) | {p.stem, p.parent.name}
        tree = ast.parse(p.read_text(encoding="utf-8"))
        names |= {n.value for n in ast.walk(tree)
                  if isinstance(n, ast.Constant) and isinstance(n.value, str)
                  and n.value.isidentifier()}
    wf = ROOT / "workflow"
    for p in [*wf.rglob("*.smk"), wf / "Snakefile"]:
        names |= set(re.findall(r"^rule (\w+):", p.read_text(encoding="utf-8"), flags=re.M))
    names |= {p.stem for p in (wf / "scripts").glob("*.py")}
    return names


def _resolve(dotted: str) -> bool:
    """``dsac.study.run_shard``, ``Model.leap``, ``newton.Orbit``, ``params.pack``, ``Q_GAMMA``
    (made from the table at import): a module (as given, under dsac, dsac.kernels,
    dsac.params) and attributes from it."""
    parts = dotted.split(".")
    parts[0] = ALIASES.get(parts[0], parts[0])
    for prefix in ("", "dsac", "dsac.kernels", "dsac.params"):
        for cut in range(len(parts), -1, -1):
            module = ".".join(filter(None, (prefix, *parts[:cut])))
            try:
                obj = importlib.import_module(module) if module else None
            except ImportError:
                continue
            if obj is None:
                continue
            try:
                for a in parts[cut:]:
                    obj = getattr(obj, a)
            except AttributeError:
                break
            return True
    return False


def test_architecture_names_exist():
    known = _known_names()
    missing = []
    for tok in _ticked():
        name = re.sub(r"\(.*\)$", "", tok).lstrip("@")
        if _is_path(tok) or not re.fullmatch(r"[A-Za-z_]\w*(\.\w+)*", name):
            continue
        if "." in name:
            if not _resolve(name):
                missing.append(tok)
        elif name not in known and not _resolve(name):
            missing.append(tok)
    assert not missing, missing


def test_architecture_phase_table_names_what_the_leap_calls():
    """Each row ``| phase | `function` | `kernels/file.py` ... |`` names a function that file
    defines (``def``) and that the leap's body, ``kernels/leap.py``'s ``_phases``, calls."""
    rows = re.findall(r"^\|[^|\n]+\| `(\w+)` \| `([\w/]+\.py)`", _doc(), flags=re.M)
    assert len(rows) >= 6, rows
    tree = ast.parse((PACKAGE / "kernels" / "leap.py").read_text(encoding="utf-8"))
    (phases,) = [f for f in tree.body if isinstance(f, ast.FunctionDef) and f.name == "_phases"]
    called = {n.func.id for n in ast.walk(phases)
              if isinstance(n, ast.Call) and isinstance(n.func, ast.Name)}
    for fn, path in rows:
        src = (PACKAGE / path).read_text(encoding="utf-8")
        assert re.search(rf"^def {fn}\(", src, flags=re.M), f"{path} has no def {fn}"
        assert fn in called, f"_phases does not call {fn} ({sorted(called)})"


def test_architecture_states_the_line_cap_the_layering_test_enforces():
    layering = (ROOT / "tests" / "docs" / "test_layering.py").read_text(encoding="utf-8")
    (cap,) = re.findall(r"splitlines\(\)\)\) > (\d+)\}", layering)
    stated = re.findall(r"a module over (\d+) lines", _doc())
    assert stated == [cap], (stated, cap)
