"""Wall contact and mass imbalance as the integrators see them (the borehole's contact loops,
dsfem.dynamics.contact's imbalance): the Newton tangents equal finite differences, and
integrated the contact conserves or only dissipates energy and rolls as a collar should."""

from __future__ import annotations

import numpy as np
import pytest

from conftest import EXAMPLES, PAPER
from dsfem.dynamics.contact import add_imbalance_forces, add_imbalance_tangent
from dsfem.model.borehole import Borehole, add_contact_forces, add_contact_tangent, nodal_imbalance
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
        dv, dw = hole.node_dofs[node, :2]
        if dv < 0 or dw < 0:
            continue
        angle = rng.uniform(0, 2 * np.pi)
        r = hole.clearance[node] + rng.uniform(1e-3, 5e-3)
        e[dv], e[dw] = r * np.cos(angle), r * np.sin(angle)
    return e, ed


def test_a_state_pushed_into_the_wall_touches_it(well):
    model, hole = well
    e, ed = _state(model, hole)
    f = np.zeros(model.n_dof)
    assert add_contact_forces(hole.node_props, hole.node_dofs, hole.active, e, ed, f) >= 5
    assert np.all(hole.normal_force(e, ed) >= 0.0) and np.any(f != 0.0)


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
    props = hole.node_props if spin == "turning" else Borehole(model, omega=0.0).node_props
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
    dv, dw = hole.node_dofs[node, :2]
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


# ------------------------------------------------------------------ integrated: energy of impacts
def _bouncing(friction: float, damping: float = 0.0):
    """A coarse paper string in a 0.311 m hole, not turning, the couplings and the bit law off
    (the model is then linear but for the wall), its collar set off 25 mm from the axis along w
    and thrown along v at 0.4 m/s, so that it hits the wall obliquely and slides where it hits
    (a motion along a line through the axis would hit head-on, with nothing to slide)."""
    data = load_config(PAPER).to_dict()
    data["sections"][0]["elements"], data["sections"][1]["elements"] = 6, 4
    for s in data["sections"]:
        s["hole_diameter"] = 0.311
    data["wellbore"] = {"contact": {"stiffness": 1e7, "damping": damping, "friction": friction,
                                    "regularisation_speed": 0.01}}
    model = Model(config_from_dict(data))
    from dsfem.dynamics.integrate import Dynamics, DynamicsOptions

    dyn = Dynamics(model, DynamicsOptions(inertia_coupling=False, axial_bending=False, bit=False,
                                          rpm=0.0))
    e0, ed0 = np.zeros(model.n_dof), np.zeros(model.n_dof)
    collar = model.mesh.node_x >= model.config.total_length - model.config.sections[1].length
    for node in np.nonzero(collar)[0]:
        dv, dw = model.free_index[6 * node + 1], model.free_index[6 * node + 2]
        if dv >= 0:
            e0[dw], ed0[dv] = 0.025, 0.4
    resp = dyn.run(t=np.linspace(0.0, 3.0, 601), e0=e0, ed0=ed0, method="fast", rtol=1e-10, atol=1e-12)
    assert resp.ok, resp.message
    hole = Borehole(model, omega=0.0)
    M, K = model.mass, model.stiffness
    energy = np.array([0.5 * xd @ M @ xd + 0.5 * x @ K @ x + hole.energy(x)
                       for x, xd in zip(resp.e, resp.ed)])
    touched = max(hole.normal_force(x).max() for x in resp.e)
    return energy, touched


def test_frictionless_undamped_impacts_conserve_energy():
    energy, touched = _bouncing(friction=0.0)
    assert touched > 100.0  # the collar hits the wall (N), more than once in 3 s
    assert np.abs(energy / energy[0] - 1.0).max() < 1e-6


def test_wall_friction_only_takes_energy_out():
    energy, touched = _bouncing(friction=0.3)
    assert touched > 100.0
    assert np.all(np.diff(energy) <= 1e-7 * energy[0])  # never gains beyond the tolerance
    assert energy[-1] < (1.0 - 1e-3) * energy[0]  # and does lose


# ------------------------------------------------------------ integrated: rolling backward whirl
def _whirling_collar(friction: float):
    """The coarse paper string turning at 110 rpm in a 0.311 m hole with a stiff wall (1e9 N/m,
    so that the orbit radius stays within 2 % of the clearance), the bit law and couplings off,
    its collar set whirling forward against the wall. Returns the whirl of a collar node over
    the last 10 of 20 s, its mean orbit radius, mean spin Ω + φ̇ and mean sliding speed."""
    from dsfem.analysis.whirl import classify_whirl
    from dsfem.dynamics.integrate import Dynamics, DynamicsOptions

    data = load_config(PAPER).to_dict()
    data["sections"][0]["elements"], data["sections"][1]["elements"] = 6, 4
    for s in data["sections"]:
        s["hole_diameter"] = 0.311
    data["wellbore"] = {"contact": {"stiffness": 1e9, "damping": 1e4, "friction": friction,
                                    "regularisation_speed": 0.01}}
    model = Model(config_from_dict(data))
    dyn = Dynamics(model, DynamicsOptions(inertia_coupling=False, axial_bending=False, bit=False))
    e0, ed0 = np.zeros(model.n_dof), np.zeros(model.n_dof)
    collar = model.mesh.node_x >= model.config.total_length - model.config.sections[1].length
    for node in np.nonzero(collar)[0]:
        dv, dw = model.free_index[6 * node + 1], model.free_index[6 * node + 2]
        if dv >= 0:  # 20 mm off the axis along −w, moving along +v: a forward orbit
            e0[dw], ed0[dv] = -0.02, 1.0
    resp = dyn.run(t=np.linspace(0.0, 20.0, 4001), e0=e0, ed0=ed0, rtol=1e-6, atol=1e-9)
    assert resp.ok, resp.message
    hole = Borehole(model)
    node = int(np.nonzero(collar)[0][1])
    dv, dw, dphi = hole.node_dofs[node, :3]
    last = resp.t >= 10.0
    z = resp.e[last, dv] + 1j * resp.e[last, dw]
    zd = resp.ed[last, dv] + 1j * resp.ed[last, dw]
    radius = np.abs(z)
    spin = dyn.omega + resp.ed[last, dphi]
    sliding = np.imag(np.conj(z) * zd) / radius + hole.contact_radius[node] * spin
    whirl = classify_whirl(resp.t[last], z.real, z.imag, hole.clearance[node])
    return whirl, radius.mean(), spin.mean(), sliding, hole.contact_radius[node], hole.clearance[node]


def test_collar_rolling_on_the_wall_whirls_backward_at_minus_omega_r_over_rc():
    """With enough wall friction the contact point sticks (rolling without slip): the collar's
    centre goes round the hole backward at −ω R / r, ω = Ω + φ̇ the local spin and r ≈ r_c the
    orbit radius, however it was set whirling."""
    whirl, r, spin, sliding, R, rc = _whirling_collar(friction=0.5)
    assert whirl.kind == "backward"
    assert r == pytest.approx(rc, rel=0.02)
    assert np.abs(sliding).mean() < 0.01 * R * spin  # the contact point creeps, it does not slide
    assert whirl.frequency_hz == pytest.approx(-spin * R / r / (2 * np.pi), rel=0.02)


def test_collar_below_the_rolling_threshold_slides_instead():
    """With little friction (μ = 0.005; here the collar rolls from about μ = 0.02) the contact
    point slides at a good part of R Ω and the orbit's rate is far from the rolling one (the
    sliding orbit itself is irregular: which way it drifts is not part of the check)."""
    whirl, r, spin, sliding, R, rc = _whirling_collar(friction=0.005)
    assert np.abs(sliding).mean() > 0.3 * R * spin
    rolling = -spin * R / r / (2 * np.pi)  # what rolling on this orbit would give
    assert abs(whirl.frequency_hz - rolling) > 0.2 * abs(rolling)
