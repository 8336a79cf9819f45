"""Generalized-α integrator (dsfem.dynamics.schemes.generalized_alpha) against DOPRI5 and against its own theory.

- Agreement with DOPRI5 at tight tolerance on a damped case with every coupling working
  (whirl + stick-slip start): the state to 1e-6 of its peak, family by family.
- Stick-slip metrics of both integrators agree on the paper's case and with the Karnopp law
  through stick phases, and with a top drive.
- Free vibration at Ω = 0, linear model, fixed step h: the energy of one mode decays per step as
  ρ(ωh)², ρ the spectral radius of the Chung & Hulbert (1993) amplification matrix, built here
  from the α-shifted form of their paper (not from dsfem's Arnold-Brüls form); ρ → ρ∞ as
  ωh → ∞, and a resolved mode keeps its energy.
- The band LU against a dense solve.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.linalg

from dsfem.dynamics.schemes import generalized_alpha
from dsfem.dynamics import rhs
from dsfem.dynamics import system
from dsfem.model.config import config_from_dict, load_config
from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
from dsfem.model.drillstring import Model
from dsfem.analysis.stickslip import simulate
from dsfem.analysis.transient import excitation
from conftest import EXAMPLES, PAPER as PAPER_TOML




def coarse(cfg):
    data = cfg.to_dict()
    data["sections"][0]["elements"] = 6
    data["sections"][1]["elements"] = 2
    return config_from_dict(data)


@pytest.fixture(scope="module")
def damped_small():
    return Model(coarse(load_config(PAPER_TOML).with_damping(rayleigh_beta=1e-3)))


def whirl(model):
    e0, _, _ = excitation(model, "initial-displacement", 1000.0, node=4)
    ed0 = np.zeros(model.n_dof)
    ed0[model.dof(4, "w")] = 0.5
    return e0, ed0


def test_band_lu_matches_dense_solve():
    rng = np.random.default_rng(11)
    n, p = 60, 7
    A = np.zeros((n, n))
    for i in range(n):
        for j in range(max(0, i - p), min(n, i + p + 1)):
            A[i, j] = rng.standard_normal()
    A += 4.0 * p * np.eye(n)  # positive pivots, as the Newton matrix has
    ab = np.zeros((2 * p + 1, n))
    for i in range(n):
        for j in range(max(0, i - p), min(n, i + p + 1)):
            ab[p + i - j, j] = A[i, j]
    lu = np.zeros((n, 2 * p + 1))
    assert generalized_alpha.band_lu(ab, p, lu)
    b = rng.standard_normal(n)
    x = b.copy()
    generalized_alpha.band_lu_solve(lu, p, x)
    assert np.allclose(x, np.linalg.solve(A, b), rtol=0, atol=1e-12 * np.abs(x).max())
    ab[p, 3] = -1.0  # a non-positive pivot is refused, not divided by
    assert not generalized_alpha.band_lu(ab, p, lu)


def test_implicit_equals_dopri5_at_tight_tolerance(damped_small):
    """Damped, all couplings, bit law on, whirl start: every family's state within 1e-6 of its
    peak (the reference DOPRI5 at rtol 1e-12 is far more accurate than that)."""
    model = damped_small
    dyn = Dynamics(model)
    e0, ed0 = whirl(model)
    t = np.linspace(0.0, 1.0, 101)
    ref = dyn.run(t, e0, ed0, method="fast", rtol=1e-12, atol=1e-14)
    got = dyn.run(t, e0, ed0, method="implicit", rtol=1e-11, atol=1e-13)
    assert ref.ok and got.ok, got.message
    fam = np.concatenate([model.dof_family, model.dof_family])
    rate = np.arange(2 * model.n_dof) >= model.n_dof
    for name in ("axial", "lateral", "torsional"):
        for is_rate in (False, True):
            cols = (fam == name) & (rate == is_rate)
            peak = np.abs(ref.y[:, cols]).max()
            assert peak > 0.0, name
            err = np.abs(got.y[:, cols] - ref.y[:, cols]).max() / peak
            assert err < 1e-6, (name, is_rate, err)


def test_implicit_steps_do_not_grow_with_the_mesh():
    """The step is set by accuracy, not by the highest element mode: doubling the elements twice
    leaves the step count within 10 % while DOPRI5's grows (damped paper case, 3 s)."""
    base = load_config(PAPER_TOML).with_damping(rayleigh_beta=1e-3)
    t = np.linspace(0.0, 3.0, 301)
    steps = {}
    for k in (1, 4):
        data = base.to_dict()
        for s in data["sections"]:
            s["elements"] *= k
        dyn = Dynamics(Model(config_from_dict(data), lateral=False))
        for method in ("implicit", "fast"):
            r = dyn.run(t, method=method, rtol=1e-6, atol=1e-8)
            assert r.ok
            steps[method, k] = r.stats["steps"]
    assert abs(steps["implicit", 4] / steps["implicit", 1] - 1.0) < 0.1, steps
    assert steps["fast", 4] > 2.0 * steps["fast", 1], steps


def _metrics_agree(a, b, rel):
    """Relative agreement; the stick fraction to 0.003 absolute (6 output samples of 10 ms in
    a 20 s window: one stick phase starting or ending a few samples apart)."""
    for key in ("peak_ratio", "ssi", "stick_fraction", "period_s"):
        x, y = a.metrics[key], b.metrics[key]
        if key == "stick_fraction":
            assert abs(x - y) <= 0.003, (key, x, y)
        elif np.isnan(x) or np.isnan(y):
            assert np.isnan(x) and np.isnan(y), (key, x, y)
        else:
            assert abs(x - y) <= rel * abs(y), (key, x, y)


@pytest.mark.slow
def test_stick_slip_metrics_agree_on_the_paper_case():
    """Axial-torsional paper case (undamped), 60 s, metrics over the last 20 s, both at rtol 1e-7
    (DOPRI5's default): they agree to 1.5 %. The undamped case is not mesh-converged (the bit
    pumps the highest modes, docs/theory/damping.md), so the 2nd-order scheme's numerical dissipation of
    those modes moves its metrics with the tolerance (measured, 60 s: peak ratio 2.41 / 2.36 /
    2.34 at rtol 1e-5 / 1e-6 / 1e-7 against DOPRI5's 2.32); this test pins the tight end. (At
    30 s the limit cycle has not settled and the period detector returns 0.07-0.09 s.)"""
    model = Model(load_config(PAPER_TOML), lateral=False)
    a = simulate(model, duration=60.0, method="fast", rtol=1e-7, atol=1e-9)
    b = simulate(model, duration=60.0, method="implicit", rtol=1e-7, atol=1e-9)
    assert a.response.ok and b.response.ok
    _metrics_agree(b, a, 0.015)


def test_stick_slip_metrics_agree_on_the_damped_case():
    """Damped paper string (rayleigh_beta = 1e-3), axial-torsional, 60 s: the implicit path at
    rtol 1e-5 and DOPRI5 at 1e-7 give the same metrics to 0.1 %."""
    model = Model(load_config(PAPER_TOML).with_damping(rayleigh_beta=1e-3), lateral=False)
    a = simulate(model, duration=60.0, method="fast", rtol=1e-7, atol=1e-9)
    b = simulate(model, duration=60.0, method="implicit", rtol=1e-5, atol=1e-7)
    assert a.response.ok and b.response.ok
    assert a.metrics["stick_fraction"] > 0.01
    _metrics_agree(b, a, 1e-3)


def test_karnopp_stick_phases_without_step_collapse():
    """Karnopp law at 30 rpm sticks about 40 % of the time: the implicit run finishes with
    accepted steps well above round-off, and its metrics follow DOPRI5's to 1 %."""
    data = load_config(PAPER_TOML).with_damping(rayleigh_beta=1e-3).to_dict()
    data["top"]["rpm"] = 30.0
    data["bit"]["friction"] = {"law": "karnopp", "mu_static": 0.08, "mu_kinetic": 0.03,
                               "stribeck_speed": 1.0, "stick_band": 1e-3}
    model = Model(config_from_dict(data), lateral=False)
    a = simulate(model, duration=20.0, method="fast")
    b = simulate(model, duration=20.0, method="implicit", rtol=1e-6, atol=1e-8)
    assert a.response.ok and b.response.ok, b.response.message
    assert b.metrics["stick_fraction"] > 0.3
    st = b.response.stats
    assert st["rejected"] < 0.5 * st["steps"], st
    assert 20.0 / st["steps"] > 1e-4  # mean step
    _metrics_agree(b, a, 0.01)


def test_top_drive_agrees_with_dopri5():
    model = Model(load_config(EXAMPLES / "stiff_pi.toml"), lateral=False)
    a = simulate(model, duration=10.0, method="fast")
    b = simulate(model, duration=10.0, method="implicit", rtol=1e-7, atol=1e-9)
    assert a.response.ok and b.response.ok
    peak = np.abs(a.series["bit_speed_rad_s"]).max()
    diff = np.abs(a.series["bit_speed_rad_s"] - b.series["bit_speed_rad_s"]).max()
    assert diff < 1e-3 * peak, diff / peak
    assert np.abs(a.series["motor_torque_nm"] - b.series["motor_torque_nm"]).max() < 1e-3 * np.abs(
        a.series["motor_torque_nm"]).max()


@pytest.mark.parametrize("progress", [None, "callback"])
def test_step_limit_and_chunks(damped_small, progress):
    """max_steps reached: a message saying so, the rows before the stop finite, the rest NaN;
    a run with a progress callback gives the rows of the run without one."""
    dyn = Dynamics(damped_small)
    t = np.linspace(0.0, 2.0, 201)
    cb = (lambda a, b: None) if progress else None
    r = dyn.run(t, max_steps=2000, progress=cb, rtol=1e-8, atol=1e-10)
    assert not r.ok and "maximum number of steps" in r.message
    assert r.stats["steps"] == 2000
    done = t <= r.stats["t_reached"]
    assert 2 <= done.sum() < t.size
    assert np.all(np.isfinite(r.y[done])) and np.all(np.isnan(r.y[~done]))
    assert np.all(np.isnan(r.diagnostics[~done]))
    whole = dyn.run(t, rtol=1e-8, atol=1e-10)
    seen = []
    chunked = dyn.run(t, rtol=1e-8, atol=1e-10, progress=lambda a, b: seen.append(a))
    # the run returns to Python after every chunk: a fiftieth of the outputs to begin with, 4-64
    # times more after a chunk cheaper than GROW_BELOW_WORK (this small model's are), and at
    # most a step budget; the rule itself is tested in test_dynamics.py
    # (test_output_chunks_grow_only_while_they_are_cheap)
    assert whole.ok and chunked.ok and len(seen) >= 3
    assert all(a <= b for a, b in zip(seen, seen[1:])) and seen[-1] == pytest.approx(t[-1])
    # the scheme's history (pseudo-acceleration, step) carries over: the same steps to a few %
    assert abs(chunked.stats["steps"] / whole.stats["steps"] - 1.0) < 0.05
    peak = np.abs(whole.y).max(axis=0).max()
    assert np.abs(chunked.y - whole.y).max() < 1e-6 * peak


# -------------------------------------------------------------------- numerical dissipation


def chung_hulbert_spectral_radius(omega_h, rho_inf):
    """Spectral radius of generalized-α on ẍ + ω²x = 0, from Chung & Hulbert's (1993) α-shifted
    form: (1 − αm) a_{n+1} + αm a_n + ω²[(1 − αf) x_{n+1} + αf x_n] = 0 with Newmark updates."""
    am = (2 * rho_inf - 1) / (rho_inf + 1)
    af = rho_inf / (rho_inf + 1)
    g = 0.5 - am + af
    b = 0.25 * (1 - am + af) ** 2
    w2, h = omega_h**2, 1.0  # in units of the step
    # unknowns (x, v, a)_{n+1}; rows: equation of motion, displacement update, velocity update
    lhs = np.array([[(1 - af) * w2, 0.0, 1 - am],
                    [1.0, 0.0, -b * h * h],
                    [0.0, 1.0, -g * h]])
    rhs = np.array([[-af * w2, 0.0, -am],
                    [1.0, h, (0.5 - b) * h * h],
                    [0.0, 1.0, (1 - g) * h]])
    return max(abs(np.linalg.eigvals(np.linalg.solve(lhs, rhs))))


@pytest.fixture(scope="module")
def linear_free():
    """Linear model at Ω = 0, bit law off, undamped: modes from the dense M, K."""
    model = Model(coarse(load_config(PAPER_TOML)), lateral=False)
    dyn = Dynamics(model, DynamicsOptions(inertia_coupling=False, axial_bending=False, bit=False,
                                          rpm=0.0))
    w2, phi = scipy.linalg.eigh(model.stiffness, model.mass)
    return model, dyn, np.sqrt(w2), phi


def spectral_radius_of_sequence(q):
    """max |root| of the order-3 linear recurrence that a scalar series obeys exactly (the
    scheme's state per mode is (e, ė, a): three roots), fitted by least squares."""
    A = np.column_stack([q[2:-1], q[1:-2], q[:-3]])
    c, *_ = np.linalg.lstsq(A, q[3:], rcond=None)
    return max(abs(np.roots([1.0, -c[0], -c[1], -c[2]])))


@pytest.mark.parametrize("omega_h", [0.05, 0.8, 3.0, 200.0])
def test_numerical_damping_matches_the_spectral_radius(linear_free, omega_h):
    """One mode of the linear string, fixed step h = ωh/ω (rtol so loose that the error test
    never shrinks the step, first step = max_step = h): the modal coordinate follows the
    scheme's amplification exactly, so the spectral radius fitted to it equals Chung &
    Hulbert's ρ(ωh); its energy ½(q̇² + ω²q²) after N steps is ρ^(2N) to O((ωh)²)."""
    model, dyn, omega, phi = linear_free
    rho_inf = 0.8
    mode = 1
    w = omega[mode]
    h = omega_h / w
    n_steps = 120
    t = h * np.arange(n_steps + 1)
    e0 = phi[:, mode] * 1e-3 / np.abs(phi[:, mode]).max()
    r = dyn.run(t, e0, None, method="implicit", rtol=1e6, atol=1e6, max_step=h, first_step=h,
                rho_inf=rho_inf)
    assert r.ok, r.message
    assert r.stats["steps"] == n_steps and r.stats["rejected"] == 0
    q = r.e @ (model.mass @ phi[:, mode])
    qd = r.ed @ (model.mass @ phi[:, mode])
    rho = chung_hulbert_spectral_radius(omega_h, rho_inf)
    measured = spectral_radius_of_sequence(q / np.abs(q).max())
    assert abs(measured - rho) < 1e-6 * rho, (omega_h, measured, rho)
    if omega_h <= 1.0:
        energy = 0.5 * (qd**2 + w**2 * q**2)
        assert abs(energy[-1] / energy[0] - rho ** (2 * n_steps)) < 0.25 * omega_h**2


# ------------------------------------------------------------------------- Newton tangents


def test_generated_coupling_tangent_matches_finite_differences_of_the_force():
    """coupling_force_tangent_rate (derive/ -> generated/) against central differences of the
    generated coupling_force kernel in ė, and the force's independence of e (∂f_c/∂e ≡ 0, as
    the derivation asserts); the SymPy comparison is in test_generated.py."""
    from dsfem import generated as gen

    rng = np.random.default_rng(7)
    props = Model(load_config(PAPER_TOML)).mesh.props
    for el in (0, props.shape[0] - 1):
        pr = props[el]
        e = 1e-2 * rng.standard_normal(12)
        ed = 1e-1 * rng.standard_normal(12)
        jac = np.empty((12, 12))
        gen.coupling_force_tangent_rate(pr, e, ed, jac)
        fp, fm, f0, f1 = np.empty(12), np.empty(12), np.empty(12), np.empty(12)
        fd = np.empty((12, 12))
        for j in range(12):
            step = 1e-3 * max(1e-2, abs(ed[j]))
            xp, xm = ed.copy(), ed.copy()
            xp[j] += step
            xm[j] -= step
            gen.coupling_force(pr, e, xp, fp)
            gen.coupling_force(pr, e, xm, fm)
            fd[:, j] = (fp - fm) / (2 * step)
        scale = np.abs(fd).max()
        assert scale > 0
        # quadratic in ė: central differences are exact up to round-off
        assert np.abs(jac - fd).max() < 1e-7 * scale, el
        gen.coupling_force(pr, e, ed, f0)
        gen.coupling_force(pr, 3.0 * e + 0.1, ed, f1)
        assert np.array_equal(f0, f1)


def test_newton_matrix_is_the_jacobian_of_the_residual(damped_small):
    """S = ∂r/∂ë_{n+1} of r = (M0 + Mc(e)) ë − f(t, e, ė) with e = e* + ck ë, ė = ė* + cg ë, at a
    whirl state with the paper bit law on (all couplings, gyroscopic, damping, bit slopes):
    the band matrix of dsfem.dynamics.schemes.generalized_alpha against central differences of the compiled forces."""
    model = damped_small
    dyn = Dynamics(model)
    n = model.n_dof
    p = model.half_bandwidth
    e0, ed0 = whirl(model)
    e0 = e0 + 1e-3 * np.random.default_rng(3).standard_normal(n)  # some twist and stretch too
    x0 = 0.3 * np.random.default_rng(4).standard_normal(n)
    cg, ck, t = 2e-3, 3e-6, 0.37
    f = np.empty(n)
    diag = np.zeros(system.N_DIAG)
    cs = np.zeros(0)

    def residual(x):
        e, ed = e0 + ck * x, ed0 + cg * x
        rhs.physical_forces(t, e, ed, cs, dyn.sys, f, dyn.ws, diag)
        r = -f.copy()
        r += model.mass @ x
        mc = system.workspace_mc(dyn.sys, dyn.ws)
        if dyn.ws[system.W_SCALARS, system.WS_MC_ACTIVE]:
            from dsfem.model.assembly import band_to_dense
            r += band_to_dense(mc) @ x
        return r

    residual(x0)  # fills Mc(e) for the Newton matrix
    S = np.empty((2 * p + 1, n))
    e, ed = e0 + ck * x0, ed0 + cg * x0
    held = generalized_alpha.newton_matrix(t, e, ed, x0, dyn.sys, cg, ck, S, np.empty(12), np.empty((12, 12)),
                           diag[system.D_HOLD], diag[system.D_MOTOR], np.empty(12), np.empty(12),
                           np.empty(12), np.empty((12, 12)), system.workspace_mc(dyn.sys, dyn.ws),
                           dyn.ws[system.W_SCALARS, system.WS_MC_ACTIVE] != 0.0)
    assert held == 0
    from dsfem.model.assembly import band_to_dense
    dense = band_to_dense(S)
    fd = np.empty((n, n))
    for j in range(n):
        step = 1e-4 * max(1.0, abs(x0[j]))
        xp, xm = x0.copy(), x0.copy()
        xp[j] += step
        xm[j] -= step
        fd[:, j] = (residual(xp) - residual(xm)) / (2 * step)
    # compare the state-dependent part (everything but M0 + ck K + cg (ΩG + C)): Mc, the
    # coupling tangents, the axial-bending tangent, the bit slopes
    linear = model.mass + ck * model.stiffness + cg * (
        dyn.omega * band_to_dense(model.band("gyroscopic")) + band_to_dense(model.damping_band))
    part_fd, part = fd - linear, dense - linear
    scale = np.abs(part_fd).max()
    assert scale > 1e-6 * np.abs(fd).max()
    err = np.abs(part - part_fd).max() / scale
    # measured 5.4e-7 (central-difference truncation of the cubic terms); 1.3e-5 with the
    # inertia-coupling tangents left out of S
    assert err < 2e-6, err


def _block_cases():
    paper = load_config(PAPER_TOML)
    karnopp = paper.with_damping(rayleigh_beta=1e-3).to_dict()
    karnopp["top"]["rpm"] = 30.0
    karnopp["bit"]["friction"] = {"law": "karnopp", "mu_static": 0.08, "mu_kinetic": 0.03,
                                  "stribeck_speed": 1.0, "stick_band": 1e-3}
    return {"paper": (coarse(paper), 4.0), "karnopp": (coarse(config_from_dict(karnopp)), 6.0),
            "top drive": (coarse(load_config(EXAMPLES / "soft_speed.toml")), 4.0)}


@pytest.mark.parametrize("case", ["paper", "karnopp", "top drive"])
def test_the_axial_torsional_restriction_changes_no_bit(case):
    """A state on the axis with nothing lateral acting is integrated on the axial-torsional DOFs
    alone (system.axial_torsional_restriction): the same steps and states, to the bit, as the
    whole model (the band LU without pivoting does the same operations on the block, its
    off-block multipliers being zeros); the lateral columns are zeros."""
    cfg, duration = _block_cases()[case]
    model = Model(cfg)
    dyn = Dynamics(model)
    t = np.linspace(0.0, duration, 201)
    dyn.axial_torsional_restriction = False
    whole = dyn.run(t, method="implicit", rtol=1e-6, atol=1e-8)
    dyn.axial_torsional_restriction = True
    alone = dyn.run(t, method="implicit", rtol=1e-6, atol=1e-8)
    assert whole.ok and alone.ok, alone.message
    assert whole.stats["dofs_integrated"] == model.n_dof
    kept = int(np.sum(dyn.sys.vecs[system.V_BENDING] == 0.0))
    assert alone.stats["dofs_integrated"] == kept < model.n_dof / 2
    assert alone.stats["steps"] > 50
    for key in ("steps", "rejected", "rhs_evaluations", "newton_iterations", "newton_matrices"):
        assert alone.stats[key] == whole.stats[key], key
    assert np.array_equal(alone.y, whole.y)
    assert np.array_equal(alone.diagnostics, whole.diagnostics, equal_nan=True)
    if alone.control is not None:
        assert np.array_equal(alone.control, whole.control)


def test_the_axial_torsional_restriction_only_where_it_is_exact(damped_small):
    """Off the axis, with a lateral force, an imbalance or an inclined hole the whole model
    runs; a run stopped early keeps its rows and NaN after them."""
    dyn = Dynamics(damped_small)
    assert system.axial_torsional_restriction(dyn.sys) is not None
    t = np.linspace(0.0, 0.5, 51)
    e0, ed0 = whirl(damped_small)
    assert dyn.run(t, e0, ed0, method="implicit").stats["dofs_integrated"] == damped_small.n_dof
    force = np.zeros(damped_small.n_dof)
    force[damped_small.dof(3, "v")] = 10.0
    assert system.axial_torsional_restriction(
        Dynamics(damped_small, DynamicsOptions(external_force=force)).sys) is None
    assert system.axial_torsional_restriction(
        Dynamics(Model(load_config(EXAMPLES / "bha_whirl.toml"))).sys) is None
    steps = dyn.run(t, method="implicit").stats["steps"]
    short = dyn.run(t, method="implicit", max_steps=steps // 2)
    assert short.stats["dofs_integrated"] < damped_small.n_dof
    reached = np.isfinite(short.y[:, 0])
    assert 1 < reached.sum() < t.size and not reached[reached.argmin():].any()
    assert np.all(short.y[reached][:, np.flatnonzero(dyn.sys.vecs[system.V_BENDING])] == 0.0)


def test_axial_torsional_block_needs_a_block_diagonal_band():
    n, p = 12, 3
    at = np.array([i % 3 == 0 for i in range(n)])
    ab = np.zeros((2 * p + 1, n))
    for j in range(n):  # a diagonal and couplings inside each set only
        ab[p, j] = 1.0
        if j + 3 < n:
            ab[p + 3, j] = ab[p - 3, j + 3] = 0.5  # A[j + 3, j], A[j, j + 3]: same set
    assert system.axial_torsional_bandwidth((ab,), at) == 1
    ab[p + 1, 0] = 0.1  # A[1, 0]: DOF 0 (in the block) to DOF 1 (not)
    assert system.axial_torsional_bandwidth((ab,), at) == -1
    imbalance = Model(load_config(EXAMPLES / "bha_whirl.toml"))  # its tangent couples φ and v, w
    assert system.axial_torsional_restriction(Dynamics(imbalance).sys) is None


@pytest.mark.parametrize("n", [5, 127, 128, 129, 300, 1148])
def test_any_bending_is_the_per_dof_test(n):
    """The blocked, branch-free scan answers as the test per DOF does, for a non-zero entry on
    or off the mask at any place (block edges included) and for a NaN."""
    from dsfem.model.assembly import any_bending

    rng = np.random.default_rng(n)
    mask = (rng.random(n) < 0.6).astype(float)
    zero = np.zeros(n)
    assert not any_bending(mask, zero, zero)
    for i in {0, n // 2, n - 1, min(127, n - 1), min(128, n - 1)}:
        for value in (1e-300, -2.0, np.nan):
            for which in (0, 1):
                x = zero.copy()
                x[i] = value
                e, ed = (x, zero) if which == 0 else (zero, x)
                assert any_bending(mask, e, ed) == (mask[i] != 0.0), (i, value, which)


def test_one_iteration_stop_while_bending_changes_the_state_below_the_tolerance(damped_small,
                                                                                 monkeypatch):
    """While the string bends the iteration may stop after one update on the carried
    contraction estimate (module docstring). The same run with that stop disabled (θ^0 = 1:
    the estimate never allows it, every step iterates to |d| <= NEWTON_TOL): the same steps,
    the states equal far below the tolerance (rtol 1e-8), with ~40 % fewer force evaluations.
    Run as Python (py_func) so that the module constant can be switched."""
    model = damped_small
    e0, ed0, force = excitation(model, "initial-velocity", node=4)
    dyn = Dynamics(model, DynamicsOptions(bit=False, external_force=force))
    y0 = dyn.physical_to_state(e0, ed0)
    t = np.linspace(0.0, 0.2, 11)
    # compiled first: numba freezes the module constant when it compiles (never the patched one)
    yc, sc, _ = generalized_alpha.generalized_alpha(dyn.sys, y0, t, 1e-8, 1e-11, 0.0, 1e300, 10**6, dyn.ws, 0.8,
                                    np.zeros(generalized_alpha.aux_size(dyn.n)))
    runs = {}
    for label, growth in (("stop", generalized_alpha.CONTRACTION_GROWTH), ("iterate", 0.0)):
        monkeypatch.setattr(generalized_alpha, "CONTRACTION_GROWTH", growth)
        runs[label] = generalized_alpha.generalized_alpha.py_func(dyn.sys, y0, t, 1e-8, 1e-11, 0.0, 1e300,
                                                  10**6, dyn.ws, 0.8,
                                                  np.zeros(generalized_alpha.aux_size(dyn.n)))
    (ys, ss, sts), (yi, si, sti) = runs["stop"], runs["iterate"]
    assert sts == sti == system.STATUS_OK
    assert ss[system.S_STEPS] == si[system.S_STEPS] > 100
    assert si[system.S_NFEV] / si[system.S_STEPS] >= 2.0  # two updates a step without the stop
    assert ss[system.S_NFEV] / ss[system.S_STEPS] <= 1.3
    assert np.abs(ys - yi).max() <= 1e-10 * np.abs(yi).max()
    # the compiled integrator takes the same decisions
    assert sc[system.S_NFEV] == ss[system.S_NFEV]
    assert np.abs(yc - ys).max() <= 1e-12 * np.abs(yi).max()
