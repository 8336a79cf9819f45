"""Shared paths and fixtures of the test suite.

Module-level constants (importable as ``from conftest import PAPER``, since pytest puts this
folder on sys.path) for the parametrisations that need a path at collection time, and the
fixtures every module used to define for itself. Fixtures are module-scoped: a test module that
changes a model (the compiled system keeps scratch state) cannot leak it into another."""

from __future__ import annotations

import signal
import time
from pathlib import Path

import pytest

# A suite started from a background job (nohup, `cmd &` in a script, some CI runners) inherits
# SIGINT ignored, so Python installs no KeyboardInterrupt handler and every child process
# inherits the ignore too: the Ctrl-C tests would then test nothing of dsfem. Run as a terminal
# would: Python's own handler here, and so the default disposition in every child (exec resets
# a handled signal, but keeps an ignored one).
signal.signal(signal.SIGINT, signal.default_int_handler)

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
#: the paper's string as printed (undamped)
PAPER = EXAMPLES / "khulief2007.toml"
#: the paper's string with mud drag and structural damping (docs/theory/damping.md)
DAMPED = EXAMPLES / "khulief2007_damped.toml"


@pytest.fixture(scope="module")
def paper():
    """The paper's model (140 free DOF, lateral included)."""
    import dsfem

    return dsfem.load(PAPER)


def demo_task(point: dict) -> dict:
    """Toy sweep task (tests/test_sweep_engine.py): ``value = 2 x + y``; sleeps ``point["sleep"]``
    s; raises if ``point["fail"]``. Dask workers import it by module path (``conftest``): a
    LocalCluster's spawned workers inherit this process's sys.path, which holds tests/."""
    x = point["x"]
    sleep = point.get("sleep", 0.0)
    if sleep:
        time.sleep(sleep)
    if point.get("fail"):
        raise RuntimeError(f"demo failure at x={x}")
    return {"value": x * 2.0 + point.get("y", 0.0)}
