"""The numba cache of a developer checkout is keyed on the compiled sources (dsfem's
import-time setup, docs/guide/developing.md): a change in a module a kernel imports never
leaves a stale compiled kernel behind, and an installed package or a user's NUMBA_CACHE_DIR is
left alone."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import dsfem

ROOT = Path(__file__).resolve().parents[1]


def _copy_checkout(tmp_path: Path) -> Path:
    """The runtime's sources as a checkout of their own (no caches)."""
    root = tmp_path / "checkout"
    ignore = shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc")
    shutil.copytree(ROOT / "src" / "dsfem", root / "src" / "dsfem", ignore=ignore)
    shutil.copytree(ROOT / "generated", root / "generated", ignore=ignore)
    shutil.copy(ROOT / "pyproject.toml", root / "pyproject.toml")
    return root


def _touch_up(path: Path) -> None:
    path.write_text(path.read_text() + "\n# edited\n")


def test_this_checkout_is_one():
    assert dsfem.checkout_root() == ROOT
    names = {p.relative_to(ROOT).as_posix() for p in dsfem.compiled_sources(ROOT)}
    # the kernels and what they import: the dynamics, the rock law, the generated kernels
    assert {"src/dsfem/dynamics/stepping.py", "src/dsfem/dynamics/system.py",
            "src/dsfem/laws/rock.py", "generated/element_kernels.py",
            "src/dsfem/model/options.py"} <= names
    # files and figures, the analyses that compile nothing, the CLI, the package root: not
    assert not {"src/dsfem/io/report.py", "src/dsfem/io/plots.py", "src/dsfem/cli.py",
                "src/dsfem/__init__.py",
                "src/dsfem/analysis/stickslip.py"} & names


def test_the_key_follows_the_compiled_sources_only(tmp_path):
    root = _copy_checkout(tmp_path)
    key = dsfem.source_key(root)
    assert dsfem.source_key(root) == key
    _touch_up(root / "src" / "dsfem" / "io" / "report.py")
    _touch_up(root / "src" / "dsfem" / "cli.py")
    assert dsfem.source_key(root) == key
    for rel in ("src/dsfem/dynamics/stepping.py", "src/dsfem/laws/rock.py",
                "generated/state_kernels.py"):
        _touch_up(root / rel)
        new = dsfem.source_key(root)
        assert new != key, rel
        key = new


def test_configure_sets_a_folder_per_key_and_respects_the_user(tmp_path, monkeypatch):
    numba = pytest.importorskip("numba")
    monkeypatch.setattr(numba.config, "CACHE_DIR", numba.config.CACHE_DIR)
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    monkeypatch.delenv("DSFEM_NUMBA_CACHE_DIR", raising=False)
    root = _copy_checkout(tmp_path)
    first = dsfem.configure_numba_cache(root)
    assert first == root / ".numba_cache" / dsfem.source_key(root) and first.is_dir()
    assert os.environ["NUMBA_CACHE_DIR"] == str(first) == numba.config.CACHE_DIR
    # a process started from this one inherits the folder and checks it again
    assert dsfem.configure_numba_cache(root) == first
    _touch_up(root / "src" / "dsfem" / "dynamics" / "rhs.py")
    second = dsfem.configure_numba_cache(root)
    assert second != first and second.name == dsfem.source_key(root)
    # a NUMBA_CACHE_DIR the user chose is theirs
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "mine"))
    assert dsfem.configure_numba_cache(root) is None
    assert os.environ["NUMBA_CACHE_DIR"] == str(tmp_path / "mine")
    # an installed package (no checkout around it) is left alone
    assert dsfem.checkout_root(tmp_path / "site-packages" / "dsfem") is None


def test_old_folders_are_pruned(tmp_path, monkeypatch):
    numba = pytest.importorskip("numba")
    monkeypatch.setattr(numba.config, "CACHE_DIR", numba.config.CACHE_DIR)
    monkeypatch.delenv("NUMBA_CACHE_DIR", raising=False)
    root = _copy_checkout(tmp_path)
    folder = root / ".numba_cache"
    for k in range(dsfem.NUMBA_CACHE_KEEP + 3):
        (folder / f"old{k}").mkdir(parents=True)
        os.utime(folder / f"old{k}", (1e9 + k, 1e9 + k))
    current = dsfem.configure_numba_cache(root)
    left = sorted(d.name for d in folder.iterdir() if d.is_dir())
    assert current.name in left
    assert sorted(set(left) - {current.name}) == sorted(
        f"old{k}" for k in range(3, dsfem.NUMBA_CACHE_KEEP + 3))


KERNEL = '''
from numba import njit
from dsfem.dynamics.helper import value

@njit(cache=True)
def kernel():
    return value()
'''


def _fake_checkout(tmp_path: Path) -> Path:
    """A checkout holding dsfem's package setup and a cached kernel that calls a compiled
    function of another module: the case numba's own cache gets wrong."""
    root = tmp_path / "fake"
    (root / "generated").mkdir(parents=True)
    (root / "generated" / "__init__.py").write_text("")
    (root / "pyproject.toml").write_text("[project]\nname = 'fake'\n")
    pkg = root / "src" / "dsfem"
    (pkg / "dynamics").mkdir(parents=True)
    shutil.copy(ROOT / "src" / "dsfem" / "__init__.py", pkg / "__init__.py")
    (pkg / "dynamics" / "__init__.py").write_text("")
    (pkg / "dynamics" / "kernel.py").write_text(KERNEL)
    _helper(root, 1)
    return root


def _helper(root: Path, value: int) -> None:
    (root / "src" / "dsfem" / "dynamics" / "helper.py").write_text(
        f"from numba import njit\n\n@njit(cache=True)\ndef value():\n    return {value}\n")


def _run(root: Path, **env) -> int:
    environ = {k: v for k, v in os.environ.items()
               if k not in ("NUMBA_CACHE_DIR", "DSFEM_NUMBA_CACHE_DIR")}
    environ.update(PYTHONPATH=str(root / "src"), **env)
    out = subprocess.run([sys.executable, "-c", "from dsfem.dynamics.kernel import kernel; "
                          "print(kernel())"], env=environ, capture_output=True, text=True,
                         check=True, cwd=root)
    return int(out.stdout.split()[-1])


def test_a_changed_import_recompiles_the_kernel(tmp_path):
    # numba alone, one cache folder whatever the sources: the kernel keeps the old helper
    control = _fake_checkout(tmp_path / "control")
    fixed = str(tmp_path / "one_folder")
    assert _run(control, NUMBA_CACHE_DIR=fixed) == 1
    _helper(control, 2)
    stale = _run(control, NUMBA_CACHE_DIR=fixed)
    if stale != 1:
        pytest.skip("this numba version recompiles a kernel whose import changed")
    # with the package's folder per source hash: the new helper
    root = _fake_checkout(tmp_path / "keyed")
    assert _run(root) == 1
    assert _run(root) == 1  # from the cache
    _helper(root, 2)
    assert _run(root) == 2
