"""Symbolic derivation of the node-to-wall contact law and the lateral gravity load
(docs/theory/borehole.md).

    lateral_load_unit()     consistent nodal load of a unit lateral load per unit length along v
                            (the low side of an inclined hole), an element kernel
    contact_law()           the generalised contact force on one node's (v, w, φ, u), its elastic
                            energy, and its tangents with respect to (v, w, φ, u) and their rates

Contact law, one node against a circular wall around the hole axis:
  r = √(v² + w²), n = (v, w)/r outward, penetration δ = r − r_c (r_c the radial clearance).
  Normal force N(δ, ṙ) = N_el(δ) + c H(δ) ṙ while δ > 0, clipped at 0 (the wall only pushes),
  N_el the penalty k δ with a quadratic onset over the width s (C¹, so Newton works):
      N_el = k δ²/(2s) for 0 < δ < s,   k (δ − s/2) for δ ≥ s;   H = N_el′/k.
  Sliding velocity of the contact point (the material point of the surface at R n) on the wall,
  two components: along the hole s_a = u̇ + V (V the reference's own axial speed: the rate of
  penetration where the string's reference advances with it, 0 otherwise) and around it
  s_t = t·(v̇, ẇ) + R(Ω + φ̇), t = e_x × n = (−n_w, n_v).
  Friction against the whole sliding velocity s = (s_a, s_t), magnitude |s|:
      F = −μ(|s|) N tanh(|s|/v_reg) s/|s|,   μ(|s|) = μk + (μs − μk) exp(−|s|²/v_s²)
  (regularised Coulomb with a static coefficient μs below the speed v_s and the kinetic μk above
  it). |s| is √(s_a² + s_t² + ε²) with ε = 1e-9 v_reg, so that the law is smooth through s = 0
  (tanh(x)/x is) and, with no axial sliding and μs = μk, equals the one-coefficient law
  −μ N tanh(s_t/v_reg) to a relative 1e-18.
  Generalised forces by virtual work: Q = −N ∂r/∂q + F_t ∂s_t/∂q̇ + F_a ∂s_a/∂q̇ (the torque
  F_t R on φ, the axial drag F_a on u). The elastic part of −N ∂r/∂q is −∂E/∂q with E = ∫N_el dδ.

This module never imports the runtime package; the runtime calls the kernel only for nodes with
r > r_c (out of contact the force is exactly zero), so the kernels may divide by r.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

import symbolic as S

# contact properties, in the order of the flat `props` array of the contact kernels
k_c, c_c, mu_w, v_reg, r_c, R_out, s_on = sp.symbols(
    "stiffness damping friction regularisation_speed clearance outer_radius onset_width", positive=True)
Omega = sp.Symbol("Omega", real=True)  # table speed, rad/s (0 for the string at rest)
# appended after the one-coefficient law's, so its props keep their positions: the static
# coefficient μs (>= friction, the kinetic μk), the speed v_s below which it holds, and the
# reference's axial speed V (m/s)
mu_s, v_s = sp.symbols("static_friction static_speed", positive=True)
V_ax = sp.Symbol("axial_speed", real=True)
CONTACT_PROPS = (k_c, c_c, mu_w, v_reg, r_c, R_out, s_on, Omega, mu_s, v_s, V_ax)
CONTACT_PROP_NAMES = tuple(str(x) for x in CONTACT_PROPS)

# u last, so v, w, φ keep their positions
CONTACT_DOF_NAMES = ("v", "w", "phi", "u")
q = sp.Matrix(sp.symbols("q_v q_w q_phi q_u", real=True))
qd = sp.Matrix(sp.symbols("qd_v qd_w qd_phi qd_u", real=True))
#: ε/v_reg of the sliding speed's floor √(s_a² + s_t² + ε²)
SPEED_FLOOR = sp.Rational(1, 10**9)


@lru_cache(maxsize=None)
def lateral_load_unit():
    """∫ N_vᵀ dx over the element: a unit load per unit length along +v (12-vector)."""
    return S.integrate_matrix(S.shape_functions()["v"].T)


@lru_cache(maxsize=None)
def contact_law():
    v, w, _phi, _u = q
    vd, wd, phid, ud = qd
    r = sp.sqrt(v**2 + w**2)
    n = sp.Matrix([v / r, w / r])
    t = sp.Matrix([-n[1], n[0]])
    delta = r - r_c
    rdot = sum(sp.diff(r, q[i]) * qd[i] for i in range(len(q)))
    ramp = (delta < s_on)  # inside the onset band
    N_el = sp.Piecewise((k_c * delta**2 / (2 * s_on), ramp), (k_c * (delta - s_on / 2), True))
    H = sp.Piecewise((delta / s_on, ramp), (1, True))
    energy_el = sp.Piecewise((0, delta <= 0), (k_c * delta**3 / (6 * s_on), ramp),
                             (k_c * (delta**2 / 2 - s_on * delta / 2 + s_on**2 / 6), True))
    N_raw = N_el + c_c * H * rdot
    N = sp.Piecewise((0, delta <= 0), (0, N_raw <= 0), (N_raw, True))
    v_t = (t.T * sp.Matrix([vd, wd]))[0, 0] + R_out * (Omega + phid)
    v_a = ud + V_ax
    speed2 = v_a**2 + v_t**2
    speed = sp.sqrt(speed2 + (SPEED_FLOOR * v_reg)**2)
    mu = mu_w + (mu_s - mu_w) * sp.exp(-speed2 / v_s**2)
    along = -mu * N * sp.tanh(speed / v_reg) / speed  # F = along · s
    F_t, F_a = along * v_t, along * v_a
    force = sp.Matrix([-N * sp.diff(r, q[i]) + F_t * sp.diff(v_t, qd[i]) + F_a * sp.diff(v_a, qd[i])
                       for i in range(len(q))])
    stiffness = force.jacobian(q)
    damping = force.jacobian(qd)
    return {
        "radius": r,
        "normal_force": N,
        "sliding_speed": v_t,
        "axial_sliding_speed": v_a,
        "friction_coefficient": mu,
        "energy": energy_el,
        "force": force,
        "stiffness": stiffness,  # ∂Q/∂q (the residual's tangent is −this)
        "damping": damping,      # ∂Q/∂q̇
    }
