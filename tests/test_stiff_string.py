"""The stiff string at rest in the curved hole (dsfem.model.stiff_string): frames, equilibrium
identities, agreement with the soft string where tension dominates, and the buckling WOB of the
string lying in the hole against Dawson–Paslay and the curved-hole criterion
(docs/theory/wells.md)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dsfem.analysis import torque_drag as TD
from dsfem.model.config import config_from_dict, load_config
from dsfem.model.stiff_string import (StiffSetup, buckling_wob, curved_hole_buckling,
                                      dawson_paslay, stiff_string)

J_WELL = Path(__file__).resolve().parents[1] / "examples" / "j_well.toml"


def _cfg(stations, length=1000.0, elements=100, hole=0.2, gravity=9.81, mu=0.3, lateral="pinned"):
    return config_from_dict({
        "title": "t", "material": {"density": 7850, "youngs_modulus": 210e9, "shear_modulus": 80e9},
        "environment": {"gravity": gravity, "mud_density": 0.0}, "bit": {"lateral": lateral},
        "sections": [{"name": "pipe", "length": length, "outer_diameter": 0.127,
                      "inner_diameter": 0.1, "elements": elements}],
        "wellbore": {"stations": stations,
                     "intervals": [{"to_md": length, "diameter": hole, "friction": mu}]}})


def test_element_frames_follow_the_path_without_spin():
    cfg = _cfg([[0, 0, 0], [200, 0, 0], [600, 50, 80], [1000, 70, 150]])
    st = StiffSetup(cfg)
    f = st.frames
    assert np.allclose(np.einsum("nij,nkj->nik", f, f), np.eye(3), atol=1e-12)
    chords = np.diff(st.x, axis=0)
    assert np.allclose(f[:, 0], chords / np.linalg.norm(chords, axis=1)[:, None], atol=1e-12)
    # parallel transport: the rotation from one frame to the next has no part about the chord
    for i in range(len(f) - 1):
        rel = f[i + 1].T @ f[i]  # maps frame i's axes onto frame i+1's, in global coordinates
        axis = np.array([rel[2, 1] - rel[1, 2], rel[0, 2] - rel[2, 0], rel[1, 0] - rel[0, 1]])
        assert abs(axis @ (f[i, 0] + f[i + 1, 0])) < 1e-12


def test_rotated_element_stiffness_keeps_the_rigid_motions():
    st = StiffSetup(_cfg([[0, 0, 0], [300, 0, 0], [1000, 60, 45]]))
    for e in (0, 40, 80, 99):
        for axis in range(3):
            move = np.zeros(12)
            move[axis] = move[6 + axis] = 1.0  # a rigid translation in global coordinates
            assert np.max(np.abs(st.ke[e] @ move)) < 1e-6 * np.max(np.abs(st.ke[e]))


def test_vertical_string_hangs_off_the_wall_with_the_soft_string_hook_load():
    cfg = _cfg([[0, 0, 0], [1000, 0, 0]])
    soft = TD.torque_drag(cfg)
    for op in ("pick_up", "slack_off", "rotating_off_bottom"):
        res = stiff_string(cfg, op)
        assert res.hook_load == pytest.approx(soft.operations[op]["hook_load_n"], rel=1e-12)
        assert np.all(res.contact_force == 0.0) and res.surface_torque == 0.0


def test_straight_inclined_string_balances_its_weight_and_friction():
    """Lying in a straight 30° hole: rotating, the hook load is w L cos α exactly (no axial
    friction); tripping, it moves by μ Σ N_j, the wall's nodal forces times the friction."""
    alpha, mu = math.radians(30.0), 0.3
    cfg = _cfg([[0, 30, 0], [1000, 30, 0]], mu=mu)
    s = cfg.sections[0]
    w = s.material.density * s.area * 9.81
    rot = stiff_string(cfg, "rotating_off_bottom")
    assert rot.hook_load == pytest.approx(w * 1000.0 * math.cos(alpha), rel=1e-9)
    for op, sign in (("pick_up", 1.0), ("slack_off", -1.0)):
        res = stiff_string(cfg, op)
        assert res.hook_load - rot.hook_load == pytest.approx(sign * mu * res.contact_force.sum(), rel=1e-6)
    # the wall carries the weight across the hole but the span next to the held top
    assert rot.contact_force.sum() == pytest.approx(w * 1000.0 * math.sin(alpha), rel=0.02)
    assert rot.contact_force.sum() < w * 1000.0 * math.sin(alpha)
    assert rot.surface_torque == pytest.approx(mu * s.outer_diameter / 2 * rot.contact_force.sum(), rel=1e-12)


def test_stiff_and_soft_agree_where_tension_dominates():
    """The J-well: hook loads within 1 %, surface torques within 3 % (stiff below soft: the
    stiff pipe bridges the end of the build and the span at the held top is off the wall)."""
    cfg = load_config(J_WELL)
    soft = TD.torque_drag(cfg)
    stiff = TD.torque_drag(cfg, model="stiff", buckling=False)
    assert stiff.model == "stiff" and stiff.buckling is None
    for op in TD.OPERATIONS:
        a, b = soft.operations[op], stiff.operations[op]
        assert b["hook_load_n"] == pytest.approx(a["hook_load_n"], rel=0.01)
        if a["surface_torque_nm"]:
            assert b["surface_torque_nm"] == pytest.approx(a["surface_torque_nm"], rel=0.03)
    # the side force of the collars lying in the tangent: w_b sin I, as the soft string says
    collar = (stiff.md > 2850) & (stiff.md < 2990)
    w = TD.buoyed_weight_per_length(cfg)[1]
    assert np.allclose(stiff.side_force["pick_up"][collar], w * math.sin(math.radians(60)), rtol=0.01)


def test_buckling_of_a_string_lying_in_a_horizontal_hole_is_dawson_paslay():
    cfg = _cfg([[0, 90, 0], [300, 90, 0]], length=300.0, elements=300)
    s = cfg.sections[0]
    ei = s.material.youngs_modulus * s.second_moment
    w = s.material.density * s.area * 9.81
    crit = buckling_wob(cfg)
    expected = dawson_paslay(ei, w, math.pi / 2, 0.5 * (0.2 - 0.127))
    assert crit["resolved"] and crit["section"] == "pipe"
    assert crit["wob_n"] == pytest.approx(expected, rel=0.005)
    assert crit["dawson_paslay_n"] == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize("gravity", [0.0, 9.81])
def test_buckling_in_a_curve_is_dawson_paslay_with_the_wall_load(gravity):
    """A horizontal turn of 3°/30 m: the compression F along the curve presses the pipe on the
    outer wall with F κ, across the weight: F² = (4 E I / r_c) |w_⊥ − F κ|. Without gravity
    that is 4 E I κ / r_c (twice this is what (4 E I κ / r_c)(1 + √(1 + …)) would give)."""
    cfg = _cfg([[0, 90, 0], [300, 90, 30]], length=300.0, elements=300, gravity=gravity)
    s = cfg.sections[0]
    ei = s.material.youngs_modulus * s.second_moment
    w = s.material.density * s.area * gravity
    kappa = math.radians(3.0) / 30.0
    r_c = 0.5 * (0.2 - 0.127)
    crit = buckling_wob(cfg)
    expected = curved_hole_buckling(ei, [0.0, 0.0, w], [0.0, kappa, 0.0], r_c)
    if gravity == 0.0:
        assert expected == pytest.approx(4 * ei * kappa / r_c, rel=1e-9)
    assert crit["wob_n"] == pytest.approx(expected, rel=0.01)


def test_curved_hole_criterion_in_a_build_and_its_limits():
    ei, w, r_c, inc = 1.6e6, 370.0, 0.04, math.radians(60)
    across = w * math.sin(inc)
    build = math.radians(3.0) / 30.0
    f = curved_hole_buckling(ei, [0.0, 0.0, across], [0.0, 0.0, -build], r_c)  # centre up-hole
    closed = (2 * ei * build / r_c) * (1 + math.sqrt(1 + r_c * across / (ei * build**2)))
    assert f == pytest.approx(closed, rel=1e-9)
    assert curved_hole_buckling(ei, [0.0, 0.0, across], [0.0, 0.0, -1e-9], r_c) == pytest.approx(
        dawson_paslay(ei, w, inc, r_c), rel=1e-6)


def test_on_a_straight_inclined_hole_it_buckles_where_dsfem_static_says():
    """examples/inclined_well.toml (a straight 30° hole, the sections' hole_diameter): the
    stiff string along the path in global coordinates and the straight-hole statics of
    `dsfem static` (its own frame, its own solver) find the same buckling WOB and hook load."""
    from dsfem.model.drillstring import Model
    from dsfem.model.statics import static_state

    cfg = load_config(Path(__file__).resolve().parents[1] / "examples" / "inclined_well.toml")
    state = static_state(Model(cfg))
    td = TD.torque_drag(cfg, model="stiff")
    assert td.buckling["wob_n"] == pytest.approx(state.buckling_wob, rel=2e-4)
    assert td.operations["drilling"]["hook_load_n"] == pytest.approx(state.model.hook_load, rel=1e-6)
    assert td.buckling["section"] == "drill pipe"
