"""Audit of the derivation: every step of derive/symbolic.py printed, each followed by checks.

    python derive/audit.py          (what `make audit` runs)

Steps follow docs/theory/kinematics.md and energies.md: the rotation product, the exact angular
velocity and its truncation, the energy densities, the split of the rotational energy, each
element matrix, the state-dependent terms. After each step, PASS/FAIL checks against references
typed in here from the literature (docs/theory/, docs/validation/), not read back from
symbolic.py: symmetry, skewness, positive definiteness at a numeric sample, the rigid-body null
space, textbook matrices in exact
arithmetic. The exit status is 1 if any check fails.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import sympy as sp

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import symbolic as S  # noqa: E402

WIDTH = 110
RESULTS: list[tuple[str, bool]] = []
SHORT = {"u": "u", "v": "v", "w": "w", "theta_y": "θy", "theta_z": "θz", "phi": "φ"}
LABELS = [SHORT[n[:-1]] + n[-1] for n in S.DOF_NAMES]
IX = {n: i for i, n in enumerate(S.DOF_NAMES)}
AXIAL = [IX["u1"], IX["u2"]]
TORSION = [IX["phi1"], IX["phi2"]]
PLANE_VZ = [IX["v1"], IX["theta_z1"], IX["v2"], IX["theta_z2"]]
PLANE_WY = [IX["w1"], IX["theta_y1"], IX["w2"], IX["theta_y2"]]
FLIP = sp.diag(1, -1, 1, -1)  # (w, θy) -> (w, w′): the w-plane textbook matrices are T·K·T
l = S.l


# ----------------------------------------------------------------------------------------------
# printing and checking
# ----------------------------------------------------------------------------------------------
def section(title: str) -> None:
    print("\n" + "=" * WIDTH + f"\n{title}\n" + "=" * WIDTH)


def show(label: str, expr) -> None:
    print(f"\n{label}\n")
    print(sp.pretty(expr, use_unicode=True, num_columns=WIDTH))


_DOTTED = {"thetad_y": "θ̇_y", "thetad_z": "θ̇_z", "psid": "ψ̇", "phid": "φ̇",
           "ud": "u̇", "vd": "v̇", "wd": "ẇ"}


def for_display(expr, trig_short=False):
    """Readable form: θ_y(t) -> θ_y, d/dt θ_y(t) -> θ̇_y, thetad_y -> θ̇_y; optionally cos θ_y -> c_y."""
    t = S.t
    subs = {}
    for name, short in (("theta_y", "y"), ("theta_z", "z"), ("psi", "ψ")):
        f = sp.Function(name, real=True)(t)
        subs[f.diff(t)] = sp.Symbol({"y": "θ̇_y", "z": "θ̇_z", "ψ": "ψ̇"}[short], real=True)
    expr = expr.subs(subs)
    funcs = {sp.Function(n, real=True)(t): sp.Symbol(n, real=True) for n in ("theta_y", "theta_z", "psi")}
    expr = expr.subs(funcs)
    expr = expr.subs({sym: sp.Symbol(_DOTTED[sym.name], real=True)
                      for sym in expr.free_symbols if sym.name in _DOTTED})
    if trig_short:
        trig = {}
        for n, short in (("theta_y", "y"), ("theta_z", "z"), ("psi", "ψ")):
            a = sp.Symbol(n, real=True)
            trig[sp.cos(a)] = sp.Symbol(f"c_{short}")
            trig[sp.sin(a)] = sp.Symbol(f"s_{short}")
        expr = expr.subs(trig)
    return expr


def check(name: str, ok: bool, detail: str = "") -> None:
    ok = bool(ok)
    RESULTS.append((name, ok))
    print(f"  [{'PASS' if ok else 'FAIL'}] {name}" + (f"  ({detail})" if detail else ""))


def is_zero(M) -> bool:
    M = M if isinstance(M, sp.MatrixBase) else sp.Matrix([M])
    return all(sp.expand(x) == 0 for x in M)


def trig_zero(expr, angles) -> bool:
    """Exact zero test for polynomials in sin/cos (sin² -> 1 − cos²), cheaper than simplify."""
    expr = sp.expand(expr).subs({sp.sin(a) ** 2: 1 - sp.cos(a) ** 2 for a in angles})
    return sp.expand(expr) == 0


def pattern(M) -> str:
    """12x12 nonzero pattern with DOF labels ('x' nonzero, '·' zero)."""
    head = "      " + " ".join(f"{lab:>4}" for lab in LABELS)
    rows = [f"{LABELS[i]:>5} " + " ".join(f"{'x' if M[i, j] != 0 else '·':>4}" for j in range(12))
            for i in range(12)]
    return "\n".join([head] + rows)


def show_matrix(name: str, M, rows, cols, factor) -> None:
    """A 4x4 (or 2x2) block, divided by a prefactor, and the full nonzero pattern."""
    blk = (M.extract(rows, cols) / factor).applyfunc(sp.factor)
    print(f"\n{name}: {M.shape[0]}x{M.shape[1]}, block rows ({', '.join(LABELS[i] for i in rows)})"
          f" x cols ({', '.join(LABELS[j] for j in cols)}) =\n")
    print(sp.pretty(sp.UnevaluatedExpr(factor) * sp.UnevaluatedExpr(blk), use_unicode=True,
                    num_columns=WIDTH))
    print(f"\nnonzero pattern of {name}:\n{pattern(M)}")


# ----------------------------------------------------------------------------------------------
# references typed in from docs/validation/index.md and the literature
# ----------------------------------------------------------------------------------------------
def textbook_mass(mass_per_length):  # Euler-Bernoulli consistent mass, (v, v′) coordinates
    return mass_per_length * l / 420 * sp.Matrix([
        [156, 22 * l, 54, -13 * l], [22 * l, 4 * l**2, 13 * l, -3 * l**2],
        [54, 13 * l, 156, -22 * l], [-13 * l, -3 * l**2, -22 * l, 4 * l**2]])


def textbook_bending(EI):
    return EI / l**3 * sp.Matrix([
        [12, 6 * l, -12, 6 * l], [6 * l, 4 * l**2, -6 * l, 2 * l**2],
        [-12, -6 * l, 12, -6 * l], [6 * l, 2 * l**2, -6 * l, 4 * l**2]])


def textbook_slope(c):  # rotary inertia (c = ρI) and constant-tension geometric stiffness (c = P)
    return c / (30 * l) * sp.Matrix([
        [36, 3 * l, -36, 3 * l], [3 * l, 4 * l**2, -3 * l, -l**2],
        [-36, -3 * l, 36, -3 * l], [3 * l, -l**2, -3 * l, 4 * l**2]])


def textbook_rod_stiffness(k):
    return k / l * sp.Matrix([[1, -1], [-1, 1]])


def textbook_rod_mass(m):
    return m * l / 6 * sp.Matrix([[2, 1], [1, 2]])


def nelson_mcvaugh(Ip):
    """Nelson & McVaugh (1976) gyroscopic matrix per unit Ω, (V, W, B, Γ) x 2, convention
    M q̈ + ΩG q̇ + Kq = Q; B = θy = −W′, Γ = θz = V′."""
    L = l
    return Ip / (30 * L) * sp.Matrix([
        [0, 36, -3 * L, 0, 0, -36, -3 * L, 0],
        [-36, 0, 0, -3 * L, 36, 0, 0, -3 * L],
        [3 * L, 0, 0, 4 * L**2, -3 * L, 0, 0, -L**2],
        [0, 3 * L, -4 * L**2, 0, 0, -3 * L, L**2, 0],
        [0, -36, 3 * L, 0, 0, 36, 3 * L, 0],
        [36, 0, 0, 3 * L, -36, 0, 0, 3 * L],
        [3 * L, 0, 0, -L**2, -3 * L, 0, 0, 4 * L**2],
        [0, 3 * L, L**2, 0, 0, -3 * L, -4 * L**2, 0]])


NM_ORDER = [IX[n] for n in ("v1", "w1", "theta_y1", "theta_z1", "v2", "w2", "theta_y2", "theta_z2")]


def rigid_body_modes():
    """Columns: axial, v and w translations, rotation about Z (v = x), about Y (w = −x), torsion."""
    R = sp.zeros(12, 6)
    R[IX["u1"], 0] = R[IX["u2"], 0] = 1
    R[IX["v1"], 1] = R[IX["v2"], 1] = 1
    R[IX["w1"], 2] = R[IX["w2"], 2] = 1
    R[IX["theta_z1"], 3] = R[IX["theta_z2"], 3] = 1
    R[IX["v2"], 3] = l
    R[IX["theta_y1"], 4] = R[IX["theta_y2"], 4] = 1
    R[IX["w2"], 4] = -l
    R[IX["phi1"], 5] = R[IX["phi2"], 5] = 1
    return R


def hermite_slopes(q):
    """v′(ξ), w′(ξ) from nodal values q, with the cubic Hermite slopes written out
    (docs/theory/kinematics.md)."""
    xi = S.xi
    dH = [(-6 * xi + 6 * xi**2) / l, 1 - 4 * xi + 3 * xi**2, (6 * xi - 6 * xi**2) / l, 3 * xi**2 - 2 * xi]
    v_slope = sum(h * q[i] for h, i in zip(dH, PLANE_VZ))
    w_slope = sum(h * qw for h, qw in zip(dH, FLIP * q.extract(PLANE_WY, [0])))  # (w, w′) = (w, −θy)
    return v_slope, w_slope


#: an exact numeric sample (drill collar-like, rational) for definiteness and rank checks
SAMPLE = {S.l: sp.Rational(25, 2), S.rho: 7850, S.A: sp.Rational(363, 10000), S.I: sp.Rational(131, 10**6),
          S.J: sp.Rational(262, 10**6), S.E: 210 * 10**9, S.G: sp.Rational(76923, 1000) * 10**9,
          S.P1: 892000, S.P2: -36000, S.c_ax: 3, S.c_lat: 5, S.c_tor: 7}


# ----------------------------------------------------------------------------------------------
# the steps
# ----------------------------------------------------------------------------------------------
def audit_kinematics():
    section("Kinematics  Rotation of the cross-section: R = Rz(θz) · Ry(θy) · Rx(ψ),  ψ = Ωt + φ")
    w = S.cross_section_angular_velocity()
    t = S.t
    R = w["rotation"]
    th_y, th_z, psi = (sp.Function(n, real=True)(t) for n in ("theta_y", "theta_z", "psi"))
    angles = (th_y, th_z, psi)
    show("R =   (c_y = cos θy, s_y = sin θy, …)", for_display(R, trig_short=True))
    c, s = sp.cos, sp.sin
    Rz = sp.Matrix([[c(th_z), -s(th_z), 0], [s(th_z), c(th_z), 0], [0, 0, 1]])
    Ry = sp.Matrix([[c(th_y), 0, s(th_y)], [0, 1, 0], [-s(th_y), 0, c(th_y)]])
    Rx = sp.Matrix([[1, 0, 0], [0, c(psi), -s(psi)], [0, s(psi), c(psi)]])
    print()
    check("R is the product bending θz, then θy, then spin ψ", is_zero(R - Rz * Ry * Rx))
    check("R is orthogonal: RᵀR = I", all(trig_zero(x, angles) for x in R.T * R - sp.eye(3)))
    check("det R = 1", trig_zero(R.det() - 1, angles))
    eps = sp.Symbol("eps")
    axis = R[:, 0].subs({th_y: eps * th_y, th_z: eps * th_z}).applyfunc(
        lambda x: sp.series(x, eps, 0, 2).removeO().subs(eps, 1))
    check("deformed axis R·eₓ ≈ (1, θz, −θy): θz = v′, θy = −w′",
          is_zero(axis - sp.Matrix([1, th_z, -th_y])))

    section("Kinematics  Angular velocity, body frame: ω = vee(Rᵀ Ṙ)")
    omega = w["omega_exact"]
    show("ω (exact) =", for_display(omega))
    W = R.T * R.diff(t)
    print()
    check("Rᵀ Ṙ is skew", all(trig_zero(x, angles) for x in W + W.T))
    check("ω = vee(Rᵀ Ṙ) recomputed here",
          all(trig_zero(x, angles) for x in omega - sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])))
    dy, dz, dp = th_y.diff(t), th_z.diff(t), psi.diff(t)
    check("ω_x = ψ̇ − sin θy θ̇z (exact)", trig_zero(omega[0] - (dp - s(th_y) * dz), angles))
    check("ω_y² + ω_z² = θ̇y² + cos²θy θ̇z² (exact)",
          trig_zero(omega[1] ** 2 + omega[2] ** 2 - (dy**2 + c(th_y) ** 2 * dz**2), angles))

    a_y, a_z, ad_y, ad_z, pd = w["symbols"]
    show("ω_x truncated to third order in the bending angles and rates =", for_display(w["omega_x"]))
    show("ω_y² + ω_z² truncated to second order =", for_display(w["omega_yz_sq"]))
    print()
    check("ω_x = ψ̇ − θ̇z θy (docs/theory/kinematics.md)",
          is_zero(w["omega_x"] - (pd - ad_z * a_y)))
    check("ω_y² + ω_z² = θ̇y² + θ̇z² (docs/theory/kinematics.md)",
          is_zero(w["omega_yz_sq"] - (ad_y**2 + ad_z**2)))
    # the dropped terms are 4th order: halving the angles and rates divides the error by 16
    vals = {a_y: sp.Rational(3, 10), a_z: sp.Rational(-7, 10), ad_y: sp.Rational(11, 10),
            ad_z: sp.Rational(-13, 10)}

    def err(k):
        sc = {q: v / k for q, v in vals.items()}
        ex = omega.subs({dy: sc[ad_y], dz: sc[ad_z], dp: 5}).subs({th_y: sc[a_y], th_z: sc[a_z], psi: 1})
        return abs(sp.N(ex[0] - w["omega_x"].subs(sc).subs(pd, 5), 40))

    ratio = err(100) / err(200)
    check("truncation error of ω_x is fourth order", abs(ratio - 16) < 0.2, f"error ratio {float(ratio):.3f}")


def audit_energies():
    section("Energies  Energy densities per unit length")
    dens = S.energy_densities()
    show("T =", for_display(dens["T"]))
    show("U =", dens["U"])
    show("V =", dens["V"])
    a_y, a_z, ad_y, ad_z, phid = dens["symbols"]
    r = lambda names: sp.symbols(names, real=True)  # noqa: E731  (the display symbols of symbolic.py)
    ud, vd, wd = r("ud vd wd")
    up, vp, wp, phip, vpp, wpp = r("u' v' w' phi' v'' w''")
    Ip, ID, W, EA = S.rho * S.J, S.rho * S.I, S.Omega, S.E * S.A
    T_ref = (sp.Rational(1, 2) * S.rho * S.A * (ud**2 + vd**2 + wd**2) + ID / 2 * (ad_y**2 + ad_z**2)
             + Ip / 2 * (W + phid) ** 2 - Ip * W * a_y * ad_z - Ip * phid * a_y * ad_z)
    strain = up + (vp**2 + wp**2) / 2
    U_ref = EA / 2 * strain**2 + S.E * S.I / 2 * (vpp**2 + wpp**2) + S.G * S.J / 2 * phip**2
    print()
    check("T = docs/theory/energies.md (rotational part from the derived ω, to cubic order)",
          is_zero(dens["T"] - T_ref))
    check("U = ½EAε² + ½EI(v″²+w″²) + ½GJφ′², ε = u′ + ½(v′²+w′²)",
          is_zero(dens["U"] - U_ref))
    check("½EAε² = ½EAu′² + ½EAu′(v′²+w′²) + ⅛EA(v′²+w′²)²",
          is_zero(EA / 2 * strain**2 - (EA / 2 * up**2 + EA / 2 * up * (vp**2 + wp**2)
                                        + EA / 8 * (vp**2 + wp**2) ** 2)))
    check("V = −ρAgu (x down)", is_zero(dens["V"] + S.rho * S.A * sp.Symbol("g", nonnegative=True) * r("u")))

    section("Energies  Split of the rotational kinetic energy density")
    parts = S.element_matrices()["parts"]
    for name in ("torsion", "rotary", "gyro", "coupling", "constant"):
        show(f"{name}:", for_display(parts[name]))
    expected = {
        "torsion": Ip / 2 * phid**2,
        "rotary": ID / 2 * (ad_y**2 + ad_z**2),
        "gyro": -Ip * W * a_y * ad_z,
        "coupling": -Ip * phid * a_y * ad_z,
        "constant": Ip / 2 * W**2 + Ip * W * phid,
    }
    print()
    for name, want in expected.items():
        check(f"part '{name}' = {sp.sstr(want)}", is_zero(parts[name] - want))
    check("the five parts add up to the derived rotational density",
          is_zero(sum(parts.values()) - dens["rotational"]))


def audit_element_matrices():
    m = S.element_matrices()
    R = rigid_body_modes()
    vz, wy = PLANE_VZ, PLANE_WY
    ext = lambda M, r, c=None: M.extract(r, r if c is None else c)  # noqa: E731

    section("Element matrices (12x12, DOF order " + " ".join(LABELS) + ")")
    M = m["mass_translational"]
    show_matrix("mass_translational Mt", M, vz, vz, S.rho * S.A * l / 420)
    check("Mt symmetric", is_zero(M - M.T))
    check("Mt (v, θz) = ρAl/420·[156, 22l, 54, −13l; …]", is_zero(ext(M, vz) - textbook_mass(S.rho * S.A)))
    check("Mt (w, θy) = T·[same]·T (θy = −w′)",
          is_zero(ext(M, wy) - FLIP * textbook_mass(S.rho * S.A) * FLIP))
    check("Mt axial = ρAl/6·[2, 1; 1, 2]", is_zero(ext(M, AXIAL) - textbook_rod_mass(S.rho * S.A)))
    check("translations carry the element mass ρAl",
          all(is_zero((R[:, k].T * M * R[:, k])[0] - S.rho * S.A * l) for k in range(3)))

    M = m["mass_rotary"]
    show_matrix("mass_rotary Mr", M, vz, vz, S.rho * S.I / (30 * l))
    check("Mr symmetric", is_zero(M - M.T))
    check("Mr (v, θz) = ρI/(30l)·[36, 3l, −36, 3l; …]", is_zero(ext(M, vz) - textbook_slope(S.rho * S.I)))
    check("Mr (w, θy) = T·[same]·T", is_zero(ext(M, wy) - FLIP * textbook_slope(S.rho * S.I) * FLIP))

    M = m["mass_torsional"]
    show_matrix("mass_torsional Mφ", M, TORSION, TORSION, S.rho * S.J * l / 6)
    check("Mφ symmetric", is_zero(M - M.T))
    check("Mφ = ρJl/6·[2, 1; 1, 2]", is_zero(ext(M, TORSION) - textbook_rod_mass(S.rho * S.J)))

    M0 = m["mass_translational"] + m["mass_rotary"] + m["mass_torsional"]
    check("M0 = Mt + Mr + Mφ positive definite at the numeric sample", M0.subs(SAMPLE).is_positive_definite)

    Gm = m["gyroscopic"]
    show_matrix("gyroscopic G (per unit Ω)", Gm, wy, vz, S.rho * S.J / (30 * l))
    check("G skew-symmetric", is_zero(Gm + Gm.T))
    check("G = Nelson & McVaugh (1976), (V, W, B, Γ) order, M q̈ + ΩG q̇ convention, I_p = ρJ",
          is_zero(Gm.extract(NM_ORDER, NM_ORDER) - nelson_mcvaugh(S.rho * S.J)))
    check("rigid precession: r_yᵀ G r_z = I_p l (Euler: M_y = I_p l Ω θ̇z)",
          is_zero((R[:, 4].T * Gm * R[:, 3])[0] - S.rho * S.J * l))

    K = m["stiffness_elastic"]
    show_matrix("stiffness_elastic Ke", K, vz, vz, S.E * S.I / l**3)
    check("Ke symmetric", is_zero(K - K.T))
    check("Ke (v, θz) = EI/l³·[12, 6l, −12, 6l; …]", is_zero(ext(K, vz) - textbook_bending(S.E * S.I)))
    check("Ke (w, θy) = T·[same]·T", is_zero(ext(K, wy) - FLIP * textbook_bending(S.E * S.I) * FLIP))
    check("Ke axial = EA/l·[1, −1; −1, 1]", is_zero(ext(K, AXIAL) - textbook_rod_stiffness(S.E * S.A)))
    check("Ke torsion = GJ/l·[1, −1; −1, 1]", is_zero(ext(K, TORSION) - textbook_rod_stiffness(S.G * S.J)))
    check("Ke annihilates the 6 rigid-body modes", is_zero(K * R))
    check("rank Ke = 6 at the numeric sample (null space = rigid-body modes)",
          K.subs(SAMPLE).rank() == 6 and R.subs(SAMPLE).rank() == 6)

    K = m["stiffness_geometric"]
    show_matrix("stiffness_geometric Kg", K, vz, vz, 1 / (60 * l))
    check("Kg symmetric", is_zero(K - K.T))
    P = sp.Symbol("P", real=True)
    Kc = K.subs({S.P1: P, S.P2: P})
    check("Kg (v, θz), constant P = P/(30l)·[36, 3l, −36, 3l; …]", is_zero(ext(Kc, vz) - textbook_slope(P)))
    check("Kg (w, θy), constant P = T·[same]·T", is_zero(ext(Kc, wy) - FLIP * textbook_slope(P) * FLIP))
    check("Kg annihilates translations", is_zero(K * R[:, :3]))
    xi, e = S.xi, S.e
    v_slope, w_slope = hermite_slopes(e)
    tension = S.P1 * (1 - xi) + S.P2 * xi
    check("Kg, linear P: eᵀKg e = ∫P(x)(v′² + w′²)dx, P = P1(1 − ξ) + P2 ξ",
          is_zero((e.T * K * e)[0]
                  - l * sp.integrate(sp.expand(tension * (v_slope**2 + w_slope**2)), (xi, 0, 1))))
    check("rigid rotation: r_zᵀ Kg r_z = ∫P dx",
          is_zero((R[:, 3].T * K * R[:, 3])[0] - (S.P1 + S.P2) / 2 * l))

    C = m["damping_viscous"]
    show_matrix("damping_viscous C", C, vz, vz, S.c_lat * l / 420)
    check("C symmetric", is_zero(C - C.T))
    check("C lateral = consistent-mass pattern with c_lateral",
          is_zero(ext(C, vz) - textbook_mass(S.c_lat))
          and is_zero(ext(C, wy) - FLIP * textbook_mass(S.c_lat) * FLIP))
    check("C axial, torsion = c·l/6·[2, 1; 1, 2]",
          is_zero(ext(C, AXIAL) - textbook_rod_mass(S.c_ax))
          and is_zero(ext(C, TORSION) - textbook_rod_mass(S.c_tor)))
    check("C positive semidefinite at the numeric sample", C.subs(SAMPLE).is_positive_semidefinite)

    for name, want in (("axial_load_unit", (l / 2, l / 2)),
                       ("prestress_force", (-(S.P1 + S.P2) / 2, (S.P1 + S.P2) / 2))):
        f = m[name]
        show(f"{name} (12-vector, nonzero entries at u1, u2) =", f.T)
        ref = sp.zeros(12, 1)
        ref[IX["u1"]], ref[IX["u2"]] = want
        check(f"{name} = {sp.sstr(want)} at (u1, u2)", is_zero(f - ref))


def audit_state_terms():
    sd = S.state_dependent_terms()
    e, ed = S.e, S.ed
    theta_y_type = {e[IX[n]] for n in ("w1", "theta_y1", "w2", "theta_y2")}

    section("State-dependent terms: torsional-transverse inertia coupling, L3 = −∫ I_p φ̇ θy θ̇z dx")
    Mc = sd["mass_coupling"]
    nz = sum(1 for x in Mc if x != 0)
    print(f"\nmass_coupling Mc = −2Me(e): 12x12, {nz} nonzero entries, {sp.count_ops(Mc)} operations")
    show(f"sample entry Mc[{LABELS[IX['phi1']]}, {LABELS[IX['v2']]}] =", sp.factor(Mc[IX["phi1"], IX["v2"]]))
    print(f"\nnonzero pattern of Mc:\n{pattern(Mc)}")
    print()
    check("Mc symmetric", is_zero(Mc - Mc.T))
    check("Mc depends on the θy-type entries (w1, θy1, w2, θy2) only",
          Mc.free_symbols & set(e) <= theta_y_type)
    check("Mc linear in e (every entry homogeneous of degree 1)",
          all(x == 0 or sp.Poly(x, *sorted(theta_y_type, key=str)).is_homogeneous
              and sp.Poly(x, *sorted(theta_y_type, key=str)).total_degree() == 1 for x in Mc))
    check("L3 = ½ ėᵀ Mc(e) ė", is_zero(sd["L3"] - (ed.T * Mc * ed)[0] / 2))
    f = sd["coupling_force"]
    print(f"\ncoupling_force f(e, ė): 12-vector, {sp.count_ops(f)} operations")
    show(f"sample entry f[{LABELS[IX['phi1']]}] =", sp.factor(f[IX["phi1"]]))
    dMc = sum((Mc.diff(q) * qd for q, qd in zip(e, ed)), sp.zeros(12, 12))
    print()
    check("power balance ėᵀf = −½ ėᵀ(dMc/dt)ė (the coupling creates no energy)",
          is_zero((ed.T * f)[0] + (ed.T * dMc * ed)[0] / 2))
    check("f = −(dMc/dt)ė + ∂L3/∂e (Lagrange)",
          is_zero(f - (-dMc * ed + sp.Matrix([sd["L3"].diff(q) for q in e]))))

    section("State-dependent terms: axial-bending coupling, "
            "U_nl = ∫ ½EA ũ′(v′²+w′²) + ⅛EA(v′²+w′²)² dx")
    U, F, Kt = sd["axial_bending_energy"], sd["axial_bending_force"], sd["axial_bending_tangent"]
    print(f"\naxial_bending_energy: scalar, {sp.count_ops(U)} operations")
    print(f"axial_bending_force: 12-vector, {sp.count_ops(F)} operations")
    print(f"axial_bending_tangent: 12x12, {sp.count_ops(Kt)} operations")
    show(f"sample entry F[{LABELS[IX['u1']]}] =", sp.factor(F[IX["u1"]]))
    print()
    # ũ′ = (u2 − u1)/l, so ∂U_nl/∂u1 = −EA/(2l)·∫(v′² + w′²)dx
    xi = S.xi
    v_slope, w_slope = hermite_slopes(e)
    slopes_sq = l * sp.integrate(sp.expand(v_slope**2 + w_slope**2), (xi, 0, 1))
    check("F[u1] = −EA/(2l)·∫(v′² + w′²)dx", is_zero(F[IX["u1"]] + S.E * S.A / (2 * l) * slopes_sq))
    check("F = ∂U_nl/∂e", is_zero(F - sp.Matrix([U.diff(q) for q in e])))
    check("tangent symmetric", is_zero(Kt - Kt.T))
    check("static tension not counted twice: U_nl has no P1, P2", not ({S.P1, S.P2} & U.free_symbols))
    zero = {q: 0 for q in e}
    check("no force and no tangent at the static state (e = 0)", is_zero(F.subs(zero)) and is_zero(Kt.subs(zero)))
    axial_only = {q: 0 for q in e if q not in (e[IX["u1"]], e[IX["u2"]], e[IX["phi1"]], e[IX["phi2"]])}
    check("pure axial stretch (and twist) without bending: F = 0", is_zero(F.subs(axial_only)))
    eps0 = sp.Symbol("epsilon_0", real=True)
    stretch = dict(zero)
    stretch[e[IX["u2"]]] = eps0 * l
    bend = PLANE_VZ + PLANE_WY
    kg = S.element_matrices()["stiffness_geometric"].subs({S.P1: S.E * S.A * eps0, S.P2: S.E * S.A * eps0})
    check("a dynamic stretch ε0 stiffens bending as a tension EAε0 in Kg",
          is_zero(Kt.subs(stretch).extract(bend, bend) - kg.extract(bend, bend)))


def main() -> int:
    start = time.perf_counter()
    print("dsfem derivation audit (derive/symbolic.py; docs/theory/kinematics.md, energies.md and "
          "docs/validation/index.md)")
    print(f"sympy {sp.__version__}; PROPS = {', '.join(S.PROP_NAMES)}")
    for step in (audit_kinematics, audit_energies, audit_element_matrices, audit_state_terms):
        try:
            step()
        except Exception as exc:  # a broken derivation step is a failed check, not the end of the audit
            check(f"{step.__name__} runs", False, f"{type(exc).__name__}: {exc}")
    failed = [name for name, ok in RESULTS if not ok]
    section(f"{len(RESULTS) - len(failed)} of {len(RESULTS)} checks passed "
            f"in {time.perf_counter() - start:.1f} s")
    for name in failed:
        print(f"  FAIL: {name}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
