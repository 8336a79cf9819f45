"""The borehole: config keys, gravity split, static state with wall contact
(docs/theory/borehole.md).

Analytic references:
- straight inclined hole, no rotation: side force per unit length w sin α where the string lies
  on the low side (w the buoyed weight per length), tension gradient w cos α;
- sinusoidal buckling of the string lying in a horizontal hole: Dawson & Paslay
  F = 2 √(E I w / r_c). α = 90° is chosen because there the compression is uniform (= W0), as
  D&P assume; at smaller α the compression of the lying string falls by w cos α per metre.
  Measured (pipe 0.127/0.095 m in a 0.2159 m hole, pinned ends, bisection to 1e-5):
      300 m: l = 3 m 1.0029, l = 1.5 m 1.0023;   600 m: l = 3 m 1.00095, l = 1.5 m 1.00036;
      1200 m: l = 3 m 1.00042, l = 1.5 m 0.99984
  The excess shrinks with the length (ends held at the hole axis lift the string off over a few
  metres, and a finite string takes a whole number of half-waves); the last −0.016 % is the
  penalty penetration (r_c grows by ≈ 4e-5 m, F ∝ r_c^(−1/2)).
"""

from __future__ import annotations

import copy
import json
import math
from pathlib import Path

import numpy as np
import pytest

from dsfem.cli import main
from dsfem.model.config import ConfigError, Wellbore, config_from_dict, load_config
from dsfem.model.drillstring import Model
from dsfem.model.statics import static_state
from conftest import EXAMPLES, PAPER

INCLINED = EXAMPLES / "inclined_well.toml"
G = 9.81


def pipe_in_hole(length, elements, inclination, wob=0.0, hole=0.2159, mud=0.0, lateral="pinned"):
    return config_from_dict({
        "title": "pipe in a hole",
        "material": {"density": 7850, "youngs_modulus": 210e9, "shear_modulus": 80e9},
        "environment": {"gravity": G, "mud_density": mud},
        "wellbore": {"inclination_deg": inclination},
        "sections": [{"name": "pipe", "length": length, "outer_diameter": 0.127,
                      "inner_diameter": 0.095, "elements": elements, "hole_diameter": hole}],
        "top": {"lateral": lateral}, "bit": {"lateral": lateral, "wob": wob}})


def dawson_paslay(cfg):
    s = cfg.sections[0]
    w = s.material.density * s.area * cfg.environment.gravity * (1 - cfg.environment.mud_density / s.material.density)
    rc = 0.5 * (s.hole_diameter - s.outer_diameter)
    return 2.0 * math.sqrt(s.material.youngs_modulus * s.second_moment * w * cfg.wellbore.lateral_gravity_share / rc)


# ----------------------------------------------------------------------------- defaults unchanged


def test_no_wellbore_reproduces_the_model_exactly():
    """A config without [wellbore] and holes, and one with inclination 0 and holes, give the same
    mesh, tension and matrices bit for bit (the wall only adds contact forces)."""
    cfg = load_config(PAPER)
    assert cfg.wellbore == Wellbore() and cfg.stabilizers == () and not cfg.has_wall
    data = cfg.to_dict()
    assert "wellbore" not in data and "stabilizers" not in data
    assert all("hole_diameter" not in s and "imbalance" not in s for s in data["sections"])
    with_hole = copy.deepcopy(data)
    with_hole["wellbore"] = {"inclination_deg": 0}
    for s in with_hole["sections"]:
        s["hole_diameter"] = 0.311
    a, b = Model(cfg), Model(config_from_dict(with_hole))
    assert np.array_equal(a.mesh.props, b.mesh.props)
    assert np.array_equal(a.mesh.tension, b.mesh.tension)
    assert np.array_equal(a.stiffness_band, b.stiffness_band)


def test_config_round_trip_with_a_borehole():
    cfg = load_config(INCLINED)
    assert cfg.wellbore.inclination_deg == 30 and len(cfg.stabilizers) == 1
    assert config_from_dict(cfg.to_dict(), source=cfg.source) == cfg


@pytest.mark.parametrize("change, message", [
    ({"wellbore": {"inclination_deg": 91}}, "wellbore.inclination_deg = 91: must be a number >= 0 and <= 90"),
    ({"wellbore": {"inclination_deg": -1}}, "wellbore.inclination_deg = -1: must be a number >= 0"),
    ({"wellbore": {"azimuth": 3}}, "wellbore.azimuth: unknown key (allowed: contact, inclination_deg, intervals, stations, survey, survey_depth_unit)"),
    ({"wellbore": {"contact": {"stiffness": 0}}}, "wellbore.contact.stiffness = 0: must be a number > 0"),
    ({"wellbore": {"contact": {"friction": -0.1}}}, "wellbore.contact.friction = -0.1: must be a number >= 0"),
    ({"wellbore": {"contact": {"regularisation_speed": 0}}},
     "wellbore.contact.regularisation_speed = 0: must be a number > 0"),
    ({"wellbore": {"contact": {"mu": 0.3}}}, "wellbore.contact.mu: unknown key (allowed: damping, friction, "
                                             "regularisation_speed, static_speed, stiffness)"),
    ({"wellbore": {"contact": {"static_speed": 0}}},
     "wellbore.contact.static_speed = 0: must be a number > 0"),
    ({"stabilizers": [{"distance_from_bit": 5, "diameter": 0.32}]},
     "stabilizers[0].diameter = 0.32: must be > the section's outer_diameter (0.2286 m) and < its hole_diameter"),
    ({"stabilizers": [{"distance_from_bit": 5}]}, "stabilizers[0].diameter: required"),
    ({"stabilizers": [{"distance_from_bit": 5, "diameter": 0.3, "blades": 3}]},
     "stabilizers[0].blades: unknown key (allowed: diameter, distance_from_bit)"),
    ({"stabilizers": [{"distance_from_bit": 2000, "diameter": 0.3}]},
     "stabilizers[0].distance_from_bit = 2000: must be >= 0 and <= the string length (1200 m)"),
])
def test_borehole_keys_are_validated_with_one_line_errors(change, message):
    data = load_config(INCLINED).to_dict()
    data.update(change)
    with pytest.raises(ConfigError) as err:
        config_from_dict(data)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_section_hole_and_imbalance_are_validated():
    data = load_config(INCLINED).to_dict()
    data["sections"][1]["hole_diameter"] = 0.2
    with pytest.raises(ConfigError, match=r"sections\[1\].hole_diameter = 0.2: must be > outer_diameter \(0.2286 m\)"):
        config_from_dict(data)
    data = load_config(INCLINED).to_dict()
    data["sections"][0]["imbalance"] = -1
    with pytest.raises(ConfigError, match=r"sections\[0\].imbalance = -1: must be a number >= 0"):
        config_from_dict(data)


def test_stabilizer_snaps_to_the_nearest_node_and_refuses_a_held_one():
    from dsfem.model.borehole import Borehole

    data = load_config(INCLINED).to_dict()
    data["stabilizers"] = [{"distance_from_bit": 11.0, "diameter": 0.308}]  # collar nodes every 5 m
    hole = Borehole(Model(config_from_dict(data)))
    (placed,) = hole.stabilizers
    assert placed.snapped_by == pytest.approx(1.0) and placed.node == hole.model.n_nodes - 2
    assert hole.clearance[placed.node - 1] == pytest.approx(0.5 * (0.311 - 0.308))
    data["stabilizers"] = [{"distance_from_bit": 1.0, "diameter": 0.308}]  # nearest node: the bit
    with pytest.raises(ConfigError, match="held laterally"):
        Borehole(Model(config_from_dict(data)))


# ----------------------------------------------------------------------------- gravity split


@pytest.mark.parametrize("alpha, mud", [(30.0, 0.0), (60.0, 1200.0)])
def test_inclined_string_lies_on_the_low_side_with_side_force_w_sin_alpha(alpha, mud):
    data = load_config(INCLINED).to_dict()
    data["wellbore"]["inclination_deg"] = alpha
    data["environment"]["mud_density"] = mud
    model = Model(config_from_dict(data))
    state = static_state(model, buckling=False)
    assert state.stable
    x, side = state.node_x, state.side_force_per_length
    v, w = state.hole.node_lateral(state.x)
    checked = 0
    # away from where the lying stretch ends (top, section change, stabilizer, bit) the string is
    # straight on the wall; the bending transitions decay geometrically from there (measured: a
    # factor ~9 per 55.6 m pipe element, ~4.4 per 5 m collar element), below 1e-6 in these windows
    for s, (top, bottom) in zip(model.config.sections, [(350.0, 650.0), (1060.0, 1130.0)]):
        weight = 7850 * s.area * G * (1 - mud / 7850)  # buoyed weight per length
        rc = 0.5 * (s.hole_diameter - s.outer_diameter)
        inside = (x > top) & (x < bottom)
        assert np.allclose(side[inside], weight * math.sin(math.radians(alpha)), rtol=1e-6, atol=0)
        assert np.all(v[inside] > rc) and np.all(v[inside] < rc + 1e-3)  # on the low side
        assert np.all(np.abs(w[inside]) < 1e-9)
        checked += int(inside.sum())
    assert checked > 15
    # the static tension uses the axial part: P(0) = Σ w cos α L − W0
    weights = sum(7850 * s.area * G * (1 - mud / 7850) * s.length for s in model.config.sections)
    assert state.to_dict()["hook_load_n"] == pytest.approx(
        weights * math.cos(math.radians(alpha)) - model.config.bit.wob, rel=1e-12)


# ----------------------------------------------------------------------------- buckling


def test_sinusoidal_buckling_in_a_horizontal_hole_matches_dawson_paslay():
    """600 m, 200 elements of 3 m (D&P half-wavelength 11.7 m): measured 1.00095."""
    cfg = pipe_in_hole(600.0, 200, 90.0)
    state = static_state(Model(cfg))
    assert state.buckling_wob / dawson_paslay(cfg) == pytest.approx(1.0, abs=2e-3)


@pytest.mark.slow
@pytest.mark.parametrize("elements, tol", [(400, 1e-3), (800, 5e-4)])
def test_sinusoidal_buckling_converges_to_dawson_paslay(elements, tol):
    """1200 m: l = 3 m measured 1.00042, l = 1.5 m 0.99984."""
    cfg = pipe_in_hole(1200.0, elements, 90.0)
    state = static_state(Model(cfg))
    assert state.buckling_wob / dawson_paslay(cfg) == pytest.approx(1.0, abs=tol)


def test_without_a_wall_the_buckling_wob_is_the_free_one():
    """Against the model's own check (its pencil Ke + Kg(W) on the lateral DOFs alone)."""
    model = Model(load_config(PAPER))
    state = static_state(model)
    assert state.buckling_wob == pytest.approx(model.buckling_wob, rel=1e-4)
    assert state.buckling_wob == pytest.approx(170.5e3, rel=2e-3)  # docs/theory/borehole.md
    assert state.to_dict()["nodes_in_contact"] == 0 and np.all(state.x == 0.0)


def test_vertical_string_past_buckling_settles_into_the_hole():
    data = load_config(PAPER).to_dict()
    data["bit"]["wob"] = 250e3
    for s in data["sections"]:
        s["hole_diameter"] = 0.311
    data["sections"][1]["elements"] = 24
    model = Model(config_from_dict(data))
    state = static_state(model)
    assert state.buckling_wob < 250e3  # past buckling: no state without the wall
    assert state.stable
    d = state.to_dict()
    assert d["nodes_in_contact"] >= 1 and d["buckled"]
    collar_rc = 0.5 * (0.311 - 0.2286)
    assert collar_rc < d["max_lateral_m"] < collar_rc + 1e-3


# ----------------------------------------------------------------------------- CLI


def test_static_cli_json_and_files(tmp_path, capsys):
    assert main(["static", str(INCLINED), "--json", "--out", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    for key in ("hook_load_n", "neutral_point_above_bit_m", "buckling_wob_n", "profile"):
        assert key in data
    prof = data["profile"]
    n = len(prof["x_m"])
    assert n == Model(load_config(INCLINED)).n_nodes
    for key in ("tension_n", "side_force_n_per_m", "lateral_m"):
        assert len(prof[key]) == n
    assert json.loads((tmp_path / "static.json").read_text()) == data
    assert (tmp_path / "static.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "static.csv").read_text().splitlines()[0].startswith("x_m,tension_n")


def test_newton_tangent_is_the_derivative_of_the_assembled_residual():
    """The band tangent Newton uses (K − ∂Q/∂x, generated contact stiffness scattered per node)
    equals central differences of the assembled residual at the lying state, on the DOFs of
    nodes in contact."""
    import dsfem.model.statics as S
    from dsfem.model import assembly

    model = Model(load_config(INCLINED))
    sys_ = S._system(model)
    x, stable = S._continue(sys_, model.config.bit.wob)
    assert stable
    prob = S._Problem(sys_, 1.0, model.config.bit.wob)
    H = assembly.band_to_dense(prob.gradient(x, hessian=True)[1])
    on_wall = np.nonzero(sys_.hole.normal_force(x) > 0)[0]
    dofs = [d for node in on_wall[::7] for d in sys_.hole.node_dofs[node][:2] if d >= 0]
    assert len(dofs) >= 10
    for j in dofs:
        h = 1e-8
        xp, xm = x.copy(), x.copy()
        xp[j] += h
        xm[j] -= h
        fd = (prob.gradient(xp)[0] - prob.gradient(xm)[0]) / (2 * h)
        assert np.allclose(fd, H[:, j], rtol=1e-5, atol=1e-6 * np.max(np.abs(H[:, j])))


def test_a_top_drive_string_has_the_same_static_buckling_load():
    """With a top drive the string may turn as a whole (K singular in torsion): the statics hold
    that rotation, so the buckling WOB is the rotary table's (it was 0 before: every tangent
    looked indefinite)."""
    from dsfem.model.statics import static_state
    from dsfem.model.drillstring import load

    model = load(EXAMPLES / "soft_speed.toml")
    state = static_state(model)
    assert state.stable
    assert state.buckling_wob == pytest.approx(model.buckling_wob, rel=1e-4)


def test_no_equilibrium_far_past_buckling_is_one_line_with_the_limit(tmp_path, capsys):
    """examples/bha_whirl.toml at 2 MN (twice the string's weight, the drill pipe in 55 m
    elements): the WOB continuation stops at the largest WOB with an equilibrium and says which
    span buckles between its contact nodes; the CLI exits 2 with that one line."""
    from dsfem.cli import main

    text = (Path(__file__).resolve().parents[1] / "examples" / "bha_whirl.toml").read_text()
    text = text.replace("wob = 100e3", "wob = 2e6")
    assert "wob = 2e6" in text
    (tmp_path / "c.toml").write_text(text)
    assert main(["static", str(tmp_path / "c.toml")]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "no static equilibrium of the string at rest found above WOB" in err
    assert "sections[0] ('drill pipe') buckles between its nodes" in err
    reached = float(err.split("above WOB ")[1].split(" kN")[0])
    assert 100.0 < reached < 2000.0
