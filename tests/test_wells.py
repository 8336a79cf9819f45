"""Real wells: the survey by minimum curvature against the ISCWSA test well, the config keys of the
well (survey, intervals, tool joints, quantities with units) and the soft-string torque and drag
against its closed forms (docs/theory/wells.md)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from dsfem.analysis import torque_drag as TD
from dsfem.cli import main
from dsfem.errors import ConfigError, InputError
from dsfem.model.config import config_from_dict, load_config
from dsfem.model.well import WellPath, path_of

ROOT = Path(__file__).resolve().parents[1]
J_WELL = ROOT / "examples" / "j_well.toml"

# ISCWSA test well no. 1 (SPE-67616, Williamson 2000): the planned path, and the TVD (m) the
# ISCWSA diagnostic listing prints at its 30 m survey stations (tests/test_data/
# iscwsa_diagnostics_1.dat of the welleng repository, jonnymaserati/welleng)
ISCWSA1_PLAN = ([0.0, 1200.0, 2100.0, 5100.0, 5400.0, 8000.0],
                [0.0, 0.0, 60.0, 60.0, 90.0, 90.0],
                [0.0, 0.0, 75.0, 75.0, 75.0, 75.0])
ISCWSA1_TVD = {1980.0: 1877.25, 2010.0: 1895.30, 2040.0: 1912.51, 2070.0: 1928.84,
               7980.0: 3521.06, 8000.0: 3521.06}


def _iscwsa1_stations():
    """The 30 m stations of the listing: inclination rising 2°/30 m over the first build,
    3°/30 m over the second, azimuth 75° below the kick-off."""
    md = np.append(np.arange(0.0, 8000.0, 30.0), 8000.0)
    plan_md, plan_inc, _ = ISCWSA1_PLAN
    inc = np.interp(md, plan_md, plan_inc)
    azi = np.where(md > 1200.0, 75.0, 0.0)
    return md, inc, azi


def test_minimum_curvature_matches_the_iscwsa_test_well_1():
    md, inc, azi = _iscwsa1_stations()
    stations = WellPath.from_stations(md, inc, azi)
    plan = WellPath.from_stations(*ISCWSA1_PLAN)
    at = np.array(list(ISCWSA1_TVD))
    expected = np.array(list(ISCWSA1_TVD.values()))
    tvd_stations = stations.position_at_stations[np.searchsorted(md, at), 2]
    assert np.max(np.abs(tvd_stations - expected)) < 0.01
    # the plan's arcs interpolated at the stations give the same points (circular arcs)
    assert np.max(np.abs(plan.position(at)[:, 2] - expected)) < 0.01
    assert np.allclose(plan.position(md), stations.position_at_stations, atol=1e-6)
    # dogleg severity of the builds: 2 and 3 deg per 30 m
    dls = np.degrees(plan.dogleg_severity) * 30.0
    assert dls[2] == pytest.approx(2.0) and dls[4] == pytest.approx(3.0)


def test_azimuth_wraps_at_north_and_a_vertical_station_azimuth_drops_out():
    across = WellPath.from_stations([0, 500, 1000], [0, 30, 30], [0, 350, 10])
    straight = WellPath.from_stations([0, 500, 1000], [0, 30, 30], [0, 10, 30])
    assert across.dogleg[1] == pytest.approx(straight.dogleg[1], rel=1e-12)
    assert across.dogleg[1] < math.radians(11)  # 20° of azimuth at 30° inclination, not 340°
    a = WellPath.from_stations([0, 300, 900], [0, 0, 40], [0, 0, 120])
    b = WellPath.from_stations([0, 300, 900], [0, 0, 40], [0, 250, 120])
    assert np.allclose(a.position_at_stations, b.position_at_stations, atol=1e-12)


def test_tangent_and_curvature_are_the_derivatives_of_the_path():
    path = WellPath.from_stations([0, 400, 1100, 1800], [0, 20, 65, 80], [0, 30, 75, 140])
    s = np.linspace(5.0, 1795.0, 37)
    h = 1e-3
    dpos = (path.position(s + h) - path.position(s - h)) / (2 * h)
    assert np.allclose(dpos, path.tangent(s), atol=1e-7)
    dt = (path.tangent(s + h) - path.tangent(s - h)) / (2 * h)
    assert np.allclose(dt, path.curvature(s), atol=1e-8)
    assert np.allclose(np.linalg.norm(path.tangent(s), axis=1), 1.0)


# ----------------------------------------------------------------------------- config


def _cfg(wellbore=None, sections=None, mud=0.0, wob=0.0, gravity=9.81, **extra):
    data = {"title": "t", "material": {"density": 7850, "youngs_modulus": 210e9, "shear_modulus": 80e9},
            "environment": {"gravity": gravity, "mud_density": mud},
            "sections": sections or [{"name": "pipe", "length": 1000, "outer_diameter": 0.127,
                                      "inner_diameter": 0.1, "elements": 10}],
            "bit": {"wob": wob}}
    if wellbore is not None:
        data["wellbore"] = wellbore
    data.update(extra)
    return config_from_dict(data)


@pytest.mark.parametrize("wellbore, message", [
    ({"stations": [[0, 0, 0]]}, "needs at least two stations"),
    ({"stations": [[0, 0, 0], [500, 10, 0], [400, 20, 0]]}, "wellbore.stations[2].md = 400: must be greater"),
    ({"stations": [[0, 0, 0], [1000, 181, 0]]}, "inclination_deg = 181: must be >= 0 and <= 180"),
    ({"stations": [[0, 0, 0], [1000, float("nan"), 0]]}, "inclination_deg = nan: must be a finite number"),
    ({"stations": [[0, 0, 0], [900, 10, 0]]}, "the string (1000 m) is longer than the last station's md (900 m)"),
    ({"stations": [[10, 0, 0], [1200, 10, 0]]}, "the first station must be at md 0"),
    ({"stations": [[0, 0, 0], [1200, 10, 0]], "inclination_deg": 5}, "either the straight-hole inclination_deg"),
    ({"stations": [[0, 0, 0], [1200, 10, 0]], "survey_depth_unit": "yd"}, 'survey_depth_unit = "yd"'),
    ({"intervals": [{"to_md": 500, "diameter": 0.3, "friction": 0.2}]}, "the intervals must reach the bit"),
    ({"intervals": [{"to_md": 1500, "diameter": 0.3, "friction": 0.2},
                    {"to_md": 1200, "diameter": 0.3, "friction": 0.2}]}, "intervals go from the top down"),
    ({"intervals": [{"to_md": 1500, "diameter": 0.1, "friction": 0.2}]}, "must be > the widest diameter"),
    ({"intervals": [{"to_md": 1500, "diameter": 0.3, "friction": 0.3, "static_friction": 0.2}]},
     "static_friction = 0.2: must be >= friction"),
    ({"intervals": [{"to_md": "1500 kg", "diameter": 0.3, "friction": 0.3}]},
     'wellbore.intervals[0].to_md = "1500 kg": must be a length'),
])
def test_bad_wells_are_refused_in_one_line(wellbore, message):
    with pytest.raises(ConfigError) as info:
        _cfg(wellbore)
    assert message in str(info.value) and "\n" not in str(info.value)


def test_hole_diameter_on_a_section_is_refused_with_what_replaces_it():
    sections = [{"name": "pipe", "length": 1000, "outer_diameter": 0.127, "inner_diameter": 0.1,
                 "elements": 10, "hole_diameter": 0.3}]
    assert _cfg(sections=sections).has_wall  # a straight hole: still the section's wall
    with pytest.raises(ConfigError, match=r"sections\[0\].hole_diameter: .*set diameter in \[\[wellbore.intervals\]\]"):
        _cfg({"stations": [[0, 0, 0], [1200, 10, 0]]}, sections=sections)


def test_tool_joints_must_be_wider_than_the_pipe():
    sections = [{"name": "pipe", "length": 1000, "outer_diameter": 0.127, "inner_diameter": 0.1,
                 "elements": 10, "tool_joint_diameter": 0.12}]
    with pytest.raises(ConfigError, match=r"tool_joint_diameter = 0.12: must be > outer_diameter"):
        _cfg(sections=sections)


def test_survey_file_relative_to_the_config_in_feet(tmp_path):
    (tmp_path / "s.csv").write_text("md,inclination_deg,azimuth_deg,remark\n0,0,0,tie-in\n"
                                    "3000,0,0,kop\n6000,45,90,x\n")
    (tmp_path / "w.toml").write_text(
        'title = "t"\n[material]\ndensity = 7850\nyoungs_modulus = 210e9\nshear_modulus = 80e9\n'
        '[wellbore]\nsurvey = "s.csv"\nsurvey_depth_unit = "ft"\n'
        '[[sections]]\nname = "p"\nlength = 1500\nouter_diameter = 0.127\ninner_diameter = 0.1\nelements = 5\n')
    cfg = load_config(tmp_path / "w.toml")
    assert [row[0] for row in cfg.wellbore.stations] == pytest.approx([0.0, 914.4, 1828.8])
    (tmp_path / "s.csv").write_text("md,inclination_deg\n0,0\n")
    with pytest.raises(ConfigError, match="missing column"):
        load_config(tmp_path / "w.toml")
    (tmp_path / "s.csv").write_text("md,inclination_deg,azimuth_deg\n0,0,0\n1000,nan,0\n6000,4,0\n")
    with pytest.raises(ConfigError, match=r"inclination_deg = nan: must be a finite number"):
        load_config(tmp_path / "w.toml")


def test_config_with_a_well_round_trips():
    cfg = load_config(J_WELL)
    again = config_from_dict(cfg.to_dict(), source=cfg.source)
    assert again == cfg


# ----------------------------------------------------------------------------- units


def _field_j_well() -> dict:
    """examples/j_well.toml written again with every length in ft and in, the WOB in klbf, the
    density in lb/ft³ and the moduli in psi."""
    ft = 1 / 0.3048
    lb_per_ft3 = 0.45359237 / 0.3048**3          # kg/m^3, exact by definition
    psi = 0.45359237 * 9.80665 / 0.0254**2        # Pa
    cfg = load_config(J_WELL).to_dict()
    cfg["material"] = {"density": f"{7850 / lb_per_ft3:.15g} lb/ft**3",
                       "youngs_modulus": f"{207e9 / psi:.15g} psi",
                       "shear_modulus": f"{79.6e9 / psi:.15g} psi"}
    cfg["environment"]["mud_density"] = "10 ppg"
    cfg["wellbore"]["stations"] = [[f"{r[0] * ft:.15g} ft", r[1], r[2]] for r in cfg["wellbore"]["stations"]]
    for iv in cfg["wellbore"]["intervals"]:
        iv["to_md"] = f"{iv['to_md'] * ft:.15g} ft"
        iv["diameter"] = f"{iv['diameter'] / 0.0254:.15g} in"
    for s in cfg["sections"]:
        s["length"] = f"{s['length'] * ft:.15g} ft"
        for key in ("outer_diameter", "inner_diameter", "tool_joint_diameter"):
            if key in s:
                s[key] = f"{s[key] / 0.0254:.15g} in"
    cfg["bit"]["wob"] = "25 klbf"
    return cfg


def test_the_same_well_in_field_units_gives_the_same_answers():
    si = load_config(J_WELL)
    field = config_from_dict(_field_j_well())
    assert field.sections[0].outer_diameter == pytest.approx(0.127, rel=1e-12)
    assert field.environment.mud_density == pytest.approx(1198.2642731689666, rel=1e-12)
    a, b = TD.torque_drag(si), TD.torque_drag(field)
    for op in TD.OPERATIONS:
        for key in ("hook_load_n", "surface_torque_nm"):
            assert b.operations[op][key] == pytest.approx(a.operations[op][key], rel=1e-9, abs=1e-6)


@pytest.mark.parametrize("key, value, message", [
    (("sections", 0, "outer_diameter"), "5 lbf", 'sections[0].outer_diameter = "5 lbf": must be a length'),
    (("bit", "wob"), "25 ft", 'bit.wob = "25 ft": must be a force'),
    (("environment", "mud_density"), "10 psi", 'environment.mud_density = "10 psi": must be a density'),
    (("material", "youngs_modulus"), "three GPa", "material.youngs_modulus"),
    (("sections", 0, "length"), "3000", 'a quantity string needs its unit'),
])
def test_a_quantity_of_the_wrong_kind_is_one_line_naming_the_key(key, value, message):
    data = load_config(J_WELL).to_dict()
    target = data
    for k in key[:-1]:
        target = target[k]
    target[key[-1]] = value
    with pytest.raises(ConfigError) as info:
        config_from_dict(data)
    assert message in str(info.value) and "\n" not in str(info.value)


# ----------------------------------------------------------------------------- soft string


def _straight(inclination_deg, mu=0.3, mud=0.0, gravity=9.81, length=1000.0):
    return _cfg({"stations": [[0, inclination_deg, 0], [length, inclination_deg, 0]],
                 "intervals": [{"to_md": length, "diameter": 0.3, "friction": mu}]},
                mud=mud, gravity=gravity)


@pytest.mark.parametrize("alpha", [0.0, 25.0, 60.0, 90.0])
def test_straight_inclined_section_closed_forms(alpha):
    mu, mud = 0.3, 1200.0
    cfg = _straight(alpha, mu, mud)
    s = cfg.sections[0]
    w = (s.material.density - mud) * s.area * 9.81
    a, length, r = math.radians(alpha), 1000.0, s.outer_diameter / 2
    td = TD.torque_drag(cfg)
    ops = td.operations
    assert ops["pick_up"]["hook_load_n"] == pytest.approx(w * length * (math.cos(a) + mu * math.sin(a)), rel=1e-9, abs=1e-6)
    assert ops["slack_off"]["hook_load_n"] == pytest.approx(w * length * (math.cos(a) - mu * math.sin(a)), rel=1e-9, abs=1e-6)
    assert ops["rotating_off_bottom"]["hook_load_n"] == pytest.approx(w * length * math.cos(a), rel=1e-9, abs=1e-6)
    assert ops["rotating_off_bottom"]["surface_torque_nm"] == pytest.approx(mu * r * w * length * math.sin(a), rel=1e-9, abs=1e-9)
    assert ops["pick_up"]["surface_torque_nm"] == 0.0
    assert np.allclose(td.side_force["pick_up"], w * math.sin(a), rtol=1e-12, atol=1e-9)


@pytest.mark.parametrize("op, sign", [("pick_up", 1.0), ("slack_off", -1.0)])
def test_weightless_arc_follows_the_capstan_law(op, sign):
    """Gravity off: a tension T_bit pulled around an arc of angle θ grows (pick-up) or decays
    (slack-off) as e^{±μθ}; rotating, T stays T_bit and the torque is μ r T_bit θ."""
    mu, theta = 0.25, math.radians(70.0)
    cfg = _cfg({"stations": [[0, 10, 40], [1000, 10 + math.degrees(theta), 40]],
                "intervals": [{"to_md": 1000, "diameter": 0.3, "friction": mu}]}, gravity=0.0)
    path = path_of(cfg)
    assert path.dogleg[0] == pytest.approx(theta)
    placed = TD.place_string(cfg, path, 1000.0)
    t_bit = 50e3
    _, tension, _, normal = TD.integrate(placed, op, t_bit)
    assert tension[0] == pytest.approx(t_bit * math.exp(sign * mu * theta), rel=1e-8)
    # rotating: no axial friction, T = T_bit all along, torque μ r T θ
    _, tension, torque, _ = TD.integrate(placed, "rotating_off_bottom", t_bit)
    r = cfg.sections[0].outer_diameter / 2
    assert tension[0] == pytest.approx(t_bit, rel=1e-12)
    assert torque[0] == pytest.approx(mu * r * t_bit * theta, rel=1e-8)


def test_rotating_off_bottom_hook_load_is_buoyed_weight_times_tvd():
    cfg = load_config(J_WELL)
    td = TD.torque_drag(cfg)
    path = td.path
    w = TD.buoyed_weight_per_length(cfg)
    collar = cfg.sections[1].length
    tvd_top_collar = path.position(cfg.total_length - collar)[0, 2]
    tvd_bit = path.position(cfg.total_length)[0, 2]
    expected = w[0] * tvd_top_collar + w[1] * (tvd_bit - tvd_top_collar)
    assert td.operations["rotating_off_bottom"]["hook_load_n"] == pytest.approx(expected, rel=1e-9)
    assert td.operations["pick_up"]["hook_load_n"] > expected > td.operations["slack_off"]["hook_load_n"]


def test_in_a_build_tension_and_weight_push_to_opposite_sides():
    """The sign of the curvature term: in a build dt/ds points to the high side, so the normal
    force per length is |T κ − w_b sin I| (a drop section: T κ + w_b sin I)."""
    cfg = load_config(J_WELL)
    td = TD.torque_drag(cfg, profile_step=10.0)
    md, n, t = td.md, td.side_force["pick_up"], td.tension["pick_up"]
    w = TD.buoyed_weight_per_length(cfg)[0]
    kappa = math.radians(3.0) / 30.0
    build = (md > 950) & (md < 1450)
    inc = td.path.inclination_at(md[build])
    assert np.allclose(n[build], np.abs(t[build] * kappa - w * np.sin(inc)), rtol=1e-9)
    assert np.all(n[build] < t[build] * kappa + w * np.sin(inc) - 1.0)
    # a drop: the same arc run the other way round adds the two
    drop = _cfg({"stations": [[0, 60, 0], [600, 0, 0], [1000, 0, 0]],
                 "intervals": [{"to_md": 1000, "diameter": 0.3, "friction": 0.3}]})
    tdd = TD.torque_drag(drop, profile_step=10.0)
    arc = (tdd.md > 5) & (tdd.md < 595)
    inc = tdd.path.inclination_at(tdd.md[arc])
    w = TD.buoyed_weight_per_length(drop)[0]
    expected = tdd.tension["pick_up"][arc] * kappa * 1.0 + w * np.sin(inc)
    assert np.allclose(tdd.side_force["pick_up"][arc], expected, rtol=1e-9)


def test_the_error_control_converges_and_the_profile_step_does_not_move_the_answers():
    cfg = load_config(J_WELL)
    loose, tight = TD.torque_drag(cfg, rtol=1e-5), TD.torque_drag(cfg, rtol=1e-11)
    coarse = TD.torque_drag(cfg, profile_step=500.0)
    for op in TD.OPERATIONS:
        a, b = tight.operations[op]["hook_load_n"], loose.operations[op]["hook_load_n"]
        assert b == pytest.approx(a, rel=1e-4)
        assert coarse.operations[op]["hook_load_n"] == pytest.approx(a, rel=1e-8)
        assert coarse.operations[op]["surface_torque_nm"] == pytest.approx(
            tight.operations[op]["surface_torque_nm"], rel=1e-8, abs=1e-6)


def test_drilling_carries_the_wob_and_the_bit_torque():
    cfg = load_config(J_WELL)
    td = TD.torque_drag(cfg)
    assert td.tension["drilling"][-1] == -cfg.bit.wob
    assert td.torque["drilling"][-1] == pytest.approx(TD.bit_torque(cfg)) and td.bit_torque_nm > 0
    # paper law: TOB = mu_k WOB f(omega)
    omega = cfg.top.omega
    f = math.tanh(omega) + 2.0 * omega / (1.0 + omega**2)
    assert td.bit_torque_nm == pytest.approx(0.04 * cfg.bit.wob * f, rel=1e-12)
    assert td.operations["drilling"]["surface_torque_nm"] > td.operations["rotating_off_bottom"]["surface_torque_nm"]


def test_broomstick_spans_the_frictions_and_matches_the_single_runs():
    cfg = load_config(J_WELL)
    bs = TD.broomstick(cfg, [0.1, 0.3], [600.0, 2000.0, 3000.0])
    assert bs.hook_load["pick_up"].shape == (2, 3)
    assert np.all(bs.hook_load["pick_up"][1] >= bs.hook_load["pick_up"][0])
    assert np.all(bs.hook_load["slack_off"][1] <= bs.hook_load["slack_off"][0])
    one = TD.torque_drag(cfg, bit_depth=2000.0, friction=0.3, profile_step=0)  # the same pieces
    assert bs.hook_load["pick_up"][1, 1] == pytest.approx(one.operations["pick_up"]["hook_load_n"], rel=1e-13)
    with pytest.raises(InputError, match="--depths 4000: must be > 0 and <= the well's last station"):
        TD.broomstick(cfg, [0.2], [4000.0])


# ----------------------------------------------------------------------------- CLI


def test_cli_well_json_and_figures(tmp_path, capsys):
    assert main(["well", str(J_WELL), "--json", "--out", str(tmp_path)]) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data["stations"]) == {"md_m", "inclination_deg", "azimuth_deg", "tvd_m", "north_m",
                                     "east_m", "dls_deg_per_30m"}
    assert data["stations"]["dls_deg_per_30m"][2] == pytest.approx(3.0)
    for name in ("well.json", "well.csv", "well_path.png", "well_3d.png"):
        assert (tmp_path / name).exists()
    assert main(["well", str(J_WELL), "--units", "field"]) == 0
    out = capsys.readouterr().out
    assert "(ft)" in out and "°/100 ft" in out and "9842.52" in out


def test_cli_torque_drag_json_and_files(tmp_path, capsys):
    code = main(["torque-drag", str(J_WELL), "--json", "--friction", "0.2:0.3:2",
                 "--depths", "1000:3000:3", "--out", str(tmp_path)])
    assert code == 0
    data = json.loads(capsys.readouterr().out)
    assert data["model"] == "soft"
    assert set(data["operations"]) == set(TD.OPERATIONS)
    assert set(data["operations"]["pick_up"]) == {"hook_load_n", "surface_torque_nm"}
    prof = data["profile"]
    assert set(prof) == {"md_m", "tension_n", "torque_nm", "side_force_n_per_m"}
    assert len(prof["tension_n"]["slack_off"]) == len(prof["md_m"])
    assert data["broomstick"]["frictions"] == [0.2, 0.3]
    for name in ("torque_drag.json", "torque_drag_profile.csv", "broomstick.csv",
                 "torque_drag_profiles.png", "broomstick.png"):
        assert (tmp_path / name).exists()
    assert main(["torque-drag", str(J_WELL), "--units", "field", "--friction", "0.3"]) == 0
    assert "klbf" in capsys.readouterr().out


@pytest.mark.parametrize("argv, message", [
    (["--friction", "0.4:0.1:3"], "--friction 0.4:0.1:3: A must not exceed B"),
    (["--depths", "0:3000:4"], "--depths 0:3000:4: depths must be > 0 m"),
    (["--depths", "100:5000:4"], "--depths 3366.67: must be > 0 and <= the well's last station (3000 m)"),
])
def test_cli_torque_drag_bad_options_exit_2(argv, message, capsys):
    assert main(["torque-drag", str(J_WELL), *argv]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_finite_element_commands_refuse_a_real_well(capsys):
    assert main(["static", str(J_WELL)]) == 2
    assert "`dsfem well` and `dsfem torque-drag` use them" in capsys.readouterr().err


def test_the_report_page_has_a_torque_and_drag_section(tmp_path, capsys):
    from dsfem.io.report import build_report

    assert main(["torque-drag", str(J_WELL), "--friction", "0.3", "--depths", "1000:3000:3",
                 "--out", str(tmp_path)]) == 0
    assert main(["well", str(J_WELL), "--out", str(tmp_path)]) == 0
    capsys.readouterr()
    page = build_report(tmp_path)
    data = json.loads((tmp_path / "torque_drag.json").read_text())
    assert '<section id="torque-drag"><h2>Torque and drag</h2>' in page
    hook = f"{data['operations']['pick_up']['hook_load_n'] / 1e3:.1f}"
    assert f'data-key="operations.pick_up.hook_load_n" data-scale="0.001" data-fmt=".1f">{hook}<' in page
    for name in ("broomstick.png", "torque_drag_profiles.png", "well_path.png", "well_3d.png"):
        assert f'data-file="{name}"' in page


def test_the_torque_and_drag_section_is_declared_and_reads_as_before(tmp_path, capsys):
    """The section comes from the result's declaration (its manifest entry) and holds what the
    hand-written layout drew (tests/legacy_report_sections.py): here for a soft-string run with
    the well's views, and the same folder with a stiff-string buckling result, resolved and
    not."""
    import shutil

    from legacy_report_sections import _torque_drag_section, legacy_section, section_html

    from dsfem.io.report import build_report
    from dsfem.io.results import read_manifest

    soft = tmp_path / "soft"
    assert main(["torque-drag", str(J_WELL), "--friction", "0.3", "--depths", "1000:3000:3",
                 "--out", str(soft)]) == 0
    assert main(["well", str(J_WELL), "--out", str(soft)]) == 0
    capsys.readouterr()
    entries = read_manifest(soft)["results"]
    assert entries["torque-drag"]["report"]["section"] == "torque-drag"
    assert {"well_path.png", "well_3d.png"} <= set(entries["well"]["files"])
    for resolved in (True, False):
        folder = tmp_path / f"stiff_{resolved}"
        shutil.copytree(soft, folder)
        data = json.loads((folder / "torque_drag.json").read_text())
        data["buckling"] = {"wob_n": 291494.14, "md_m": 2650.0, "section": "drill pipe",
                            "compression_n": 150e3, "dawson_paslay_n": 140e3,
                            "curved_hole_n": 520e3, "resolved": resolved}
        (folder / "torque_drag.json").write_text(json.dumps(data))
    files = sorted(p.relative_to(tmp_path).as_posix() for p in tmp_path.glob("**/torque_drag.json"))
    page = build_report(tmp_path)
    assert section_html(page, "torque-drag") == legacy_section(tmp_path, _torque_drag_section, files)
    assert page.count("not resolved by the mesh") == 1 and page.count("Dawson–Paslay") == 2


def test_the_tutorial_runs(tmp_path):
    import subprocess
    import sys

    script = ROOT / "docs" / "tutorials" / "real_wells.py"
    out = subprocess.run([sys.executable, str(script), str(tmp_path)], capture_output=True,
                         text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-2000:]
    assert "buoyed weight x TVD" in out.stdout
    for name in ("well_path.png", "torque_drag_profiles.png", "broomstick.png"):
        assert (tmp_path / name).exists()


@pytest.mark.parametrize("text, kind, si", [
    ("5 in", "length", 0.127), ("3000 ft", "length", 914.4), ("19.5 lb/ft", "mass_per_length", 29.0191969),
    ("10 ppg", "density", 1198.2642732), ("25 klbf", "force", 111205.5404), ("207 GPa", "pressure", 207e9),
    ("15 kft*lbf", "torque", 20337.2692), ("1e8 N/m", "stiffness", 1e8),
])
def test_quantity_strings_in_si(text, kind, si):
    from dsfem.model.units import to_si

    assert to_si(text, kind, "key") == pytest.approx(si, rel=1e-8)
    assert to_si(12.5, kind, "key") == 12.5  # a plain number is SI already


def test_field_quantities_reach_every_kind_of_key():
    data = load_config(J_WELL).to_dict()
    data["top"]["torque_limit"] = "15 kft*lbf"
    data["wellbore"]["contact"] = {"stiffness": "5.71e5 lbf/in"}
    # 30 ft: nearer the node above the bit than the bit's own node (the collar's elements are
    # 10 m), which the bit's clamped boundary conditions hold laterally (refused there)
    data["stabilizers"] = [{"distance_from_bit": "30 ft", "diameter": "12 in"}]
    cfg = config_from_dict(data)
    assert cfg.top.torque_limit == pytest.approx(20337.2692, rel=1e-8)
    assert cfg.wellbore.contact.stiffness == pytest.approx(5.71e5 * 4.4482216152605 / 0.0254, rel=1e-9)
    assert cfg.stabilizers[0].distance_from_bit == pytest.approx(9.144)
