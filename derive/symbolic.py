"""Symbolic derivation of the rotating 3D drill-string beam element (docs/theory/kinematics.md and
energies.md).

Stages, each a plain function so that `derive/audit.py` can print and check them one by one:

    cross_section_angular_velocity()  ω from the rotation matrices (kinematics), series in the bending angles
    shape_functions()                 linear axial/torsion, cubic Hermite bending (kinematics)
    energy_densities()                T, U, V per unit length (energies)
    element_matrices()                the constant matrices (Mt, Mr, Mφ, G, Ke, Kg) and load vectors
    state_dependent_terms()           torsional-transverse inertia coupling and axial-bending coupling

Everything is exact rational arithmetic in SymPy; nothing here is numeric. This module never
imports the runtime package.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

# ----------------------------------------------------------------------------------------------
# Symbols. Element properties are the kernel inputs; their order here is the `props` contract.
# ----------------------------------------------------------------------------------------------
l, rho, A, I, J, E, G = sp.symbols("l rho A I J E G", positive=True)
P1, P2 = sp.symbols("P1 P2", real=True)  # static tension at the element's upper / lower node (N)
c_ax, c_lat, c_tor = sp.symbols("c_axial c_lateral c_torsional", nonnegative=True)

#: Order of the flat `props` array every kernel receives (docs/theory/kinematics.md; units SI).
PROPS = (l, rho, A, I, J, E, G, P1, P2, c_ax, c_lat, c_tor)
PROP_NAMES = tuple(str(s) for s in PROPS)

xi = sp.Symbol("xi", real=True)  # x / l along the element
t = sp.Symbol("t", real=True)
Omega = sp.Symbol("Omega", real=True)  # table speed (rad/s)

NODE_DOF_NAMES = ("u", "v", "w", "theta_y", "theta_z", "phi")
DOF_NAMES = tuple(f"{n}{k}" for k in (1, 2) for n in NODE_DOF_NAMES)
#: nodal coordinates e and their rates (docs/theory/kinematics.md ordering)
e = sp.Matrix(sp.symbols(" ".join(f"e_{n}" for n in DOF_NAMES), real=True))
ed = sp.Matrix(sp.symbols(" ".join(f"ed_{n}" for n in DOF_NAMES), real=True))


# ----------------------------------------------------------------------------------------------
# docs/theory/kinematics.md: angular velocity of the cross-section from the rotation matrices
# ----------------------------------------------------------------------------------------------
def _rot(axis: int, angle):
    c, s = sp.cos(angle), sp.sin(angle)
    if axis == 0:
        return sp.Matrix([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == 1:
        return sp.Matrix([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return sp.Matrix([[c, -s, 0], [s, c, 0], [0, 0, 1]])


@lru_cache(maxsize=None)
def cross_section_angular_velocity():
    """Body-frame angular velocity of the cross-section.

    Sequence (docs/theory/kinematics.md, Decision): bending θz about Z, then θy about the new y,
    then the spin ψ = Ωt + φ about the deformed axis. ω_body = vee(Rᵀ Ṙ). Returns the exact
    components, and the truncations ω_x to third order and ω_y² + ω_z² to second order in the
    bending angles (the order the energies of docs/theory/energies.md need).
    """
    th_y = sp.Function("theta_y", real=True)(t)
    th_z = sp.Function("theta_z", real=True)(t)
    psi = sp.Function("psi", real=True)(t)
    R = _rot(2, th_z) * _rot(1, th_y) * _rot(0, psi)
    W = sp.simplify(R.T * R.diff(t))
    omega_exact = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]]).applyfunc(sp.simplify)

    # bookkeeping parameter ε for the smallness of the bending angles (not of ψ̇)
    eps = sp.Symbol("epsilon")
    a_y, a_z, ad_y, ad_z, p, pd = sp.symbols("theta_y theta_z thetad_y thetad_z psi psid", real=True)
    subs = {
        th_y.diff(t): eps * ad_y,
        th_z.diff(t): eps * ad_z,
        psi.diff(t): pd,
    }
    w = omega_exact.subs(subs).subs({th_y: eps * a_y, th_z: eps * a_z, psi: p})

    def trunc(expr, order):
        return sp.expand(sp.series(expr, eps, 0, order + 1).removeO()).subs(eps, 1)

    omega_x = trunc(w[0], 3)
    omega_yz_sq = trunc(sp.expand(w[1] ** 2 + w[2] ** 2), 2)
    return {
        "rotation": R,
        "omega_exact": omega_exact,
        "omega_x": omega_x,  # ψ̇ − θ̇z θy (+ third-order terms)
        "omega_yz_sq": sp.simplify(omega_yz_sq),  # θ̇y² + θ̇z²
        "symbols": (a_y, a_z, ad_y, ad_z, pd),
    }


# ----------------------------------------------------------------------------------------------
# docs/theory/kinematics.md: shape functions
# ----------------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def shape_functions():
    """Rows of N (1x12 each) for the fields u, v, w, θy, θz, φ as functions of ξ."""
    L1, L2 = 1 - xi, xi
    H1 = 1 - 3 * xi**2 + 2 * xi**3
    H2 = l * (xi - 2 * xi**2 + xi**3)
    H3 = 3 * xi**2 - 2 * xi**3
    H4 = l * (xi**3 - xi**2)
    z = sp.S.Zero
    # node-wise ordering u v w θy θz φ
    N_u = sp.Matrix([[L1, z, z, z, z, z, L2, z, z, z, z, z]])
    N_v = sp.Matrix([[z, H1, z, z, H2, z, z, H3, z, z, H4, z]])
    # θy = −w′, so the w-interpolation carries −H2, −H4 on the θy entries
    N_w = sp.Matrix([[z, z, H1, -H2, z, z, z, z, H3, -H4, z, z]])
    N_phi = sp.Matrix([[z, z, z, z, z, L1, z, z, z, z, z, L2]])
    d = lambda N: N.diff(xi) / l  # noqa: E731  (d/dx = (1/l) d/dξ)
    N_thz = d(N_v)  # θz = v′
    N_thy = -d(N_w)  # θy = −w′
    return {"u": N_u, "v": N_v, "w": N_w, "theta_y": N_thy, "theta_z": N_thz, "phi": N_phi, "d": d}


def field(name: str, q=e):
    """Interpolated field (scalar expression in ξ and the nodal values q)."""
    return (shape_functions()[name] * q)[0, 0]


def integrate_element(expr):
    """∫_0^l expr dx = l ∫_0^1 expr dξ, exact for the polynomial integrands used here."""
    poly = sp.Poly(sp.expand(expr), xi)
    total = sp.S.Zero
    for (k,), coeff in poly.terms():
        total += coeff / (k + 1)
    return sp.expand(l * total)


def integrate_matrix(Mat):
    return Mat.applyfunc(integrate_element)


# ----------------------------------------------------------------------------------------------
# docs/theory/energies.md: energies per unit length (as the audit prints them)
# ----------------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def energy_densities():
    """T, U, V per unit length in terms of the field symbols (for display and checks).

    T's rotational part is built from the derived ω, not typed in: ½(I_p ω_x² + I_D(ω_y² + ω_z²))
    with ψ̇ = Ω + φ̇, truncated to the order kept by the element (cubic in small quantities).
    """
    w = cross_section_angular_velocity()
    a_y, a_z, ad_y, ad_z, pd = w["symbols"]
    u, v, ww, phi = sp.symbols("u v w phi", real=True)
    ud, vd, wd, phid = sp.symbols("ud vd wd phid", real=True)
    up, vp, wp, phip, vpp, wpp = sp.symbols("u' v' w' phi' v'' w''", real=True)
    Ip, ID = rho * J, rho * I
    rot = sp.Rational(1, 2) * (Ip * w["omega_x"] ** 2 + ID * w["omega_yz_sq"])
    rot = sp.expand(rot.subs(pd, Omega + phid))
    # keep terms up to cubic order in the small quantities (θ, θ̇, φ̇)
    eps = sp.Symbol("epsilon")
    scaled = rot.subs({a_y: eps * a_y, a_z: eps * a_z, ad_y: eps * ad_y, ad_z: eps * ad_z, phid: eps * phid})
    rot = sp.expand(sp.series(sp.expand(scaled), eps, 0, 4).removeO().subs(eps, 1))
    T = sp.Rational(1, 2) * rho * A * (ud**2 + vd**2 + wd**2) + rot
    strain = up + sp.Rational(1, 2) * (vp**2 + wp**2)
    U = sp.Rational(1, 2) * E * A * strain**2 + sp.Rational(1, 2) * E * I * (vpp**2 + wpp**2)
    U += sp.Rational(1, 2) * G * J * phip**2
    g = sp.Symbol("g", nonnegative=True)
    V = -rho * A * g * u
    return {"T": T, "U": U, "V": V, "rotational": rot, "symbols": (a_y, a_z, ad_y, ad_z, phid)}


def _rotational_kinetic_energy_element():
    """The derived rotational energy density with the fields replaced by shape functions."""
    dens = energy_densities()
    a_y, a_z, ad_y, ad_z, phid = dens["symbols"]
    th_y, th_z = field("theta_y"), field("theta_z")
    return dens["rotational"].subs(
        {a_y: th_y, a_z: th_z, ad_y: field("theta_y", ed), ad_z: field("theta_z", ed), phid: field("phi", ed)},
        simultaneous=True,
    )


def _quadratic_form_matrix(Q, q):
    """Symmetric matrix H with Q = ½ qᵀ H q (Q a homogeneous quadratic in q)."""
    return sp.hessian(Q, q)


# ----------------------------------------------------------------------------------------------
# Constant element matrices and load vectors
# ----------------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def element_matrices():
    """The linear element: 12x12 matrices and 12-vectors, explicit in PROPS.

    The rotational kinetic density is split by its dependence on Ω and on the state:
      ½I_p(Ω+φ̇)²        -> torsional mass (the ½I_pΩ² and I_pΩφ̇ parts give no force at constant Ω)
      ½I_D(θ̇y²+θ̇z²)     -> rotary inertia
      −I_p Ω θy θ̇z       -> gyroscopic matrix (per unit Ω)
      −I_p φ̇ θy θ̇z       -> state-dependent coupling, see state_dependent_terms()
    """
    Nf = shape_functions()
    d = Nf["d"]
    dens = energy_densities()
    a_y, a_z, ad_y, ad_z, phid = dens["symbols"]
    rot = dens["rotational"]
    # identify the parts of the derived density rather than typing them (checked in the audit)
    rot_poly = sp.Poly(rot, Omega, phid, a_y, a_z, ad_y, ad_z)
    parts = {"torsion": 0, "rotary": 0, "gyro": 0, "coupling": 0, "constant": 0}
    for monom, coeff in rot_poly.terms():
        om, pd_, ay, az, ady, adz = monom
        term = coeff * Omega**om * phid**pd_ * a_y**ay * a_z**az * ad_y**ady * ad_z**adz
        if ay + az + ady + adz == 0:
            parts["torsion" if pd_ == 2 else "constant"] += term
        elif ady + adz == 2 and ay + az == 0 and om == 0 and pd_ == 0:
            parts["rotary"] += term
        elif om == 1 and ay == 1 and adz == 1 and pd_ == 0:
            parts["gyro"] += term
        elif pd_ == 1 and ay == 1 and adz == 1 and om == 0:
            parts["coupling"] += term
        else:
            raise AssertionError(f"unexpected term in the rotational energy: {term}")

    Nu, Nv, Nw, Nty, Ntz, Nphi = (Nf[k] for k in ("u", "v", "w", "theta_y", "theta_z", "phi"))
    Ip = rho * J
    mass_translational = integrate_matrix(rho * A * (Nu.T * Nu + Nv.T * Nv + Nw.T * Nw))
    mass_rotary = integrate_matrix(_coef(parts["rotary"], ad_y**2) * 2 * Nty.T * Nty
                                   + _coef(parts["rotary"], ad_z**2) * 2 * Ntz.T * Ntz)
    mass_torsional = integrate_matrix(_coef(parts["torsion"], phid**2) * 2 * Nphi.T * Nphi)
    # L_g = c Ω θy θ̇z with c = −I_p:  d/dt ∂L/∂ė − ∂L/∂e = c Ω (Ntzᵀ Nty − Ntyᵀ Ntz) ė
    c_g = _coef(parts["gyro"], Omega * a_y * ad_z)
    gyroscopic = integrate_matrix(c_g * (Ntz.T * Nty - Nty.T * Ntz))  # per unit Ω

    stiffness_axial = integrate_matrix(E * A * d(Nu).T * d(Nu))
    stiffness_bending = integrate_matrix(E * I * (d(d(Nv)).T * d(d(Nv)) + d(d(Nw)).T * d(d(Nw))))
    stiffness_torsion = integrate_matrix(G * J * d(Nphi).T * d(Nphi))
    stiffness_elastic = stiffness_axial + stiffness_bending + stiffness_torsion
    P = P1 * (1 - xi) + P2 * xi  # static tension, linear within the element (theory/energies)
    stiffness_geometric = integrate_matrix(P * (d(Nv).T * d(Nv) + d(Nw).T * d(Nw)))
    damping_viscous = integrate_matrix(c_ax * Nu.T * Nu + c_lat * (Nv.T * Nv + Nw.T * Nw)
                                       + c_tor * Nphi.T * Nphi)
    # consistent load of a uniform axial load per unit length (gravity: ρ A g (1 − ρ_mud/ρ)),
    # per unit load intensity
    axial_load_unit = integrate_matrix(Nu.T)
    # δ of ∫ P ũ′ dx: the internal force of the static prestress, balances gravity and W0 exactly
    prestress_force = integrate_matrix(P * d(Nu).T)
    return {
        "parts": parts,
        "mass_translational": mass_translational,
        "mass_rotary": mass_rotary,
        "mass_torsional": mass_torsional,
        "gyroscopic": gyroscopic,
        "stiffness_axial": stiffness_axial,
        "stiffness_bending": stiffness_bending,
        "stiffness_torsion": stiffness_torsion,
        "stiffness_elastic": stiffness_elastic,
        "stiffness_geometric": stiffness_geometric,
        "damping_viscous": damping_viscous,
        "axial_load_unit": axial_load_unit,
        "prestress_force": prestress_force,
    }


def _coef(expr, monomial):
    return sp.Poly(expr, *sorted(monomial.free_symbols, key=str)).coeff_monomial(monomial) if expr != 0 else 0


# ----------------------------------------------------------------------------------------------
# State-dependent terms
# ----------------------------------------------------------------------------------------------
@lru_cache(maxsize=None)
def state_dependent_terms():
    """The torsional-transverse inertia coupling and the nonlinear axial-bending coupling.

    Inertia coupling, L3 = ∫ −I_p φ̇ θy θ̇z dx (the derived 'coupling' part of T):
      Lagrange's equations give (∂²L3/∂ė²) ë + (∂²L3/∂ė∂e) ė − ∂L3/∂e. The first factor is the
      state-dependent mass −2Me(e) (linear in θy); the rest is a force quadratic in ė, moved to
      the right-hand side as coupling_force = −[(∂²L3/∂ė∂e) ė − ∂L3/∂e].
    Axial-bending coupling (docs/theory/energies.md, Decision): with ũ measured from the static
    state,
      U_nl = ∫ ½EA ũ′(v′² + w′²) + ⅛EA(v′² + w′²)² dx; the static part ½P(v′²+w′²) is Kg and is
      NOT in U_nl. Internal force ∂U_nl/∂e and tangent ∂²U_nl/∂e².
    """
    dens = energy_densities()
    a_y, a_z, ad_y, ad_z, phid = dens["symbols"]
    coupling_density = element_matrices()["parts"]["coupling"]
    L3 = integrate_element(coupling_density.subs(
        {a_y: field("theta_y"), ad_z: field("theta_z", ed), phid: field("phi", ed)}, simultaneous=True))
    mass_coupling = sp.hessian(L3, ed)  # = −2 Me(e)
    jac = sp.Matrix(12, 12, lambda i, j: sp.diff(L3, ed[i], e[j]))
    coupling_force = -(jac * ed - sp.Matrix([sp.diff(L3, q) for q in e])).applyfunc(sp.expand)
    # Newton tangents of the coupling force (dsfem.dynamics.implicit). ∂f_c/∂e vanishes identically: L3
    # is linear in θy, so ∂L3/∂e and (∂²L3/∂ė∂e) ė depend on ė alone; only ∂f_c/∂ė is a kernel
    if coupling_force.jacobian(e).applyfunc(sp.expand) != sp.zeros(12, 12):
        raise AssertionError("coupling force depends on e: a state tangent kernel is needed")
    coupling_force_tangent_rate = coupling_force.jacobian(ed).applyfunc(sp.expand)

    Nf = shape_functions()
    d = Nf["d"]
    up = (d(Nf["u"]) * e)[0, 0]
    s = (d(Nf["v"]) * e)[0, 0] ** 2 + (d(Nf["w"]) * e)[0, 0] ** 2
    U_nl = integrate_element(sp.Rational(1, 2) * E * A * up * s + sp.Rational(1, 8) * E * A * s**2)
    axial_bending_force = sp.Matrix([sp.expand(sp.diff(U_nl, q)) for q in e])
    axial_bending_tangent = sp.Matrix(12, 12, lambda i, j: sp.diff(axial_bending_force[i], e[j]))
    return {
        "L3": L3,
        "mass_coupling": mass_coupling,
        "coupling_force": coupling_force,
        "coupling_force_tangent_rate": coupling_force_tangent_rate,
        "axial_bending_energy": U_nl,
        "axial_bending_force": axial_bending_force,
        "axial_bending_tangent": axial_bending_tangent,
    }
