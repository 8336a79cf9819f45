"""dsfem: finite-element drill-string vibration (Khulief, Al-Sulaiman & Bashmal 2007 and beyond).

The package is layered; each layer imports only the ones below it (tests/test_layers.py):

    dsfem.errors    every error type dsfem raises on purpose
    dsfem.io        files and figures: result formats, plots, the HTML report
    dsfem.distributed  the Dask sweep engine: locks, clusters, durable records, resume
    dsfem.model     config, mesh and assembly, static state, buckling, borehole, eigenproblems
    dsfem.laws      bit-rock friction laws and top-drive control
    dsfem.reduction reduced bases: retained complex modes and residual static modes
    dsfem.dynamics  the compiled system, its workspace, the integrators by name, the driver
    dsfem.analysis  modes, stability, transients, stick-slip, statics, severity maps, convergence
    dsfem.cli       the ``dsfem`` command: parses arguments, calls one analysis, writes its result

The names below are loaded on first use, so that ``import dsfem`` and ``dsfem --help`` stay
fast (numba and the kernels load with the first model).

    model = dsfem.load("examples/khulief2007.toml")
    dsfem.modes(model, rpm=110, count=12).plot()
"""

import importlib
import os
import re
import sys
from pathlib import Path

__version__ = "0.1.0"

#: public name -> the module that defines it
_API = {
    "load": "dsfem.model.drillstring",
    "Model": "dsfem.model.drillstring",
    "ConfigError": "dsfem.errors",
    "InputError": "dsfem.errors",
    "modes": "dsfem.analysis.modes",
    "campbell": "dsfem.analysis.modes",
    "simulate": "dsfem.analysis.stickslip",
    "run_transient": "dsfem.analysis.transient",
    "stability_map": "dsfem.analysis.stability",
}

__all__ = [*_API, "__version__"]


def __getattr__(name):
    if name in _API:
        return getattr(importlib.import_module(_API[name]), name)
    raise AttributeError(f"module 'dsfem' has no attribute {name!r}")


# ----------------------------------------------------------------------------- the numba cache
#
# numba keys a compiled function's on-disk cache on its own file only: a kernel that calls a
# compiled function (or reads a constant) from another module keeps running the old code after
# that module changed. In a developer checkout the cache therefore lives in a folder named by a
# hash of every source numba compiles, set before numba is configured
# (docs/guide/developing.md): a changed source gives a new, empty folder, never a stale entry.

#: the folders of earlier source hashes kept beside the current one (switching branches back)
NUMBA_CACHE_KEEP = 4
#: where the package records the NUMBA_CACHE_DIR it chose (one it did not choose is the user's)
_CACHE_MARK = "DSFEM_NUMBA_CACHE_DIR"
#: an import line, and a line importing numba (patterns, compiled when the key is computed)
_IMPORT = (r"^[ \t]*(?:from[ \t]+(\.*[\w.]*)[ \t]+import[ \t]+\(?([\w, \t]+)"
           r"|import[ \t]+([\w.]+))")
#: layers numba never compiles nor reads from (files and figures: no physics lives there);
#: the package root (its version and lazy names) is left out too
_NOT_COMPILED = ("dsfem.io",)
_NUMBA = (r"^[ \t]*(?:from|import)[ \t]+numba\b")


def checkout_root(package: Path | None = None) -> Path | None:
    """The source checkout this package runs from (src/dsfem beside generated/ and
    pyproject.toml, as in an editable install), or None for an installed package."""
    package = Path(__file__).resolve().parent if package is None else package
    root = package.parent.parent
    if package.parent.name == "src" and (root / "pyproject.toml").is_file() \
            and (root / "generated").is_dir():
        return root
    return None


def _source_files(root: Path) -> list[tuple[str, str]]:
    """(module name, file) of the runtime's sources in a checkout (dsfem.generated is
    root/generated), found with os.walk (caches and __pycache__ skipped): import-time work."""
    found = []
    for base, prefix in ((os.path.join(root, "src", "dsfem"), "dsfem"),
                         (os.path.join(root, "generated"), "dsfem.generated")):
        for folder, dirs, names in os.walk(base):
            dirs[:] = sorted(d for d in dirs if d != "__pycache__" and not d.startswith("."))
            rel = os.path.relpath(folder, base)
            parts = [] if rel == "." else rel.split(os.sep)
            for name in sorted(names):
                if name.endswith(".py"):
                    stem = name[:-3]
                    module = ".".join([prefix, *parts] + ([] if stem == "__init__" else [stem]))
                    found.append((module, os.path.join(folder, name)))
    return found


def _module_files(root: Path) -> dict[str, Path]:
    """{module name: file} of the runtime's sources in a checkout."""
    return {name: Path(path) for name, path in _source_files(root)}


def compiled_sources(root: Path) -> list[Path]:
    """The sources numba compiles in the checkout at ``root``: every module that imports numba
    and, recursively, every dsfem module those import (their functions and constants are
    compiled into the kernels that use them), except dsfem.io (files and figures, which
    compiled code never calls) and the package root. Sorted."""
    import_line, numba_line = re.compile(_IMPORT, re.M), re.compile(_NUMBA, re.M)
    files = _module_files(root)
    names = {path: name for name, path in files.items()}
    texts = {path: path.read_text(encoding="utf-8") for path in files.values()}
    todo = [path for path, text in texts.items() if numba_line.search(text)]
    seen = set(todo)
    while todo:
        path = todo.pop()
        name = names[path]
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for frm, what, plain in import_line.findall(texts[path]):
            if plain:
                targets = [plain]
            else:
                dots = len(frm) - len(frm.lstrip("."))
                base = frm
                if dots:
                    anchor = package.split(".")
                    anchor = anchor[:len(anchor) - (dots - 1)] if dots > 1 else anchor
                    base = ".".join([*anchor, frm[dots:]] if frm[dots:] else anchor)
                targets = [base] + [f"{base}.{w.strip()}" for w in what.split(",") if w.strip()]
            for target in targets:
                found = files.get(target)
                if (found is not None and found not in seen and target != "dsfem"
                        and not target.startswith(_NOT_COMPILED)):
                    seen.add(found)
                    todo.append(found)
    return sorted(seen)


def source_key(root: Path) -> str:
    """A hash of the compiled sources of the checkout at ``root`` (their paths and bytes)."""
    import hashlib

    digest = hashlib.sha256()
    for path in compiled_sources(root):
        digest.update(path.relative_to(root).as_posix().encode() + b"\0")
        digest.update(path.read_bytes() + b"\0")
    return digest.hexdigest()[:16]


def _prune(folder: Path, keep: Path) -> None:
    """Remove all but the NUMBA_CACHE_KEEP most recently used cache folders beside ``keep``."""
    try:
        others = sorted((d for d in folder.iterdir() if d.is_dir() and d != keep),
                        key=lambda d: d.stat().st_mtime, reverse=True)
    except OSError:
        return
    if len(others) > NUMBA_CACHE_KEEP:
        import shutil

        for old in others[NUMBA_CACHE_KEEP:]:
            shutil.rmtree(old, ignore_errors=True)


def _stamped_key(root: Path, folder: Path) -> str:
    """source_key(root), reused from ``folder/key.txt`` while no runtime source's size or
    modification time changed (a stat of each file instead of reading them all)."""
    stats = []
    for _, path in _source_files(root):
        st = os.stat(path)
        stats.append(f"{path} {st.st_mtime_ns} {st.st_size}")
    stamp = "\n".join(stats)
    record = folder / "key.txt"
    try:
        saved_key, _, saved_stamp = record.read_text().partition("\n")
        if saved_stamp == stamp and saved_key:
            return saved_key
    except (OSError, ValueError):
        pass
    key = source_key(root)
    folder.mkdir(parents=True, exist_ok=True)
    tmp = record.with_name(f".key.{os.getpid()}.tmp")
    tmp.write_text(f"{key}\n{stamp}")
    tmp.replace(record)
    return key


def configure_numba_cache(root: Path | None = None) -> Path | None:
    """In a developer checkout, point numba's on-disk cache at ``.numba_cache/<source_key>``
    under the checkout (created; older folders pruned) and return it. A NUMBA_CACHE_DIR the
    user set is left alone, and so is an installed package (its sources do not change): None."""
    chosen = os.environ.get("NUMBA_CACHE_DIR")
    if chosen and chosen != os.environ.get(_CACHE_MARK):
        return None
    root = checkout_root() if root is None else root
    if root is None:
        return None
    try:
        folder = root / ".numba_cache"
        cache = folder / _stamped_key(root, folder)
        cache.mkdir(parents=True, exist_ok=True)
        os.utime(cache)  # most recently used: kept by _prune
    except OSError:  # a read-only checkout: numba's default (stale-prone) cache, as before
        return None
    _prune(folder, cache)
    os.environ["NUMBA_CACHE_DIR"] = os.environ[_CACHE_MARK] = str(cache)
    numba = sys.modules.get("numba")
    if numba is not None:  # numba read its configuration already: set it there too
        numba.config.CACHE_DIR = str(cache)
    return cache


configure_numba_cache()
