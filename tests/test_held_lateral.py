"""The held-lateral model along a real well (docs/guide/well_dynamics.md): the lateral DOFs
held at the string's static state in the hole, the wall's static and kinetic friction on the
axial and torsional DOFs with that state's normal forces (dsfem.laws.wall), its config keys,
refusals and CLI options, and its checks against the soft string's torque and drag."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from dsfem.analysis.stickslip import simulate
from dsfem.analysis.torque_drag import breakaway_torque, torque_drag
from dsfem.cli import main
from dsfem.dynamics.integrate import Dynamics
from dsfem.errors import InputError
from dsfem.laws.wall import held_wall
from dsfem.model.config import ConfigError, config_from_dict, load_config
from dsfem.model.drillstring import Model
from conftest import EXAMPLES

#: a 1300 m J-well (vertical to 400 m, 3°/30 m to 60° at 1000 m, hold), 1200 m of string on a
#: coarse mesh, a top drive with a stiff PI loop, the bit off bottom
SMALL = """
title = "small J-well"
[material]
density = 7850
youngs_modulus = 207e9
shear_modulus = 79.6e9
[environment]
gravity = 9.81
mud_density = 1198
[wellbore]
stations = [[0, 0, 0], [400, 0, 0], [1000, 60, 0], [1300, 60, 0]]
[[wellbore.intervals]]
to_md = 1300
diameter = 0.31115
friction = 0.2
static_friction = 0.3
[[sections]]
name = "drill pipe"
length = 1100
outer_diameter = 0.127
inner_diameter = 0.1086
tool_joint_diameter = 0.168
elements = 22
[[sections]]
name = "drill collar"
length = 100
outer_diameter = 0.2032
inner_diameter = 0.0714
elements = 4
[top]
lateral = "clamped"
rpm = 120
model = "drive"
inertia = 2000
ramp_time = 5
[top.controller]
type = "stiff"
[bit]
lateral = "free"
axial = "free"
on_bottom = false
[dynamics]
lateral = "held"
[damping]
mud_torsional = 0.05
mud_axial = 0.210
rayleigh_beta = 1e-3
"""


def small_config(tmp_path, text=SMALL, name="small.toml"):
    path = tmp_path / name
    path.write_text(text)
    return load_config(path), path


def test_dynamics_table_reads_and_defaults(tmp_path):
    cfg, _ = small_config(tmp_path)
    assert cfg.dynamics.lateral == "held"
    assert cfg.dynamics.wall_stribeck_speed == 0.01
    assert cfg.dynamics.wall_regularisation_speed == 1e-4
    assert cfg.dynamics.trip_speed == 0.0
    assert config_from_dict(cfg.to_dict()) == dataclasses.replace(cfg, source=None)
    plain = load_config(EXAMPLES / "stiff_pi.toml")
    assert plain.dynamics.lateral == "full" and "dynamics" not in plain.to_dict()


@pytest.mark.parametrize("line, message", [
    ('lateral = "half"', 'dynamics.lateral = "half": must be one of "full", "held", "none"'),
    ("wall_regularisation_speed = 0", "dynamics.wall_regularisation_speed = 0: must be a number > 0"),
    ("wall_stribeck_speed = -1", "dynamics.wall_stribeck_speed = -1: must be a number > 0"),
    ('trip_speed = "fast"', 'dynamics.trip_speed = "fast": must be a number > -100 and < 100'),
    ("stick = 1", "dynamics.stick: unknown key"),
])
def test_bad_dynamics_keys_are_one_line(tmp_path, line, message):
    text = SMALL.replace('[dynamics]\nlateral = "held"', f'[dynamics]\nlateral = "held"\n{line}')
    if line.startswith("lateral"):
        text = SMALL.replace('lateral = "held"', line)
    with pytest.raises(ConfigError) as err:
        small_config(tmp_path, text)
    assert message in str(err.value) and "\n" not in str(err.value)


def test_held_without_a_wall_is_refused(tmp_path):
    text = (EXAMPLES / "stiff_pi.toml").read_text() + '\n[dynamics]\nlateral = "held"\n'
    with pytest.raises(ConfigError, match='dynamics.lateral = "held": needs a wall'):
        small_config(tmp_path, text)


def test_static_friction_below_friction_is_refused(tmp_path):
    with pytest.raises(ConfigError, match=r"static_friction = 0.1: must be >= friction \(0.2\)"):
        small_config(tmp_path, SMALL.replace("static_friction = 0.3", "static_friction = 0.1"))


def test_held_model_static_state(tmp_path):
    """The lateral DOFs are held; the static tension carries w cos I along the path (the hook
    load is the soft string's rotating one, w times the TVD); the normal forces are the stiff
    string's, whose μs Σ N r is within 1 % of the soft string's break-away torque."""
    cfg, _ = small_config(tmp_path)
    model = Model(cfg)
    assert model.held and not model.lateral
    assert set(model.dof_names) == {"u", "phi"}
    soft = torque_drag(cfg).summary()["operations"]["rotating_off_bottom"]
    assert model.hook_load == pytest.approx(soft["hook_load_n"], rel=1e-9)
    wall = held_wall(model, cfg.top.omega)
    assert wall.props.shape[0] > 0 and np.all(wall.normal_force > 0.0)
    assert np.all(wall.md > 400.0 - 1e-9)  # nothing presses on the vertical string
    assert wall.breakaway_torque == pytest.approx(breakaway_torque(cfg), rel=0.01)
    assert wall.sliding_torque == pytest.approx(soft["surface_torque_nm"], rel=0.01)
    assert wall.sliding_torque / wall.breakaway_torque == pytest.approx(0.2 / 0.3, rel=1e-12)


def test_held_model_has_no_reduced_form(tmp_path):
    cfg, _ = small_config(tmp_path)
    with pytest.raises(InputError, match="held-lateral model"):
        Dynamics(Model(cfg), modes=4)


def test_steady_sliding_torque_is_the_soft_strings_with_the_kinetic_coefficient(tmp_path):
    """Turning at 120 rpm (every contact sliding at ~1 m/s, far past the Stribeck speed): the
    mean surface torque is the soft string's rotating torque with μk plus the mud's drag c L Ω,
    within 2 %; the hook load is the static one (nothing slides along the hole)."""
    cfg, _ = small_config(tmp_path)
    res = simulate(Model(cfg), duration=30.0, window_s=10.0, start="rest")
    s = res.summary()
    soft = torque_drag(cfg).summary()["operations"]["rotating_off_bottom"]
    mud = cfg.damping.mud_torsional * cfg.total_length * cfg.top.omega
    assert s["surface_torque_mean_nm"] == pytest.approx(soft["surface_torque_nm"] + mud, rel=0.02)
    assert s["hook_load_mean_n"] == pytest.approx(soft["hook_load_n"], rel=1e-3)
    assert s["lateral_model"] == "held"
    assert s["held_wall"]["sliding_torque_nm"] == pytest.approx(soft["surface_torque_nm"], rel=0.01)
    assert s["stick_fraction"] == 0.0


def test_breakaway_from_standstill_reaches_the_static_friction_torque(tmp_path):
    """From standstill the wall holds the bit while the top winds the string up; the bit
    lets go when the surface torque is between μk Σ N r and μs Σ N r of the static state (the
    upper string, already turning, slides with μk while the lower part still sticks: the
    break-free runs down the string), and the surface torque then reaches μs Σ N r as the
    whole string accelerates (docs/theory/well_dynamics.md)."""
    cfg, _ = small_config(tmp_path)
    cfg = cfg.with_top(rpm=60)
    res = simulate(Model(cfg), duration=10.0, window_s=3.0, start="standstill")
    s = res.summary()
    needed = s["held_wall"]["breakaway_torque_nm"]
    t = res.series["t_s"]
    bit = res.series["bit_speed_rad_s"]
    torque = res.series["surface_torque_nm"]
    moves = int(np.argmax(bit > 0.1))
    assert moves > 0 and t[moves] > 1.0  # held at rest while the top winds the string up
    sliding = s["held_wall"]["sliding_torque_nm"]
    assert sliding < torque[moves] < needed
    assert s["surface_torque_peak_nm"] >= needed


def test_cli_simulate_lateral_held(tmp_path, capsys):
    _, path = small_config(tmp_path)
    assert main(["simulate", str(path), "--duration", "2", "--window", "1", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["lateral_model"] == "held" and s["dof"] == Model(load_config(path)).n_dof
    # the same config with the table key removed, and --lateral held on the command line
    plain = tmp_path / "plain.toml"
    plain.write_text(SMALL.replace('[dynamics]\nlateral = "held"', ""))
    assert main(["simulate", str(plain), "--duration", "2", "--window", "1", "--json",
                 "--lateral", "held"]) == 0
    assert json.loads(capsys.readouterr().out)["lateral_model"] == "held"


@pytest.mark.parametrize("args, message", [
    (["--lateral", "none"], "has a survey or [[wellbore.intervals]]"),
    (["--no-lateral"], "has a survey or [[wellbore.intervals]]"),
    (["--lateral", "held", "--no-lateral"], "--no-lateral: not with --lateral held"),
    (["--lateral", "held", "--model", "reduced"], "--lateral held: only with --model full"),
])
def test_cli_refusals(tmp_path, capsys, args, message):
    _, path = small_config(tmp_path)
    assert main(["simulate", str(path), "--duration", "1", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and err.count("\n") == 1


def test_cli_lateral_held_needs_a_wall(capsys):
    assert main(["simulate", str(EXAMPLES / "stiff_pi.toml"), "--duration", "1",
                 "--lateral", "held"]) == 2
    assert "--lateral held: needs a wall" in capsys.readouterr().err


@pytest.mark.slow
def test_offbottom_example_sticks_and_slips_about_the_sliding_torque():
    """examples/offbottom_well.toml from standstill, 90 s: the string sticks and slips on its
    wall friction alone; the surface torque swings about the sliding torque μk Σ N r + c_t L Ω
    (its mean within 2 %), never above the static state's μs Σ N r in the window, and the
    period is longer than the fundamental torsional period (the stick adds the build-up time).
    The Aarsnes–Shor swing 2(1 − μk/μs) τ̄ and period (build-up + fundamental) do not hold
    for this string within 20 % (docs/theory/well_dynamics.md says where and why): they are
    not asserted."""
    model = Model(load_config(EXAMPLES / "offbottom_well.toml"))
    res = simulate(model, duration=90.0, window_s=60.0, start="standstill")
    s = res.summary()
    cfg = model.config
    wall = s["held_wall"]
    sliding = wall["sliding_torque_nm"] + cfg.damping.mud_torsional * cfg.total_length * cfg.top.omega
    assert s["surface_torque_mean_nm"] == pytest.approx(sliding, rel=0.02)
    assert s["stick_fraction"] > 0.3 and s["stick_slip"]
    assert s["surface_torque_max_nm"] < wall["breakaway_torque_nm"]
    t, bit = res.series["t_s"], res.series["bit_speed_rad_s"]
    window = t > t[-1] - 60.0
    onsets = t[1:][window[1:] & (bit[1:] > 0.1) & (bit[:-1] <= 0.1)]
    assert np.mean(np.diff(onsets)) > torsional_period_top_held(model)


def torsional_period_top_held(model) -> float:
    """The lowest torsional period (s) of the model with its top held and the bit free."""
    from scipy.linalg import eigh

    from dsfem.model.assembly import band_to_dense

    tor = np.flatnonzero(model.dof_family == "torsional")
    top = model.top_torsion_dof
    keep = tor[tor != top]
    k = band_to_dense(model.stiffness_band)[np.ix_(keep, keep)]
    m = band_to_dense(model.mass_band)[np.ix_(keep, keep)]
    return float(2 * np.pi / np.sqrt(eigh(k, m, eigvals_only=True)[0]))


def test_report_page_shows_the_held_model(tmp_path):
    """A held-model run written to a folder is declared to the report page in a section of
    its own, which quotes its surface torque and the static state's break-away torque."""
    from dsfem.io.report import build_report

    cfg, path = small_config(tmp_path)
    out = tmp_path / "results" / "offbottom"
    assert main(["simulate", str(path), "--start", "standstill", "--duration", "3",
                 "--window", "1", "--out", str(out)]) == 0
    html = build_report(tmp_path / "results")
    assert "Along a real well: the held-lateral model" in html
    assert "break-away μs Σ N r (static state)" in html
    summary = json.loads((out / "summary.json").read_text())
    assert f"{summary['held_wall']['breakaway_torque_nm'] * 1e-3:.2f}" in html
    assert "sticking.png" in html


def test_axial_wall_drag_of_a_string_running_in_enters_the_hook_load(tmp_path):
    """Running in at 0.2 m/s while turning at 120 rpm: each contact's friction lies along its
    whole sliding velocity, so the wall carries Σ μk N v_a / √(v_a² + (r Ω)²) of the string's
    weight up the hole, which the hook load loses (within 1 %); the torque loses the share the
    axial speed takes, Σ μk N r · r Ω / √(v_a² + (r Ω)²)."""
    text = SMALL.replace('[dynamics]\nlateral = "held"', '[dynamics]\nlateral = "held"\ntrip_speed = 0.2')
    cfg, _ = small_config(tmp_path, text)
    model = Model(cfg)
    res = simulate(model, duration=30.0, window_s=10.0, start="rest")
    s = res.summary()
    wall = held_wall(model, cfg.top.omega)
    n, mu, r = wall.normal_force, wall.props[:, 2], wall.props[:, 3]
    va, vt = 0.2, r * cfg.top.omega
    speed = np.sqrt(va ** 2 + vt ** 2)
    drag = float(np.sum(mu * n * va / speed))
    torque = float(np.sum(mu * n * r * vt / speed))
    mud = cfg.damping.mud_torsional * cfg.total_length * cfg.top.omega
    assert model.hook_load - s["hook_load_mean_n"] == pytest.approx(drag, rel=0.01)
    assert s["surface_torque_mean_nm"] == pytest.approx(torque + mud, rel=0.01)
