"""The element against physics and the literature (docs/theory/kinematics.md, energies.md and
docs/validation/index.md).

The generated kernels are exercised numerically; the SymPy matrices are used where exact
arithmetic makes the statement sharper. References are built here, independently of derive/:
textbook matrices from their literature formulas, and Gauss-Legendre quadrature of the
energies of docs/theory/energies.md with shape functions written out again in numpy.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from dsfem import generated as gen

from conftest import ROOT  # noqa: E402

sys.path.insert(0, str(ROOT / "derive"))

import symbolic as S  # noqa: E402

# ------------------------------------------------------------------------------------------
# DOF layout (docs/theory/kinematics.md), written out here rather than read from the code
# ------------------------------------------------------------------------------------------
DOFS = ("u1", "v1", "w1", "theta_y1", "theta_z1", "phi1",
        "u2", "v2", "w2", "theta_y2", "theta_z2", "phi2")
IX = {n: i for i, n in enumerate(DOFS)}
AXIAL = [IX["u1"], IX["u2"]]
TORSION = [IX["phi1"], IX["phi2"]]
PLANE_VZ = [IX["v1"], IX["theta_z1"], IX["v2"], IX["theta_z2"]]  # θz = v′
PLANE_WY = [IX["w1"], IX["theta_y1"], IX["w2"], IX["theta_y2"]]  # θy = −w′
THETA_Y_TYPE = PLANE_WY  # the entries that build θy(x) = −w′(x)
#: (w, θy) -> (w, w′) coordinates: the textbook matrices of the w-plane are T·K·T
FLIP = np.diag([1.0, -1.0, 1.0, -1.0])
GROUPS = (AXIAL, PLANE_VZ, PLANE_WY, TORSION)


def props(l=7.5, rho=7850.0, A=1.2e-2, I=3.0e-5, J=None, E=2.1e11, G=8.0e10, P1=3.0e5, P2=-2.0e5,
          c_axial=0.0, c_lateral=0.0, c_torsional=0.0):
    J = 2.0 * I if J is None else J
    return np.array([l, rho, A, I, J, E, G, P1, P2, c_axial, c_lateral, c_torsional], dtype=float)


def random_props(rng):
    I = 10.0 ** rng.uniform(-6.0, np.log10(2e-4))
    return props(l=rng.uniform(1.0, 60.0), rho=7850.0 * rng.uniform(0.95, 1.05),
                 A=10.0 ** rng.uniform(-3.0, np.log10(5e-2)), I=I, E=2e11 * rng.uniform(0.95, 1.05),
                 G=8e10 * rng.uniform(0.95, 1.05), P1=rng.uniform(-1e6, 1e6), P2=rng.uniform(-1e6, 1e6),
                 c_axial=rng.uniform(0, 100), c_lateral=rng.uniform(0, 100), c_torsional=rng.uniform(0, 100))


def random_state(rng, l, size=1e-2):
    e = size * rng.uniform(0.1, 1.0, 12) * rng.choice([-1.0, 1.0], 12)
    rot = [IX[n] for n in DOFS if n.startswith("theta")]
    e[rot] /= l
    return e


PROP_SETS = [props(), props(l=1.0), props(l=60.0, A=5e-2, I=2e-4, P1=-1e6, P2=1e6)] + [
    random_props(np.random.default_rng(k)) for k in range(5)
]


def matrix(name, p):
    out = np.full((12, 12), np.nan)
    getattr(gen, name)(p, out)
    return out


def vector(name, p, *state, n=12):
    out = np.full(n, np.nan)
    getattr(gen, name)(p, *state, out)
    return out


def mass_coupling(p, e):
    out = np.full((12, 12), np.nan)
    gen.mass_coupling(p, e, out)
    return out


def tangent(p, e):
    out = np.full((12, 12), np.nan)
    gen.axial_bending_tangent(p, e, out)
    return out


def energy(p, e):
    return vector("axial_bending_energy", p, e, n=1)[0]


def block(Mat, rows, cols=None):
    return Mat[np.ix_(rows, rows if cols is None else cols)]


def assert_close(got, want, rtol=1e-13, what=""):
    scale = max(np.max(np.abs(want)), np.max(np.abs(got)))
    if scale == 0.0:  # both exactly zero (e.g. P1 = −P2)
        return
    err = np.max(np.abs(np.asarray(got) - np.asarray(want))) / scale
    assert err <= rtol, f"{what}: relative error {err:.3e} > {rtol:.0e}"


def assert_only_blocks(Mat, blocks, what=""):
    """Entries outside the given (rows, cols) blocks are exactly zero."""
    mask = np.zeros((12, 12), bool)
    for r, c in blocks:
        mask[np.ix_(r, c)] = True
    assert np.all(Mat[~mask] == 0.0), f"{what}: nonzero entries outside {blocks}"


# ------------------------------------------------------------------------------------------
# Textbook matrices (literature formulas; docs/validation/index.md), in the (v, v′) coordinates
# ------------------------------------------------------------------------------------------
def eb_consistent_mass(rhoA, l):
    return rhoA * l / 420.0 * np.array([[156, 22 * l, 54, -13 * l], [22 * l, 4 * l**2, 13 * l, -3 * l**2],
                                        [54, 13 * l, 156, -22 * l], [-13 * l, -3 * l**2, -22 * l, 4 * l**2]])


def eb_bending_stiffness(EI, l):
    return EI / l**3 * np.array([[12, 6 * l, -12, 6 * l], [6 * l, 4 * l**2, -6 * l, 2 * l**2],
                                 [-12, -6 * l, 12, -6 * l], [6 * l, 2 * l**2, -6 * l, 4 * l**2]])


def slope_matrix(l):
    """∫ H′ᵀH′ dx: rotary inertia per ρI, geometric stiffness per P (Przemieniecki)."""
    return 1.0 / (30.0 * l) * np.array([[36, 3 * l, -36, 3 * l], [3 * l, 4 * l**2, -3 * l, -l**2],
                                        [-36, -3 * l, 36, -3 * l], [3 * l, -l**2, -3 * l, 4 * l**2]])


def rod_stiffness(k, l):
    return k / l * np.array([[1.0, -1.0], [-1.0, 1.0]])


def rod_mass(m, l):
    return m * l / 6.0 * np.array([[2.0, 1.0], [1.0, 2.0]])


def nelson_mcvaugh_gyroscopic(Ip, l):
    """Nelson & McVaugh (1976) element gyroscopic matrix per unit Ω, ordering (V, W, B, Γ)x2.

    Written in the convention M q̈ + Ω G q̇ + K q = Q (as ROSS and Friswell et al. use it), with
    I_p = ρJ the polar inertia per unit length; V, W lateral, B = −W′, Γ = V′.
    """
    L = l
    g = np.array([
        [0, 36, -3 * L, 0, 0, -36, -3 * L, 0],
        [-36, 0, 0, -3 * L, 36, 0, 0, -3 * L],
        [3 * L, 0, 0, 4 * L**2, -3 * L, 0, 0, -L**2],
        [0, 3 * L, -4 * L**2, 0, 0, -3 * L, L**2, 0],
        [0, -36, 3 * L, 0, 0, 36, 3 * L, 0],
        [36, 0, 0, 3 * L, -36, 0, 0, 3 * L],
        [3 * L, 0, 0, -L**2, -3 * L, 0, 0, 4 * L**2],
        [0, 3 * L, L**2, 0, 0, -3 * L, -4 * L**2, 0],
    ], dtype=float)
    return Ip / (30.0 * L) * g


#: our indices of Nelson & McVaugh's (V1, W1, B1, Γ1, V2, W2, B2, Γ2)
NM_ORDER = [IX[n] for n in ("v1", "w1", "theta_y1", "theta_z1", "v2", "w2", "theta_y2", "theta_z2")]


# ------------------------------------------------------------------------------------------
# Independent numpy shape functions and quadrature (docs/theory/kinematics.md and energies.md)
# ------------------------------------------------------------------------------------------
GAUSS_X, GAUSS_W = np.polynomial.legendre.leggauss(8)  # exact to degree 15
XI_Q, W_Q = 0.5 * (GAUSS_X + 1.0), 0.5 * GAUSS_W


def hermite(xi, l):
    """H, dH/dx, d²H/dx² of the cubic Hermite functions (H1..H4 of docs/theory/kinematics.md)."""
    H = np.array([1 - 3 * xi**2 + 2 * xi**3, l * (xi - 2 * xi**2 + xi**3), 3 * xi**2 - 2 * xi**3,
                  l * (xi**3 - xi**2)])
    dH = np.array([(-6 * xi + 6 * xi**2) / l, 1 - 4 * xi + 3 * xi**2, (6 * xi - 6 * xi**2) / l,
                   3 * xi**2 - 2 * xi])
    return H, dH


def fields(q, l, xi):
    """u′, v′, w′, θy, θz, φ at ξ from nodal values q (12,)."""
    H, dH = hermite(xi, l)
    qv = q[PLANE_VZ]
    qw = FLIP @ q[PLANE_WY]  # (w1, w1′, w2, w2′) = (w1, −θy1, w2, −θy2)
    du = (q[IX["u2"]] - q[IX["u1"]]) / l
    dv, dw = dH @ qv, dH @ qw
    phi = (1 - xi) * q[IX["phi1"]] + xi * q[IX["phi2"]]
    return {"du": du, "dv": dv, "dw": dw, "theta_y": -dw, "theta_z": dv, "phi": phi}


def quad(fun, l):
    return l * sum(w * fun(x) for x, w in zip(XI_Q, W_Q))


def energy_quadrature(p, e):
    """∫ ½EA ũ′(v′² + w′²) + ⅛EA(v′² + w′²)² dx (docs/theory/energies.md, ũ from the static
    state)."""
    l, EA = p[0], p[5] * p[2]

    def density(xi):
        f = fields(e, l, xi)
        s = f["dv"] ** 2 + f["dw"] ** 2
        return 0.5 * EA * f["du"] * s + 0.125 * EA * s**2

    return quad(density, l)


def coupling_lagrangian_quadrature(p, e, ed):
    """L3 = ∫ −I_p φ̇ θy θ̇z dx, I_p = ρJ (docs/theory/energies.md)."""
    l, Ip = p[0], p[1] * p[4]
    return quad(lambda xi: -Ip * fields(ed, l, xi)["phi"] * fields(e, l, xi)["theta_y"]
                * fields(ed, l, xi)["theta_z"], l)


def rigid_body_modes(l):
    """Axial, two lateral translations, rotations about Z and Y, rigid torsion (columns)."""
    modes = np.zeros((12, 6))
    modes[[IX["u1"], IX["u2"]], 0] = 1.0
    modes[[IX["v1"], IX["v2"]], 1] = 1.0
    modes[[IX["w1"], IX["w2"]], 2] = 1.0
    modes[[IX["theta_z1"], IX["theta_z2"]], 3] = 1.0  # rotation about Z: v = x, θz = v′ = 1
    modes[IX["v2"], 3] = l
    modes[[IX["theta_y1"], IX["theta_y2"]], 4] = 1.0  # rotation about Y: w = −x, θy = −w′ = 1
    modes[IX["w2"], 4] = -l
    modes[[IX["phi1"], IX["phi2"]], 5] = 1.0
    return modes


# ------------------------------------------------------------------------------------------
# Layout, symmetry, definiteness
# ------------------------------------------------------------------------------------------
def test_dof_layout_is_reference_section_1():
    assert gen.DOF_NAMES == DOFS
    assert gen.PROP_NAMES == ("l", "rho", "A", "I", "J", "E", "G", "P1", "P2",
                              "c_axial", "c_lateral", "c_torsional")


SYMMETRIC = ("mass_translational", "mass_rotary", "mass_torsional", "stiffness_elastic",
             "stiffness_geometric", "damping_viscous")


@pytest.mark.parametrize("name", SYMMETRIC)
def test_symmetric_matrices(name):
    exact = S.element_matrices()[name]
    assert (exact - exact.T).applyfunc(sp.expand) == sp.zeros(12, 12)
    for p in PROP_SETS:
        Mat = matrix(name, p)
        assert np.all(np.isfinite(Mat))
        assert np.array_equal(Mat, Mat.T)


def test_gyroscopic_is_skew_and_does_no_work():
    exact = S.element_matrices()["gyroscopic"]
    assert (exact + exact.T).applyfunc(sp.expand) == sp.zeros(12, 12)
    rng = np.random.default_rng(1)
    for p in PROP_SETS:
        Gm = matrix("gyroscopic", p)
        assert np.array_equal(Gm, -Gm.T)
        ed = rng.standard_normal(12)
        assert abs(ed @ Gm @ ed) <= 1e-14 * np.abs(Gm).max() * ed @ ed


def test_total_mass_positive_definite():
    for p in PROP_SETS:
        M0 = matrix("mass_translational", p) + matrix("mass_rotary", p) + matrix("mass_torsional", p)
        d = 1.0 / np.sqrt(np.diag(M0))
        eig = np.linalg.eigvalsh(d[:, None] * M0 * d[None, :])
        assert eig.min() > 1e-6, eig.min()
        np.linalg.cholesky(M0)
    # exact, at a rational sample (leading principal minors > 0)
    m = S.element_matrices()
    M0 = m["mass_translational"] + m["mass_rotary"] + m["mass_torsional"]
    sample = {S.l: 5, S.rho: 7850, S.A: sp.Rational(1, 100), S.I: sp.Rational(3, 100000),
              S.J: sp.Rational(6, 100000)}
    assert M0.subs(sample).is_positive_definite


def test_damping_positive_semidefinite():
    for p in PROP_SETS:
        C = matrix("damping_viscous", p)
        eig = np.linalg.eigvalsh(C)
        assert eig.min() >= -1e-12 * max(eig.max(), 1e-300)


def test_rigid_body_kinetic_energy():
    """Translation: ½(ρAl)V², rotation about Z or Y through node 1: ½(ρAl³/3 + ρIl)ω², spin: ½ρJl."""
    for p in PROP_SETS:
        l, rho, A, I, J = p[:5]
        Mt, Mr, Mphi = (matrix(n, p) for n in ("mass_translational", "mass_rotary", "mass_torsional"))
        M0 = Mt + Mr + Mphi
        R = rigid_body_modes(l)
        for k in range(3):
            assert R[:, k] @ M0 @ R[:, k] == pytest.approx(rho * A * l, rel=1e-13)
        for k in (3, 4):
            assert R[:, k] @ M0 @ R[:, k] == pytest.approx(rho * A * l**3 / 3 + rho * I * l, rel=1e-13)
            assert R[:, k] @ Mr @ R[:, k] == pytest.approx(rho * I * l, rel=1e-13)
        assert R[:, 5] @ M0 @ R[:, 5] == pytest.approx(rho * J * l, rel=1e-13)


# ------------------------------------------------------------------------------------------
# Rigid-body null space
# ------------------------------------------------------------------------------------------
def test_elastic_stiffness_null_space_is_rigid_body_motion():
    """12 DOF − 6 rigid motions: rank 6, and the 6 rigid modes span the null space."""
    # exact
    Ke = S.element_matrices()["stiffness_elastic"]
    sample = {S.l: sp.Rational(15, 2), S.A: sp.Rational(1, 80), S.I: sp.Rational(3, 10**5),
              S.J: sp.Rational(6, 10**5), S.E: 210 * 10**9, S.G: 80 * 10**9}
    Ke_num = Ke.subs(sample)
    assert Ke_num.rank() == 6
    R_exact = sp.Matrix(rigid_body_modes(1.0)).applyfunc(sp.nsimplify)
    R_exact[IX["v2"], 3], R_exact[IX["w2"], 4] = S.l, -S.l
    assert (Ke * R_exact).applyfunc(sp.simplify) == sp.zeros(12, 6)
    # numeric, kernels
    for p in PROP_SETS:
        K = matrix("stiffness_elastic", p)
        R = rigid_body_modes(p[0])
        assert np.linalg.matrix_rank(R) == 6
        d = 1.0 / np.sqrt(np.diag(K))
        Ks = d[:, None] * K * d[None, :]  # equilibrated: entries O(1)
        sv = np.linalg.svd(Ks, compute_uv=False)
        assert np.sum(sv > 1e-10 * sv[0]) == 6, sv
        assert np.max(np.abs(K @ R)) <= 1e-11 * np.max(np.abs(K)) * p[0]


def test_geometric_stiffness_annihilates_translations_only_bending():
    for p in PROP_SETS:
        Kg = matrix("stiffness_geometric", p)
        R = rigid_body_modes(p[0])
        assert np.max(np.abs(Kg @ R[:, :3])) <= 1e-12 * np.max(np.abs(Kg))
        assert np.all(Kg @ R[:, 5] == 0.0)  # no torsion in Kg
        # a rigid rotation stretches nothing but does see the prestress: ½∫P dx·θ²
        for k in (3, 4):
            assert R[:, k] @ Kg @ R[:, k] == pytest.approx(0.5 * (p[7] + p[8]) * p[0], rel=1e-12)
        assert_only_blocks(Kg, [(PLANE_VZ, PLANE_VZ), (PLANE_WY, PLANE_WY)], "Kg")


# ------------------------------------------------------------------------------------------
# Textbook matrices
# ------------------------------------------------------------------------------------------
def test_translational_mass_is_textbook():
    for p in PROP_SETS:
        l, rhoA = p[0], p[1] * p[2]
        Mt = matrix("mass_translational", p)
        assert_close(block(Mt, PLANE_VZ), eb_consistent_mass(rhoA, l), what="Mt (v, θz)")
        assert_close(block(Mt, PLANE_WY), FLIP @ eb_consistent_mass(rhoA, l) @ FLIP, what="Mt (w, θy)")
        assert_close(block(Mt, AXIAL), rod_mass(rhoA, l), what="Mt axial")
        assert_only_blocks(Mt, [(g, g) for g in (AXIAL, PLANE_VZ, PLANE_WY)], "Mt")


def test_translational_mass_exact():
    Mt = S.element_matrices()["mass_translational"]
    ref = sp.Matrix(4, 4, [156, 22 * S.l, 54, -13 * S.l, 22 * S.l, 4 * S.l**2, 13 * S.l, -3 * S.l**2,
                           54, 13 * S.l, 156, -22 * S.l, -13 * S.l, -3 * S.l**2, -22 * S.l, 4 * S.l**2])
    ref = S.rho * S.A * S.l / 420 * ref
    flip = sp.diag(1, -1, 1, -1)
    assert sp.expand(Mt.extract(PLANE_VZ, PLANE_VZ) - ref) == sp.zeros(4, 4)
    assert sp.expand(Mt.extract(PLANE_WY, PLANE_WY) - flip * ref * flip) == sp.zeros(4, 4)


def test_rotary_inertia_is_textbook():
    for p in PROP_SETS:
        l, rhoI = p[0], p[1] * p[3]
        Mr = matrix("mass_rotary", p)
        assert_close(block(Mr, PLANE_VZ), rhoI * slope_matrix(l), what="Mr (v, θz)")
        assert_close(block(Mr, PLANE_WY), rhoI * FLIP @ slope_matrix(l) @ FLIP, what="Mr (w, θy)")
        assert_only_blocks(Mr, [(PLANE_VZ, PLANE_VZ), (PLANE_WY, PLANE_WY)], "Mr")


def test_torsional_mass_and_stiffness_are_textbook():
    for p in PROP_SETS:
        l, rho, J, G = p[0], p[1], p[4], p[6]
        Mphi = matrix("mass_torsional", p)
        assert_close(block(Mphi, TORSION), rod_mass(rho * J, l), what="Mφ")
        assert_only_blocks(Mphi, [(TORSION, TORSION)], "Mφ")
        K = matrix("stiffness_elastic", p)
        assert_close(block(K, TORSION), rod_stiffness(G * J, l), what="torsion stiffness")


def test_elastic_stiffness_is_textbook():
    for p in PROP_SETS:
        l, A, I, E = p[0], p[2], p[3], p[5]
        K = matrix("stiffness_elastic", p)
        assert_close(block(K, PLANE_VZ), eb_bending_stiffness(E * I, l), what=f"Ke (v, θz), l={l}")
        assert_close(block(K, PLANE_WY), FLIP @ eb_bending_stiffness(E * I, l) @ FLIP, what="Ke (w, θy)")
        assert_close(block(K, AXIAL), rod_stiffness(E * A, l), what="Ke axial")
        assert_only_blocks(K, [(g, g) for g in GROUPS], "Ke")


def test_elastic_stiffness_exact():
    K = S.element_matrices()["stiffness_elastic"]
    l, EI = S.l, S.E * S.I
    ref = EI / l**3 * sp.Matrix(4, 4, [12, 6 * l, -12, 6 * l, 6 * l, 4 * l**2, -6 * l, 2 * l**2,
                                       -12, -6 * l, 12, -6 * l, 6 * l, 2 * l**2, -6 * l, 4 * l**2])
    flip = sp.diag(1, -1, 1, -1)
    assert sp.simplify(K.extract(PLANE_VZ, PLANE_VZ) - ref) == sp.zeros(4, 4)
    assert sp.simplify(K.extract(PLANE_WY, PLANE_WY) - flip * ref * flip) == sp.zeros(4, 4)
    assert sp.simplify(K.extract(AXIAL, AXIAL) - S.E * S.A / l * sp.Matrix([[1, -1], [-1, 1]])) == sp.zeros(2, 2)


def test_geometric_stiffness_constant_tension_is_textbook():
    for p0 in PROP_SETS:
        for P in (p0[7], -4.0e5):
            p = p0.copy()
            p[7] = p[8] = P
            Kg = matrix("stiffness_geometric", p)
            assert_close(block(Kg, PLANE_VZ), P * slope_matrix(p[0]), what="Kg (v, θz)")
            assert_close(block(Kg, PLANE_WY), P * FLIP @ slope_matrix(p[0]) @ FLIP, what="Kg (w, θy)")


def test_geometric_stiffness_linear_tension_by_quadrature():
    """P(x) = P1(1−ξ) + P2ξ: ½eᵀKg e = ½∫P(v′² + w′²) dx, checked by Gauss quadrature."""
    rng = np.random.default_rng(5)
    for p in PROP_SETS:
        l, P1, P2 = p[0], p[7], p[8]
        Kg = matrix("stiffness_geometric", p)
        for _ in range(3):
            q = random_state(rng, l)
            f = lambda xi, q=q: (P1 * (1 - xi) + P2 * xi) * (fields(q, l, xi)["dv"] ** 2  # noqa: E731
                                                            + fields(q, l, xi)["dw"] ** 2)
            assert 0.5 * q @ Kg @ q == pytest.approx(0.5 * quad(f, l), rel=1e-11)
        # linear in (P1, P2)
        pa, pb = p.copy(), p.copy()
        pa[7:9], pb[7:9] = (1.0, 0.0), (0.0, 1.0)
        assert_close(Kg, P1 * matrix("stiffness_geometric", pa) + P2 * matrix("stiffness_geometric", pb))


def test_gyroscopic_is_nelson_mcvaugh():
    """G per unit Ω from L = −I_p Ω θy θ̇z: Lagrange gives G = I_p ∫(N_θyᵀN_θz − N_θzᵀN_θy) dx.

    With θy = B, θz = Γ this is Nelson & McVaugh's matrix in the M q̈ + ΩG q̇ convention,
    exactly. With θy = −H′·T·q_(w,θy) it is also J/I times the rotary-inertia pattern:
    G_(w,θy),(v,θz) = −(J/I)·T·Mr_(v,θz), T = diag(1, −1, 1, −1).
    """
    for p in PROP_SETS:
        l, rho, I, J = p[0], p[1], p[3], p[4]
        Gm = matrix("gyroscopic", p)
        assert_close(Gm[np.ix_(NM_ORDER, NM_ORDER)], nelson_mcvaugh_gyroscopic(rho * J, l), what="G vs N&M")
        assert_only_blocks(Gm, [(PLANE_VZ, PLANE_WY), (PLANE_WY, PLANE_VZ)], "G")
        Mr = matrix("mass_rotary", p)
        assert_close(block(Gm, PLANE_WY, PLANE_VZ), -(J / I) * FLIP @ block(Mr, PLANE_VZ), what="G = −(J/I)TMr")


def test_gyroscopic_sign_is_rigid_body_euler():
    """A rigid spinning rod whose axis turns at rate θ̇z about Z needs the moment
    M_y = dH_y/dt = I_p l Ω θ̇z about Y (H = I_p l Ω·axis, axis ≈ (1, θz, −θy))."""
    for p in PROP_SETS:
        l, rho, J = p[0], p[1], p[4]
        R = rigid_body_modes(l)
        rot_z, rot_y = R[:, 3], R[:, 4]
        Gm = matrix("gyroscopic", p)
        assert rot_y @ Gm @ rot_z == pytest.approx(rho * J * l, rel=1e-13)
        assert rot_z @ Gm @ rot_y == pytest.approx(-rho * J * l, rel=1e-13)


def test_damping_is_consistent_viscous():
    for p0 in PROP_SETS:
        p = p0.copy()
        p[9:12] = (11.0, 23.0, 37.0)
        l = p[0]
        C = matrix("damping_viscous", p)
        assert_close(block(C, AXIAL), rod_mass(11.0, l), what="C axial")
        assert_close(block(C, PLANE_VZ), eb_consistent_mass(23.0, l), what="C (v, θz)")
        assert_close(block(C, PLANE_WY), FLIP @ eb_consistent_mass(23.0, l) @ FLIP, what="C (w, θy)")
        assert_close(block(C, TORSION), rod_mass(37.0, l), what="C torsion")
        assert_only_blocks(C, [(g, g) for g in GROUPS], "C")


def test_load_vectors():
    for p in PROP_SETS:
        l, P1, P2 = p[0], p[7], p[8]
        want = np.zeros(12)
        want[AXIAL] = l / 2.0
        assert_close(vector("axial_load_unit", p), want, what="axial_load_unit")
        want = np.zeros(12)
        want[AXIAL] = (-(P1 + P2) / 2.0, (P1 + P2) / 2.0)  # ∫P N_u′ dx
        assert_close(vector("prestress_force", p), want, what="prestress_force")


# ------------------------------------------------------------------------------------------
# State-dependent kernels: axial-bending coupling
# ------------------------------------------------------------------------------------------
STATE_RNG_SEEDS = range(6)


def _random_cases():
    for k in STATE_RNG_SEEDS:
        rng = np.random.default_rng(100 + k)
        p = random_props(rng)
        yield p, random_state(rng, p[0])


def test_axial_bending_energy_is_reference_integral():
    for p, e in _random_cases():
        assert energy(p, e) == pytest.approx(energy_quadrature(p, e), rel=1e-12)


def test_axial_bending_force_is_energy_gradient():
    for p, e in _random_cases():
        force = vector("axial_bending_force", p, e)
        grad = np.empty(12)
        for k in range(12):
            h = 1e-4 * max(abs(e[k]), 1e-3 / p[0])
            ep, em = e.copy(), e.copy()
            ep[k] += h
            em[k] -= h
            grad[k] = (energy(p, ep) - energy(p, em)) / (2 * h)
        assert_close(force, grad, rtol=1e-6, what="∂U/∂e")


def test_axial_bending_tangent_is_force_jacobian():
    for p, e in _random_cases():
        Kt = tangent(p, e)
        jac = np.empty((12, 12))
        for k in range(12):
            h = 1e-4 * max(abs(e[k]), 1e-3 / p[0])
            ep, em = e.copy(), e.copy()
            ep[k] += h
            em[k] -= h
            jac[:, k] = (vector("axial_bending_force", p, ep) - vector("axial_bending_force", p, em)) / (2 * h)
        assert_close(Kt, jac, rtol=1e-6, what="∂F/∂e")
        assert np.array_equal(Kt, Kt.T)


def test_axial_stretch_alone_gives_no_coupling_force():
    """Pure axial motion (plus rigid torsion) with no bending: ½EAũ′·0 — no force, no energy."""
    rng = np.random.default_rng(7)
    for p in PROP_SETS:
        e = np.zeros(12)
        e[AXIAL] = rng.uniform(-1e-2, 1e-2, 2)
        e[TORSION] = rng.uniform(-1e-2, 1e-2, 2)
        assert np.all(vector("axial_bending_force", p, e) == 0.0)
        assert energy(p, e) == 0.0


def test_static_prestress_not_counted_twice():
    """U_nl holds only the dynamic stretch ũ′ (docs/theory/energies.md): the static tension lives in
    Kg.

    So the nonlinear kernels ignore P1, P2, vanish to first order about the static state, and an
    extra dynamic stretch ε0 acts on bending exactly like an extra tension EAε0 in Kg.
    """
    for p, e in _random_cases():
        q = p.copy()
        q[7:9] = (1.23e6, -4.56e5)
        assert energy(p, e) == energy(q, e)
        assert np.array_equal(vector("axial_bending_force", p, e), vector("axial_bending_force", q, e))
        assert np.array_equal(tangent(p, e), tangent(q, e))
        assert np.all(tangent(p, np.zeros(12)) == 0.0)
        assert np.all(vector("axial_bending_force", p, np.zeros(12)) == 0.0)
        # dynamic stretch ε0 == extra tension EA ε0 on the bending DOFs
        l, EA, eps0 = p[0], p[5] * p[2], 1e-4
        stretch = np.zeros(12)
        stretch[IX["u2"]] = eps0 * l
        kg = p.copy()
        kg[7:9] = EA * eps0
        bending = PLANE_VZ + PLANE_WY
        assert_close(block(tangent(p, stretch), bending), block(matrix("stiffness_geometric", kg), bending),
                     rtol=1e-12, what="stretch == tension")


# ------------------------------------------------------------------------------------------
# State-dependent kernels: torsional-transverse inertia coupling (L3 = −∫I_p φ̇ θy θ̇z dx)
# ------------------------------------------------------------------------------------------
def _coupling_cases():
    for k in STATE_RNG_SEEDS:
        rng = np.random.default_rng(200 + k)
        p = random_props(rng)
        e = random_state(rng, p[0])
        ed = 1e-2 * rng.standard_normal(12)
        edd = 1e-1 * rng.standard_normal(12)
        yield p, e, ed, edd


def coupling_force(p, e, ed):
    return vector("coupling_force", p, e, ed)


def test_mass_coupling_is_the_reference_quadratic_form():
    """½ėᵀMc(e)ė = −∫ I_p φ̇ θy θ̇z dx for every e, ė: Mc = −2Me of the paper."""
    for p, e, ed, _ in _coupling_cases():
        Mc = mass_coupling(p, e)
        assert np.array_equal(Mc, Mc.T)
        assert 0.5 * ed @ Mc @ ed == pytest.approx(coupling_lagrangian_quadrature(p, e, ed), rel=1e-11)
        assert_only_blocks(Mc, [(TORSION, PLANE_VZ), (PLANE_VZ, TORSION)], "Mc (φ̇·θ̇z pairs)")


def test_mass_coupling_linear_in_theta_y_entries_only():
    rng = np.random.default_rng(3)
    for p, e, _, _ in _coupling_cases():
        assert np.all(mass_coupling(p, np.zeros(12)) == 0.0)
        e2 = random_state(rng, p[0])
        a, b = 1.7, -0.4
        assert_close(mass_coupling(p, a * e + b * e2), a * mass_coupling(p, e) + b * mass_coupling(p, e2),
                     rtol=1e-13, what="linearity")
        other = [k for k in range(12) if k not in THETA_Y_TYPE]
        moved = e.copy()
        moved[other] += rng.uniform(-1.0, 1.0, len(other))
        assert np.array_equal(mass_coupling(p, moved), mass_coupling(p, e))
        for k in THETA_Y_TYPE:  # and each θy-type entry does matter
            bumped = e.copy()
            bumped[k] += 1e-3
            assert not np.array_equal(mass_coupling(p, bumped), mass_coupling(p, e)), DOFS[k]


def _dMc_dt(p, e, ed, h=1e-3):
    """d/dt Mc(e(t)) = Σ ∂Mc/∂e_k ė_k, by a central difference along ė."""
    return (mass_coupling(p, e + h * ed) - mass_coupling(p, e - h * ed)) / (2 * h)


def test_coupling_force_is_lagrange_of_L3():
    """f = −[d/dt(∂L3/∂ė) − Mc ë − ∂L3/∂e] = −(dMc/dt) ė + ∂L3/∂e, L3 = ½ėᵀMc(e)ė."""
    for p, e, ed, _ in _coupling_cases():
        dL_de = np.empty(12)
        for k in range(12):
            h = 1e-3
            ep, em = e.copy(), e.copy()
            ep[k] += h
            em[k] -= h
            dL_de[k] = 0.5 * ed @ (mass_coupling(p, ep) - mass_coupling(p, em)) @ ed / (2 * h)
        want = -_dMc_dt(p, e, ed) @ ed + dL_de
        assert_close(coupling_force(p, e, ed), want, rtol=1e-9, what="coupling force")


def test_coupling_power_balance():
    """L3 is homogeneous quadratic in ė, so its energy is T3 = ½ėᵀMc(e)ė and
    dT3/dt = ėᵀMc ë + ½ėᵀ(dMc/dt)ė. The equations carry Mc ë on the left and f on the right;
    their power ėᵀ(Mc ë − f) must be dT3/dt (nothing created), i.e. ėᵀf = −½ėᵀ(dMc/dt)ė."""
    for p, e, ed, edd in _coupling_cases():
        Mc, dMc = mass_coupling(p, e), _dMc_dt(p, e, ed)
        f = coupling_force(p, e, ed)
        scale = abs(ed) @ abs(dMc) @ abs(ed)
        assert scale > 0.0
        assert abs(ed @ f + 0.5 * ed @ dMc @ ed) <= 1e-10 * scale
        # dT3/dt along the trajectory e(t) = e + ėt + ½ët², ė(t) = ė + ët. T3(t) is a quartic in
        # t, so the five-point derivative below is exact up to rounding.
        def T3(s):
            return 0.5 * (ed + s * edd) @ mass_coupling(p, e + s * ed + 0.5 * s * s * edd) @ (ed + s * edd)

        h = 1e-3
        dT3 = (-T3(2 * h) + 8 * T3(h) - 8 * T3(-h) + T3(-2 * h)) / (12 * h)
        assert dT3 == pytest.approx(ed @ Mc @ edd + 0.5 * ed @ dMc @ ed, rel=1e-9)
        assert dT3 == pytest.approx(ed @ (Mc @ edd - f), rel=1e-9)


def test_pattern_scatter_of_the_coupling_mass_equals_the_full_scatter():
    """add_state_terms scatters Mc(e) over its non-zero pattern only: the band is the same to
    the bit as the scatter of every entry (adding 0.0 changes no value)."""
    import dsfem
    from dsfem.generated import mass_coupling
    from dsfem.model.assembly import _MC_PATTERN, _scatter_matrix, _scatter_pattern, gather

    model = dsfem.load(ROOT / "examples" / "khulief2007.toml")
    props, dofmap, p, n = model.mesh.props, model.dofmap, model.half_bandwidth, model.n_dof
    rng = np.random.default_rng(11)
    e = 1e-3 * rng.standard_normal(n)
    full = np.zeros((2 * p + 1, n))
    sparse = np.zeros((2 * p + 1, n))
    loc, buf = np.empty(12), np.empty((12, 12))
    for el in range(props.shape[0]):
        gather(e, dofmap[el], loc)
        mass_coupling(props[el], loc, buf)
        _scatter_matrix(buf, dofmap[el], p, full)
        _scatter_pattern(buf, dofmap[el], p, sparse, _MC_PATTERN)
    assert np.any(full != 0.0)
    assert np.array_equal(full, sparse)
