"""The exponential integrator of the reduced stick-slip model (dsfem.dynamics.schemes.exponential;
docs/theory/integrators.md).

- it is what a reduced stick-slip run uses by default, DOPRI5 what a basis with bending uses;
- on a damped stick-slip case it follows DOPRI5 at tight tolerances;
- on a linear problem (bit law off, constant force) it is the closed-form modal solution;
- its order is observed under step halving (2 for the trapezoid, 3 for the default);
- Karnopp stick phases agree with DOPRI5's;
- a run split into many chunks continues where each stopped.
"""

from __future__ import annotations

import numpy as np
import pytest

from dsfem.analysis.stickslip import simulate
from dsfem.dynamics.schemes import exponential
from dsfem.dynamics import integrate
from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
from dsfem.laws.bit import pack_law, torque_on_bit, torque_on_bit_wob_slope
from dsfem.model.config import config_from_dict, load_config
from dsfem.model.drillstring import Model
from conftest import DAMPED, PAPER

STICK_SLIP = ("torsional", "axial")


@pytest.fixture(scope="module")
def damped_dyn():
    return Dynamics(Model(load_config(DAMPED)), DynamicsOptions(), modes=12, families=STICK_SLIP)


def test_default_integrator_per_basis(damped_dyn, paper):
    t = np.linspace(0.0, 0.5, 51)
    r = damped_dyn.run(t)
    assert damped_dyn.exponential and r.ok
    assert r.stats["integrator"].startswith("exponential")
    assert damped_dyn.run(t, method="fast").stats["integrator"] == "dopri5 (reduced model)"
    # a basis with bending rows and the couplings on: DOP853 (DOPRI5 on request), and
    # "exponential" is refused
    bending = Dynamics(paper, DynamicsOptions(bit=False), modes=5)
    assert not bending.exponential
    assert bending.run(t).stats["integrator"] == "dop853 (reduced model)"
    assert bending.run(t, method="fast").stats["integrator"] == "dopri5 (reduced model)"
    with pytest.raises(ValueError, match="exponential"):
        bending.run(t, method="exponential")
    res = simulate(damped_dyn.model, 1.0, modes=3)
    assert res.summary()["integrator"] == "exponential (reduced model, order 3)"


def test_matches_dopri5_on_damped_stick_slip(damped_dyn):
    """20 s of the damped example (stick-slip from rest): at rtol 1e-7 the exponential run's bit
    speed is within 1e-6 rad/s of DOPRI5's at rtol 1e-10 (measured 5.4e-8; peak 26 rad/s) and its
    modal state within 1e-6 relative (measured 7.7e-8)."""
    t = np.linspace(0.0, 20.0, 2001)
    ref = damped_dyn.run(t, method="fast", rtol=1e-10, atol=1e-12)
    ex = damped_dyn.run(t, method="exponential", rtol=1e-7, atol=1e-9)
    assert ref.ok and ex.ok
    assert ref.diagnostics[:, 2].min() < 1.0  # the bit nearly stops: stick-slip
    assert np.abs(ex.diagnostics[:, 2] - ref.diagnostics[:, 2]).max() < 1e-6
    assert np.abs(ex.q - ref.q).max() < 1e-6 * np.abs(ref.q).max()
    assert np.abs(ex.diagnostics[:, :2] - ref.diagnostics[:, :2]).max() < 1e-3  # WOB, TOB in N, N m


@pytest.mark.parametrize("modes", [1, 5])
def test_exact_on_the_linear_problem(damped_model_linear, modes):
    """Bit law off (constant W0), couplings off, a constant torque at the bit, static modes in the
    basis: q(t) = e^{Λt}(q0 + Λ⁻¹c) − Λ⁻¹c per mode with c every constant force projected; the
    integrator (adaptive, long steps) matches it to 1e-12 relative at every output."""
    m, force = damped_model_linear
    opts = DynamicsOptions(inertia_coupling=False, axial_bending=False, bit=False,
                           external_force=force)
    dyn = Dynamics(m, opts, modes=modes, families=STICK_SLIP)
    assert dyn.exponential
    k = dyn.basis.k
    lam = dyn.basis.eigenvalues
    n = m.n_dof
    c = dyn.sys.L1[n] - dyn.sys.L1[m.bit_axial_dof] * m.config.bit.wob
    rng = np.random.default_rng(3)
    q0 = (rng.standard_normal(k) + 1j * rng.standard_normal(k)) * np.abs(c / lam)
    t = np.linspace(0.0, 30.0, 301)
    Y, stats = dyn._run_exponential(np.concatenate([q0.real, q0.imag]), t, 1e-8, 1e-10, np.inf,
                                    10**7, None, "raise")[:2]
    assert stats["steps"] < 300  # steps of several output intervals: nothing limits them
    exact = np.exp(np.outer(t, lam)) * (q0 + c / lam) - c / lam
    got = Y[:, :k] + 1j * Y[:, k:]
    assert np.abs(got - exact).max() < 1e-12 * np.abs(exact).max()


@pytest.fixture(scope="module")
def damped_model_linear():
    m = Model(load_config(DAMPED))
    force = np.zeros(m.n_dof)
    force[m.bit_torsion_dof] = -4500.0  # N m, about the steady TOB
    return m, force


@pytest.mark.parametrize("order, ratio", [(2, 4.0), (3, 8.0)])
def test_observed_order(damped_dyn, order, ratio):
    """Fixed steps Δ/2^j (Δ = 10 ms) over 2 s of steady drilling perturbed by the WOB ripple:
    halving the step divides the error against a fine run by 2^order (measured 4.00-4.04 and
    7.6-8.0)."""
    e0, ed0, _ = damped_dyn.steady_state()
    y0 = damped_dyn.physical_to_state(e0, ed0)
    t = np.linspace(0.0, 2.0, 201)

    def run(level, order_):
        return damped_dyn._run_exponential(y0, t, 1e-8, 1e-10, np.inf, 10**8, None, "raise",
                                           0.0, order_, level)[0]

    fine = run(7, 3)
    errs = np.array([np.abs(run(level, order) - fine).max() for level in (1, 2, 3)])
    ratios = errs[:-1] / errs[1:]
    assert np.all(np.abs(ratios / ratio - 1.0) < 0.1), ratios


def test_karnopp_stick_phases_agree_with_dopri5():
    """Karnopp law at 30 rpm (the implicit integrator's stick case), 12 modes, 20 s: the
    exponential run at its default tolerance sticks for the same share of the time as DOPRI5
    at rtol 1e-9 (about 41 %; measured difference 0.0035) and its mean TOB is within 1 %
    (measured 0.1 %)."""
    data = load_config(PAPER).with_damping(rayleigh_beta=1e-3).to_dict()
    data["top"]["rpm"] = 30.0
    data["bit"]["friction"] = {"law": "karnopp", "mu_static": 0.08, "mu_kinetic": 0.03,
                               "stribeck_speed": 1.0, "stick_band": 1e-3}
    model = Model(config_from_dict(data), lateral=False)
    a = simulate(model, 20.0, modes=12, method="fast", rtol=1e-9, atol=1e-11)
    b = simulate(model, 20.0, modes=12)
    assert a.response.ok and b.response.ok, b.response.message
    assert b.response.stats["integrator"].startswith("exponential")
    assert a.metrics["stick_fraction"] > 0.3
    assert abs(b.metrics["stick_fraction"] - a.metrics["stick_fraction"]) < 0.01
    assert b.metrics["tob_mean_nm"] == pytest.approx(a.metrics["tob_mean_nm"], rel=0.01)
    assert b.response.stats["steps"] < 0.5 * a.response.stats["steps"]


def test_chunks_continue_where_they_stopped(damped_dyn, monkeypatch):
    """A step budget of 500 per chunk (chunks that stop inside output intervals) gives the run of
    one chunk to 1e-7 rad/s in bit speed (measured 2.5e-9): the history crosses in aux."""
    t = np.linspace(0.0, 5.0, 501)
    one = damped_dyn.run(t, method="exponential", rtol=1e-7, atol=1e-9)
    monkeypatch.setattr(integrate, "CHUNK_WORK", 500 * damped_dyn.state_size)
    seen = []
    many = damped_dyn.run(t, method="exponential", rtol=1e-7, atol=1e-9,
                          progress=lambda tr, te: seen.append(tr))
    assert many.ok and len(seen) > 10
    assert np.abs(many.diagnostics[:, 2] - one.diagnostics[:, 2]).max() < 1e-7


@pytest.mark.parametrize("law, params, wob, omega", [
    ("paper", {}, 1.1e5, 0.7), ("karnopp", {}, 9e4, -2.0), ("detournay", {}, 1e5, 5.0)])
def test_wob_slope_of_the_bit_laws(law, params, wob, omega):
    law_id, p = pack_law(law, params)
    d = 1.0
    fd = (torque_on_bit(law_id, p, wob + d, omega, 0.0)[0]
          - torque_on_bit(law_id, p, wob - d, omega, 0.0)[0]) / (2 * d)
    assert torque_on_bit_wob_slope(law_id, p, wob, omega) == pytest.approx(fd, rel=1e-8)
    assert fd != 0.0


def test_phi_functions_series_and_closed_form_meet():
    """Either side of |z| = 1 (series inside, closed form outside) the φ-functions agree."""
    for d in (1.0 + 0.0j, -0.5 + 0.86j, 1j, -1.0 + 0.0j):
        d = d / abs(d)
        inside = np.array(exponential.phi_functions(d * (1 - 1e-9)))
        outside = np.array(exponential.phi_functions(d * (1 + 1e-9)))
        assert np.abs(inside - outside).max() < 1e-8
        z = d * (1 - 1e-9)
        assert abs(inside[0] - np.exp(z)) < 1e-15
        assert abs(inside[1] - (np.exp(z) - 1) / z) < 1e-14
        assert abs(inside[2] - (np.exp(z) - 1 - z) / z**2) < 1e-13
