"""The full model's element state terms in one fused loop, the axial-bending force by Gauss
quadrature (dsfem.model.assembly.add_state_terms_fused, docs/theory/integrators.md, "A string on
the wall"): the same forces and Mc(e) band as the generated closed-form kernels
(add_state_terms) to round-off, element by element and assembled, on random states of every
size, and the same run."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import EXAMPLES
from dsfem.analysis.stickslip import simulate
from dsfem.dynamics.integrate import Dynamics
from dsfem.generated import axial_bending_force
from dsfem.model.assembly import (
    ELEMENT_DOFS,
    add_state_terms,
    add_state_terms_fused,
    axial_bending_force_quadrature,
    bending_mask,
    half_bandwidth,
)
from dsfem.model.config import load_config
from dsfem.model.drillstring import Model


@pytest.fixture(scope="module")
def model():
    return Model(load_config(EXAMPLES / "bha_whirl.toml"))


def _rel(a, b):
    return np.max(np.abs(a - b)) / np.max(np.abs(b))


def test_quadrature_is_the_closed_form_force(model):
    """Element by element, at lateral amplitudes from 1e-6 to 1 of the element length (the
    quartic term dominating at the large ones) and an axial strain of either sign."""
    rng = np.random.default_rng(7)
    props = model.mesh.props
    worst = 0.0
    for trial in range(400):
        pr = props[trial % props.shape[0]]
        loc = rng.standard_normal(ELEMENT_DOFS) * pr[0] * 10.0 ** rng.uniform(-6.0, 0.0)
        ref = np.empty(ELEMENT_DOFS)
        axial_bending_force(pr, loc, ref)
        out = np.zeros(ELEMENT_DOFS)
        axial_bending_force_quadrature(pr, loc, out)
        worst = max(worst, _rel(-out, ref))
        # the torsional entries are not touched (the kernel's are zero)
        assert out[5] == 0.0 and out[11] == 0.0 and ref[5] == 0.0 and ref[11] == 0.0
    assert worst < 1e-12


def _state_terms(fn, model, e, ed, inertia, ab):
    n = model.n_dof
    p = half_bandwidth(model.dofmap)
    mc = np.zeros((2 * p + 1, n))
    f = np.zeros(n)
    added = fn(model.mesh.props, model.dofmap, p, e, ed, inertia, ab, mc, f,
               np.empty(ELEMENT_DOFS), np.empty(ELEMENT_DOFS),
               np.empty((ELEMENT_DOFS, ELEMENT_DOFS)), np.empty(ELEMENT_DOFS))
    return added, f, mc


@pytest.mark.parametrize("inertia, ab", [(True, True), (True, False), (False, True)])
def test_fused_state_terms_match_the_kernels(model, inertia, ab):
    """Assembled: the force vector to 1e-12 of its largest entry, Mc(e) exactly (the same
    kernel), on random states, one with half the nodes exactly on the axis (the skip rule)."""
    rng = np.random.default_rng(11)
    n = model.n_dof
    for trial in range(12):
        scale = 10.0 ** rng.uniform(-5.0, -1.0)
        e = scale * rng.standard_normal(n)
        ed = 10.0 * scale * rng.standard_normal(n)
        if trial % 3 == 0:
            e[: n // 2] = 0.0
            ed[: n // 2] = 0.0
        a_ref, f_ref, mc_ref = _state_terms(add_state_terms, model, e, ed, inertia, ab)
        a_new, f_new, mc_new = _state_terms(add_state_terms_fused, model, e, ed, inertia, ab)
        assert a_new == a_ref
        assert _rel(f_new, f_ref) < 1e-12
        np.testing.assert_array_equal(mc_new, mc_ref)
    # axial and torsional state only (no bending): nothing added
    axial_torsional = rng.standard_normal(n) * (1.0 - bending_mask(model.dofmap, n))
    a_new, f_new, mc_new = _state_terms(add_state_terms_fused, model, axial_torsional,
                                        axial_torsional, inertia, ab)
    assert not a_new and not np.any(f_new) and not np.any(mc_new)


def test_fused_run_matches_the_kernels_run(model):
    """A short run of examples/bha_whirl.toml on the wall: the same steps and, to far below the
    tolerance, the same answer with either path."""
    out = {}
    try:
        for label in ("kernels", "fused"):
            Dynamics.state_kernels = label == "kernels"
            out[label] = simulate(model, 0.2, window_s=0.1)
    finally:
        Dynamics.state_kernels = False
    ref, new = out["kernels"].response, out["fused"].response
    assert abs(new.stats["steps"] - ref.stats["steps"]) <= 2
    y_ref, y_new = ref.y[-1], new.y[-1]
    assert np.max(np.abs(y_new - y_ref)) <= 1e-6 * np.max(np.abs(y_ref))
