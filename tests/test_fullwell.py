"""The full lateral model in a curved well (docs/theory/well_dynamics_full.md): the reference
configuration along the path, the start from the stiff string at rest, the wall law with static
and kinetic friction and axial drag."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
from dsfem.errors import ConfigError
from dsfem.model.config import config_from_dict, load_config
from dsfem.model.curved_statics import rest_state
from dsfem.model.drillstring import Model

CASE = Path(__file__).parent / "data" / "curved_offbottom.toml"


@pytest.fixture(scope="module")
def still():
    """The case with nothing to drive it: a constant-speed table at 0 rpm."""
    cfg = load_config(CASE).with_top(model="constant_speed", rpm=0.0, inertia=None, controller=None)
    model = Model(cfg)
    return model, rest_state(model)


def test_reference_follows_the_path():
    model = Model(load_config(CASE))
    curve = model.curve
    # the build's curvature, 3 deg per 30 m, in the plane of the build (e2 carried from north)
    build = (curve.md[:-1] >= 1500.0) & (curve.md[1:] <= 2100.0)
    kappa = np.hypot(*curve.curvature_start[build].T)
    assert kappa == pytest.approx(np.radians(3.0) / 30.0, rel=1e-3)
    assert np.all(curve.curvature_start[~build & (curve.md[1:] <= 1500.0)] == 0.0)
    # the prestress hangs along the path: top tension = Σ buoyed weight × the section's TVD
    w = model.mesh.load_intensity / curve.cos_inclination
    tvd = curve.path.position(np.array([0.0, 2300.0, 2500.0]))[:, 2]
    hanging = float(w[0]) * (tvd[1] - tvd[0]) + float(w[-1]) * (tvd[2] - tvd[1])
    assert model.mesh.tension[0] == pytest.approx(hanging, rel=1e-9)
    assert np.max(np.abs(model.static_residual())) < 1e-6 * model.mesh.tension[0]


def test_rest_state_carries_the_stiff_strings_contact_forces(still):
    _, rest = still
    n_dyn, n_stiff = rest.normal_force, rest.stiff_normal_force
    assert n_stiff.sum() > 1e5  # the string lies on the wall
    assert n_dyn.sum() == pytest.approx(n_stiff.sum(), rel=2e-3)
    # node by node: within 2 % of the largest (the node at the kick-off, where the chords' kink
    # and the node frames' explicit curvature load share the first push differently, differs most)
    assert rest.contact_force_difference < 0.02
    # away from the two changes of curvature (1500 m, 2100 m: two elements either side) within
    # 0.2 % (the chord's kink T·2 sin(κl/2) against the arc's P κ l)
    md = rest.stiff.md
    inside = (np.abs(md - 1500.0) > 45.0) & (np.abs(md - 2100.0) > 45.0) & (n_stiff > 0.0)
    assert np.max(np.abs(n_dyn - n_stiff)[inside] / n_stiff[inside]) < 2e-3
    assert rest.contact_force_difference > 0.0
    # the same nodes touch
    assert np.array_equal(n_dyn > 0.0, n_stiff > 0.0)


def test_at_rest_stays_at_rest(still):
    model, rest = still
    dyn = Dynamics(model, DynamicsOptions())
    resp = dyn.run(np.linspace(0.0, 0.5, 6), e0=rest.x.copy(), method="generalized_alpha",
                   rtol=1e-5, atol=1e-7)
    assert resp.status == 0
    assert np.max(np.abs(resp.e - rest.x[None, :])) < 1e-10   # m, rad
    assert np.max(np.abs(resp.ed)) < 1e-9                      # m/s, rad/s
    # the carried stiff-string state itself was off by discretisation only (Newton settles it)
    assert rest.iterations > 0


def test_lateral_key():
    data = load_config(CASE).to_dict()
    data["dynamics"] = {"lateral": "full"}
    assert config_from_dict(data).dynamics.lateral == "full"
    data["dynamics"] = {"lateral": "sideways"}
    with pytest.raises(ConfigError, match=r'dynamics.lateral = "sideways": must be one of'):
        config_from_dict(data)


def test_cli_simulates_the_curved_well(tmp_path, capsys):
    from dsfem.cli import main

    out = tmp_path / "out"
    assert main(["simulate", str(CASE), "--lateral", "full", "--duration", "0.4", "--window", "0.2",
                 "--start", "standstill", "--out", str(out), "--json"]) == 0
    import json

    summary = json.loads((out / "summary.json").read_text())
    assert np.isfinite(summary["surface_torque_peak_nm"])


def test_cli_refuses_what_the_full_model_cannot_run(tmp_path, capsys):
    from dsfem.cli import main

    text = CASE.read_text()
    # hole intervals without a survey: no path to follow
    no_survey = tmp_path / "n.toml"
    no_survey.write_text(text.replace("stations = [[0, 0, 0], [1500, 0, 0], [2100, 60, 0], [2500, 60, 0]]", ""))
    out = tmp_path / "out"
    assert main(["simulate", str(no_survey), "--duration", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "needs both the survey" in err[0] and not out.exists()
    assert main(["simulate", str(CASE), "--no-lateral", "--duration", "1", "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    # --no-lateral is lateral "none": the string held at zero, a straight hole's model
    assert len(err) == 1 and "has a survey or [[wellbore.intervals]]" in err[0] and not out.exists()
    # the other finite-element commands still model a straight hole
    assert main(["modes", str(CASE)]) == 2
    assert "has a survey" in capsys.readouterr().err


def sliding_case():
    """The case with μs = μk = 0.2, turning from the stiff string's rest state at 60 rpm: steady
    and fully sliding."""
    data = load_config(CASE).to_dict()
    data["wellbore"]["intervals"][0]["static_friction"] = 0.2
    return config_from_dict(data)


@pytest.mark.slow
def test_steady_rotating_torque_is_the_stiff_and_soft_strings():
    """Rotating steadily and sliding everywhere, the full model's mean surface torque is the
    stiff string's rotating torque Σ μk N r, with each contact climbed up the wall to the
    friction angle (tan ψ = μk: the normal force of a lying node drops to W/√(1 + μk²)), plus the
    mud's drag c L Ω, within 1 %; and the soft string's so corrected within 2 % (the soft string
    has no bending stiffness: its normal force is |T κ − w⊥| per length, where the stiff
    string's concentrates at the kick-off and the end of the build). Over a 12 s window (about
    four torsional periods: the start's torsional ringing is hardly damped);
    docs/theory/well_dynamics_full.md gives the numbers."""
    from dsfem.analysis.stickslip import simulate
    from dsfem.analysis.torque_drag import torque_drag
    from dsfem.model.stiff_string import stiff_string

    cfg = sliding_case()
    result = simulate(Model(cfg), duration=24.0, window_s=12.0, start="rest")
    assert result.response.ok
    summary = result.summary()
    assert summary["stick_fraction"] == 0.0
    mud = cfg.damping.mud_torsional * cfg.total_length * cfg.top.omega
    climbed = 1.0 / np.sqrt(1.0 + 0.2**2)
    stiff = stiff_string(cfg, "rotating_off_bottom").surface_torque
    soft = torque_drag(cfg).operations["rotating_off_bottom"]["surface_torque_nm"]
    assert summary["surface_torque_mean_nm"] == pytest.approx(climbed * stiff + mud, rel=0.01)
    assert summary["surface_torque_mean_nm"] == pytest.approx(climbed * soft + mud, rel=0.02)


def test_held_and_full_agree_on_the_steady_rotating_torque():
    """The held-lateral model (lateral DOFs at the static state, wall friction on u and φ with
    its normal forces) and the full one agree on the steady rotating surface torque within 5 %.
    Runs once the held model exists (dynamics.lateral = "held")."""
    from dsfem.model.config import LATERAL_MODELS

    if "held" not in LATERAL_MODELS:
        pytest.skip('the held-lateral model (dynamics.lateral = "held") is not in this build')
    from dsfem.analysis.stickslip import simulate

    torques = {}
    for lateral in ("full", "held"):
        data = sliding_case().to_dict()
        data["dynamics"] = {"lateral": lateral}
        result = simulate(Model(config_from_dict(data)), duration=24.0, window_s=12.0, start="rest")
        assert result.response.ok
        torques[lateral] = result.summary()["surface_torque_mean_nm"]
    assert torques["held"] == pytest.approx(torques["full"], rel=0.05)


@pytest.mark.slow
def test_breakaway_from_standstill_reaches_the_static_torque():
    """From standstill (the top drive ramping to 60 rpm over 5 s) the string stays stuck while
    the top winds it up, and the surface torque's first peak reaches μs Σ N r of the rest state:
    at least the largest the regularised law holds, max over |s| of μ(|s|) tanh(|s|/v_reg) (0.967
    μs for v_s = 10 v_reg), and above μs Σ N r itself by no more than the torque that accelerates
    the string once it lets go."""
    from dsfem.analysis.stickslip import simulate

    model = Model(load_config(CASE))
    cfg = model.config
    rest = rest_state(model)
    mu_k, mu_s = 0.2, 0.3
    c = cfg.wellbore.contact
    s = np.linspace(0.0, 10.0 * c.static_speed, 20001)
    held = np.max((mu_k + (mu_s - mu_k) * np.exp(-(s / c.static_speed) ** 2))
                  * np.tanh(s / c.regularisation_speed)) / mu_s
    from dsfem.model.borehole import Borehole

    radius = Borehole(model, omega=0.0).contact_radius
    static_torque = mu_s * float(np.sum(rest.normal_force * radius))
    result = simulate(model, duration=10.0, window_s=2.0, start="standstill")
    assert result.response.ok
    series = result.series
    early = series["t_s"] <= 6.0
    assert np.all(np.abs(series["bit_speed_rad_s"][early]) < 0.05 * cfg.top.omega)
    peak = result.summary()["surface_torque_peak_nm"]
    assert held * static_torque <= peak <= 1.1 * static_torque
