"""Reduced (complex modal) models that pay for themselves (docs/theory/equations.md, the
reduction; dsfem.reduction).

- the local right-hand side (bit rows only; lateral couplings only when the basis bends) equals
  the reference that rebuilds every DOF and projects the whole force vector, on the same states;
- the Karnopp hold torque stops the reduced model's own bit;
- the residual static modes leave the retained modes as they were and make a constant force's
  steady state exact at any mode count;
- --modes auto returns a count within the tolerance whose predecessor is not.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from dsfem.dynamics import rhs
from dsfem.dynamics.schemes import dopri5
from dsfem.dynamics import system
from dsfem.cli import main
from dsfem.model.config import config_from_dict, load_config
from dsfem.dynamics.integrate import Dynamics, DynamicsOptions
from dsfem.reduction import reduced_basis
from dsfem.model.drillstring import Model
from dsfem.analysis.stickslip import reduction_error, simulate
from dsfem.analysis.transient import excitation, run_transient
from conftest import DAMPED, PAPER

PAPER_TOML, DAMPED_TOML = PAPER, DAMPED
STICK_SLIP = ("torsional", "axial")


@pytest.fixture(scope="module")
def damped_model():
    return Model(load_config(DAMPED_TOML))


def rhs_and_diag(dyn, t, y):
    out, diag = np.empty_like(y), np.zeros(system.N_DIAG)
    rhs.rhs(t, y, dyn.sys, out, dyn.ws, diag)
    return out, diag[[system.D_WOB, system.D_TOB, system.D_BIT_SPEED, system.D_HOLD]].copy()


def assert_same_rhs(local, ref, t, states):
    """Both reduced right-hand sides and their diagnostics (WOB, TOB, bit speed, hold) agree to
    round-off on every state."""
    assert local.sys.iflags[system.F_REDUCED] == system.REDUCED_LOCAL
    assert ref.sys.iflags[system.F_REDUCED] == system.REDUCED_FULL_PROJECTION
    for ti, y in zip(t, states):
        a, da = rhs_and_diag(local, ti, y)
        b, db = rhs_and_diag(ref, ti, y)
        assert np.abs(a - b).max() <= 1e-12 * np.abs(b).max(), (ti, np.abs(a - b).max())
        assert np.abs(da - db).max() <= 1e-12 * np.abs(db).max(), (ti, da, db)


# --------------------------------------------------------------------- local right-hand side


@pytest.mark.parametrize("modes", [1, 12])
def test_local_rhs_equals_full_projection_stick_slip(paper, modes):
    """Paper bit law, torsional + axial basis with its static modes: states along 6 s of
    stick-slip (the bit sticks and slips) and random states."""
    opts = DynamicsOptions()
    local = Dynamics(paper, opts, modes=modes, families=STICK_SLIP)
    ref = Dynamics(paper, opts, modes=modes, families=STICK_SLIP,
                   reduced_rhs="full_projection")
    assert local.basis.static_vectors == 2  # WOB and TOB patterns
    assert local.sys.iflags[system.F_RED_LATERAL] == 0  # nothing lateral to visit
    t = np.linspace(0.0, 6.0, 61)
    resp = local.run(t, rtol=1e-7, atol=1e-9)
    assert resp.ok
    assert resp.diagnostics[:, 2].min() < 1.0 < 20.0 < resp.diagnostics[:, 2].max()  # stick, slip
    rng = np.random.default_rng(3)
    states = list(resp.q) + list(rng.standard_normal((5, local.state_size)) * 1e-3)
    assert_same_rhs(local, ref, list(t) + [1.7] * 5, states)


@pytest.mark.parametrize("case, modes", [("constant-force", 8), ("initial-velocity", 5)])
def test_local_rhs_equals_full_projection_transient(paper, case, modes):
    """Transient set-up (both couplings on, bit law off), lateral basis with the excitation's
    static mode: the local path evaluates the axial-bending force on the bending DOFs only
    (Gauss points, system.axial_bending_quadrature) and skips the inertia coupling, whose projection on a basis
    without torsional rows is exactly zero."""
    e0, ed0, force = excitation(paper, case)
    pattern = np.zeros(paper.n_dof)
    pattern[paper.dof(10, "v")] = 1.0
    opts = DynamicsOptions(bit=False, external_force=force)
    local = Dynamics(paper, opts, modes=modes, load_patterns=[pattern])
    ref = Dynamics(paper, opts, modes=modes, load_patterns=[pattern],
                   reduced_rhs="full_projection")
    flags = local.sys.iflags
    assert (flags[system.F_RED_LATERAL], flags[system.F_RED_TORSION]) == (1, 0)
    # the field DOFs are the bending ones (the basis has no axial rows: no u)
    assert local.sys.ab_proj.shape[0] == int(local.sys.vecs[system.V_BENDING].sum())
    t = np.linspace(0.0, 5.0, 26)
    resp = local.run(t, e0, ed0)
    assert resp.ok
    assert_same_rhs(local, ref, t, resp.q)


def test_local_rhs_equals_full_projection_all_couplings():
    """A 26-mode basis holding lateral, torsional and axial modes on a coarse string: every
    coupling projects, including the Mc(e) ë fixed point (in modal space in the local path)."""
    data = load_config(PAPER_TOML).to_dict()
    data["sections"][0]["elements"], data["sections"][1]["elements"] = 6, 2
    m = Model(config_from_dict(data))
    local = Dynamics(m, DynamicsOptions(), modes=26)
    ref = Dynamics(m, DynamicsOptions(), modes=26, reduced_rhs="full_projection")
    assert {"lateral", "torsional", "axial"} <= set(local.basis.families)
    flags = local.sys.iflags
    assert (flags[system.F_RED_LATERAL], flags[system.F_RED_TORSION]) == (1, 1)
    rng = np.random.default_rng(5)
    states = rng.standard_normal((8, local.state_size)) * 1e-2
    local.rhs(0.0, states[0])
    assert local.ws[system.W_SCALARS, system.WS_MC_ACTIVE] == 1  # the inertia-coupling mass is in play
    assert_same_rhs(local, ref, np.linspace(0.0, 3.0, 8), states)


@pytest.mark.parametrize("modes, families", [(8, None), (34, ("lateral", "axial"))])
def test_modal_axial_bending_force_equals_the_element_kernels(paper, modes, families):
    """The axial-bending force alone (with it on minus off), the local path's Gauss quadrature on
    the field DOFs against the full projection of the generated kernel (axial_bending_force),
    on states large enough for the force to be far from linear; with axial rows in the basis
    the ũ′ terms are in play."""
    opts = [DynamicsOptions(inertia_coupling=False, axial_bending=on, bit=False)
            for on in (True, False)]
    local = [Dynamics(paper, o, modes=modes, families=families, static_correction=False)
             for o in opts]
    ref = [Dynamics(paper, o, modes=modes, families=families, static_correction=False,
                    reduced_rhs="full_projection") for o in opts]
    axial = "axial" in local[0].basis.families
    assert axial == (families is not None)
    bending = int(local[0].sys.vecs[system.V_BENDING].sum())
    # the field DOFs: the bending ones, and the axial ones with axial rows in the basis
    assert local[0].sys.ab_proj.shape[0] == (bending + paper.mesh.props.shape[0] if axial
                                             else bending)
    rng = np.random.default_rng(11)
    for scale in (1e-2, 1.0, 30.0):
        y = rng.standard_normal(local[0].state_size) * scale
        full = ref[0].rhs(0.0, y)
        a = local[0].rhs(0.0, y) - local[1].rhs(0.0, y)
        b = full - ref[1].rhs(0.0, y)
        assert np.abs(b).max() > 1e-6 * np.abs(full).max()
        # round-off of the force, and of the linear part the difference cancels
        bound = 1e-12 * np.abs(b).max() + 1e-15 * np.abs(full).max()
        assert np.abs(a - b).max() <= bound, (scale, np.abs(a - b).max(), np.abs(b).max())


def test_karnopp_hold_stops_the_reduced_bit():
    """Karnopp law, bit inside its stick band: TOB is the hold torque, and with it the reduced
    model's bit acceleration 2 Re(R1_b q̇) vanishes (to round-off of the acceleration that the
    other forces alone would give)."""
    data = load_config(PAPER_TOML).to_dict()
    data["bit"]["friction"] = {"law": "karnopp"}
    m = Model(config_from_dict(data))
    dyn = Dynamics(m, DynamicsOptions(), modes=12, families=STICK_SLIP)
    k, bphi = dyn.basis.k, m.bit_torsion_dof
    R1b = dyn.basis.right[bphi]
    a = 2.0 * np.concatenate([R1b.real, -R1b.imag])  # bit rate = a · y
    rng = np.random.default_rng(11)
    checked = 0
    for _ in range(5):
        y = rng.standard_normal(2 * k) * 1e-3
        y += a * (-dyn.omega - a @ y) / (a @ a)  # absolute bit speed exactly 0: stuck
        ydot, diag = rhs_and_diag(dyn, 2.0, y)
        wob, tob, speed, hold = diag
        assert abs(speed) < 1e-9
        mu_s = 0.06  # the Karnopp default static coefficient
        if abs(hold) < mu_s * wob:
            assert tob == hold
            acc = a @ ydot  # bit acceleration with the hold torque
            free = abs(hold) * 2.0 * np.real(R1b @ dyn.sys.L1[bphi])  # what the torque cancels
            assert abs(acc) <= 1e-10 * free, (acc, free)
            checked += 1
    assert checked >= 3


# --------------------------------------------------------------------- static correction


def test_static_modes_keep_the_retained_modes(paper):
    """The residual static modes are added beside the retained modes, which keep their
    eigenvalues and shapes, and the enlarged basis stays biorthonormal (LᵀAR = I, ½ for a real
    mode)."""
    omega = 110 * 2 * np.pi / 60
    n = paper.n_dof
    for families, dofs in ((STICK_SLIP, (paper.bit_axial_dof, paper.bit_torsion_dof)),
                           (None, (paper.dof(10, "v"),))):
        plain = reduced_basis(paper, omega, 5, families)
        patterns = [np.eye(n)[d] for d in dofs]
        aug = reduced_basis(paper, omega, 5, families, load_patterns=patterns)
        assert aug.k == 5 + len(dofs) and aug.static_vectors == len(dofs) and aug.retained == 5
        assert np.array_equal(aug.eigenvalues[:5], plain.eigenvalues)
        assert np.array_equal(aug.right[:, :5], plain.right)
        # round-off measured on the scale |l_i| |A| |r_j| of each product (A holds M and K,
        # nine orders of magnitude apart)
        scale = np.outer(np.linalg.norm(aug.left, axis=0), np.linalg.norm(aug.right, axis=0))
        scale *= np.linalg.norm(aug.A, 2)
        gram = aug.left.T @ aug.A @ aug.right
        expect = np.diag(np.where(np.abs(aug.eigenvalues.imag) > 0, 1.0, 0.5))
        assert (np.abs(gram - expect) / scale).max() < 1e-12
        assert (np.abs(aug.left.T @ aug.A @ aug.right.conj()) / scale).max() < 1e-12


@pytest.mark.parametrize("modes", [1, 2, 5])
@pytest.mark.parametrize("load", ["lateral", "torsional"])
def test_static_correction_settles_on_the_full_static_solution(paper, modes, load):
    """Constant force from rest, linear model (couplings and bit law off), mass-proportional
    damping α = 0.3 /s (every mode decays at least at α/2): after 250 s the reduced state is
    K⁻¹F to 1e-8 relative at any mode count; without the static correction it is not."""
    cfg = paper.config.with_damping(rayleigh_alpha=0.3)
    m = Model(cfg)
    n = m.n_dof
    force = np.zeros(n)
    families = None
    if load == "lateral":
        force[m.dof(10, "v")] = 100.0  # N, the transient case's force
    else:
        force[m.bit_torsion_dof] = -4500.0  # N m, about the steady TOB
        families = STICK_SLIP
    exact = np.linalg.solve(m.stiffness, force)
    opts = DynamicsOptions(inertia_coupling=False, axial_bending=False, bit=False,
                           external_force=force)
    t = np.linspace(0.0, 250.0, 6)
    errors = {}
    for corrected in (True, False):
        dyn = Dynamics(m, opts, modes=modes, families=families, static_correction=corrected)
        r = dyn.run(t, rtol=1e-11, atol=1e-14 * np.abs(exact).max())
        assert r.ok, r.message
        errors[corrected] = np.abs(r.e[-1] - exact).max() / np.abs(exact).max()
    assert errors[True] < 1e-8, errors
    assert errors[False] > 1e-3, errors  # the plain truncation misses the cut modes' flexibility


def test_damped_stick_slip_reduced_matches_full(damped_model):
    """Damped paper case (rayleigh_beta = 1e-3), 60 s, metrics over the last 20 s: the 12-mode
    reduced model with its static modes gives peak ratio, SSI, period and mean TOB within 1 % of
    the full model (measured: 2e-5 at most)."""
    full = simulate(damped_model, 60.0)
    red = simulate(damped_model, 60.0, modes=12)
    assert red.response.ok and red.response.reduced_modes == 12
    assert red.summary()["modes"] == 12 and red.summary()["static_modes"] == 2
    err, each = reduction_error(full.metrics, red.metrics)
    assert set(each) == {"peak_ratio", "ssi", "period_s", "tob_mean_nm"}
    assert err < 0.01, each


# --------------------------------------------------------------------- --modes auto


def test_simulate_modes_auto(damped_model, capsys):
    """dsfem simulate --modes auto --tolerance 0.005: the count it reports is within the
    tolerance of the full model on its check run (30 s, last 15 s), one fewer is not; both
    re-measured here independently."""
    tol = 0.005
    assert main(["simulate", str(DAMPED_TOML), "--modes", "auto", "--tolerance", str(tol),
                 "--duration", "30", "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    k = summary["modes"]
    assert summary["model"] == "reduced" and summary["dof"] == k
    assert summary["reduction_error"] <= tol
    sel = summary["mode_selection"]
    assert sel["modes"] == k and sel["check_run_s"] == 30.0 and sel["check_window_s"] == 15.0
    full = simulate(damped_model, 30.0, window_s=15.0, method="fast")  # as select_modes does
    err_k, _ = reduction_error(full.metrics,
                               simulate(damped_model, 30.0, modes=k, window_s=15.0).metrics)
    assert err_k == pytest.approx(summary["reduction_error"], rel=1e-9)
    assert err_k <= tol
    assert k > 1  # at this tolerance the minimum count is not enough
    err_fewer, _ = reduction_error(full.metrics,
                                   simulate(damped_model, 30.0, modes=k - 1, window_s=15.0).metrics)
    assert err_fewer > tol
    assert err_fewer == pytest.approx(sel["error_one_fewer"], rel=1e-9)


def test_transient_modes_auto(paper, tmp_path, capsys):
    """dsfem transient --modes auto: RMS error at node 3 within the tolerance, one fewer not."""
    tol = 0.25
    assert main(["transient", str(PAPER_TOML), "--case", "constant-force", "--modes", "auto",
                 "--tolerance", str(tol), "--duration", "5", "--out", str(tmp_path / "tr")]) == 0
    summary = json.loads((tmp_path / "tr" / "summary.json").read_text())
    capsys.readouterr()
    (k,) = summary["modes"]
    assert summary["reduction_error"] <= tol
    check = run_transient(paper, "constant-force", modes=(k - 1, k) if k > 1 else (k,),
                          duration=5.0).summary()["rms_error_reduced_vs_full"]
    assert check[str(k)] == pytest.approx(summary["reduction_error"], rel=1e-9)
    assert k == 1 or check[str(k - 1)] > tol


@pytest.mark.parametrize("argv, word", [
    (["transient", str(PAPER_TOML), "--case", "constant-force", "--modes", "auto", "3"],
     "--modes auto"),
    (["simulate", str(DAMPED_TOML), "--modes", "0"], "--modes"),
    (["simulate", str(DAMPED_TOML), "--modes", "x"], "--modes"),
    (["simulate", str(DAMPED_TOML), "--modes", "auto", "--tolerance", "0"], "--tolerance"),
])
def test_bad_modes_arguments(argv, word, tmp_path, capsys):
    if argv[0] == "transient":
        argv = argv + ["--out", str(tmp_path / "never")]
    assert main(argv + ["--duration", "1"]) == 2
    assert word in capsys.readouterr().err
    assert not (tmp_path / "never").exists()


def test_chunked_run_of_large_steps_costs_about_the_steps_of_one_call():
    """The driver's output chunks each end on an output time and cut a step there; a run of a
    few large steps (the 8-mode transient: ~200 steps for 20 s) doubles its chunks instead of
    paying a cut step per chunk (it took 306 steps chunked against 197 in one call before)."""
    model = Model(load_config(PAPER))
    e0, ed0, force = excitation(model, "initial-velocity")
    opts = DynamicsOptions(bit=False, external_force=force)
    dyn = Dynamics(model, opts, modes=8)
    t = np.linspace(0.0, 20.0, 4001)
    chunked = dyn.run(t, e0, ed0, method="fast", rtol=1e-8, atol=1e-11)
    _, stats, status = dopri5.dopri5(dyn.sys, dyn.physical_to_state(e0, ed0), t, 1e-8, 1e-11, 0.0,
                                np.inf, 10**7, dyn.ws)
    assert chunked.ok and status == system.STATUS_OK
    one_call = int(stats[system.S_STEPS])
    assert one_call > 100
    assert chunked.stats["steps"] <= 1.15 * one_call, (chunked.stats["steps"], one_call)


@pytest.mark.parametrize("case", ["initial-velocity", "constant-force"])
def test_transient_default_tolerances_keep_the_reported_digits(paper, case):
    """run_transient's defaults are per integrator (TRANSIENT_TOLERANCES): the full model's
    generalized-α at 1e-6 / 1e-9, the reduced models' explicit schemes at 1e-8 / 1e-11, and the
    summary says so. The reported RMS errors (three decimals) are those of the full run at the
    explicit schemes' 1e-8 / 1e-11."""
    kw = {"modes": (5, 8), "duration": 10.0}
    default = run_transient(paper, case, **kw).summary()
    assert (default["full"]["rtol"], default["full"]["atol"]) == (1e-6, 1e-9)
    assert default["full"]["integrator"].startswith("generalized-alpha")
    for k in ("5", "8"):
        assert (default["reduced"][k]["rtol"], default["reduced"][k]["atol"]) == (1e-8, 1e-11)
    tight = run_transient(paper, case, rtol=1e-8, atol=1e-11, **kw).summary()
    assert tight["full"]["steps"] > 3 * default["full"]["steps"]
    for k in ("5", "8"):
        a = default["rms_error_reduced_vs_full"][k]
        b = tight["rms_error_reduced_vs_full"][k]
        assert round(a, 3) == round(b, 3) and abs(a - b) < 2e-4 * b, (k, a, b)
