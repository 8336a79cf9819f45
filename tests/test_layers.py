"""The runtime's layers import one way (see src/dsfem/__init__.py): a module may import its own
layer and the ones below it, never one above. Imports inside functions are allowed only to
defer a heavy dependency (matplotlib, Dask, scipy.sparse; scipy.integrate, ~0.3 s of start-up that
`dsfem simulate` would pay without calling it) or, in the CLI and the package's lazy façade, to
keep ``dsfem --help`` from loading numba. The test reads the sources, so a new
module is checked as soon as it exists."""

from __future__ import annotations

import ast
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "dsfem"

#: bottom to top
LAYERS = ["errors", "generated", "io", "distributed", "model", "laws", "reduction", "dynamics",
          "analysis", "cli", "__main__"]
#: the ground every layer may stand on: errors, files and figures, tasks; never a model
GROUND = ("errors", "io", "distributed")
#: the layers that know a drill string
MODEL_LAYERS = ("model", "laws", "reduction", "dynamics", "analysis", "cli", "__main__")
#: third-party modules that may be imported inside a function (heavy, and not always needed)
DEFERRED_OK = ("matplotlib", "dask", "distributed", "scipy.sparse", "scipy.integrate",
               "pint")  # pint: ~1.5 s to import and build its registry, only for quantity strings
#: modules that may import dsfem inside functions, and why
LAZY_DSFEM_OK = {
    "dsfem": "the package façade loads its public names on first use",
    "dsfem.cli": "commands load their analysis when they run, so --help never loads numba",
}


def _module_name(path: Path) -> str:
    rel = path.relative_to(SRC.parent).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _layer(module: str) -> int | None:
    parts = module.split(".")
    if parts[0] != "dsfem":
        return None
    if len(parts) == 1:
        return 0  # the package root: __version__ and the lazy façade
    return LAYERS.index(parts[1]) if parts[1] in LAYERS else None


def _imports(tree: ast.AST, module: str):
    """(imported module, line, inside a function) for every import in the tree."""
    package = module if (SRC.parent / Path(*module.split("."))).is_dir() else module.rpartition(".")[0]

    def visit(node, in_function):
        for child in ast.iter_child_nodes(node):
            nested = in_function or isinstance(child, (ast.FunctionDef, ast.AsyncFunctionDef))
            if isinstance(child, ast.Import):
                for alias in child.names:
                    yield alias.name, child.lineno, in_function
            elif isinstance(child, ast.ImportFrom):
                if child.level:
                    base = package.split(".")
                    base = base[:len(base) - child.level + 1]
                    target = ".".join(base + ([child.module] if child.module else []))
                else:
                    target = child.module
                if target == "dsfem" or (child.level and not child.module):
                    for alias in child.names:  # from dsfem import io -> dsfem.io
                        yield f"{target}.{alias.name}" if alias.name != "__version__" else target, \
                            child.lineno, in_function
                else:
                    yield target, child.lineno, in_function
            yield from visit(child, nested)

    yield from visit(tree, False)


def _sources():
    return sorted(p for p in SRC.rglob("*.py") if "__pycache__" not in p.parts)


def test_every_runtime_module_belongs_to_a_layer():
    for path in _sources():
        module = _module_name(path)
        assert _layer(module) is not None, f"{module}: not in any layer of {LAYERS}"


@pytest.mark.parametrize("path", _sources(), ids=lambda p: _module_name(p))
def test_imports_go_down_only(path):
    module = _module_name(path)
    own = _layer(module)
    tree = ast.parse(path.read_text(), str(path))
    for target, line, in_function in _imports(tree, module):
        layer = _layer(target)
        where = f"{path.relative_to(SRC.parent)}:{line}"
        if layer is not None:
            assert layer <= own, (f"{where}: {module} (layer {LAYERS[own] if own else 'root'}) "
                                  f"imports {target} (layer {LAYERS[layer]}), which is above it")
            if in_function and target != module:
                assert module in LAZY_DSFEM_OK, (
                    f"{where}: import of {target} inside a function; import it at the top")
        elif in_function:
            assert target.startswith(DEFERRED_OK) or target.split(".")[0] in sys.stdlib_module_names, (
                f"{where}: {target} imported inside a function; only {DEFERRED_OK} may be deferred")


@pytest.mark.parametrize("path", [p for p in _sources() if _module_name(p).split(".")[1:2]
                                  and _module_name(p).split(".")[1] in GROUND],
                         ids=lambda p: _module_name(p))
def test_the_ground_layers_never_import_a_model(path):
    module = _module_name(path)
    tree = ast.parse(path.read_text(), str(path))
    for target, line, _ in _imports(tree, module):
        parts = target.split(".")
        assert not (parts[0] == "dsfem" and len(parts) > 1 and parts[1] in MODEL_LAYERS), (
            f"{path.relative_to(SRC.parent)}:{line}: {module} (ground layer) imports {target}")


def test_every_error_type_is_defined_in_errors():
    """One module defines the errors the CLI turns into one line; the others import them."""
    for path in _sources():
        if _module_name(path) == "dsfem.errors":
            continue
        tree = ast.parse(path.read_text(), str(path))
        for node in ast.walk(tree):
            if isinstance(node, ast.ClassDef) and (
                    node.name.endswith(("Error", "Interrupted")) or any(
                        isinstance(b, ast.Name) and b.id.endswith(("Error", "Exception"))
                        for b in node.bases)):
                assert _module_name(path) in ERRORS_ELSEWHERE, (
                    f"{path.relative_to(SRC.parent)}:{node.lineno}: class {node.name} is an "
                    "error type; define it in dsfem/errors.py and import it here")


#: modules that still define an error of their own, and why
ERRORS_ELSEWHERE: dict[str, str] = {}


def test_the_check_catches_an_upward_import(tmp_path, monkeypatch):
    """The rule is not vacuous: a model module importing an analysis is reported."""
    tree = ast.parse("from dsfem.analysis.modes import modes\n")
    found = [(t, _layer(t)) for t, _, _ in _imports(tree, "dsfem.model.drillstring")]
    assert found == [("dsfem.analysis.modes", LAYERS.index("analysis"))]
    assert _layer("dsfem.model.drillstring") < LAYERS.index("analysis")
    tree = ast.parse("def f():\n    from ..io import plots\n")
    assert list(_imports(tree, "dsfem.analysis.modes")) == [("dsfem.io", 2, True)]


def test_cli_help_and_version_do_not_load_numba():
    code = ("import sys; from dsfem.cli import main\n"
            "for argv in (['--version'], ['--help'], ['simulate', '--help'], ['sweep', '--help']):\n"
            "    try:\n        main(argv)\n    except SystemExit:\n        pass\n"
            "heavy = [m for m in ('numba', 'dsfem.generated', 'scipy', 'matplotlib', 'dask') if m in sys.modules]\n"
            "print('HEAVY', heavy)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "HEAVY []" in out.stdout, out.stdout[-500:]
