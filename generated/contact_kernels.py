# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# derivation: derive/contact.py, derive/kernels.py
# template:   derive/templates/contact_kernels.py.j2
# inputs sha256: a32638cbe081374dc7a2cda0acf9f50361ac8e74125bcadaf55b1fc1ca6a6db9
# sympy 1.14.0; 685 operations in 5 kernels
"""Node-to-wall contact of the string in the borehole (docs/theory/borehole.md, derive/contact.py).

Kernel contract: inputs are flat float64 arrays; `props` is ordered as PROP_NAMES, `e` and `ed`
are one node's (v, w, φ, u) and their rates, ordered as DOF_NAMES. Each kernel writes every entry
of the caller-owned `out` and allocates nothing. Valid for √(v² + w²) > 0; the force is exactly
zero for √(v² + w²) ≤ clearance, so callers skip such nodes.
"""

import math

from numba import njit

PROP_NAMES = ('stiffness', 'damping', 'friction', 'regularisation_speed', 'clearance', 'outer_radius', 'onset_width', 'Omega', 'static_friction', 'static_speed', 'axial_speed')
DOF_NAMES = ('v', 'w', 'phi', 'u')


@njit(cache=True)
def contact_force(props, e, ed, out):
    """Generalised wall-contact force on (v, w, φ, u): penalty normal force with damping, regularised static/kinetic friction against the whole sliding velocity, its torque and its axial drag.

    out: (4,); 73 operations after CSE.
    """
    Omega = props[7]
    axial_speed = props[10]
    clearance = props[4]
    damping = props[1]
    friction = props[2]
    onset_width = props[6]
    outer_radius = props[5]
    q_v = e[0]
    q_w = e[1]
    qd_phi = ed[2]
    qd_u = ed[3]
    qd_v = ed[0]
    qd_w = ed[1]
    regularisation_speed = props[3]
    static_friction = props[8]
    static_speed = props[9]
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
    t15 = outer_radius*(Omega + qd_phi) - qd_v*t8 + qd_w*t7
    t16 = axial_speed + qd_u
    t17 = (t15*t15) + (t16*t16)
    t18 = math.sqrt((1e-18)*(regularisation_speed*regularisation_speed) + t17)
    t19 = (-friction - (-friction + static_friction)*math.exp(-t17/(static_speed*static_speed)))*math.tanh(t18/regularisation_speed)/t18
    t20 = t15*t19
    t21 = t12*t19
    out[0] = -t13 - t14*t20
    out[1] = t13*t20 - t14
    out[2] = outer_radius*t15*t21
    out[3] = t16*t21


@njit(cache=True)
def contact_stiffness(props, e, ed, out):
    """Tangent ∂Q/∂(v, w, φ, u) of the contact force.

    out: (4, 4); 282 operations after CSE.
    """
    Omega = props[7]
    axial_speed = props[10]
    clearance = props[4]
    damping = props[1]
    friction = props[2]
    onset_width = props[6]
    outer_radius = props[5]
    q_v = e[0]
    q_w = e[1]
    qd_phi = ed[2]
    qd_u = ed[3]
    qd_v = ed[0]
    qd_w = ed[1]
    regularisation_speed = props[3]
    static_friction = props[8]
    static_speed = props[9]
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
    t20 = q_v*t4
    t21 = stiffness*t20
    t22 = q_v*q_w*t19
    t23 = qd_w*t22
    t24 = t0*t19
    t25 = damping*t16
    t26 = ((0.0) if t15 else (t12*((t20*t8) if t7 else (0.0)) + t25*(-qd_v*t24 + t10 - t23) + ((t13*t21) if t7 else (t21))))
    t27 = t20*t26
    t28 = t17*t22
    t29 = outer_radius*(Omega + qd_phi) + q_v*t11 - q_w*t10
    t30 = axial_speed + qd_u
    t31 = (t29*t29)
    t32 = (t30*t30) + t31
    t33 = (1e-18)*(regularisation_speed*regularisation_speed) + t32
    t34 = math.sqrt(t33)
    t35 = (1.0/(t34))
    t36 = (1.0/(static_speed*static_speed))
    t37 = (-friction + static_friction)*math.exp(-t32*t36)
    t38 = -friction - t37
    t39 = (1.0/(regularisation_speed))
    t40 = math.tanh(t34*t39)
    t41 = t38*t40
    t42 = t35*t41
    t43 = t29*t42
    t44 = -t28*t43
    t45 = qd_v*t22
    t46 = qd_w*t24
    t47 = t42*(t11 + t45 - t46)
    t48 = q_w*t18
    t49 = t31*t48
    t50 = 2.0*t11 + 2.0*t45 - 2.0*t46
    t51 = t35*t36*t37*t40
    t52 = t50*t51
    t53 = t33**(-1.5)
    t54 = (0.5)*t50
    t55 = t38*t39*(1.0 - (t40*t40))/t33
    t56 = t54*t55
    t57 = q_w*t4
    t58 = t26*t57
    t59 = stiffness*t57
    t60 = t1*t19
    t61 = ((0.0) if t15 else (t12*((t57*t8) if t7 else (0.0)) + t25*(qd_w*t4 - qd_w*t60 - t45) + ((t13*t59) if t7 else (t59))))
    t62 = t20*t61
    t63 = t18*t43
    t64 = t42*(qd_v*t1*t19 - t10 - t23)
    t65 = 2.0*qd_v*t1*t19 - 2.0*t10 - 2.0*t23
    t66 = t49*t65
    t67 = (0.5)*t55
    t68 = t57*t61
    t69 = q_v*t18
    t70 = t31*t69
    t71 = t41*t53
    t72 = t54*t71
    t73 = t65*t70
    t74 = (0.5)*t71
    t75 = t65*t74
    t76 = outer_radius*t17
    t77 = t31*t76
    t78 = outer_radius*t43
    t79 = t65*t77
    t80 = t17*t29*t30
    t81 = t30*t42
    t82 = t65*t80
    out[0, 0] = (0.5)*q_w*t17*t31*t38*t4*t40*t50*t53 + t0*t17*t19 - t18 - t27 - t43*t58 - t44 - t47*t48 - t49*t52 - t49*t56
    out[0, 1] = q_v*q_w*t17*t19 + (0.5)*q_w*t17*t31*t38*t4*t40*t53*t65 + t1*t17*t19*t29*t35*t38*t40 - t43*t68 - t48*t64 - t51*t66 - t62 - t63 - t66*t67
    out[0, 2] = 0.0
    out[0, 3] = 0.0
    out[1, 0] = -t17*t24*t43 + t27*t43 + t28 + t47*t69 + t52*t70 + t56*t70 - t58 + t63 - t70*t72
    out[1, 1] = t17*t60 - t18 + t43*t62 + t44 + t51*t73 + t64*t69 + t67*t73 - t68 - t70*t75
    out[1, 2] = 0.0
    out[1, 3] = 0.0
    out[2, 0] = t26*t78 + t47*t76 + t52*t77 + t56*t77 - t72*t77
    out[2, 1] = t51*t79 + t61*t78 + t64*t76 + t67*t79 - t74*t79
    out[2, 2] = 0.0
    out[2, 3] = 0.0
    out[3, 0] = t26*t81 + t52*t80 + t56*t80 - t72*t80
    out[3, 1] = t51*t82 + t61*t81 + t67*t82 - t75*t80
    out[3, 2] = 0.0
    out[3, 3] = 0.0


@njit(cache=True)
def contact_damping(props, e, ed, out):
    """Tangent ∂Q/∂(v̇, ẇ, φ̇, u̇) of the contact force.

    out: (4, 4); 274 operations after CSE.
    """
    Omega = props[7]
    axial_speed = props[10]
    clearance = props[4]
    damping = props[1]
    friction = props[2]
    onset_width = props[6]
    outer_radius = props[5]
    q_v = e[0]
    q_w = e[1]
    qd_phi = ed[2]
    qd_u = ed[3]
    qd_v = ed[0]
    qd_w = ed[1]
    regularisation_speed = props[3]
    static_friction = props[8]
    static_speed = props[9]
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
    t19 = t11*t18
    t20 = outer_radius*(Omega + qd_phi) - qd_v*t11 + qd_w*t10
    t21 = -friction + static_friction
    t22 = (1.0/(static_speed*static_speed))
    t23 = axial_speed + qd_u
    t24 = (t23*t23)
    t25 = (t20*t20)
    t26 = t24 + t25
    t27 = math.exp(-t22*t26)
    t28 = t21*t27
    t29 = -friction - t28
    t30 = (1e-18)*(regularisation_speed*regularisation_speed) + t26
    t31 = math.sqrt(t30)
    t32 = (1.0/(t31))
    t33 = (1.0/(regularisation_speed))
    t34 = math.tanh(t31*t33)
    t35 = t32*t34
    t36 = t29*t35
    t37 = t20*t36
    t38 = (1.0/(t2))
    t39 = ((0.0) if t15 else (t12*t16 + ((t8) if t6 else (t14))))
    t40 = t29*t39
    t41 = t25*t40
    t42 = t30**(-1.5)
    t43 = t34*t42
    t44 = t41*t43
    t45 = (1.0/(t30))
    t46 = 1.0 - (t34*t34)
    t47 = ((0.0) if t15 else (t11*t17))
    t48 = t10*t47
    t49 = t11*t47
    t50 = t35*t40
    t51 = t38*t50
    t52 = q_v*q_w
    t53 = t33*t45*t46
    t54 = t41*t53
    t55 = t38*t54
    t56 = t22*t28*t35*t39
    t57 = 2.0*t56
    t58 = t25*t57
    t59 = t38*t58
    t60 = -q_v*q_w*t25*t29*t34*t38*t39*t42 + t51*t52 + t52*t55 + t52*t59
    t61 = outer_radius*t50
    t62 = outer_radius*t58
    t63 = outer_radius*t54
    t64 = -outer_radius*q_w*t25*t29*t34*t39*t42*t9 + t11*t61 + t11*t62 + t11*t63
    t65 = -2.0*axial_speed - 2.0*qd_u
    t66 = -t23*t40*t43
    t67 = t20*t66
    t68 = t40*t53
    t69 = t20*t23
    t70 = t68*t69
    t71 = t11*t70
    t72 = -outer_radius*t10*t44 + t10*t61 + t10*t62 + t10*t63
    t73 = t56*t65
    t74 = t10*t70
    t75 = (outer_radius*outer_radius)
    t76 = t41*t75
    t77 = outer_radius*t20
    t78 = t23*t77
    t79 = t68*t78
    t80 = t23*t36
    t81 = t57*t69
    t82 = t40*t43
    t83 = t69*t82
    out[0, 0] = 2.0*t1*t21*t22*t25*t27*t32*t34*t38*t39 + t1*t25*t29*t33*t38*t39*t45*t46 + t1*t29*t32*t34*t38*t39 - t1*t38*t44 - t10*t18 - t19*t37
    out[0, 1] = -t37*t49 - t48 - t60
    out[0, 2] = -t64
    out[0, 3] = q_w*t20*t21*t22*t27*t32*t34*t39*t65*t9 - t11*t67 - t71
    out[1, 0] = q_v*t18*t20*t29*t32*t34*t9 - t19 - t60
    out[1, 1] = -t0*t38*t44 + t0*t51 + t0*t55 + t0*t59 + t37*t48 - t49
    out[1, 2] = t72
    out[1, 3] = -t10*t20*t73 + t10*t67 + t74
    out[2, 0] = outer_radius*t18*t20*t29*t32*t34 - t64
    out[2, 1] = outer_radius*t37*t47 + t72
    out[2, 2] = -t43*t76 + t50*t75 + t53*t76 + t58*t75
    out[2, 3] = t66*t77 - t73*t77 + t79
    out[3, 0] = -t11*t81 + t11*t83 + t18*t80 - t71
    out[3, 1] = t10*t81 - t10*t83 + t47*t80 + t74
    out[3, 2] = t57*t78 - t78*t82 + t79
    out[3, 3] = t23*t66 - t23*t73 + t24*t68 + t50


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
