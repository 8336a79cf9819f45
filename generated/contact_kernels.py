# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# derivation: derive/contact.py, derive/kernels.py
# template:   derive/templates/contact_kernels.py.j2
# inputs sha256: 81052321ade614a03f6decd40322eb8d264068a2e6b299ad0e12ae30fcc831a1
# sympy 1.14.0; 382 operations in 5 kernels
"""Node-to-wall contact of the string in the borehole (docs/theory/borehole.md, derive/contact.py).

Kernel contract: inputs are flat float64 arrays; `props` is ordered as PROP_NAMES, `e` and `ed`
are one node's (v, w, φ) and their rates, ordered as DOF_NAMES. Each kernel writes every entry
of the caller-owned `out` and allocates nothing. Valid for √(v² + w²) > 0; the force is exactly
zero for √(v² + w²) ≤ clearance, so callers skip such nodes.
"""

import math

from numba import njit

PROP_NAMES = ('stiffness', 'damping', 'friction', 'regularisation_speed', 'clearance', 'outer_radius', 'onset_width', 'Omega')
DOF_NAMES = ('v', 'w', 'phi')


@njit(cache=True)
def contact_force(props, e, ed, out):
    """Generalised wall-contact force on (v, w, φ): penalty normal force with damping, regularised Coulomb friction and its torque.

    out: (3,); 54 operations after CSE.
    """
    Omega = props[7]
    clearance = props[4]
    damping = props[1]
    friction = props[2]
    onset_width = props[6]
    outer_radius = props[5]
    q_v = e[0]
    q_w = e[1]
    qd_phi = ed[2]
    qd_v = ed[0]
    qd_w = ed[1]
    regularisation_speed = props[3]
    stiffness = props[0]
    t0 = math.sqrt((q_v*q_v) + (q_w*q_w))
    t1 = clearance - t0
    t2 = -t1
    t3 = (onset_width > t2)
    t4 = (1.0/(onset_width))
    t5 = (0.5)*stiffness*(t2*t2)*t4
    t6 = (1.0/(t0))
    t7 = q_v*t6
    t8 = q_w*t6
    t9 = damping*(qd_v*t7 + qd_w*t8)
    t10 = t2*t4
    t11 = stiffness*(-0.5*onset_width - t1)
    t12 = ((0.0) if (t1 >= 0.0) or (((t10*t9 + t5 <= 0.0)) if t3 else ((t11 + t9 <= 0.0))) else (t9*((t10) if t3 else (1.0)) + ((t5) if t3 else (t11))))
    t13 = t12*t7
    t14 = t12*t8
    t15 = friction*math.tanh((outer_radius*(Omega + qd_phi) - qd_v*t8 + qd_w*t7)/regularisation_speed)
    out[0] = -t13 + t14*t15
    out[1] = -t13*t15 - t14
    out[2] = -outer_radius*t12*t15


@njit(cache=True)
def contact_stiffness(props, e, ed, out):
    """Tangent ∂Q/∂(v, w, φ) of the contact force.

    out: (3, 3); 169 operations after CSE.
    """
    Omega = props[7]
    clearance = props[4]
    damping = props[1]
    friction = props[2]
    onset_width = props[6]
    outer_radius = props[5]
    q_v = e[0]
    q_w = e[1]
    qd_phi = ed[2]
    qd_v = ed[0]
    qd_w = ed[1]
    regularisation_speed = props[3]
    stiffness = props[0]
    t0 = (q_v*q_v)
    t1 = (q_w*q_w)
    t2 = t0 + t1
    t3 = math.sqrt(t2)
    t4 = (1.0/(t3))
    t5 = clearance - t3
    t6 = -t5
    t7 = (onset_width > t6)
    t8 = (1.0/(onset_width))
    t9 = (0.5)*stiffness*(t6*t6)*t8
    t10 = qd_v*t4
    t11 = qd_w*t4
    t12 = damping*(q_v*t10 + q_w*t11)
    t13 = t6*t8
    t14 = stiffness*(-0.5*onset_width - t5)
    t15 = (t5 >= 0.0) or (((t12*t13 + t9 <= 0.0)) if t7 else ((t12 + t14 <= 0.0)))
    t16 = ((t13) if t7 else (1.0))
    t17 = ((0.0) if t15 else (t12*t16 + ((t9) if t7 else (t14))))
    t18 = t17*t4
    t19 = t2**(-1.5)
    t20 = q_v*q_w*t19
    t21 = t17*t20
    t22 = (1.0/(regularisation_speed))
    t23 = math.tanh(t22*(outer_radius*(Omega + qd_phi) + q_v*t11 - q_w*t10))
    t24 = friction*t23
    t25 = t21*t24
    t26 = q_v*t4
    t27 = stiffness*t26
    t28 = qd_w*t20
    t29 = t0*t19
    t30 = damping*t16
    t31 = ((0.0) if t15 else (t12*((t26*t8) if t7 else (0.0)) + t30*(-qd_v*t29 + t10 - t28) + ((t13*t27) if t7 else (t27))))
    t32 = t26*t31
    t33 = qd_v*t20
    t34 = -qd_w*t29 + t11 + t33
    t35 = 1.0 - (t23*t23)
    t36 = t18*t24
    t37 = t1*t19
    t38 = q_w*t4
    t39 = stiffness*t38
    t40 = ((0.0) if t15 else (t12*((t38*t8) if t7 else (0.0)) + t30*(-qd_w*t37 + qd_w*t4 - t33) + ((t13*t39) if t7 else (t39))))
    t41 = t26*t40
    t42 = friction*t22*t35
    t43 = t42*(qd_v*t1*t19 - t10 - t28)
    t44 = t38*t40
    t45 = t34*t42
    t46 = q_v*t18
    t47 = outer_radius*t17
    t48 = outer_radius*t24
    out[0, 0] = friction*q_w*t17*t22*t34*t35*t4 + friction*q_w*t23*t31*t4 + t0*t17*t19 - t18 - t25 - t32
    out[0, 1] = q_w*t18*t43 - t17*t24*t37 + t21 + t24*t44 + t36 - t41
    out[0, 2] = 0.0
    out[1, 0] = friction*t0*t17*t19*t23 + q_v*q_w*t17*t19 - t24*t32 - t31*t38 - t36 - t45*t46
    out[1, 1] = t1*t17*t19 - t18 - t24*t41 + t25 - t43*t46 - t44
    out[1, 2] = 0.0
    out[2, 0] = -t31*t48 - t45*t47
    out[2, 1] = -t40*t48 - t43*t47
    out[2, 2] = 0.0


@njit(cache=True)
def contact_damping(props, e, ed, out):
    """Tangent ∂Q/∂(v̇, ẇ, φ̇) of the contact force.

    out: (3, 3); 103 operations after CSE.
    """
    Omega = props[7]
    clearance = props[4]
    damping = props[1]
    friction = props[2]
    onset_width = props[6]
    outer_radius = props[5]
    q_v = e[0]
    q_w = e[1]
    qd_phi = ed[2]
    qd_v = ed[0]
    qd_w = ed[1]
    regularisation_speed = props[3]
    stiffness = props[0]
    t0 = (q_v*q_v)
    t1 = (q_w*q_w)
    t2 = t0 + t1
    t3 = math.sqrt(t2)
    t4 = clearance - t3
    t5 = -t4
    t6 = (onset_width > t5)
    t7 = (1.0/(onset_width))
    t8 = (0.5)*stiffness*(t5*t5)*t7
    t9 = (1.0/(t3))
    t10 = q_v*t9
    t11 = q_w*t9
    t12 = damping*(qd_v*t10 + qd_w*t11)
    t13 = t5*t7
    t14 = stiffness*(-0.5*onset_width - t4)
    t15 = (t4 >= 0.0) or (((t12*t13 + t8 <= 0.0)) if t6 else ((t12 + t14 <= 0.0)))
    t16 = ((t13) if t6 else (1.0))
    t17 = damping*t16
    t18 = ((0.0) if t15 else (t10*t17))
    t19 = t10*t18
    t20 = (1.0/(regularisation_speed))
    t21 = math.tanh(t20*(outer_radius*(Omega + qd_phi) - qd_v*t11 + qd_w*t10))
    t22 = (1.0/(t2))
    t23 = 1.0 - (t21*t21)
    t24 = ((0.0) if t15 else (t12*t16 + ((t8) if t6 else (t14))))
    t25 = friction*t20*t23*t24
    t26 = t22*t25
    t27 = ((0.0) if t15 else (t11*t17))
    t28 = t10*t27
    t29 = t11*t27
    t30 = friction*t21
    t31 = outer_radius*t25
    t32 = t11*t31
    t33 = t10*t31
    t34 = outer_radius*t30
    out[0, 0] = friction*q_w*t18*t21*t9 - t1*t26 - t19
    out[0, 1] = q_v*q_w*t26 - t28 + t29*t30
    out[0, 2] = t32
    out[1, 0] = friction*q_v*q_w*t20*t22*t23*t24 - t11*t18 - t19*t30
    out[1, 1] = -t0*t26 - t28*t30 - t29
    out[1, 2] = -t33
    out[2, 0] = -t18*t34 + t32
    out[2, 1] = -t27*t34 - t33
    out[2, 2] = -(outer_radius*outer_radius)*t25


@njit(cache=True)
def contact_energy(props, e, out):
    """Elastic energy of the penalty normal force, ∫N_el dδ.

    out: (1,); 21 operations after CSE.
    """
    clearance = props[4]
    onset_width = props[6]
    q_v = e[0]
    q_w = e[1]
    stiffness = props[0]
    t0 = clearance - math.sqrt((q_v*q_v) + (q_w*q_w))
    t1 = -t0
    out[0] = ((0.0) if (t0 >= 0.0) else ((0.16666666666666666)*stiffness*(t1*t1*t1)/onset_width) if (onset_width > t1) else (stiffness*((0.16666666666666666)*(onset_width*onset_width) - 0.5*onset_width*t1 + (0.5)*(t1*t1))))


@njit(cache=True)
def contact_normal_force(props, e, ed, out):
    """Normal force N ≥ 0 (the side force of this node).

    out: (1,); 35 operations after CSE.
    """
    clearance = props[4]
    damping = props[1]
    onset_width = props[6]
    q_v = e[0]
    q_w = e[1]
    qd_v = ed[0]
    qd_w = ed[1]
    stiffness = props[0]
    t0 = math.sqrt((q_v*q_v) + (q_w*q_w))
    t1 = clearance - t0
    t2 = -t1
    t3 = (onset_width > t2)
    t4 = (1.0/(onset_width))
    t5 = (0.5)*stiffness*(t2*t2)*t4
    t6 = (1.0/(t0))
    t7 = damping*(q_v*qd_v*t6 + q_w*qd_w*t6)
    t8 = t2*t4
    t9 = stiffness*(-0.5*onset_width - t1)
    out[0] = ((0.0) if (t1 >= 0.0) or (((t5 + t7*t8 <= 0.0)) if t3 else ((t7 + t9 <= 0.0))) else (t7*((t8) if t3 else (1.0)) + ((t5) if t3 else (t9))))
