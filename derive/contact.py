"""Symbolic derivation of the node-to-wall contact law and the lateral gravity load
(docs/theory/borehole.md).

    lateral_load_unit()     consistent nodal load of a unit lateral load per unit length along v
                            (the low side of an inclined hole), an element kernel
    contact_law()           the generalised contact force on one node's (v, w, φ), its elastic
                            energy, and its tangents with respect to (v, w, φ) and their rates

Contact law, one node against a circular wall around the hole axis:
  r = √(v² + w²), n = (v, w)/r outward, penetration δ = r − r_c (r_c the radial clearance).
  Normal force N(δ, ṙ) = N_el(δ) + c H(δ) ṙ while δ > 0, clipped at 0 (the wall only pushes),
  N_el the penalty k δ with a quadratic onset over the width s (C¹, so Newton works):
      N_el = k δ²/(2s) for 0 < δ < s,   k (δ − s/2) for δ ≥ s;   H = N_el′/k.
  Sliding speed of the contact point (the material point of the surface at R n), around the
  axis: v_t = t·(v̇, ẇ) + R(Ω + φ̇), t = e_x × n = (−n_w, n_v).
  Friction F_t = −μ N tanh(v_t / v_reg) along t (regularised Coulomb).
  Generalised forces by virtual work: Q = −N ∂r/∂q + F_t ∂v_t/∂q̇ (∂v_t/∂φ̇ = R: the torque
  −μ N R tanh(...) on φ). The elastic part of −N ∂r/∂q is −∂E/∂q with E = ∫N_el dδ.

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
CONTACT_PROPS = (k_c, c_c, mu_w, v_reg, r_c, R_out, s_on, Omega)
CONTACT_PROP_NAMES = tuple(str(x) for x in CONTACT_PROPS)

CONTACT_DOF_NAMES = ("v", "w", "phi")
q = sp.Matrix(sp.symbols("q_v q_w q_phi", real=True))
qd = sp.Matrix(sp.symbols("qd_v qd_w qd_phi", real=True))


@lru_cache(maxsize=None)
def lateral_load_unit():
    """∫ N_vᵀ dx over the element: a unit load per unit length along +v (12-vector)."""
    return S.integrate_matrix(S.shape_functions()["v"].T)


@lru_cache(maxsize=None)
def contact_law():
    v, w, _phi = q
    vd, wd, phid = qd
    r = sp.sqrt(v**2 + w**2)
    n = sp.Matrix([v / r, w / r])
    t = sp.Matrix([-n[1], n[0]])
    delta = r - r_c
    rdot = sum(sp.diff(r, q[i]) * qd[i] for i in range(3))
    ramp = (delta < s_on)  # inside the onset band
    N_el = sp.Piecewise((k_c * delta**2 / (2 * s_on), ramp), (k_c * (delta - s_on / 2), True))
    H = sp.Piecewise((delta / s_on, ramp), (1, True))
    energy_el = sp.Piecewise((0, delta <= 0), (k_c * delta**3 / (6 * s_on), ramp),
                             (k_c * (delta**2 / 2 - s_on * delta / 2 + s_on**2 / 6), True))
    N_raw = N_el + c_c * H * rdot
    N = sp.Piecewise((0, delta <= 0), (0, N_raw <= 0), (N_raw, True))
    v_t = (t.T * sp.Matrix([vd, wd]))[0, 0] + R_out * (Omega + phid)
    F_t = -mu_w * N * sp.tanh(v_t / v_reg)
    force = sp.Matrix([-N * sp.diff(r, q[i]) + F_t * sp.diff(v_t, qd[i]) for i in range(3)])
    stiffness = force.jacobian(q)
    damping = force.jacobian(qd)
    return {
        "radius": r,
        "normal_force": N,
        "sliding_speed": v_t,
        "energy": energy_el,
        "force": force,
        "stiffness": stiffness,  # ∂Q/∂q (the residual's tangent is −this)
        "damping": damping,      # ∂Q/∂q̇
    }
