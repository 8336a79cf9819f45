"""Wall contact and mass imbalance as the integrators see them (dsfem.dynamics.contact): the
force loop equals the statics' assembly, and the Newton tangents equal finite differences."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import EXAMPLES
from dsfem.dynamics.contact import (
    add_contact_forces,
    add_contact_tangent,
    add_imbalance_forces,
    add_imbalance_tangent,
    nodal_imbalance,
)
from dsfem.model.borehole import Borehole
from dsfem.model.config import config_from_dict, load_config
from dsfem.model.drillstring import Model


@pytest.fixture(scope="module")
def well():
    data = load_config(EXAMPLES / "inclined_well.toml").to_dict()
    data["sections"][-1]["imbalance"] = 0.4  # kg m on the collar
    data.setdefault("wellbore", {}).setdefault("contact", {})["damping"] = 2e3  # N s/m
    model = Model(config_from_dict(data))
    return model, Borehole(model)


def _state(model, hole, seed=1):
    """A state with about half the walled nodes pushed 1-5 mm into the wall, moving."""
    rng = np.random.default_rng(seed)
    e = rng.normal(scale=1e-4, size=model.n_dof)
    ed = rng.normal(scale=0.05, size=model.n_dof)
    for node in np.nonzero(hole.active)[0][::2]:
        dv, dw, _ = hole.node_dofs[node]
        if dv < 0 or dw < 0:
            continue
        angle = rng.uniform(0, 2 * np.pi)
        r = hole.clearance[node] + rng.uniform(1e-3, 5e-3)
        e[dv], e[dw] = r * np.cos(angle), r * np.sin(angle)
    return e, ed


def test_force_loop_equals_the_statics_assembly(well):
    model, hole = well
    e, ed = _state(model, hole)
    mine, ref = np.zeros(model.n_dof), np.zeros(model.n_dof)
    touching = add_contact_forces(hole.node_props, hole.node_dofs, hole.active, e, ed, mine)
    hole.add_contact(e, ed, ref)
    assert touching >= 5
    np.testing.assert_array_equal(mine, ref)


def _band_to_dense(S, p):
    n = S.shape[1]
    out = np.zeros((n, n))
    for j in range(n):
        for i in range(max(0, j - p), min(n, j + p + 1)):
            out[i, j] = S[p + i - j, j]
    return out


def _forces(model, props, hole, imb, t, e, ed):
    f = np.zeros(model.n_dof)
    add_contact_forces(props, hole.node_dofs, hole.active, e, ed, f)
    add_imbalance_forces(imb, hole.node_dofs, model.omega, t, e, ed, f)
    return f


@pytest.mark.parametrize("which", ["state", "rate"])
@pytest.mark.parametrize("spin", ["turning", "still"])
def test_tangents_equal_finite_differences(well, which, spin):
    """At the config's speed the wall friction is saturated (sliding at R Ω ≫ the
    regularisation speed); at rest it is not, so its slope enters the rate tangent."""
    model, hole = well
    imb = nodal_imbalance(model)
    props = hole.node_props if spin == "turning" else hole.with_speed(0.0)
    e, ed = _state(model, hole, seed=2)
    if spin == "still":
        ed *= 0.05  # sliding speeds of the order of the regularisation speed
    t, p = 3.7, model.half_bandwidth
    ck, cg = (1.0, 0.0) if which == "state" else (0.0, 1.0)
    S = np.zeros((2 * p + 1, model.n_dof))
    add_contact_tangent(props, hole.node_dofs, hole.active, e, ed, ck, cg, S, p)
    add_imbalance_tangent(imb, hole.node_dofs, model.omega, t, e, ed, ck, cg, S, p)
    analytic = -_band_to_dense(S, p)  # S holds −∂f
    wall = np.zeros_like(S)
    add_contact_tangent(props, hole.node_dofs, hole.active, e, ed, ck, cg, wall, p)
    assert np.abs(wall).max() > 0 or (which, spin) == ("rate", "turning")  # the wall is in it
    fd = np.zeros_like(analytic)
    for j in range(model.n_dof):
        # steps large enough that the round-off of contact forces of ~1e5 N stays below
        # the truncation error
        h = (1e-7 if which == "state" else 1e-5) * max(1.0, abs((e if which == "state" else ed)[j]))
        plus, minus = [x.copy() for x in ((e, e) if which == "state" else (ed, ed))]
        plus[j] += h
        minus[j] -= h
        args_p = (plus, ed) if which == "state" else (e, plus)
        args_m = (minus, ed) if which == "state" else (e, minus)
        fd[:, j] = (_forces(model, props, hole, imb, t, *args_p) - _forces(model, props, hole, imb, t, *args_m)) / (2 * h)
    scale = np.abs(fd).max()
    assert scale > 0
    np.testing.assert_allclose(analytic, fd, atol=1e-6 * scale)


def test_imbalance_force_turns_with_the_string(well):
    """mε ω² at the angle Ωt + φ: a quarter turn later it points along +w; the nodal shares add
    up to the section's imbalance."""
    model, hole = well
    imb = nodal_imbalance(model)
    assert imb.sum() == pytest.approx(0.4)
    zero = np.zeros(model.n_dof)
    node = int(np.argmax(imb))
    dv, dw, _ = hole.node_dofs[node]
    f0 = np.zeros(model.n_dof)
    add_imbalance_forces(imb, hole.node_dofs, model.omega, 0.0, zero, zero, f0)
    f1 = np.zeros(model.n_dof)
    add_imbalance_forces(imb, hole.node_dofs, model.omega, 0.5 * np.pi / model.omega, zero, zero, f1)
    assert f0[dv] == pytest.approx(imb[node] * model.omega**2) and abs(f0[dw]) < 1e-12 * f0[dv]
    assert f1[dw] == pytest.approx(imb[node] * model.omega**2) and abs(f1[dv]) < 1e-9 * f1[dw]


def test_output_nodes_are_validated_and_follow_refinement():
    from dsfem.analysis.converge import refined
    from dsfem.model.config import ConfigError

    data = load_config(EXAMPLES / "inclined_well.toml").to_dict()
    data["output"] = {"nodes": [185, 180]}
    cfg = config_from_dict(data)
    assert cfg.output.nodes == (185, 180) and config_from_dict(cfg.to_dict()) == cfg
    fine = refined(cfg, 2)
    model, fine_model = Model(cfg), Model(fine)
    for a, b in zip(cfg.output.nodes, fine.output.nodes):  # the same place on the string
        assert fine_model.mesh.node_x[b - 1] == pytest.approx(model.mesh.node_x[a - 1])
    for bad in ([0], [186], [3, 3], [], [1.5], "x"):
        data["output"] = {"nodes": bad}
        with pytest.raises(ConfigError, match=r"output\.nodes = .*: must be a non-empty array of "
                                              r"distinct node numbers from 1 \(top\) to 185 \(bit\)"):
            config_from_dict(data)
    data["output"] = {"node": [1]}
    with pytest.raises(ConfigError, match=r"output\.node: unknown key \(allowed: nodes\)"):
        config_from_dict(data)
