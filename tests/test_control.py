"""Top drive and controllers (docs/theory/control.md): tuning, the closed loop against the nonlinear
dynamics, steady drilling, the torque limit, and stick-slip removed by soft / torque-feedback
control where stiff control sticks."""

import math
from pathlib import Path

import numpy as np
import pytest
import scipy.linalg as sla

import dsfem
from dsfem.laws.bit import friction_slope, pack_law, torque_on_bit
from dsfem.model.config import ConfigError
from dsfem.laws.control import (
    CONTROLLERS,
    STIFF_FACTOR,
    tune,
    with_controller,
)
from dsfem.dynamics.integrate import Dynamics
from dsfem.model.subsystems import string_torque_coefficient
from dsfem.model.drillstring import Model
from dsfem.analysis.stability import closed_loop, stability_map, torsional_subsystem
from dsfem.analysis.stickslip import simulate
from dsfem.analysis import modes as modal
from conftest import EXAMPLES, PAPER



@pytest.fixture(scope="module")
def damped(paper):
    """The controller examples' damping (docs/theory/damping.md: the undamped mesh's 46 Hz bit
    mode)."""
    return paper.config.with_damping(rayleigh_beta=1e-3)


# ------------------------------------------------------------------------------ tuning
def test_tuned_gains_follow_the_stated_rules(paper):
    s = paper.config.sections[0]
    # ζ = J √(Gρ) from the section's diameters, independently of dsfem.laws.control
    J = math.pi / 32 * (s.outer_diameter**4 - s.inner_diameter**4)
    zeta = J * math.sqrt(s.material.shear_modulus * s.material.density)
    assert zeta == pytest.approx(431.1, abs=0.1)
    # ω_s: the first torsional mode of the constant-speed string (tests/test_modes_analytic.py)
    modes = modal.modes(paper, count=40)
    f1 = modes.frequencies_hz[[f == "torsional" for f in modes.families]][0]
    ws = 2 * math.pi * f1
    for kind in CONTROLLERS:
        g = tune(Model(with_controller(paper.config, kind)))
        assert g.impedance == pytest.approx(zeta, rel=1e-12)
        assert g.stick_slip_frequency == pytest.approx(ws, rel=1e-9)
        assert g.inertia == 500.0 and g.kp_tuned and g.ki_tuned
        if kind == "soft":
            assert (g.kp, g.ki) == pytest.approx((zeta, ws**2 * 500.0), rel=1e-9)
        else:
            assert (g.kp, g.ki) == pytest.approx((STIFF_FACTOR * zeta, STIFF_FACTOR * zeta * ws), rel=1e-9)
        assert g.feedback_gain == (pytest.approx(1 / zeta) if kind == "torque_feedback" else 0.0)


def test_given_gains_are_kept_and_reported():
    g = tune(dsfem.load(EXAMPLES / "stiff_pi.toml"))
    assert (g.kp, g.ki, g.kp_tuned, g.ki_tuned) == (5e4, 5e4, False, False)
    assert "(given)" in g.describe() and g.to_dict()["torque_limit"] == 60e3


def test_controller_needs_a_top_drive(paper):
    with pytest.raises(ValueError, match="top.model"):
        tune(paper)
    with pytest.raises(ValueError, match="controller"):
        with_controller(paper.config, "fuzzy")
    with pytest.raises(ConfigError, match="top.inertia"):
        paper.config.with_top(model="drive")


def test_reduced_model_with_a_top_drive_is_refused(paper):
    with pytest.raises(ValueError, match="modes: a reduced model needs the top twist held"):
        Dynamics(Model(with_controller(paper.config, "soft")), modes=8)


def _torsional(modes):
    return np.array([f for f, fam in zip(modes.frequencies_hz, modes.families) if fam == "torsional"])


def test_open_loop_modes_with_a_top_drive(paper):
    """Controller off: a 0 Hz rigid-body rotation, torsional modes between the free-top and the
    held-top string; J_td → ∞ gives back the paper's held top; lateral and axial unchanged; the
    state-space route (110 rpm) agrees with the symmetric one (0 rpm) for torsion."""
    held = modal.modes(paper, rpm=0, count=60)
    drive = Model(with_controller(paper.config, "soft"))
    m0 = modal.modes(drive, rpm=0, count=61)
    t0 = _torsional(m0)
    assert t0[0] < 1e-5 and _torsional(held)[0] < t0[1]
    assert _torsional(modal.modes(drive, rpm=110, count=60))[0] == pytest.approx(t0[1], rel=1e-9)
    others = lambda m: np.array([f for f, fam in zip(m.frequencies_hz, m.families) if fam != "torsional"])  # noqa: E731
    np.testing.assert_allclose(others(m0)[:40], others(held)[:40], rtol=1e-9)
    heavy = Model(paper.config.with_top(model="drive", inertia=1e9, controller={"type": "soft"}))
    assert _torsional(modal.modes(heavy, rpm=0, count=61))[1] == pytest.approx(_torsional(held)[0], rel=1e-5)


# ------------------------------------------------------------ closed loop vs nonlinear
@pytest.mark.parametrize("controller", ("constant_speed",) + CONTROLLERS)
def test_linear_closed_loop_matches_the_nonlinear_dynamics_at_small_amplitude(damped, controller):
    """From steady drilling (constant WOB: kf = 0) perturbed by 1e-4 rad/s at the bit, the full
    nonlinear model (friction law, top drive, controller states in numba) and exp(A t) x0 of the
    linearised closed loop of dsfem.analysis.stability give the same bit speed to 1e-4 of its peak."""
    cfg = damped.with_bit(formation_stiffness=0.0, wob=150e3).with_top(rpm=50)
    m = Model(with_controller(cfg, controller))
    dyn = Dynamics(m)
    e0, ed0, c0 = dyn.steady_state()
    kick = np.zeros(m.n_dof)
    kick[m.bit_torsion_dof] = 1e-4
    t = np.linspace(0.0, 8.0, 161)
    # DOPRI5, the high-order reference: the check is of the linearisation, at 1e-4 of a kick that
    # is 1e-5 of the state (the 2nd-order implicit path reaches 1.1e-4 here at rtol 1e-10)
    r = dyn.run(t, e0=e0, ed0=ed0 + kick, c0=c0, rtol=1e-10, atol=1e-12, method="fast")
    assert r.ok
    M, K, C, bit, top = torsional_subsystem(m)
    law, params = pack_law(cfg.bit.friction.law, cfg.bit.friction.as_dict())
    cb = friction_slope(law, params, cfg.bit.wob, dyn.omega)
    A = closed_loop(M, K, C, bit, cb, top, dyn.gains, string_torque_coefficient(m))
    idx = np.nonzero(m.dof_family == "torsional")[0]
    x0 = np.zeros(A.shape[0])
    x0[idx.size:2 * idx.size] = kick[idx]
    step = sla.expm(A * (t[1] - t[0]))
    lin = [x0]
    for _ in t[1:]:
        lin.append(step @ lin[-1])
    lin = np.array(lin)[:, idx.size + bit]
    nonlin = r.ed[:, m.bit_torsion_dof]
    assert np.abs(lin - nonlin).max() < 1e-4 * np.abs(lin).max()
    if top >= 0:  # the motor holds the steady TOB and moves with the perturbation
        tob0, _ = torque_on_bit(law, params, cfg.bit.wob, dyn.omega, 0.0)
        assert r.diagnostics[0, 4] == pytest.approx(tob0, rel=1e-9)


def test_steady_drilling_is_an_equilibrium(damped):
    """Steady start, constant WOB: nothing moves; the motor supplies the TOB, the string carries
    it, the top drive turns at the set point."""
    cfg = with_controller(damped.with_bit(formation_stiffness=0.0), "torque_feedback")
    m = Model(cfg)
    res = simulate(m, duration=5.0, window_s=2.0, start="steady")
    tob0 = 0.04 * 100e3 * (math.tanh(11.52) + 2 * 11.5192 / (1 + 11.5192**2))
    s = res.series
    assert np.abs(s["tob_nm"] / tob0 - 1).max() < 1e-6
    assert np.abs(s["motor_torque_nm"] / tob0 - 1).max() < 1e-6
    assert np.abs(s["surface_torque_nm"] / tob0 - 1).max() < 1e-6
    assert np.abs(s["bit_speed_rad_s"] - cfg.top.omega).max() < 1e-6
    assert np.abs(s["top_drive_speed_rpm"] - 110.0).max() < 1e-5


def test_torque_limit_saturates_the_motor(damped):
    """A motor limited below the steady TOB cannot keep the string turning: the torque stays at
    the limit (never above) and the top drive slows down; the integrator does not wind up, so
    the motor comes off the limit as soon as the speed error reverses."""
    limit = 3000.0
    cfg = with_controller(damped, "stiff").with_top(torque_limit=limit)
    res = simulate(Model(cfg), duration=20.0, window_s=5.0)
    motor = res.series["motor_torque_nm"]
    assert np.abs(motor).max() <= limit * (1 + 1e-12)
    assert (np.abs(motor) > limit * (1 - 1e-9)).mean() > 0.3
    assert res.series["table_speed_rad_s"][-500:].mean() < 0.5 * cfg.top.omega


def test_very_stiff_pi_reproduces_the_constant_speed_table(damped):
    """kp, ki → ∞ is the paper's constant-speed table: the same limit cycle (kp = ki = 1e6,
    2300 ζ). With the damped mesh: undamped, the bit-local 46 Hz ripple makes the peak speed of
    individual cycles sensitive (measured: 1 % apart at kp = 1e6, 12 % at kp = 2e5)."""
    cfg = damped.with_top(model="drive", inertia=500.0,
                          controller={"type": "stiff", "kp": 1e6, "ki": 1e6})
    drive = simulate(Model(cfg), duration=30.0, window_s=12.0).metrics
    table = simulate(Model(damped), duration=30.0, window_s=12.0).metrics
    assert table["regime"] == "stick-slip"
    for key in ("tob_mean_nm", "bit_speed_max_rad_s", "period_s", "ssi"):
        assert drive[key] == pytest.approx(table[key], rel=0.005), key


def test_axial_torsional_model_is_exact_for_stick_slip():
    """Stick-slip never moves the lateral DOFs (they stay exactly 0 in the 140-DOF run), so the
    model with them held (what sweeps use) gives the same bit speed, up to the integrator
    tolerance: 1.6e-9 rad/s at rtol 1e-10 (measured; 4e-6 at rtol 1e-7)."""
    cfg = dsfem.load(EXAMPLES / "torque_feedback.toml").config
    full, small = Model(cfg), Model(cfg, lateral=False)
    assert full.n_dof == 141 and small.n_dof == 49
    a = simulate(full, 10.0, rtol=1e-10, atol=1e-12, window_s=5.0, method="fast")
    b = simulate(small, 10.0, rtol=1e-10, atol=1e-12, window_s=5.0, method="fast")
    lateral = full.dof_family == "lateral"
    assert np.all(a.response.e[:, lateral] == 0.0) and np.all(a.response.ed[:, lateral] == 0.0)
    for col in ("bit_speed_rad_s", "tob_nm", "motor_torque_nm", "bit_axial_m"):
        scale = np.abs(a.series[col]).max()
        assert np.abs(a.series[col] - b.series[col]).max() < 1e-7 * scale, col


# ------------------------------------------------------------------ soft control damps stick-slip
@pytest.fixture(scope="module")
def example_runs():
    """The three controller examples at the paper's point (100 kN, 110 rpm), the paper's start."""
    return {name: simulate(dsfem.load(EXAMPLES / f"{name}.toml"), duration=40.0, window_s=15.0)
            for name in ("stiff_pi", "soft_speed", "torque_feedback")}


def test_stiff_control_sticks_where_soft_and_torque_feedback_do_not(example_runs):
    stiff = example_runs["stiff_pi"].metrics
    assert stiff["regime"] == "stick-slip" and stiff["stick_fraction"] > 0.01
    assert stiff["ssi"] > 0.9
    for name in ("soft_speed", "torque_feedback"):
        m = example_runs[name].metrics
        assert m["stick_fraction"] == 0.0, name
        assert m["ssi"] < 0.2, (name, m["ssi"])
        assert m["bit_speed_min_rad_s"] > 0.7 * m["table_speed_rad_s"], name
        assert m["bit_speed_mean_rad_s"] == pytest.approx(110 * math.pi / 30, rel=0.02)


def test_linear_map_agrees_with_the_examples(example_runs):
    """Linear stability at the same point: stiff unstable, soft and torque feedback stable."""
    growth = {name: stability_map(dsfem.load(EXAMPLES / f"{name}.toml"), [100e3], [110.0]).growth_rate[0, 0]
              for name in example_runs}
    assert growth["stiff_pi"] > 0 > growth["soft_speed"]
    assert growth["torque_feedback"] < 0
