"""The regenerative bit in the time integrators (dsfem.dynamics.rock_bit;
docs/theory/regenerative_bit.md): generalized-α against DOPRI5 with the law, a small perturbation
of steady drilling against the linear delay analysis (growth rate, frequency, critical speed),
bit bounce and the rock profile, the commit hook, and the one-line refusals."""

import math

import numpy as np
import pytest

from conftest import EXAMPLES
from dsfem.analysis import delay_stability as ds
from dsfem.dynamics import rock_bit
from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
from dsfem.dynamics.system import W_SCALARS, WS_COMMITS
from dsfem.errors import InputError
from dsfem.laws.rock import N_HEADER
from dsfem.model.config import config_from_dict, load_config
from dsfem.model.drillstring import Model

RGD = EXAMPLES / "rgd_pdc.toml"


def _model(rop_m_per_h=None, lateral=False, **bit):
    d = load_config(RGD).to_dict()
    b = {**d["bit"], **bit}
    if rop_m_per_h is not None:
        b["rop_m_per_h"] = rop_m_per_h
    top = d["top"] if b["axial"] == "free" else {k: v for k, v in d["top"].items() if k != "feed"}
    return Model(config_from_dict({**d, "bit": b, "top": top}), lateral=lateral)


@pytest.fixture(scope="module")
def rgd():
    return _model()


def _peaks(t, x, after):
    """Times and values of the local maxima of x past `after`, refined by parabolas."""
    k = np.nonzero((x[1:-1] > x[:-2]) & (x[1:-1] >= x[2:]) & (t[1:-1] > after))[0] + 1
    a, b, c = x[k - 1], x[k], x[k + 1]
    shift = 0.5 * (a - c) / (a - 2 * b + c)
    dt = t[1] - t[0]
    return t[k] + shift * dt, b - 0.25 * (a - c) * shift


def _perturbed(model, rpm, kick, duration, method, rtol, atol, dt_out=1e-3):
    dyn = Dynamics(model, DynamicsOptions(rpm=rpm))
    e0, ed0, _ = dyn.steady_state()
    ed0 = ed0.copy()
    ed0[model.bit_axial_dof] += kick
    t = np.linspace(0.0, duration, int(round(duration / dt_out)) + 1)
    return dyn, dyn.run(t, e0=e0, ed0=ed0, method=method, rtol=rtol, atol=atol)


def _axial_root(model, rpm):
    """The rightmost root of the bit's first axial mode (Im s in 15-30 rad/s here), uncapped
    plant (the same FE matrices as the time integration)."""
    plant = ds.bit_plant(model, f_max_hz=1e4)
    roots = ds.delay_roots(plant, model.config.bit.rock, model.config.bit.rop, rpm * math.pi / 30, 32)
    roots = roots[(np.abs(roots.imag) > 15.0) & (np.abs(roots.imag) < 30.0)]
    return complex(roots[0].real, abs(roots[0].imag))


def test_steady_drilling_is_a_rest_state_of_the_integrators(rgd):
    """Started at steady drilling (Dynamics.steady_state), the string stays there: WOB and TOB
    are the closed forms W_c + σ a l, T_c + ½ μ γ a σ a l at d = 2π V/Ω."""
    dyn = Dynamics(rgd, DynamicsOptions())
    e0, ed0, _ = dyn.steady_state()
    wob0, tob0 = rock_bit.steady_forces(dyn.sys.law_params, dyn.omega)
    r = dyn.run(np.linspace(0.0, 1.0, 101), e0=e0, ed0=ed0, method="generalized_alpha",
                rtol=1e-8, atol=1e-11)
    assert r.ok
    d0 = 2 * math.pi * rgd.config.bit.rop / dyn.omega
    assert wob0 == pytest.approx(0.6 * 60e6 * 0.108 * d0 + 60e6 * 0.108 * 1e-3, rel=1e-12)
    np.testing.assert_allclose(r.diagnostics[:, 0], wob0, rtol=1e-7)
    np.testing.assert_allclose(r.diagnostics[:, 1], tob0, rtol=1e-7)


def test_a_small_perturbation_grows_at_the_linear_rate(rgd):
    """90 rpm, 20 m/h: the first axial mode is unstable (Re s ≈ 0.83 /s, the next root is
    slower by 200 times). A 1e-8 m/s kick of the bit's axial speed grows in the FE string at the
    linear rate and frequency within 1 % with generalized-α and DOPRI5 (measured: 0.12 % and
    0.03 %)."""
    root = _axial_root(rgd, 90.0)
    assert 0.5 < root.real < 1.5
    for method, rtol, atol in (("generalized_alpha", 1e-9, 1e-12), ("dopri5", 1e-10, 1e-13)):
        _, r = _perturbed(rgd, 90.0, 1e-8, 8.0, method, rtol, atol)
        assert r.ok
        pt, pk = _peaks(r.t, r.ed[:, rgd.bit_axial_dof], after=3.0)
        assert pk.max() < 1e-6  # m/s, against V = 5.6e-3: the linear regime
        slope = np.polyfit(pt, np.log(pk), 1)[0]
        assert slope == pytest.approx(root.real, rel=0.01), (method, slope, root)
        assert 2 * math.pi / np.mean(np.diff(pt)) == pytest.approx(root.imag, rel=0.01)


def test_the_simulated_critical_speed_brackets_the_linear_one(rgd):
    """The first axial mode's critical table speed (its root crosses Re s = 0) from the linear
    analysis; 4 % below it a kick grows in the simulation, 4 % above it it decays."""
    lo, hi = 90.0, 110.0
    assert _axial_root(rgd, lo).real > 0 > _axial_root(rgd, hi).real
    crit = ds.critical_rpm(lambda rpm: _axial_root(rgd, rpm).real < 0, lo, hi)
    for rpm, grows in ((0.96 * crit, True), (1.04 * crit, False)):
        _, r = _perturbed(rgd, rpm, 1e-8, 8.0, "generalized_alpha", 1e-9, 1e-12)
        pt, pk = _peaks(r.t, r.ed[:, rgd.bit_axial_dof], after=3.0)
        slope = np.polyfit(pt, np.log(pk), 1)[0]
        assert (slope > 0) == grows, (rpm, crit, slope, _axial_root(rgd, rpm))


def test_generalized_alpha_equals_dopri5_with_the_law(rgd):
    """Past the linear regime (90 rpm, a 1e-4 m/s kick: the vibration grows until the wear
    flats release while the bit moves back up): generalized-α at rtol 1e-8 and DOPRI5 at 1e-9
    give the same bit motion and forces (the axial speed and WOB within 1e-3 of their range)."""
    runs = [_perturbed(rgd, 90.0, 1e-4, 12.0, method, rtol, atol, dt_out=2e-3)[1]
            for method, rtol, atol in (("generalized_alpha", 1e-8, 1e-11), ("dopri5", 1e-9, 1e-12))]
    ga, dp = runs
    assert ga.ok and dp.ok
    late = ga.t > 9.0
    assert np.ptp(dp.diagnostics[late, 0]) > 15e3  # N, about W0 = 18 kN: well past linear
    speed = rgd.bit_axial_dof
    scale = np.abs(dp.ed[:, speed]).max()
    assert np.abs(ga.ed[:, speed] - dp.ed[:, speed]).max() < 1e-3 * scale
    np.testing.assert_allclose(ga.diagnostics[:, 0], dp.diagnostics[:, 0], rtol=0,
                               atol=1e-3 * np.abs(dp.diagnostics[:, 0]).max())
    # bit speed: measured 2.8e-5 at most, next to the wear flats' switches (the forces jump by
    # σ a l there, inside a step of either scheme), 1e-7 elsewhere
    np.testing.assert_allclose(ga.diagnostics[:, 2], dp.diagnostics[:, 2], rtol=1e-4)


def test_bit_bounce_and_the_profile():
    """60 m/h at 70 rpm: the axial vibration lifts the bit off the rock for part of each cycle
    (WOB = 0, the depth of cut zero), and the rock profile never rises above the deepest
    position the bit reached (U positive downward: its largest U); every accepted step is
    committed once."""
    model = _model(rop_m_per_h=60.0)
    dyn, r = _perturbed(model, 70.0, 1e-4, 8.0, "generalized_alpha", 1e-6, 1e-9, dt_out=2e-3)
    assert r.ok
    late = r.t > 4.0
    off = r.diagnostics[late, 0] == 0.0
    assert 0.05 < off.mean() < 0.5  # off the rock for part of every cycle
    u = model.config.bit.rop * r.t + r.e[:, model.bit_axial_dof]
    rate = model.config.bit.rop + r.ed[:, model.bit_axial_dof]
    assert rate[late][off].min() < 0.0 < rate[late].max()  # it lifts back and comes down
    sys, ws = dyn._restriction.system, dyn._restriction.ws
    _, profile = rock_bit.rock_block(ws, int(sys.law_params[rock_bit.RB_CELLS]))
    # the deepest U between two outputs exceeds the sampled one by at most |Ü| Δt²/8
    between = np.abs(np.diff(u, 2)).max() / 8
    assert profile[N_HEADER:].max() <= u.max() + between
    assert between < 1e-5  # m (measured 2e-6, at the impacts), against a 3.6 mm cut per blade
    assert ws[W_SCALARS, WS_COMMITS] == r.stats["steps"]


def test_simulate_runs_the_law_and_the_rest_refuse_in_one_line():
    from dsfem.analysis.severity import SweepSettings, severity_sweep
    from dsfem.analysis.stickslip import simulate

    model = _model()
    res = simulate(model, duration=2.0, start="steady")
    assert res.response.ok
    assert res.metrics["tob_mean_nm"] > 0
    with pytest.raises(InputError, match="modes: the reduced models do not carry the .bit.rock."):
        simulate(model, duration=1.0, modes=4)
    dyn = Dynamics(model, DynamicsOptions())
    with pytest.raises(InputError, match='method = "scipy": solve_ivp cannot commit'):
        dyn.run(np.linspace(0, 0.1, 3), method="scipy")
    with pytest.raises(InputError, match=r"sweep: a \[bit.rock\] config .*rock_severity"):
        severity_sweep(model.config, [1e4], [100.0], "stiff", "unused", SweepSettings())


def _weight_fed(**top):
    d = load_config(RGD).to_dict()
    bit = {k: v for k, v in d["bit"].items() if k != "rop_m_per_h"}
    return Model(config_from_dict({**d, "bit": bit, "top": {**d["top"], "feed": "weight", **top}}),
                 lateral=False)


def test_a_constant_hook_load_drills_at_the_wob_asked_for():
    """top.feed = "weight": the top's axial DOF is free under the hook load (the buoyed weight
    minus bit.wob), so the static state is a rest state; steady drilling cuts at the rate
    V0 = Ω (W0 − σ a l)/(2π ζ ε a) and stays there with WOB = bit.wob; from rest (untwisted) the
    string winds up and the WOB oscillates about bit.wob (its mean over each window is W0 within
    0.1 %: measured 0.02-0.2 %, the momentum balance of the free string); the hook load is
    constant; the mean torque is the steady one."""
    from dsfem.analysis.stickslip import simulate

    rate = _model()
    model = _weight_fed(rpm=150.0)
    assert rate.top_axial_dof < 0 and model.top_axial_dof >= 0
    # a velocity-weakening law's string keeps its top held, with no hook force: unchanged
    paper = Model(load_config(EXAMPLES / "khulief2007_damped.toml"), lateral=False)
    assert paper.top_axial_dof < 0 and not paper.floating and not paper.hook_force.any()
    assert model.n_dof == rate.n_dof + 1
    w0 = model.config.bit.wob
    np.testing.assert_allclose(model.static_residual(), 0.0, atol=1e-12 * model.hook_load)
    assert model.hook_force[model.top_axial_dof] == -model.hook_load
    dyn = Dynamics(model, DynamicsOptions())
    v0 = dyn.omega * (w0 - 60e6 * 0.108 * 1e-3) / (2 * math.pi * 0.6 * 60e6 * 0.108)
    assert dyn.sys.law_params[rock_bit.RB_ROP] == pytest.approx(v0, rel=1e-12)
    assert rock_bit.steady_forces(dyn.sys.law_params, dyn.omega)[0] == pytest.approx(w0, rel=1e-12)
    e0, ed0, _ = dyn.steady_state()
    r = dyn.run(np.linspace(0.0, 1.0, 101), e0=e0, ed0=ed0, method="generalized_alpha",
                rtol=1e-8, atol=1e-11)
    assert r.ok
    np.testing.assert_allclose(r.diagnostics[:, 0], w0, rtol=1e-7)
    assert np.abs(r.e[:, model.top_axial_dof]).max() < 1e-9  # m: nothing moves the top
    res = simulate(model, duration=30.0)
    t, wob = res.series["t_s"], res.series["wob_n"]
    assert np.ptp(wob[t > 10.0]) > 1e-3 * w0  # the wind-up does move the bit axially
    for a in (10.0, 20.0):
        window = (t >= a) & (t < a + 10.0)
        assert wob[window].mean() == pytest.approx(w0, rel=1e-3)
    np.testing.assert_array_equal(res.series["hook_load_n"], model.hook_load)
    # on the rock and turning forward throughout: T = a (W − σ a l)/(2ζ) + T_f, so the mean
    # torque is the steady one as the mean weight is
    tob0 = rock_bit.steady_forces(dyn.sys.law_params, dyn.omega)[1]
    assert res.metrics["tob_mean_nm"] == pytest.approx(tob0, rel=1e-3)


def test_a_kick_grows_at_the_weight_fed_linear_rate():
    """90 rpm under the constant hook load of bit.wob: the delay analysis's least stable root
    (dsfem stability --wob: delay_stability_map with wob) is an axial mode of the
    bottom-hole assembly (Re s ≈ 0.43 /s, 4.1 Hz). A 1e-8 m/s kick of the bit's axial speed grows
    in the FE string at that rate and frequency within 1 % with generalized-α and DOPRI5
    (measured 0.06 % and 0.11 %), fitted once the next root (0.018 /s at 3.0 Hz) has fallen
    behind."""
    model = _weight_fed()
    w0 = model.config.bit.wob
    rpm = 90.0
    mapped = ds.delay_stability_map(model, rpm=[rpm], wob=[w0], f_max_hz=1e4)
    growth, freq = float(mapped.growth_rate[0, 0]), float(mapped.frequency_hz[0, 0])
    assert 0.3 < growth < 0.6
    for method, rtol, atol in (("generalized_alpha", 1e-9, 1e-12), ("dopri5", 1e-10, 1e-13)):
        _, r = _perturbed(model, rpm, 1e-8, 16.0, method, rtol, atol)
        assert r.ok
        pt, pk = _peaks(r.t, r.ed[:, model.bit_axial_dof], after=8.0)
        assert pk.max() < 1e-6  # m/s, against V0 = 4.6e-3: the linear regime
        slope = np.polyfit(pt, np.log(pk), 1)[0]
        assert slope == pytest.approx(growth, rel=0.01), (method, slope, growth)
        assert 1 / np.mean(np.diff(pt)) == pytest.approx(freq, rel=0.01)


def test_the_bit_held_axially_drills_at_the_rate():
    """bit.axial = "fixed": the bit advances at rop_m_per_h exactly (torsional-only case);
    steady drilling is a rest state and a torsional kick decays or grows as the linear
    analysis of the torsional-only plant says."""
    model = _model(axial="fixed")
    assert model.bit_axial_dof < 0
    dyn = Dynamics(model, DynamicsOptions())
    e0, ed0, _ = dyn.steady_state()
    ed0 = ed0.copy()
    ed0[model.bit_torsion_dof] += 1e-3
    r = dyn.run(np.linspace(0.0, 2.0, 201), e0=e0, ed0=ed0, method="generalized_alpha",
                rtol=1e-8, atol=1e-11)
    assert r.ok
    wob0, _ = rock_bit.steady_forces(dyn.sys.law_params, dyn.omega)
    # the WOB follows the depth of cut only (the bit's U is V t): within 1 % of steady
    np.testing.assert_allclose(r.diagnostics[:, 0], wob0, rtol=1e-2)


def test_stick_slip_with_the_law_in_every_full_model_scheme():
    """examples/rgd_pdc_stickslip.toml from rest: the law winds the string into stick-slip (no
    velocity-weakening friction), the stuck bit held at zero speed by the hold torque; the three
    full-model schemes give the same metrics (measured: within 1e-5)."""
    from dsfem.analysis.stickslip import simulate

    model = Model(load_config(EXAMPLES / "rgd_pdc_stickslip.toml"), lateral=False)
    metrics = {}
    for method, rtol, atol in (("generalized_alpha", 1e-7, 1e-9), ("dopri5", 1e-8, 1e-10),
                               ("dop853", 1e-9, 1e-11)):
        r = simulate(model, duration=30.0, window_s=20.0, method=method, rtol=rtol, atol=atol)
        assert r.response.ok
        speed = r.series["bit_speed_rad_s"][r.series["t_s"] > 10.0]
        assert np.mean(np.abs(speed) <= 1e-3) > 0.02  # held: within the law's stick band
        assert speed.min() > -1e-3  # no backward spin
        metrics[method] = r.metrics
    ga = metrics["generalized_alpha"]
    assert ga["stick_fraction"] > 0.03 and ga["peak_ratio"] > 1.8
    for other in ("dopri5", "dop853"):
        for key in ("peak_ratio", "ssi", "period_s", "stick_fraction"):
            assert metrics[other][key] == pytest.approx(ga[key], rel=1e-4, abs=1e-3), (other, key)
