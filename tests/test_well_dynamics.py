"""The string off bottom and started from standstill (docs/guide/well_dynamics.md): the bit law
switched off by bit.on_bottom = false, the top drive's ramped set speed, the refusals, and the
surface-torque and hook-load outputs."""

from __future__ import annotations

import json

import numpy as np
import pytest

import dsfem
from dsfem.analysis.stickslip import COLUMNS, simulate
from dsfem.cli import main
from dsfem.errors import InputError
from dsfem.model.config import ConfigError, load_config
from conftest import EXAMPLES

STIFF_PI = (EXAMPLES / "stiff_pi.toml").read_text()


def config_text(on_bottom=None, hole=True, drive=True, ramp=None):
    """examples/stiff_pi.toml on a coarse mesh (6 + 2 elements), optionally in a hole, off
    bottom, with a constant-speed table and a ramp time."""
    text = STIFF_PI.replace("elements = 6", "elements = 2").replace("elements = 18",
                                                                    "elements = 6")
    if hole:
        text = text.replace("length = 1000 ", "hole_diameter = 0.311\nlength = 1000 ", 1)
    if on_bottom is not None:
        text = text.replace("wob = 100e3", f"wob = 100e3\non_bottom = {on_bottom}", 1)
    if ramp is not None:
        text = text.replace("torque_limit = 60e3", f"torque_limit = 60e3\nramp_time = {ramp}", 1)
    if not drive:
        start = text.index('model = "drive"')
        end = text.index("[bit]")
        text = text[:start] + 'model = "constant_speed"\n\n' + text[end:]
    return text


def load(tmp_path, name="c.toml", **kw):
    path = tmp_path / name
    path.write_text(config_text(**kw))
    return dsfem.load(path), path


def test_config_reads_on_bottom_and_ramp_time(tmp_path):
    model, _ = load(tmp_path, on_bottom="false", ramp=2.5)
    assert model.config.bit.on_bottom is False
    assert model.config.bit.wob == 100e3  # the bit-law keys stay as written
    assert model.config.bit.applied_wob == 0.0
    assert model.config.top.ramp_time == 2.5
    default, _ = load(tmp_path, "d.toml")
    assert default.config.bit.on_bottom is True and default.config.bit.applied_wob == 100e3
    assert default.config.top.ramp_time == 5.0


@pytest.mark.parametrize("kw, message", [
    ({"ramp": 0}, "top.ramp_time = 0: must be a number > 0"),
    ({"ramp": -1.0}, "top.ramp_time = -1.0: must be a number > 0"),
    ({"on_bottom": '"no"'}, 'bit.on_bottom = "no": must be true or false'),
    ({"on_bottom": 1}, "bit.on_bottom = 1: must be true or false"),
])
def test_bad_ramp_and_on_bottom_are_one_line(tmp_path, kw, message):
    with pytest.raises(ConfigError) as err:
        load(tmp_path, **kw)
    assert str(err.value).endswith(": " + message) and "\n" not in str(err.value)


def test_off_bottom_hangs_the_bit_free(tmp_path):
    """Off bottom the whole buoyed weight hangs at the hook and the bit feels no force or torque
    (on bottom with wob = 0 the paper law would still give the kf x0 ripple and a torque)."""
    off, _ = load(tmp_path, on_bottom="false")
    on, _ = load(tmp_path, "on.toml")
    assert off.hook_load == pytest.approx(on.hook_load + 100e3, rel=1e-12)
    result = simulate(off, duration=2.0, window_s=1.0, method="generalized_alpha")
    assert np.all(result.series["tob_nm"] == 0.0)
    assert np.all(result.series["wob_n"] == 0.0)
    summary = result.summary()
    assert summary["bit_law"].startswith("off")
    assert simulate(on, duration=0.5, window_s=0.2).summary()["bit_law"] == "on"


def test_standstill_ramps_the_top_drive(tmp_path):
    """From standstill the top and the bit start at rest and the top follows the ramped set speed
    Ω t / ramp_time (a stiff PI loop: within a few percent of it once the string is turning)."""
    model, _ = load(tmp_path, on_bottom="false", ramp=2.0)
    result = simulate(model, duration=4.0, window_s=1.0, start="standstill",
                      method="generalized_alpha")
    assert result.response.ok
    s = result.series
    omega = model.config.top.omega
    assert s["table_speed_rad_s"][0] == 0.0 and s["bit_speed_rad_s"][0] == 0.0
    late = s["t_s"] >= 3.0
    assert np.allclose(s["table_speed_rad_s"][late], omega, rtol=0.05)
    mid = np.argmin(abs(s["t_s"] - 1.0))
    assert s["table_speed_rad_s"][mid] == pytest.approx(omega / 2, rel=0.1)
    summary = result.summary()
    assert summary["start"] == "standstill"
    window = s["surface_torque_nm"][s["t_s"] >= 3.0 - 1e-9]
    assert summary["surface_torque_mean_nm"] == pytest.approx(window.mean())
    assert summary["surface_torque_min_nm"] == pytest.approx(window.min())
    assert summary["surface_torque_max_nm"] == pytest.approx(window.max())
    assert summary["surface_torque_peak_nm"] == pytest.approx(np.abs(s["surface_torque_nm"]).max())
    # the torque that spins the string up: ∫ J ω̇ ds over the string is the peak's order
    assert summary["surface_torque_peak_nm"] >= max(abs(window.min()), abs(window.max()))
    assert summary["hook_load_mean_n"] == pytest.approx(model.hook_load, rel=1e-6)


def test_standstill_refusals(tmp_path):
    table, _ = load(tmp_path, "t.toml", drive=False)
    with pytest.raises(InputError, match="needs a top drive"):
        simulate(table, duration=1.0, window_s=0.5, start="standstill")
    open_hole, _ = load(tmp_path, "o.toml", hole=False)
    with pytest.raises(InputError, match="needs a wall"):
        simulate(open_hole, duration=1.0, window_s=0.5, start="standstill")


def test_cli_standstill_without_drive_writes_nothing(tmp_path, capsys):
    _, path = load(tmp_path, "t.toml", drive=False)
    out = tmp_path / "out"
    assert main(["simulate", str(path), "--start", "standstill", "--duration", "1",
                 "--window", "0.5", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "needs a top drive" in err[0]
    assert not out.exists()


def test_cli_writes_surface_torque_and_hook_load(tmp_path, capsys):
    _, path = load(tmp_path, on_bottom="false")
    out = tmp_path / "out"
    assert main(["simulate", str(path), "--duration", "1", "--window", "0.5", "--out", str(out),
                 "--json", "--integrator", "generalized_alpha"]) == 0
    summary = json.loads((out / "summary.json").read_text())
    for key in ("surface_torque_mean_nm", "surface_torque_min_nm", "surface_torque_max_nm",
                "surface_torque_peak_nm", "hook_load_mean_n"):
        assert np.isfinite(summary[key])
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert "surface_torque_nm" in header and "hook_load_n" in header
    assert "hook_load_n" in [name for name, _, _ in COLUMNS]


def test_breakaway_torque_is_the_soft_strings_static_rotating_torque(tmp_path):
    """In a straight inclined hole the break-away torque is μs r w L sin I per section (the
    soft string's closed form, docs/theory/wells.md); with intervals each one's static_friction
    counts, not its kinetic friction."""
    from dsfem.analysis.torque_drag import breakaway_torque
    from dsfem.model.borehole import buoyed_weight_per_length

    path = tmp_path / "i.toml"
    path.write_text((EXAMPLES / "inclined_well.toml").read_text())
    cfg = dsfem.load(path).config
    w = buoyed_weight_per_length(cfg)
    inc = np.radians(cfg.wellbore.inclination_deg)
    expected = sum(cfg.wellbore.contact.friction * 0.5 * s.outer_diameter * w[i] * s.length
                   * np.sin(inc) for i, s in enumerate(cfg.sections))
    assert breakaway_torque(cfg) == pytest.approx(expected, rel=1e-6)
    text = (EXAMPLES / "j_well.toml").read_text()
    assert "static_friction = 0.4" in text
    (tmp_path / "static.toml").write_text(text)
    (tmp_path / "kinetic.toml").write_text(text.replace("static_friction = 0.4", ""))
    static = breakaway_torque(load_config(tmp_path / "static.toml"))
    kinetic = breakaway_torque(load_config(tmp_path / "kinetic.toml"))
    assert kinetic > 0.0 and static > kinetic


def test_standstill_refuses_a_top_drive_too_weak_to_start_the_string(tmp_path):
    text = (EXAMPLES / "inclined_well.toml").read_text()
    text = text.replace('model = "constant_speed"', 'model = "drive"\ninertia = 500\n'
                        'torque_limit = 1000\n[top.controller]\ntype = "stiff"', 1)
    text = text.replace("wob = 100e3", "wob = 100e3\non_bottom = false", 1)
    path = tmp_path / "weak.toml"
    path.write_text(text)
    model = dsfem.load(path)
    with pytest.raises(InputError, match=r"top.torque_limit = 1000 N m: the top drive cannot start"):
        simulate(model, duration=1.0, window_s=0.5, start="standstill")


def inclined_drive_text(rpm: float) -> str:
    """examples/inclined_well.toml off bottom, turned by a top drive (J = 2900 kg m^2, the field
    rig of Aarsnes & Shor; stiff PI loop) at `rpm`."""
    text = (EXAMPLES / "inclined_well.toml").read_text()
    for old, new in (('model = "constant_speed"',
                      'model = "drive"\ninertia = 2900\n[top.controller]\ntype = "stiff"'),
                     ("wob = 100e3", "wob = 100e3\non_bottom = false"),
                     ("rpm = 110 ", f"rpm = {rpm:g} ")):
        assert old in text
        text = text.replace(old, new, 1)
    return text


def test_standstill_in_an_inclined_hole_breaks_away_and_slides_at_the_soft_strings_torque(tmp_path):
    """From standstill in the 30° hole (full lateral model, the wall's one friction coefficient)
    the surface torque reaches the break-away torque μ Σ N r of the soft string before the bit
    moves, and once the whole string slides its mean is the soft string's rotating torque plus
    the mud's torsional drag within 2 % (docs/theory/well_dynamics.md)."""
    from dsfem.analysis.torque_drag import breakaway_torque

    path = tmp_path / "incl.toml"
    path.write_text(inclined_drive_text(60))
    model = dsfem.load(path)
    cfg = model.config
    result = simulate(model, duration=30.0, window_s=10.0, start="standstill",
                      method="generalized_alpha")
    assert result.response.ok
    s, summary = result.series, result.summary()
    soft = breakaway_torque(cfg)
    mud = cfg.damping.mud_torsional * cfg.total_length * cfg.top.omega
    # stuck while the top winds the string up: the bit has not turned at 3 s
    early = s["t_s"] <= 3.0
    assert np.all(np.abs(s["bit_speed_rad_s"][early]) < 0.1 * cfg.top.omega)
    assert summary["surface_torque_peak_nm"] >= soft
    assert summary["stick_fraction"] == 0.0  # the window is all sliding
    assert summary["surface_torque_mean_nm"] == pytest.approx(soft + mud, rel=0.02)


def test_sticking_map_and_its_figure(tmp_path):
    """From standstill every node starts stuck (speed 0) and, with the string turning at the set
    speed, none is; the figure of where it sticks is written."""
    model, _ = load(tmp_path, on_bottom="false", ramp=1.0)
    result = simulate(model, duration=3.0, window_s=1.0, start="standstill",
                      method="generalized_alpha")
    sticking = result.sticking
    assert sticking["md_m"].shape == (model.n_nodes,)
    assert sticking["md_m"][-1] == pytest.approx(model.mesh.node_x[-1])
    speed = sticking["speed_rad_s"]
    assert np.all(speed[0] == 0.0)
    assert np.allclose(speed[:, -1], result.series["bit_speed_rad_s"])
    assert np.allclose(speed[:, 0], result.series["table_speed_rad_s"])
    paths = result.write(tmp_path / "out")
    assert (tmp_path / "out" / "sticking.png") in [p for p in paths]
    from dsfem.io.report import build_report

    assert 'data-file="sticking.png"' in build_report(tmp_path / "out")  # on the report page
    on, _ = load(tmp_path, "on.toml")
    assert simulate(on, duration=0.5, window_s=0.2).sticking is None
