"""The package layout's import rules (CONTRIBUTING.md), checked on the source itself:

- core/ imports nothing of the physics or the faces; solid/ and fluid/ never import each other;
  only fsi/ imports both;
- no physics module (core, solid, fluid, fsi) imports case/, run/, io/ or validation/; io/ is
  physics-agnostic; nothing under src but the CLI imports validation/;
- across sub-packages, only the names a sub-package's ``__init__`` exports (``__all__``), and
  never an underscore name;
- no import cycles between modules; no module over ~500 lines.
"""

from __future__ import annotations

import ast
import importlib
import pathlib

import pytest

SRC = pathlib.Path(__file__).resolve().parents[1] / "src" / "lagfsi"

#: What each sub-package may import besides itself and lagfsi.errors.
ALLOWED = {
    "core": set(),
    "solid": {"core"},
    "fluid": {"core"},
    "fsi": {"core", "solid", "fluid"},
    "io": set(),
    "case": {"core", "solid", "fluid", "fsi"},
    "run": {"core", "solid", "fluid", "fsi", "case", "io", "numba_cache"},
    "validation": {"core", "solid", "fluid", "fsi", "case", "run", "io"},
    "cli": {"core", "solid", "fluid", "fsi", "case", "run", "io", "validation"},
    "errors": set(),
    "numba_cache": set(),  # imported first of all, before numba: imports nothing
    "": {
        "core",
        "solid",
        "fluid",
        "fsi",
        "case",
        "run",
        "numba_cache",
    },  # lagfsi/__init__.py: the public API
}
MAX_LINES = 550


def modules() -> dict[str, pathlib.Path]:
    out = {}
    for p in SRC.rglob("*.py"):
        parts = p.relative_to(SRC.parent).with_suffix("").parts
        name = ".".join(parts[:-1] if parts[-1] == "__init__" else parts)
        out[name] = p
    return out


MODULES = modules()


def imports(name: str, path: pathlib.Path) -> list[tuple[str, str, int]]:
    """(imported module, imported name or "", line) of every lagfsi import in a module,
    module level or inside functions, relative imports resolved."""
    is_pkg = path.name == "__init__.py"
    here = name.split(".") if is_pkg else name.split(".")[:-1]
    out = []
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out += [(a.name, "", node.lineno) for a in node.names if a.name.startswith("lagfsi")]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = here[: len(here) - (node.level - 1)]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module or ""
            if not mod.startswith("lagfsi"):
                continue
            for a in node.names:
                sub = f"{mod}.{a.name}"
                if sub in MODULES:  # a submodule imported from its package
                    out.append((sub, "", node.lineno))
                else:
                    out.append((mod, a.name, node.lineno))
    return out


def package_of(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else ""


@pytest.mark.parametrize("name", sorted(MODULES))
def test_imports_follow_the_layout(name):
    pkg = package_of(name)
    allowed = ALLOWED[pkg] | {pkg, "errors"}
    for mod, item, line in imports(name, MODULES[name]):
        target = package_of(mod)
        where = f"{MODULES[name].relative_to(SRC.parent)}:{line} imports {mod} {item}".strip()
        assert target in allowed or mod == "lagfsi", (
            f"{where}: {pkg or 'lagfsi'} may not import {target}"
        )
        if target in ("", "errors", pkg) or mod == "lagfsi":
            continue
        # another sub-package: only what its __init__ exports, never a private name
        package = importlib.import_module(f"lagfsi.{target}")
        exported = getattr(package, "__all__", [])
        if item == "":  # a module: the package itself, or a submodule it exports
            sub = mod.rpartition(".")[2]
            assert mod == f"lagfsi.{target}" or sub in exported, f"{where}: not exported"
            continue
        assert mod == f"lagfsi.{target}", f"{where}: import from lagfsi.{target}, not a submodule"
        assert not item.startswith("_"), f"{where}: a private name of another sub-package"
        assert item in exported, f"{where}: {item!r} is not in lagfsi.{target}.__all__"


def test_no_import_cycles():
    graph = {name: {m for m, _, _ in imports(name, path)} & set(MODULES) for name, path in
             MODULES.items()}  # fmt: skip
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(n: str) -> None:
        state[n] = 1
        stack.append(n)
        for m in sorted(graph[n]):
            if m == "lagfsi":
                continue  # the root's __init__ is the public API, imported by nothing inside
            if state.get(m) == 1:
                cycle = stack[stack.index(m) :] + [m]
                raise AssertionError("import cycle: " + " -> ".join(cycle))
            if m not in state:
                visit(m)
        stack.pop()
        state[n] = 2

    for n in sorted(graph):
        if n not in state:
            visit(n)


def test_modules_stay_small():
    big = {n: len(p.read_text().splitlines()) for n, p in MODULES.items()}
    assert {n: k for n, k in big.items() if k > MAX_LINES} == {}


def test_the_rules_catch_a_violation(tmp_path, monkeypatch):
    """The checker itself can fail: a solid module that imports the fluid is caught."""
    bad = tmp_path / "lagfsi" / "solid" / "bad.py"
    bad.parent.mkdir(parents=True)
    bad.write_text("from ..fluid.step import _kick_drift\n")
    found = imports("lagfsi.solid.bad", bad)
    assert found == [("lagfsi.fluid.step", "_kick_drift", 1)]
    assert package_of(found[0][0]) not in ALLOWED["solid"] | {"solid", "errors"}
