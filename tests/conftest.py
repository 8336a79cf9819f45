"""Shared paths and fixtures of the test suite.

Module-level constants (importable as ``from conftest import PAPER``, since pytest puts this
folder on sys.path) for the parametrisations that need a path at collection time, and the
fixtures every module used to define for itself. Fixtures are module-scoped: a test module that
changes a model (the compiled system keeps scratch state) cannot leak it into another."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
#: the paper's string as printed (undamped)
PAPER = EXAMPLES / "khulief2007.toml"
#: the paper's string with mud drag and structural damping (issue 11)
DAMPED = EXAMPLES / "khulief2007_damped.toml"


@pytest.fixture(scope="module")
def paper():
    """The paper's model (140 free DOF, lateral included)."""
    import dsfem

    return dsfem.load(PAPER)
