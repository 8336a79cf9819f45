"""Symbolic derivation of the held-lateral model's wall friction (docs/theory/well_dynamics.md).

    wall_friction_law()   the friction force on one node's axial and torsional DOFs (u, φ) and its
                          tangent with respect to their rates

One node lying on the wall with the normal force N of the string's static state in the hole
(held: the lateral DOFs do not move, N does not change) at the contact radius r. The contact
point slides along the hole at v_a = v_trip + u̇ (the imposed tripping speed or rate of
penetration, positive down, plus the axial vibration) and around it at v_t = r (Ω + φ̇). Its
sliding speed v = √(v_a² + v_t²). The friction opposes the whole sliding velocity:

    F = −μ(v) N (v_a, v_t) / √(v² + v_reg²),   μ(v) = μk + (μs − μk) exp(−(v / v_s)²)

with μs the static and μk the kinetic coefficient, v_s the Stribeck speed over which μ falls
from μs to μk, v_reg the stick's regularisation speed (below it the force grows linearly with the
speed, μs N v / v_reg: a stiff viscous stick). Every term is smooth in (u̇, φ̇): v enters only as
v², so the kernel never divides by v. Generalised forces by virtual work: Q_u = F_a,
Q_φ = r F_t (the torque about the axis).

This module never imports the runtime package.
"""

from __future__ import annotations

from functools import lru_cache

import sympy as sp

# the wall props of one node, in the order of the flat `props` array of the wall kernels
N_w, mu_s, mu_k, r_w, v_s, v_reg = sp.symbols(
    "normal_force static_friction kinetic_friction contact_radius stribeck_speed "
    "regularisation_speed", positive=True)
Omega, v_trip = sp.symbols("Omega trip_speed", real=True)
WALL_PROPS = (N_w, mu_s, mu_k, r_w, v_s, v_reg, Omega, v_trip)
WALL_PROP_NAMES = tuple(str(x) for x in WALL_PROPS)

WALL_DOF_NAMES = ("u", "phi")
qd = sp.Matrix(sp.symbols("qd_u qd_phi", real=True))


@lru_cache(maxsize=None)
def wall_friction_law():
    ud, phid = qd
    v_a = v_trip + ud
    v_t = r_w * (Omega + phid)
    speed2 = v_a**2 + v_t**2
    mu = mu_k + (mu_s - mu_k) * sp.exp(-speed2 / v_s**2)
    scale = -mu * N_w / sp.sqrt(speed2 + v_reg**2)
    force = sp.Matrix([scale * v_a, scale * v_t * r_w])
    return {
        "sliding_speed_squared": speed2,
        "coefficient": mu,
        "force": force,
        "damping": force.jacobian(qd),  # ∂Q/∂q̇ (the residual's tangent is −this)
    }
