"""The contract between the compiled kernels and the integrators (docs/theory/integrators.md):
the packed layouts declared once, by name, and documented from their declarations; the System
read-only, every scratch value in the workspace; one registry of schemes called by name; and the
history hook that commits accepted steps only."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dsfem.analysis.transient import excitation
from dsfem.dynamics import registry, stepping, system
from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
from dsfem.dynamics.layout import Layout
from dsfem.dynamics.schemes import exponential, generalized_alpha
from dsfem.errors import InputError
from dsfem.model.config import load_config
from dsfem.model.drillstring import Model
from conftest import DAMPED

DOCS = Path(__file__).resolve().parents[1] / "docs" / "theory" / "integrators.md"
LAYOUTS = (system.IFLAGS, system.FPAR, system.MATS, system.VECS, system.DIAG, system.STATS,
           system.STATUS, system.WORKSPACE, system.SCALARS, generalized_alpha.AUX,
           exponential.AUX)


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda lay: lay.array)
def test_each_layout_is_declared_once_with_its_length_derived(layout):
    """Offsets follow the declared sizes without gaps; the module constants are the slots."""
    assert layout.offsets == list(np.cumsum([0] + layout.sizes[:-1]))
    assert layout.size == sum(layout.sizes)
    assert len(set(layout.names)) == len(layout)
    module = {system.IFLAGS: system, generalized_alpha.AUX: generalized_alpha,
              exponential.AUX: exponential}.get(layout, system)
    layout.check(vars(module))


def test_derived_lengths():
    assert system.N_IFLAGS == len(system.IFLAGS) == system.F_STATE_KERNELS + 1
    assert system.STATS_STATE == system.STATS.size
    assert system.N_DIAG == system.D_RATES + system.N_CONTROL
    assert generalized_alpha.aux_size(5) == generalized_alpha.AUX.size + 2 * 5
    assert len(system.STATUS_TEXT) == system.STATUS.size


def test_layout_refuses_a_bad_declaration():
    with pytest.raises(RuntimeError, match="twice"):
        Layout("x", "A_", [("A_ONE", "one"), ("A_ONE", "again")])
    with pytest.raises(RuntimeError, match="starting with"):
        Layout("x", "A_", [("B_ONE", "one")])
    with pytest.raises(RuntimeError, match="description"):
        Layout("x", "A_", [("A_ONE", "")])
    with pytest.raises(RuntimeError, match="offset"):
        Layout("x", "A_", [("A_ONE", "one"), ("A_TWO", "two")]).check({"A_ONE": 1, "A_TWO": 0})


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda lay: lay.array)
def test_the_docs_show_each_layout_as_declared(layout):
    assert layout.markdown() in DOCS.read_text(encoding="utf-8"), (
        f"docs/theory/integrators.md: the table of {layout.array} is not its declaration; "
        "paste Layout.markdown()")


def test_registry_names_and_aliases():
    assert set(registry.SCHEMES) == {"dopri5", "dop853", "generalized_alpha", "exponential",
                                     "scipy"}
    assert registry.resolve("fast", reduced=False, exponential=False) == "dopri5"
    assert registry.resolve("implicit", reduced=False, exponential=False) == "generalized_alpha"
    assert registry.resolve("implicit", reduced=True, exponential=True) == "exponential"
    assert registry.resolve("implicit", reduced=True, exponential=False) == "dop853"
    with pytest.raises(InputError, match="must be one of"):
        registry.resolve("rk4", reduced=False, exponential=False)
    with pytest.raises(InputError, match="only for the full model"):
        registry.resolve("generalized_alpha", reduced=True, exponential=False)


@pytest.fixture(scope="module")
def damped():
    return Model(load_config(DAMPED))


def _snapshot(sys):
    return {name: np.array(value, copy=True) for name, value in sys._asdict().items()}


def _runs(damped):
    """(Dynamics, method, t, e0, ed0, the workspace the run writes) for each compiled scheme:
    the reduced stick-slip model for the explicit and exponential schemes, the full model off
    the axis (no axial-torsional restriction) for generalized-α."""
    reduced = Dynamics(damped, DynamicsOptions(), modes=8, families=("torsional", "axial"))
    e0, ed0, force = excitation(damped, "initial-velocity")
    full = Dynamics(damped, DynamicsOptions(bit=False, external_force=force))
    t = np.linspace(0.0, 0.3, 31)
    return [(reduced, "dopri5", t, None, None, reduced.ws),
            (reduced, "dop853", t, None, None, reduced.ws),
            (reduced, "exponential", t, None, None, reduced.ws),
            (full, "generalized_alpha", np.linspace(0.0, 0.05, 11), e0, ed0, full.ws)]


def test_system_is_read_only_and_commits_count_accepted_steps(damped, monkeypatch):
    """Every compiled scheme leaves the System it reads unchanged to the bit, and calls the
    commit hook once per accepted step, never for a rejected one: the workspace's commit count
    equals the accepted steps summed over chunks (small chunks: several calls), with rejected
    steps in the run."""
    from dsfem.dynamics import integrate

    monkeypatch.setattr(integrate, "CHUNK_WORK", 0)
    monkeypatch.setattr(integrate, "MIN_CHUNK_STEPS", 7)
    rejected = 0
    for dyn, method, t, e0, ed0, ws in _runs(damped):
        before = _snapshot(dyn.sys)
        ws[system.W_SCALARS, system.WS_COMMITS] = 0.0
        # a tight first step guess far too large forces rejections at the start
        r = dyn.run(t, e0, ed0, method=method, rtol=1e-9, atol=1e-12,
                    first_step=0.05 if method in ("generalized_alpha", "exponential") else 0.0)
        assert r.ok, (method, r.message)
        assert r.stats["steps"] > 7  # several chunks
        assert ws[system.W_SCALARS, system.WS_COMMITS] == r.stats["steps"], method
        rejected += r.stats["rejected"]
        after = _snapshot(dyn.sys)
        for name, value in before.items():
            assert np.array_equal(value, after[name], equal_nan=True), (method, name)
    assert rejected > 0


def test_commit_copies_only_the_declared_law_state():
    """commit_step: the trial row's first law_state values become the committed ones; the rest
    of the committed row stays; the count goes up by one per call."""
    ws = system.workspace(20, 3)
    ws[system.W_LAW_TRIAL, :4] = [1.0, 2.0, 3.0, 4.0]
    ws[system.W_LAW_COMMITTED, :4] = -1.0
    stepping.commit_step(ws, 2)
    stepping.commit_step(ws, 2)
    assert list(ws[system.W_LAW_COMMITTED, :4]) == [1.0, 2.0, -1.0, -1.0]
    assert ws[system.W_SCALARS, system.WS_COMMITS] == 2.0


def test_controller_factors():
    """The shared controller: accepted SAFETY·err^(−α)·err_old^β within its bounds, rejected
    max(fac_min, SAFETY·err^(−1/q)), the bound when err = 0; a cut step keeps the step wanted
    before it only on request."""
    assert stepping.accepted_factor(0.0, 1e-4, 0.2, 0.0, 0.2, 10.0) == 10.0
    assert stepping.accepted_factor(1e-30, 1.0, 0.2, 0.0, 0.2, 10.0) == 10.0
    assert stepping.accepted_factor(0.5, 1.0, 1.0 / 3.0, 0.0, 0.2, 2.0) == pytest.approx(
        0.9 * 0.5 ** (-1.0 / 3.0), rel=1e-15)
    assert stepping.rejected_factor(1e6, 0.2, 0.2) == 0.2
    assert stepping.rejected_factor(2.0, 0.2, 0.2) == pytest.approx(0.9 * 2.0 ** -0.2, rel=1e-15)
    h, wanted = stepping.cut_at_end(0.9, 0.3, 1.0)
    assert wanted == 0.3 and h == pytest.approx(0.1)
    assert stepping.next_step(h, 2.0, wanted, 1e300, True) == 0.3
    assert stepping.next_step(h, 2.0, wanted, 1e300, False) == 2.0 * h
    assert stepping.cut_at_end(0.0, 0.3, 1.0) == (0.3, 0.0)
