# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# derivation: derive/wall.py, derive/kernels.py
# template:   derive/templates/wall_kernels.py.j2
# inputs sha256: a32638cbe081374dc7a2cda0acf9f50361ac8e74125bcadaf55b1fc1ca6a6db9
# sympy 1.14.0; 91 operations in 2 kernels
"""Wall friction of the held-lateral model: static and kinetic coefficients on a node's axial and torsional DOFs (docs/theory/well_dynamics.md, derive/wall.py).

Kernel contract: inputs are flat float64 arrays; `props` is ordered as PROP_NAMES, `ed` holds
one node's rates of the DOFs DOF_NAMES (u̇, φ̇). Each kernel writes every entry of the
caller-owned `out` and allocates nothing. The law is smooth at every rate (derive/wall.py).
"""

import math

from numba import njit

PROP_NAMES = ('normal_force', 'static_friction', 'kinetic_friction', 'contact_radius', 'stribeck_speed', 'regularisation_speed', 'Omega', 'trip_speed')
DOF_NAMES = ('u', 'phi')


@njit(cache=True)
def wall_friction_force(props, ed, out):
    """Wall friction on (u, φ) of a node held on the wall: static and kinetic coefficients against the whole sliding velocity, regularised stick.

    out: (2,); 23 operations after CSE.
    """
    Omega = props[6]
    contact_radius = props[3]
    kinetic_friction = props[2]
    normal_force = props[0]
    qd_phi = ed[1]
    qd_u = ed[0]
    regularisation_speed = props[5]
    static_friction = props[1]
    stribeck_speed = props[4]
    trip_speed = props[7]
    t0 = qd_u + trip_speed
    t1 = (contact_radius*contact_radius)
    t2 = Omega + qd_phi
    t3 = (t0*t0) + t1*(t2*t2)
    t4 = normal_force*(-kinetic_friction - (-kinetic_friction + static_friction)*math.exp(-t3/(stribeck_speed*stribeck_speed)))/math.sqrt((regularisation_speed*regularisation_speed) + t3)
    out[0] = t0*t4
    out[1] = t1*t2*t4


@njit(cache=True)
def wall_friction_damping(props, ed, out):
    """Tangent ∂Q/∂(u̇, φ̇) of the wall friction (2 x 2, row-major).

    out: (2, 2); 68 operations after CSE.
    """
    Omega = props[6]
    contact_radius = props[3]
    kinetic_friction = props[2]
    normal_force = props[0]
    qd_phi = ed[1]
    qd_u = ed[0]
    regularisation_speed = props[5]
    static_friction = props[1]
    stribeck_speed = props[4]
    trip_speed = props[7]
    t0 = qd_u + trip_speed
    t1 = (contact_radius*contact_radius)
    t2 = Omega + qd_phi
    t3 = (t0*t0) + t1*(t2*t2)
    t4 = (regularisation_speed*regularisation_speed) + t3
    t5 = 1.0/math.sqrt(t4)
    t6 = -kinetic_friction + static_friction
    t7 = (1.0/(stribeck_speed*stribeck_speed))
    t8 = math.exp(-t3*t7)
    t9 = t6*t8
    t10 = normal_force*(-kinetic_friction - t9)
    t11 = t10*t5
    t12 = -2.0*qd_u - 2.0*trip_speed
    t13 = normal_force*t5*t7*t9
    t14 = t10/t4**(1.5)
    t15 = -t0*t14
    t16 = 2.0*Omega + 2.0*qd_phi
    t17 = (0.5)*t14
    t18 = t1*t2
    t19 = (contact_radius*contact_radius*contact_radius*contact_radius)*t16*t2
    out[0, 0] = -t0*t12*t13 + t0*t15 + t11
    out[0, 1] = normal_force*t0*t1*t16*t5*t6*t7*t8 - t0*t1*t16*t17
    out[1, 0] = -t12*t13*t18 + t15*t18
    out[1, 1] = t1*t11 + t13*t19 - t17*t19
