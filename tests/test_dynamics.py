"""Coupled nonlinear dynamics: rest state, conservation, weak-nonlinearity limits, reduction,
integrator cross-checks and failure handling (docs/theory/equations.md, docs/theory/bit.md,
docs/theory/integrators.md).

The physics checks integrate with DOPRI5 (method="fast"), the high-order reference, at tight
tolerances; the default implicit path is checked against it in tests/test_implicit.py.

Most checks run on a coarse version of the paper string (drill pipe 6 elements, collar 2: 9
nodes, 44 free DOF; node 4 is the middle of the pipe), which has the same physics as the
24-element paper mesh at a fraction of the cost. The paper mesh is used where its node numbering
matters (the transient cases of the paper: excite node 10, observe node 3) and for the
Jacobian at the static state.

"Whirl" excitation used below: the static lateral deflection v under a lateral force at the middle
of the pipe (transient case "initial-displacement") plus a lateral velocity ẇ at the same node,
perpendicular to it. Both are purely lateral. A planar (v only) motion cannot twist the string by
mirror symmetry (θy ≡ 0, and the inertia coupling −I_p φ̇ θy θ̇z needs both bending planes), so
a non-planar initial state is what makes every coupling term work at once.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from dsfem import generated as gen
from dsfem.model.assembly import axial_bending_energy_total, band_to_dense
from dsfem.model.config import config_from_dict, load_config
from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
from dsfem.dynamics.system import STATUS_STEP_FAILED, STATUS_TEXT
from dsfem.model.drillstring import Model
from dsfem.analysis.modes import complex_modes
from dsfem.analysis.transient import excitation
from conftest import PAPER as PAPER_TOML


# Table 1 of Khulief, Al-Sulaiman & Bashmal (2007), restated so that the weight scale does
# not come from dsfem
RHO, GRAV, W0 = 7850.0, 9.81, 100e3
PIPE_AREA = math.pi / 4 * (0.127**2 - 0.095**2)
COLLAR_AREA = math.pi / 4 * (0.2286**2 - 0.0762**2)
TOTAL_WEIGHT = RHO * GRAV * (PIPE_AREA * 1000.0 + COLLAR_AREA * 200.0)  # N, no buoyancy

LINEAR = dict(inertia_coupling=False, axial_bending=False)
#: whirl excitation at the middle of the pipe of the coarse model: 1 kN static lateral force
#: (0.48 m peak deflection) and 0.5 m/s perpendicular velocity
WHIRL_NODE, WHIRL_FORCE_N, WHIRL_SPEED_M_S = 4, 1000.0, 0.5


# ------------------------------------------------------------------------------------ models


@pytest.fixture(scope="module")
def small_model():
    data = load_config(PAPER_TOML).to_dict()
    data["sections"][0]["elements"] = 6
    data["sections"][1]["elements"] = 2
    model = Model(config_from_dict(data))
    assert model.n_dof == 44
    return model


def whirl_state(model, scale=1.0):
    e0, _, _ = excitation(model, "initial-displacement", WHIRL_FORCE_N * scale, node=WHIRL_NODE)
    ed0 = np.zeros(model.n_dof)
    ed0[model.dof(WHIRL_NODE, "w")] = WHIRL_SPEED_M_S * scale
    return e0, ed0


def family_columns(model):
    """Column masks of Response.y ([e; ė]) per (family, displacement/rate)."""
    fam = model.dof_family
    zero = np.zeros_like(fam, dtype=bool)
    out = {}
    for name in ("axial", "lateral", "torsional"):
        out[name] = np.concatenate([fam == name, zero])
        out[name + " rate"] = np.concatenate([zero, fam == name])
    return out


def energy_series(dyn, resp):
    return np.array([dyn.energy(e, ed) for e, ed in zip(resp.e, resp.ed)])


# ------------------------------------------------------------------------- static rest state


def test_static_state_is_a_rest_state(paper, small_model):
    """e = ė = 0 with the bit law off (constant W0) and every coupling on is an equilibrium:
    gravity, prestress and W0 balance to round-off, and the right-hand side vanishes."""
    for model in (paper, small_model):
        grav, _ = model.static_loads
        # the loads are not trivially zero: gravity on the free DOFs is of the order of the weight
        assert 0.5 * TOTAL_WEIGHT < np.abs(grav).sum() < 1.5 * TOTAL_WEIGHT
        assert np.isclose(model.hook_load, TOTAL_WEIGHT - W0, rtol=1e-9)
        res = model.static_residual()
        assert np.abs(res).max() / TOTAL_WEIGHT < 1e-12
        for modes in (None, 12):
            dyn = Dynamics(model, DynamicsOptions(bit=False), modes=modes)  # 110 rpm, all couplings
            ydot = dyn.rhs(0.0, np.zeros(dyn.state_size))
            if modes is None:
                n = model.n_dof
                assert np.all(ydot[:n] == 0.0)  # velocities
                acc = ydot[n:]
            else:  # physical accelerations of the reduced model, ë = 2 Re(R1 q̇)
                k = dyn.basis.k
                qdot = ydot[:k] + 1j * ydot[k:]
                acc = 2.0 * np.real(dyn.basis.right[: model.n_dof] @ qdot)
            # m/s² (rad/s² for rotations): round-off, against g = 9.81 m/s²
            assert np.abs(acc).max() < 1e-9, (model.n_dof, modes, np.abs(acc).max())


def test_static_tension_counted_once(paper):
    """The Jacobian of the full right-hand side at the static state is −M⁻¹(Ke + Kg) w.r.t. e and
    −M⁻¹ΩG w.r.t. ė: the nonlinear internal forces add no linear stiffness there.

    Guard against the classic error of counting the static tension twice (docs/theory/energies.md): if the
    axial-bending force used the total strain u_s′ + ũ′ instead of ũ′, the Jacobian would be
    −M⁻¹(Ke + 2Kg). The lateral stiffness of the paper string is dominated by the tension (Kg ≫
    bending), so the difference is of the size of M⁻¹Kg itself, and the test measures the error
    against that scale. Central differences cancel the quadratic terms exactly; the cubic ones
    leave O(h²).
    """
    model = paper
    n = model.n_dof
    dyn = Dynamics(model, DynamicsOptions(bit=False))  # all couplings on, 110 rpm
    M, K = model.mass, model.stiffness
    Ke = band_to_dense(model.band("stiffness_elastic"))
    Kg = band_to_dense(model.band("stiffness_geometric"))
    assert np.allclose(K, Ke + Kg, rtol=0, atol=1e-12 * np.abs(Ke).max())
    rotation = np.isin(model.dof_names, ["theta_y", "theta_z", "phi"])
    h = np.where(rotation, 1e-6, 1e-5)
    jac_e = np.zeros((n, n))
    jac_ed = np.zeros((n, n))
    y = np.zeros(2 * n)
    for j in range(n):
        for block, jac in ((0, jac_e), (n, jac_ed)):
            y[block + j] = h[j]
            plus = dyn.rhs(0.0, y)[n:]
            y[block + j] = -h[j]
            minus = dyn.rhs(0.0, y)[n:]
            y[block + j] = 0.0
            jac[:, j] = (plus - minus) / (2 * h[j])
    scale = np.linalg.norm(np.linalg.solve(M, Kg))
    assert scale > 1e-3 * np.linalg.norm(np.linalg.solve(M, Ke))  # Kg is not negligible
    err = np.linalg.norm(jac_e + np.linalg.solve(M, K)) / scale
    assert err < 1e-6, err
    err_double = np.linalg.norm(jac_e + np.linalg.solve(M, Ke + 2 * Kg)) / scale
    assert err_double > 0.5  # the test does see a doubled Kg
    gyro = dyn.omega * model.gyroscopic
    gyro_acc = np.linalg.solve(M, gyro)
    err_ed = np.linalg.norm(jac_ed + gyro_acc) / np.linalg.norm(gyro_acc)
    assert err_ed < 1e-6, err_ed


def test_axial_bending_kernel_has_no_linear_part(paper):
    """The generated element force of the nonlinear axial-bending coupling is zero with zero
    gradient at e = 0 for every element (tension, compression, pipe and collar), although the
    element carries its static tension P1, P2 in its props; its energy has no quadratic part."""
    out = np.empty(12)
    tangent = np.empty((12, 12))
    kg = np.empty((12, 12))
    rng = np.random.default_rng(7)
    for props in paper.mesh.props:
        zero = np.zeros(12)
        gen.axial_bending_force(props, zero, out)
        assert np.all(out == 0.0)
        gen.axial_bending_tangent(props, zero, tangent)
        assert np.all(tangent == 0.0)
        gen.stiffness_geometric(props, kg)
        # central differences (h = 1e-8 m or rad): the quadratic forces cancel, the cubic ones
        # leave O(h²) ~ EA h² (7e-3 at h = 1e-6 for the collar, 7e-7 here)
        jac = np.zeros((12, 12))
        for a in range(12):
            e = np.zeros(12)
            e[a] = 1e-8
            gen.axial_bending_force(props, e, out)
            plus = out.copy()
            e[a] = -1e-8
            gen.axial_bending_force(props, e, out)
            jac[:, a] = (plus - out) / 2e-8
        assert np.abs(jac).max() < 1e-9 * np.abs(kg).max()
        # U_nl(h d) = O(h³): halving h divides it by 8 (or more), never by only 4
        d = rng.normal(size=12) * np.where(np.isin(np.arange(12) % 6, [3, 4, 5]), 1e-3, 1e-1)
        u = []
        for hh in (1e-2, 5e-3):
            energy = np.empty(1)
            gen.axial_bending_energy(props, hh * d, energy)
            u.append(abs(energy[0]))
        assert u[1] < u[0] / 7.0


# ------------------------------------------------------------------------------ conservation


@pytest.fixture(scope="module")
def conservation_runs(small_model):
    """10 s, no damping, bit law off, every coupling on, whirl excitation; Ω = 0 at two
    tolerances and Ω = 110 rpm at the tight one."""
    e0, ed0 = whirl_state(small_model)
    t = np.linspace(0.0, 10.0, 1001)
    out = {}
    for rpm, rtol in ((0.0, 1e-8), (0.0, 1e-10), (110.0, 1e-10)):
        dyn = Dynamics(small_model, DynamicsOptions(bit=False, rpm=rpm))
        resp = dyn.run(t, e0, ed0, method="fast", rtol=rtol, atol=1e-14)
        assert resp.ok, resp.message
        out[rpm, rtol] = (dyn, resp, energy_series(dyn, resp))
    return out


def drift(energy):
    return float(np.abs(energy - energy[0]).max() / energy[0])


def test_energy_conserved_without_rotation(small_model, conservation_runs):
    """Ω = 0: T + U (with the state-dependent mass and the nonlinear axial-bending energy) is
    constant to a drift set by the integrator tolerance. Measured: 2.1e-8 at rtol 1e-8 and
    2.6e-10 at rtol 1e-10 (80x smaller for 100x tighter). The axial-bending energy reaches ~4 %
    of the total here, so a non-conservative nonlinear force would show."""
    dyn, resp, energy = conservation_runs[0.0, 1e-10]
    _, _, energy_loose = conservation_runs[0.0, 1e-8]
    m = small_model
    u_nl = np.array([axial_bending_energy_total(m.mesh.props, m.dofmap, e) for e in resp.e])
    assert np.abs(u_nl).max() / energy[0] > 0.01  # the nonlinear energy is a visible fraction
    # the motion is three-dimensional and couples into the axial and torsional DOFs
    assert np.abs(resp.e[:, m.bit_axial_dof]).max() > 1e-3  # m
    assert np.abs(resp.e[:, m.bit_torsion_dof]).max() > 1e-7  # rad
    tight, loose = drift(energy), drift(energy_loose)
    assert tight < 1e-8, tight
    assert loose < 1e-6, loose
    assert loose / tight > 20.0, (loose, tight)


def test_jacobi_integral_conserved_at_table_speed(conservation_runs):
    """Ω = 110 rpm (constant): the gyroscopic forces do no work, so the same energy (the Jacobi
    integral T2 + U; the rigid-rotation kinetic energy is constant) is conserved. The gyroscopic
    terms change the response by ~5e-5 of its size here, 4-5 orders of magnitude above the
    drift, so a gyroscopic matrix with a symmetric (working) part would show."""
    _, resp0, _ = conservation_runs[0.0, 1e-10]
    _, resp, energy = conservation_runs[110.0, 1e-10]
    assert drift(energy) < 1e-8, drift(energy)
    effect = np.abs(resp.y - resp0.y).max() / np.abs(resp0.y).max()
    assert effect > 1e-6, effect


# ------------------------------------------------------------------ weak-nonlinearity limits


@pytest.fixture(scope="module")
def lateral_runs(small_model):
    """Whirl excitation at amplitude scale s in {1, 0.5, 0.1}, 110 rpm, bit law off, 5 s: every
    coupling on, and the linear model (couplings off) at s = 1."""
    t = np.linspace(0.0, 5.0, 501)
    e0, ed0 = whirl_state(small_model)
    nonlinear = Dynamics(small_model, DynamicsOptions(bit=False))
    linear = Dynamics(small_model, DynamicsOptions(bit=False, **LINEAR))
    runs = {"linear": linear.run(t, e0, ed0, method="fast", rtol=1e-10, atol=1e-14)}
    for s in (1.0, 0.5, 0.1):
        runs[s] = nonlinear.run(t, s * e0, s * ed0, method="fast", rtol=1e-10, atol=1e-12)
    for r in runs.values():
        assert r.ok, r.message
    return runs


def test_small_amplitude_limit_is_the_linear_model(small_model, lateral_runs):
    """y_nl(a)/a → y_lin as a → 0. The couplings are quadratic, so the axial and torsional
    response is O(a²) (O(a) after dividing by a) and feeds back into the lateral motion at O(a³):
    the relative difference of the whole state falls 10x per decade of amplitude, that of the
    lateral part 100x. Measured: 3.1e-2 → 3.0e-3 (whole state), 7.0e-3 → 7.4e-5 (lateral)."""
    lin = lateral_runs["linear"].y
    lateral = np.tile(small_model.dof_family == "lateral", 2)

    def rel(s, cols=slice(None)):
        diff = lateral_runs[s].y[:, cols] / s - lin[:, cols]
        return np.linalg.norm(diff) / np.linalg.norm(lin[:, cols])

    big, small = rel(1.0), rel(0.1)
    assert 1e-2 < big < 0.2  # the nonlinearity is visible at the larger amplitude
    assert 8.0 < big / small < 12.5, (big, small)  # O(a): about 10x
    big_lat, small_lat = rel(1.0, lateral), rel(0.1, lateral)
    assert big_lat / small_lat > 50.0, (big_lat, small_lat)


def test_coupling_is_real_and_quadratic(small_model, lateral_runs):
    """A purely lateral initial state moves the bit axially and in torsion, with peaks growing
    4x when the lateral amplitude doubles (measured 3.966 axial, 3.945 torsion at the 0.48 m
    amplitude). With the couplings off, torsion stays exactly zero; the axial bit DOF only sees
    the round-off of the static balance (gravity − prestress − W0 ≈ 1e-16 of the weight)."""
    m = small_model
    u, phi = m.bit_axial_dof, m.bit_torsion_dof

    def peaks(r):
        return np.abs(r.e[:, u]).max(), np.abs(r.e[:, phi]).max()

    u1, phi1 = peaks(lateral_runs[1.0])
    u_half, phi_half = peaks(lateral_runs[0.5])
    assert u1 > 1e-4 and phi1 > 1e-8  # m, rad: clearly non-zero
    assert 3.6 <= u1 / u_half <= 4.4, u1 / u_half
    assert 3.6 <= phi1 / phi_half <= 4.4, phi1 / phi_half
    lin = lateral_runs["linear"]
    assert np.all(lin.e[:, phi] == 0.0) and np.all(lin.ed[:, phi] == 0.0)
    nonlateral = np.tile(m.dof_family != "lateral", 2)
    assert np.abs(lin.y[:, nonlateral]).max() < 1e-10 * u1  # measured 8e-16 m against 1.9e-3 m
    # the lateral response itself is there and of the same size in both models
    lateral = np.tile(m.dof_family == "lateral", 2)
    peak_lin = np.abs(lin.y[:, lateral]).max()
    assert np.isclose(peak_lin, np.abs(lateral_runs[1.0].y[:, lateral]).max(), rtol=0.05)


def test_planar_motion_does_not_twist(small_model):
    """Mirror symmetry: at Ω = 0 a motion in the X-Y plane only (v, θz) leaves θy ≡ 0, so the
    inertia coupling −I_p φ̇ θy θ̇z cannot twist the string, while the axial-bending coupling still
    moves the bit axially."""
    e0, ed0, _ = excitation(small_model, "initial-displacement", WHIRL_FORCE_N, node=WHIRL_NODE)
    dyn = Dynamics(small_model, DynamicsOptions(bit=False, rpm=0.0))
    r = dyn.run(np.linspace(0.0, 2.0, 201), e0, ed0, method="fast", rtol=1e-8, atol=1e-12)
    assert r.ok
    m = small_model
    out_of_plane = np.tile(np.isin(m.dof_names, ["w", "theta_y", "phi"]), 2)
    assert np.all(r.y[:, out_of_plane] == 0.0)
    assert np.abs(r.e[:, m.bit_axial_dof]).max() > 1e-4


# ------------------------------------------------------------------------------- reduction


@pytest.fixture(scope="module")
def transient_errors(paper):
    """Linear paper model (couplings and bit law off, 110 rpm), 10 s: RMS error of the reduced
    lateral response v at node 3 against the full model, excitation at node 10, and the same error
    of the exact modal truncation (closed-form, from the complex modes)."""
    m = paper
    n = m.n_dof
    opts = DynamicsOptions(bit=False, **LINEAR)
    t = np.linspace(0.0, 10.0, 1001)
    obs = m.dof(3, "v")
    cases = {case: excitation(m, case, None, 10)[:2]
             for case in ("initial-displacement", "initial-velocity")}
    full = {case: Dynamics(m, opts).run(t, e0, ed0, method="fast", rtol=1e-10, atol=1e-14).e[:, obs]
            for case, (e0, ed0) in cases.items()}
    cm = complex_modes(m, Dynamics(m, opts).omega)
    errors, exact_errors, deviation = {}, {}, {}
    counts = (5, 8, 16, 40, 60)
    for k in counts:
        dyn = Dynamics(m, opts, modes=k)
        for case, (e0, ed0) in cases.items():
            r = dyn.run(t, e0, ed0, method="fast", rtol=1e-10, atol=1e-14)
            assert r.ok, r.message
            ref = full[case]
            rms = np.sqrt(np.mean(ref**2))
            errors[case, k] = float(np.sqrt(np.mean((r.e[:, obs] - ref) ** 2)) / rms)
            # exact truncation: v(t) = 2 Re Σ_{j<k} r_j q_j e^{λ_j t}, q = Lᵀ A y0
            q0 = cm.left[:, :k].T @ (cm.A @ np.concatenate([ed0, e0]))
            v = 2 * np.real(np.exp(np.outer(t, cm.eigenvalues[:k])) @ (cm.right[n + obs, :k] * q0))
            exact_errors[case, k] = float(np.sqrt(np.mean((v - ref) ** 2)) / rms)
            deviation[case, k] = float(np.abs(r.e[:, obs] - v).max() / np.abs(ref).max())
    return counts, errors, exact_errors, deviation


def test_reduced_model_is_the_exact_modal_truncation(transient_errors):
    """Whatever the truncation error, the reduced integrator reproduces the closed-form solution
    of the retained modes (to the integration tolerance)."""
    counts, _, _, deviation = transient_errors
    worst = max(deviation.values())
    assert worst < 1e-9, deviation  # measured 9e-12 of the peak response at rtol 1e-10


def test_reduction_converges(transient_errors):
    """RMS error of v at node 3 (full = 140 DOF) for 5, 8, 16, 40, 60 complex modes, 10 s.

    Measured (initial displacement): 0.30, 0.27, 0.11, 0.019, 0.005;
    (initial velocity): 0.78, 0.76, 0.48, 0.13, 0.023.
    The error falls as modes are added and is below 5 % with many modes (40 for the initial
    displacement, 60 for the initial velocity), and 8 modes beat 5 in both cases.

    Not reproduced from the paper: "5 modes already follow the 140-DOF response". At 5-8 modes
    the error at node 3 is 30 % (displacement) and 75 % (velocity), the exact modal truncation
    gives the same numbers (so it is the modal content, not the integrator): the string is under
    ~900 kN tension and its lateral modes are string-like (ω_n ∝ n), so a point load has modal
    amplitudes ∝ 1/n² and a point velocity ∝ 1/n, and the lateral modes come in forward/backward
    pairs that share the excitation. The 8-beats-5 margin for the velocity case is small (3 %)
    and reverses over a 5 s window (0.712 vs 0.719), which is shorter than the 43 s period of the
    first lateral mode.
    """
    counts, errors, exact_errors, _ = transient_errors
    for case in ("initial-displacement", "initial-velocity"):
        e = [errors[case, k] for k in counts]
        assert all(a > b for a, b in zip(e, e[1:])), (case, e)
        assert e[-1] < 0.05, (case, e)
        assert errors[case, 8] < errors[case, 5], (case, e)
        for k in counts:
            assert abs(errors[case, k] - exact_errors[case, k]) < 1e-6
    assert errors["initial-displacement", 40] < 0.05


def test_reduced_model_reproduces_a_retained_mode_exactly(small_model):
    """Linear model, initial state y0 = Re(r_j) of one retained complex mode: the exact solution is
    y(t) = Re(r_j e^{λ_j t}); the reduced model with k modes (and the full model) follow it to
    ~1e-8 of its size (measured 6e-11 lateral, 2e-10 torsional at rtol 1e-10)."""
    m = small_model
    n = m.n_dof
    opts = DynamicsOptions(bit=False, **LINEAR)
    reduced = Dynamics(m, opts, modes=16)
    full = Dynamics(m, opts)
    basis = reduced.basis
    # biorthonormal basis: LᵀAR = I
    assert np.abs(basis.left.T @ basis.A @ basis.right - np.eye(basis.k)).max() < 1e-9
    t = np.linspace(0.0, 10.0, 401)
    families = set()
    for j in (2, 14):
        r = basis.right[:, j]
        families.add(basis.families[j])
        exact = np.real(np.exp(basis.eigenvalues[j] * t)[:, None] * r[None, :])  # rows [ė; e]
        exact = np.concatenate([exact[:, n:], exact[:, :n]], axis=1)  # rows [e; ė]
        size = np.abs(exact).max()
        for dyn in (reduced, full):
            resp = dyn.run(t, np.real(r[n:]), np.real(r[:n]), method="fast", rtol=1e-10, atol=1e-14 * size)
            assert resp.ok
            err = np.abs(resp.y - exact).max() / size
            assert err < 1e-8, (j, dyn.reduced, err)
        q = basis.project(np.real(r))
        expect = np.zeros(basis.k, dtype=complex)
        expect[j] = 0.5
        assert np.abs(q - expect).max() < 1e-9
    assert families == {"lateral", "torsional"}


# ---------------------------------------------------------------------- fast path vs SciPy


@pytest.mark.parametrize("modes", [None, 26], ids=["full", "reduced26"])
def test_fast_path_matches_scipy_reference(small_model, modes):
    """DOPRI5 in numba against SciPy's DOP853 on the same right-hand side, rtol 1e-10, 2 s, every
    coupling on and the bit law on (paper physics), whirl excitation of 0.3 of the reference.
    The 26-mode basis holds lateral, torsional and axial modes, so the couplings act in it too.

    State tolerance: per family (axial, lateral, torsional; displacements and rates separately),
    max_t |y_fast − y_scipy| ≤ 2e-7 · max_t |y_scipy| (measured worst 1.2e-8, axial rate);
    diagnostics (WOB, TOB, bit speed) to 2e-7 of their peak."""
    m = small_model
    dyn = Dynamics(m, DynamicsOptions(), modes=modes)
    if modes is not None:
        assert {"lateral", "torsional", "axial"} <= set(dyn.basis.families)
    e0, ed0 = whirl_state(m, 0.3)
    t = np.linspace(0.0, 2.0, 201)
    fast = dyn.run(t, e0, ed0, method="fast", rtol=1e-10, atol=1e-13)
    ref = dyn.run(t, e0, ed0, method="scipy", rtol=1e-10, atol=1e-13)
    assert fast.ok and ref.ok, (fast.message, ref.message)
    checked = 0
    for name, cols in family_columns(m).items():
        size = np.abs(ref.y[:, cols]).max()
        if size == 0.0:
            assert np.all(fast.y[:, cols] == 0.0), name
            continue
        err = np.abs(fast.y[:, cols] - ref.y[:, cols]).max() / size
        assert err < 2e-7, (name, err)
        checked += 1
    assert checked == 6  # every family moves
    for col in range(3):
        size = np.abs(ref.diagnostics[:, col]).max()
        assert np.abs(fast.diagnostics[:, col] - ref.diagnostics[:, col]).max() < 2e-7 * size
    # the run in chunks with a progress callback gives the same answer
    seen = []
    chunked = dyn.run(t, e0, ed0, method="fast", rtol=1e-10, atol=1e-13, progress=lambda a, b: seen.append((a, b)))
    assert chunked.ok
    assert len(seen) > 2 and all(b == t[-1] for _, b in seen)
    assert seen[-1][0] == pytest.approx(t[-1])
    assert all(x[0] <= y[0] for x, y in zip(seen, seen[1:]))
    assert np.abs(chunked.y - fast.y).max() < 2e-7 * np.abs(ref.y).max()


# ------------------------------------------------------------------------ failure and input


@pytest.mark.parametrize("progress", [None, "callback"])
def test_step_limit_returns_partial_response(small_model, progress):
    """max_steps reached: ok False, a message saying so, the rows before the stop finite, the
    rest (state and diagnostics) NaN."""
    dyn = Dynamics(small_model, DynamicsOptions())
    t = np.linspace(0.0, 5.0, 501)
    cb = (lambda a, b: None) if progress else None
    r = dyn.run(t, max_steps=200, progress=cb, method="fast")
    assert not r.ok and r.status != 0
    assert "maximum number of steps" in r.message
    reached = r.stats["t_reached"]
    assert 0.0 < reached < t[-1]
    done = t <= reached
    assert 2 <= done.sum() < t.size
    assert np.all(np.isfinite(r.y[done])) and np.all(np.isfinite(r.diagnostics[done][:, :3]))
    assert np.all(np.isnan(r.y[~done])) and np.all(np.isnan(r.diagnostics[~done]))


def test_scipy_step_failure_is_reported_as_a_failed_step(small_model):
    """solve_ivp's failure (status −1: its step fell below the spacing of floats, here on a
    right-hand side that turns non-finite) is a failed step, not "maximum number of steps" (it
    has no step limit); the rows before it are kept."""
    dyn = Dynamics(small_model, DynamicsOptions())
    compiled = dyn.rhs
    dyn.rhs = lambda t, y: compiled(t, y) if t < 0.02 else np.full_like(y, np.nan)
    t = np.linspace(0.0, 0.05, 6)
    r = dyn.run(t, method="scipy", scipy_method="RK45")
    assert not r.ok and r.status == STATUS_STEP_FAILED
    assert r.message.startswith(STATUS_TEXT[STATUS_STEP_FAILED])
    assert "spacing between numbers" in r.message  # solve_ivp's own reason follows
    assert "maximum number of steps" not in r.message
    assert np.all(np.isfinite(r.y[t < 0.02])) and np.all(np.isnan(r.y[t > 0.02]))


@pytest.mark.parametrize("kwargs, word", [
    (dict(t=np.array([0.0, 1.0, 1.0])), "t"),
    (dict(t=np.array([0.0, 2.0, 1.0])), "t"),
    (dict(t=np.array([0.0])), "t"),
    (dict(t=np.array([0.0, np.nan])), "t"),
    (dict(t=np.linspace(0, 1, 3), rtol=0.0), "rtol"),
    (dict(t=np.linspace(0, 1, 3), rtol=-1e-8), "rtol"),
    (dict(t=np.linspace(0, 1, 3), rtol=np.nan), "rtol"),
    (dict(t=np.linspace(0, 1, 3), atol=0.0), "atol"),
    (dict(t=np.linspace(0, 1, 3), method="rk4"), "method"),
])
def test_bad_run_arguments_raise(small_model, kwargs, word):
    dyn = Dynamics(small_model, DynamicsOptions())
    with pytest.raises(ValueError, match=rf"^{word}\b"):
        dyn.run(**kwargs)


@pytest.mark.parametrize("steps_per_output", [1, 400])
def test_output_chunks_grow_only_while_they_are_cheap(steps_per_output):
    """The driver splits the outputs into about 50 chunks; a chunk that reached its outputs with
    less work (steps × state size) than GROW_BELOW_WORK gives the next one 4 to 64 times its
    outputs (the factor that brings its work to GROW_BELOW_WORK), an expensive one does not
    (dsfem.dynamics.integrate._run_chunked)."""
    from dsfem.dynamics import integrate
    from dsfem.dynamics.system import S_H, S_STEPS, S_T, STATUS_OK

    m = 10
    t = np.linspace(0.0, 1.0, 5001)
    sizes = []

    def chunk(y, t_chunk, h, budget):  # a stand-in integrator: steps_per_output steps an output
        rows = t_chunk.size - 1
        sizes.append(rows)
        steps = min(budget, rows * steps_per_output)
        done = steps // steps_per_output
        Y = np.full((t_chunk.size, m), np.nan)
        Y[:done + 1] = 1.0
        stats = np.zeros(8 + m)
        stats[S_STEPS], stats[S_T], stats[S_H] = steps, t_chunk[done], 1e-3
        stats[8:] = 1.0
        return Y, stats, STATUS_OK if done == rows else integrate.STATUS_MAX_STEPS

    Y, total, t_now, status = integrate.Dynamics._run_chunked(chunk, np.ones(m), t, 1e-3, 10**9, None,
                                                      "raise", 8)
    assert status == STATUS_OK and t_now == t[-1] and np.all(Y == 1.0)
    assert sum(sizes) == t.size - 1 and sizes[0] == 100
    cheap = 100 * steps_per_output * m < integrate.GROW_BELOW_WORK
    if cheap:  # 100 (work 1 000: 18x), 1 800 (work 18 000: at least 4x), then the rest
        assert sizes == [100, 1800, 3100]
    else:  # budget-sized pieces of each fiftieth, never more than a fiftieth of the outputs
        assert max(sizes) == 100 and len(sizes) >= 50
