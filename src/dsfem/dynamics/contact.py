"""Mass imbalance in the equations of motion (docs/theory/borehole.md), compiled; the wall contact's
node loops are dsfem.model.borehole.add_contact_forces / add_contact_tangent (statics and
integrators share them).

The contact law is the generated one (derive/contact.py, dsfem.generated.contact_kernels), on
each node with a wall: Q(v, w, φ, v̇, ẇ, φ̇) with its tangents ∂Q/∂q and ∂Q/∂q̇, evaluated only
where the node touches (out of contact Q ≡ 0). The geometry and contact properties per node come
from dsfem.model.borehole.Borehole (``node_props``, ``node_dofs``, ``active``).

Mass imbalance: an eccentric mass mε at a node (kg m) turning with the string at the angle
θ = Ωt + φ (from +Y towards +Z) and the speed ω = Ω + φ̇ pushes the node outwards with
mε ω² (cos θ, sin θ) on (v, w). The tangential part mε ω̇ and the imbalance's own inertia are
left out (second order for a string whose speed changes slowly against ω²).

Newton tangents for the implicit integrator: the residual is r = M ë − f, so its Jacobian
receives −ck ∂f/∂e − cg ∂f/∂ė (ck, cg the scheme's coefficients of the displacement and the
velocity increments).
"""

from __future__ import annotations

import math

from numba import njit


@njit(cache=True)
def add_imbalance_forces(imbalance, node_dofs, omega, t, e, ed, f):
    """f += mε ω² (cos θ, sin θ) on each node's (v, w), θ = Ωt + φ, ω = Ω + φ̇."""
    for node in range(imbalance.shape[0]):
        me = imbalance[node]
        if me == 0.0:
            continue
        dv, dw, dphi = node_dofs[node, 0], node_dofs[node, 1], node_dofs[node, 2]
        angle = omega * t + (e[dphi] if dphi >= 0 else 0.0)
        rate = omega + (ed[dphi] if dphi >= 0 else 0.0)
        force = me * rate * rate
        if dv >= 0:
            f[dv] += force * math.cos(angle)
        if dw >= 0:
            f[dw] += force * math.sin(angle)


@njit(cache=True)
def add_imbalance_tangent(imbalance, node_dofs, omega, t, e, ed, ck, cg, S, p):
    """S −= ck ∂f/∂φ + cg ∂f/∂φ̇ of the imbalance force (columns of the node's φ)."""
    for node in range(imbalance.shape[0]):
        me = imbalance[node]
        dphi = node_dofs[node, 2]
        if me == 0.0 or dphi < 0:
            continue
        angle = omega * t + e[dphi]
        rate = omega + ed[dphi]
        force = me * rate * rate
        c, s_ = math.cos(angle), math.sin(angle)
        # f_v = mε ω² cos θ: ∂/∂φ = −mε ω² sin θ, ∂/∂φ̇ = 2 mε ω cos θ
        # f_w = mε ω² sin θ: ∂/∂φ =  mε ω² cos θ, ∂/∂φ̇ = 2 mε ω sin θ
        for i, d_angle, d_rate in ((node_dofs[node, 0], -force * s_, 2.0 * me * rate * c),
                                   (node_dofs[node, 1], force * c, 2.0 * me * rate * s_)):
            if i >= 0 and abs(i - dphi) <= p:
                S[p + i - dphi, dphi] -= ck * d_angle + cg * d_rate
