"""The documentation cannot drift from the code: every tutorial script runs, and the site builds
with warnings as errors and every reference resolved (the same build as ``make docs``).

Tutorials are found by glob (``docs/tutorials/*.py``), so a script added there is run without
editing this file; each must exit 0 (they assert what they show) and write only into the folder
given as their argument."""

from __future__ import annotations

import os
import pkgutil
import re
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
TUTORIALS = sorted((DOCS / "tutorials").glob("*.py"))


def _env() -> dict:
    return {**os.environ, "MPLBACKEND": "Agg", "PYTHONHASHSEED": "0"}


def test_there_are_tutorials():
    assert len(TUTORIALS) >= 4, [p.name for p in TUTORIALS]


@pytest.mark.parametrize("script", TUTORIALS, ids=[p.stem for p in TUTORIALS])
def test_tutorial_runs(script: Path, tmp_path: Path):
    proc = subprocess.run([sys.executable, str(script), str(tmp_path / "out")], cwd=tmp_path,
                          env=_env(), capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, \
        f"{script.name} failed:\n{proc.stdout[-2000:]}\n{proc.stderr[-4000:]}"
    assert proc.stdout.strip(), f"{script.name} printed nothing"


@pytest.mark.parametrize("script", TUTORIALS, ids=[p.stem for p in TUTORIALS])
def test_tutorial_has_its_page(script: Path):
    page = script.with_suffix(".md")
    assert page.exists(), f"docs/tutorials/{script.stem}.md shows {script.name}: missing"
    assert re.search(r"literalinclude\}?\s+" + re.escape(script.name), page.read_text()), \
        f"{page.name} does not include {script.name}"


def test_docs_build_with_warnings_as_errors(tmp_path: Path):
    proc = subprocess.run(
        [sys.executable, "-m", "sphinx", "-E", "-W", "-n", "--keep-going", "-q", "-b", "html",
         "-d", str(tmp_path / "doctrees"), str(DOCS), str(tmp_path / "html")],
        cwd=ROOT, env=_env(), capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, f"the docs build failed (make docs):\n{proc.stderr[-6000:]}"
    assert (tmp_path / "html" / "index.html").exists()
    # the API reference walks the package: every top-level module or package has its page
    import dsfem

    for m in pkgutil.iter_modules(dsfem.__path__):
        if not m.name.startswith("_") and m.name != "generated":
            assert (tmp_path / "html" / "_api" / f"dsfem.{m.name}.html").exists(), m.name
