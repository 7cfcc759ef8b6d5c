"""The layering (shared/ARCHITECTURE.md): data flows one way, so a module imports only
modules of lower layers (or of its own unit); no private name crosses a module; PROSIM's own
imports sit at the top of each module, where they show the dependency graph, unless a cycle
forces one into a function (listed below, with the cycle); PROSIM_QUICK is read in one
place; and the heavy extras load only when used.

Read from the source with ``ast``: a new module is checked as soon as it exists, and a new
unit (a module or package directly under ``prosim/``) must be given its layer here.
"""
import ast
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1] / "prosim"

# lowest first; a unit imports only units of lower rows (units of one row are independent)
LAYERS = [
    ("errors",),
    ("quick", "registry", "memory", "files", "interrupts", "bounds", "controls"),
    ("materials",),
    ("geometry", "polygons", "photometry"),
    ("records",),
    ("scene", "testing", "report"),
    ("patches",),
    ("formfactors",),
    ("solvers",),
    ("adaptive", "hierarchical", "thermal"),
    ("render",),
    ("trade", "design", "compare", "export"),
    ("bench", "run", "lessons"),
    ("helptext", "site", "pictures", "lesson_figures"),   # the README's figures: benches' tables
    ("cli",),
    ("prosim",),            # the package itself: the public API, re-exported
]
RANK = {unit: rank for rank, row in enumerate(LAYERS) for unit in row}

# (module, imported module): why the import cannot sit at the top of the module
LATE_IMPORTS: dict[tuple[str, str], str] = {}


def modules():
    """(dotted name, path) of every module of the package."""
    for path in sorted(ROOT.rglob("*.py")):
        parts = list(path.relative_to(ROOT.parent).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts.pop()
        yield ".".join(parts), path


def unit(module: str) -> str:
    parts = module.split(".")
    return parts[1] if len(parts) > 1 else "prosim"


def _type_checking_only(tree) -> set:
    """The import nodes inside ``if TYPE_CHECKING:`` blocks (annotations only)."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.If) and getattr(node.test, "id", None) == "TYPE_CHECKING":
            out.update(id(n) for n in ast.walk(node) if isinstance(n, ast.ImportFrom))
    return out


def _is_module(dotted: str) -> bool:
    path = ROOT.parent.joinpath(*dotted.split("."))
    return path.with_suffix(".py").exists() or (path / "__init__.py").exists()


def imports(module: str, path: Path):
    """(imported module, names, line, at the top level?) for each import of PROSIM's own."""
    tree = ast.parse(path.read_text())
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    skipped = _type_checking_only(tree)
    top = {id(node) for node in tree.body}
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and id(node) not in skipped:
            if node.level:
                base = package.split(".")[:len(package.split(".")) - node.level + 1]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != "prosim":
                continue
            names = [alias.name for alias in node.names]
            if not node.module:         # "from . import x": x may be a submodule
                for name in names:
                    if _is_module(f"{target}.{name}"):
                        yield f"{target}.{name}", [], node.lineno, id(node) in top
                    else:
                        yield target, [name], node.lineno, id(node) in top
            else:
                yield target, names, node.lineno, id(node) in top
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.split(".")[0] == "prosim":
                    yield alias.name, [], node.lineno, id(node) in top


ALL = list(modules())


def test_every_unit_has_a_layer():
    missing = sorted({unit(m) for m, _ in ALL} - set(RANK))
    assert not missing, f"give these units a row in LAYERS: {missing}"


@pytest.mark.parametrize("module, path", ALL, ids=[m for m, _ in ALL])
def test_imports_go_down_the_layers(module, path):
    upward = [f"{path.name}:{line} imports {target} ({unit(target)} is not below "
              f"{unit(module)})"
              for target, _, line, _ in imports(module, path)
              if unit(target) != unit(module) and RANK[unit(target)] >= RANK[unit(module)]]
    assert not upward, "\n".join(upward)


@pytest.mark.parametrize("module, path", ALL, ids=[m for m, _ in ALL])
def test_no_private_name_crosses_a_module(module, path):
    private = [f"{path.name}:{line} takes {name} from {target}"
               for target, names, line, _ in imports(module, path) if target != module
               for name in names if name.startswith("_") and not name.startswith("__")]
    assert not private, "\n".join(private)


@pytest.mark.parametrize("module, path", ALL, ids=[m for m, _ in ALL])
def test_own_imports_are_at_the_top_unless_a_cycle_forces_them_down(module, path):
    late = [f"{path.name}:{line} imports {target} inside a function"
            for target, _, line, at_top in imports(module, path)
            if not at_top and (module, target) not in LATE_IMPORTS]
    assert not late, "\n".join(late) + "\n(move them to the top, or name the cycle in " \
        "LATE_IMPORTS)"


def test_late_imports_listed_are_still_there():
    found = {(m, target) for m, path in ALL for target, _, _, at_top in imports(m, path)
             if not at_top}
    assert set(LATE_IMPORTS) <= found, set(LATE_IMPORTS) - found


def test_prosim_quick_is_read_in_one_place():
    readers = [str(path.relative_to(ROOT)) for _, path in ALL
               if any(isinstance(node, ast.Constant) and node.value == "PROSIM_QUICK"
                      for node in ast.walk(ast.parse(path.read_text())))]
    assert readers == ["quick.py"]


def test_the_layers_test_sees_an_upward_import(tmp_path):
    """The checks above can fail: a formfactors module importing render is caught."""
    path = tmp_path / "upward.py"
    path.write_text("from ..render import render\n\ndef f():\n    from ..solvers import solve\n"
                    "from .base import _private\n")
    found = {(target, tuple(names), top)
             for target, names, _, top in imports("prosim.formfactors.upward", path)}
    assert found == {("prosim.render", ("render",), True), ("prosim.solvers", ("solve",), False),
                     ("prosim.formfactors.base", ("_private",), True)}
    assert RANK[unit("prosim.render")] > RANK["formfactors"]


def test_the_pipeline_and_the_command_line_load_no_heavy_extra():
    """Soft edges: the stages, and ``prosim`` itself (``prosim --help`` starts at once),
    import neither jax, pyvista, build123d, nlopt nor matplotlib until they are used."""
    code = ("import sys, prosim, prosim.formfactors, prosim.solvers, prosim.adaptive, "
            "prosim.formfactors.elements, prosim.cli; "
            "print(sorted(m for m in ('jax', 'pyvista', 'build123d', 'nlopt', 'matplotlib') "
            "if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                         check=True).stdout.strip()
    assert out == "[]"
