# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# derivation: derive/symbolic.py, derive/kernels.py
# template:   derive/templates/kernels.py.j2
# inputs sha256: a32638cbe081374dc7a2cda0acf9f50361ac8e74125bcadaf55b1fc1ca6a6db9
# sympy 1.14.0; 2604 operations in 6 kernels
"""State-dependent element terms: inertia coupling and nonlinear axial-bending coupling.

Kernel contract: inputs are flat float64 arrays; `props` is ordered as PROP_NAMES, `e` and `ed`
are the 12 local coordinates (and rates) ordered as DOF_NAMES. Each kernel writes every entry of
the caller-owned `out` and allocates nothing.
"""

from numba import njit

PROP_NAMES = ('l', 'rho', 'A', 'I', 'J', 'E', 'G', 'P1', 'P2', 'c_axial', 'c_lateral', 'c_torsional')
DOF_NAMES = ('u1', 'v1', 'w1', 'theta_y1', 'theta_z1', 'phi1', 'u2', 'v2', 'w2', 'theta_y2', 'theta_z2', 'phi2')

#: (row, column) of the entries of mass_coupling that are not identically zero, row-major
MASS_COUPLING_NONZERO = ((1, 5), (1, 11), (4, 5), (4, 11), (5, 1), (5, 4), (5, 7), (5, 10), (7, 5), (7, 11), (10, 5), (10, 11), (11, 1), (11, 4), (11, 7), (11, 10))


@njit(cache=True)
def mass_coupling(props, e, out):
    """State-dependent mass −2Me(e) of the torsional-transverse inertia coupling.

    out: (12, 12); 46 operations after CSE.
    """
    J = props[4]
    e_theta_y1 = e[3]
    e_theta_y2 = e[9]
    e_w1 = e[2]
    e_w2 = e[8]
    l = props[0]
    rho = props[1]
    t0 = J*rho
    t1 = (0.1)*t0
    t2 = e_theta_y2*t1
    t3 = (1.0/(l))
    t4 = -0.6*J*e_w1*rho*t3 + (0.6)*e_w2*t0*t3
    t5 = t2 + t4
    t6 = e_theta_y1*t1
    t7 = t4 + t6
    t8 = -0.016666666666666666*J*e_theta_y2*l*rho
    t9 = e_w2*t1
    t10 = l*t0
    t11 = e_theta_y1*t10
    t12 = (0.016666666666666666)*t11
    out[0, 0] = 0.0
    out[0, 1] = out[1, 0] = 0.0
    out[0, 2] = out[2, 0] = 0.0
    out[0, 3] = out[3, 0] = 0.0
    out[0, 4] = out[4, 0] = 0.0
    out[0, 5] = out[5, 0] = 0.0
    out[0, 6] = out[6, 0] = 0.0
    out[0, 7] = out[7, 0] = 0.0
    out[0, 8] = out[8, 0] = 0.0
    out[0, 9] = out[9, 0] = 0.0
    out[0, 10] = out[10, 0] = 0.0
    out[0, 11] = out[11, 0] = 0.0
    out[1, 1] = 0.0
    out[1, 2] = out[2, 1] = 0.0
    out[1, 3] = out[3, 1] = 0.0
    out[1, 4] = out[4, 1] = 0.0
    out[1, 5] = out[5, 1] = -t5
    out[1, 6] = out[6, 1] = 0.0
    out[1, 7] = out[7, 1] = 0.0
    out[1, 8] = out[8, 1] = 0.0
    out[1, 9] = out[9, 1] = 0.0
    out[1, 10] = out[10, 1] = 0.0
    out[1, 11] = out[11, 1] = -t7
    out[2, 2] = 0.0
    out[2, 3] = out[3, 2] = 0.0
    out[2, 4] = out[4, 2] = 0.0
    out[2, 5] = out[5, 2] = 0.0
    out[2, 6] = out[6, 2] = 0.0
    out[2, 7] = out[7, 2] = 0.0
    out[2, 8] = out[8, 2] = 0.0
    out[2, 9] = out[9, 2] = 0.0
    out[2, 10] = out[10, 2] = 0.0
    out[2, 11] = out[11, 2] = 0.0
    out[3, 3] = 0.0
    out[3, 4] = out[4, 3] = 0.0
    out[3, 5] = out[5, 3] = 0.0
    out[3, 6] = out[6, 3] = 0.0
    out[3, 7] = out[7, 3] = 0.0
    out[3, 8] = out[8, 3] = 0.0
    out[3, 9] = out[9, 3] = 0.0
    out[3, 10] = out[10, 3] = 0.0
    out[3, 11] = out[11, 3] = 0.0
    out[4, 4] = 0.0
    out[4, 5] = out[5, 4] = -l*t6 - t8
    out[4, 6] = out[6, 4] = 0.0
    out[4, 7] = out[7, 4] = 0.0
    out[4, 8] = out[8, 4] = 0.0
    out[4, 9] = out[9, 4] = 0.0
    out[4, 10] = out[10, 4] = 0.0
    out[4, 11] = out[11, 4] = (0.1)*J*e_w1*rho - 0.03333333333333333*t11 - t8 - t9
    out[5, 5] = 0.0
    out[5, 6] = out[6, 5] = 0.0
    out[5, 7] = out[7, 5] = t5
    out[5, 8] = out[8, 5] = 0.0
    out[5, 9] = out[9, 5] = 0.0
    out[5, 10] = out[10, 5] = -0.03333333333333333*e_theta_y2*t10 + e_w1*t1 + t12 - t9
    out[5, 11] = out[11, 5] = 0.0
    out[6, 6] = 0.0
    out[6, 7] = out[7, 6] = 0.0
    out[6, 8] = out[8, 6] = 0.0
    out[6, 9] = out[9, 6] = 0.0
    out[6, 10] = out[10, 6] = 0.0
    out[6, 11] = out[11, 6] = 0.0
    out[7, 7] = 0.0
    out[7, 8] = out[8, 7] = 0.0
    out[7, 9] = out[9, 7] = 0.0
    out[7, 10] = out[10, 7] = 0.0
    out[7, 11] = out[11, 7] = t7
    out[8, 8] = 0.0
    out[8, 9] = out[9, 8] = 0.0
    out[8, 10] = out[10, 8] = 0.0
    out[8, 11] = out[11, 8] = 0.0
    out[9, 9] = 0.0
    out[9, 10] = out[10, 9] = 0.0
    out[9, 11] = out[11, 9] = 0.0
    out[10, 10] = 0.0
    out[10, 11] = out[11, 10] = -l*t2 + t12
    out[11, 11] = 0.0


@njit(cache=True)
def coupling_force(props, e, ed, out):
    """Velocity-dependent force of the torsional-transverse inertia coupling (right-hand side).

    out: (12,); 156 operations after CSE.
    """
    J = props[4]
    ed_phi1 = ed[5]
    ed_phi2 = ed[11]
    ed_theta_y1 = ed[3]
    ed_theta_y2 = ed[9]
    ed_theta_z1 = ed[4]
    ed_theta_z2 = ed[10]
    ed_v1 = ed[1]
    ed_v2 = ed[7]
    ed_w1 = ed[2]
    ed_w2 = ed[8]
    l = props[0]
    rho = props[1]
    t0 = J*rho
    t1 = (0.1)*t0
    t2 = ed_phi1*t1
    t3 = ed_phi2*t1
    t4 = ed_phi1*t0
    t5 = (0.6)/l
    t6 = ed_w1*t5
    t7 = ed_w2*t5
    t8 = ed_phi2*t0
    t9 = ed_theta_y1*t3 + ed_theta_y2*t2 - t4*t6 + t4*t7 - t6*t8 + t7*t8
    t10 = ed_v1*t5
    t11 = ed_v2*t5
    t12 = ed_theta_z1*t3 + ed_theta_z2*t2 + t10*t4 + t10*t8 - t11*t4 - t11*t8
    t13 = ed_theta_z1*l
    t14 = (0.03333333333333333)*t8
    t15 = ed_theta_y1*l
    t16 = (0.016666666666666666)*l
    t17 = ed_theta_y2*t16
    t18 = ed_theta_y2*t1
    t19 = ed_theta_z2*t1
    t20 = ed_theta_y1*t1
    t21 = ed_theta_y2*t0
    t22 = ed_theta_z2*l
    t23 = (0.03333333333333333)*t22
    t24 = ed_v1*t0
    t25 = ed_v2*t0
    t26 = ed_theta_y1*t0
    t27 = (0.016666666666666666)*t13
    t28 = -ed_theta_z2*t16*t26 - t21*t27 - t24*t6 + t24*t7 + t25*t6 - t25*t7
    t29 = ed_theta_y1*t16
    t30 = ed_theta_z1*t1
    out[0] = 0.0
    out[1] = t9
    out[2] = t12
    out[3] = (0.016666666666666666)*J*ed_phi1*ed_theta_z2*l*rho + (0.016666666666666666)*J*ed_phi2*ed_theta_z2*l*rho + (0.1)*J*ed_phi2*ed_v2*rho - ed_v1*t3 - t13*t14 - t13*t2
    out[4] = -ed_w1*t3 + ed_w2*t3 + t14*t15 + t15*t2 - t17*t4 - t17*t8
    out[5] = ed_v1*t18 - ed_v2*t18 - ed_w1*t19 + ed_w2*t19 + t13*t20 + t21*t23 + t28
    out[6] = 0.0
    out[7] = -t9
    out[8] = -t12
    out[9] = -ed_v1*t2 + ed_v2*t2 - t22*t3 - t23*t4 + t27*t4 + t27*t8
    out[10] = (0.03333333333333333)*J*ed_phi1*ed_theta_y2*l*rho + (0.1)*J*ed_phi1*ed_w2*rho + (0.1)*J*ed_phi2*ed_theta_y2*l*rho - ed_w1*t2 - t29*t4 - t29*t8
    out[11] = ed_v1*t20 - ed_v2*t20 - ed_w1*t30 + ed_w2*t30 + (0.03333333333333333)*t13*t26 + t18*t22 + t28

#: (row, column) of the entries of coupling_force_tangent_rate that are not identically zero, row-major
COUPLING_FORCE_TANGENT_RATE_NONZERO = ((1, 2), (1, 3), (1, 5), (1, 8), (1, 9), (1, 11), (2, 1), (2, 4), (2, 5), (2, 7), (2, 10), (2, 11), (3, 1), (3, 4), (3, 5), (3, 7), (3, 10), (3, 11), (4, 2), (4, 3), (4, 5), (4, 8), (4, 9), (4, 11), (5, 1), (5, 2), (5, 3), (5, 4), (5, 7), (5, 8), (5, 9), (5, 10), (7, 2), (7, 3), (7, 5), (7, 8), (7, 9), (7, 11), (8, 1), (8, 4), (8, 5), (8, 7), (8, 10), (8, 11), (9, 1), (9, 4), (9, 5), (9, 7), (9, 10), (9, 11), (10, 2), (10, 3), (10, 5), (10, 8), (10, 9), (10, 11), (11, 1), (11, 2), (11, 3), (11, 4), (11, 7), (11, 8), (11, 9), (11, 10))


@njit(cache=True)
def coupling_force_tangent_rate(props, e, ed, out):
    """Newton tangent ∂f_c/∂ė of the inertia-coupling force (dsfem.dynamics.implicit); ∂f_c/∂e ≡ 0.

    out: (12, 12); 102 operations after CSE.
    """
    J = props[4]
    ed_phi1 = ed[5]
    ed_phi2 = ed[11]
    ed_theta_y1 = ed[3]
    ed_theta_y2 = ed[9]
    ed_theta_z1 = ed[4]
    ed_theta_z2 = ed[10]
    ed_v1 = ed[1]
    ed_v2 = ed[7]
    ed_w1 = ed[2]
    ed_w2 = ed[8]
    l = props[0]
    rho = props[1]
    t0 = J*rho
    t1 = ed_phi1*t0
    t2 = (0.6)/l
    t3 = t0*t2
    t4 = ed_phi2*t3 + t1*t2
    t5 = -t4
    t6 = (0.1)*t0
    t7 = ed_phi2*t6
    t8 = -ed_w1*t3 + ed_w2*t3
    t9 = ed_theta_y2*t6 + t8
    t10 = ed_phi1*t6
    t11 = ed_theta_y1*t6
    t12 = t11 + t8
    t13 = ed_theta_z2*t6
    t14 = ed_v1*t3 - ed_v2*t3
    t15 = t13 + t14
    t16 = ed_theta_z1*t6
    t17 = t14 + t16
    t18 = -t7
    t19 = l*t0
    t20 = ed_phi2*t19
    t21 = l*t10 + (0.03333333333333333)*t20
    t22 = -0.016666666666666666*J*ed_theta_z2*l*rho
    t23 = l*t16 + t22
    t24 = l*t1
    t25 = (0.016666666666666666)*t20 + (0.016666666666666666)*t24
    t26 = ed_v1*t6
    t27 = ed_v2*t6
    t28 = (0.03333333333333333)*t19
    t29 = ed_theta_z1*t28 + t22 + t26 - t27
    t30 = (0.016666666666666666)*t19
    t31 = -ed_theta_y2*t30
    t32 = l*t11 + t31
    t33 = -t25
    t34 = ed_w1*t6
    t35 = ed_theta_y1*t28 + ed_w2*t6 + t31 - t34
    t36 = -t15
    t37 = -t9
    t38 = ed_theta_z1*t30
    t39 = -0.03333333333333333*J*ed_theta_z2*l*rho - t26 + t27 + t38
    t40 = ed_theta_y1*t30
    t41 = (0.03333333333333333)*J*ed_theta_y2*l*rho + (0.1)*J*ed_w2*rho - t34 - t40
    t42 = -t10
    t43 = -t12
    t44 = -t17
    t45 = l*t7 + (0.03333333333333333)*t24
    t46 = -l*t13 + t38
    t47 = (0.1)*J*ed_theta_y2*l*rho - t40
    out[0, 0] = 0.0
    out[0, 1] = 0.0
    out[0, 2] = 0.0
    out[0, 3] = 0.0
    out[0, 4] = 0.0
    out[0, 5] = 0.0
    out[0, 6] = 0.0
    out[0, 7] = 0.0
    out[0, 8] = 0.0
    out[0, 9] = 0.0
    out[0, 10] = 0.0
    out[0, 11] = 0.0
    out[1, 0] = 0.0
    out[1, 1] = 0.0
    out[1, 2] = t5
    out[1, 3] = t7
    out[1, 4] = 0.0
    out[1, 5] = t9
    out[1, 6] = 0.0
    out[1, 7] = 0.0
    out[1, 8] = t4
    out[1, 9] = t10
    out[1, 10] = 0.0
    out[1, 11] = t12
    out[2, 0] = 0.0
    out[2, 1] = t4
    out[2, 2] = 0.0
    out[2, 3] = 0.0
    out[2, 4] = t7
    out[2, 5] = t15
    out[2, 6] = 0.0
    out[2, 7] = t5
    out[2, 8] = 0.0
    out[2, 9] = 0.0
    out[2, 10] = t10
    out[2, 11] = t17
    out[3, 0] = 0.0
    out[3, 1] = t18
    out[3, 2] = 0.0
    out[3, 3] = 0.0
    out[3, 4] = -t21
    out[3, 5] = -t23
    out[3, 6] = 0.0
    out[3, 7] = t7
    out[3, 8] = 0.0
    out[3, 9] = 0.0
    out[3, 10] = t25
    out[3, 11] = -t29
    out[4, 0] = 0.0
    out[4, 1] = 0.0
    out[4, 2] = t18
    out[4, 3] = t21
    out[4, 4] = 0.0
    out[4, 5] = t32
    out[4, 6] = 0.0
    out[4, 7] = 0.0
    out[4, 8] = t7
    out[4, 9] = t33
    out[4, 10] = 0.0
    out[4, 11] = t35
    out[5, 0] = 0.0
    out[5, 1] = t9
    out[5, 2] = t36
    out[5, 3] = t23
    out[5, 4] = t32
    out[5, 5] = 0.0
    out[5, 6] = 0.0
    out[5, 7] = t37
    out[5, 8] = t15
    out[5, 9] = -t39
    out[5, 10] = t41
    out[5, 11] = 0.0
    out[6, 0] = 0.0
    out[6, 1] = 0.0
    out[6, 2] = 0.0
    out[6, 3] = 0.0
    out[6, 4] = 0.0
    out[6, 5] = 0.0
    out[6, 6] = 0.0
    out[6, 7] = 0.0
    out[6, 8] = 0.0
    out[6, 9] = 0.0
    out[6, 10] = 0.0
    out[6, 11] = 0.0
    out[7, 0] = 0.0
    out[7, 1] = 0.0
    out[7, 2] = t4
    out[7, 3] = t18
    out[7, 4] = 0.0
    out[7, 5] = t37
    out[7, 6] = 0.0
    out[7, 7] = 0.0
    out[7, 8] = t5
    out[7, 9] = t42
    out[7, 10] = 0.0
    out[7, 11] = t43
    out[8, 0] = 0.0
    out[8, 1] = t5
    out[8, 2] = 0.0
    out[8, 3] = 0.0
    out[8, 4] = t18
    out[8, 5] = t36
    out[8, 6] = 0.0
    out[8, 7] = t4
    out[8, 8] = 0.0
    out[8, 9] = 0.0
    out[8, 10] = t42
    out[8, 11] = t44
    out[9, 0] = 0.0
    out[9, 1] = t42
    out[9, 2] = 0.0
    out[9, 3] = 0.0
    out[9, 4] = t25
    out[9, 5] = t39
    out[9, 6] = 0.0
    out[9, 7] = t10
    out[9, 8] = 0.0
    out[9, 9] = 0.0
    out[9, 10] = -t45
    out[9, 11] = t46
    out[10, 0] = 0.0
    out[10, 1] = 0.0
    out[10, 2] = t42
    out[10, 3] = t33
    out[10, 4] = 0.0
    out[10, 5] = t41
    out[10, 6] = 0.0
    out[10, 7] = 0.0
    out[10, 8] = t10
    out[10, 9] = t45
    out[10, 10] = 0.0
    out[10, 11] = t47
    out[11, 0] = 0.0
    out[11, 1] = t12
    out[11, 2] = t44
    out[11, 3] = t29
    out[11, 4] = t35
    out[11, 5] = 0.0
    out[11, 6] = 0.0
    out[11, 7] = t43
    out[11, 8] = t17
    out[11, 9] = -t46
    out[11, 10] = t47
    out[11, 11] = 0.0


@njit(cache=True)
def axial_bending_energy(props, e, out):
    """Nonlinear axial-bending strain energy ∫½EAũ′(v′²+w′²)+⅛EA(v′²+w′²)² dx.

    out: (1,); 556 operations after CSE.
    """
    A = props[2]
    E = props[5]
    e_theta_y1 = e[3]
    e_theta_y2 = e[9]
    e_theta_z1 = e[4]
    e_theta_z2 = e[10]
    e_u1 = e[0]
    e_u2 = e[6]
    e_v1 = e[1]
    e_v2 = e[7]
    e_w1 = e[2]
    e_w2 = e[8]
    l = props[0]
    t0 = e_theta_y1*e_theta_y2
    t1 = A*E
    t2 = (0.03333333333333333)*t1
    t3 = e_u1*t2
    t4 = e_u2*t2
    t5 = e_theta_z1*e_theta_z2
    t6 = (e_theta_y1*e_theta_y1)
    t7 = (0.06666666666666667)*t1
    t8 = e_u1*t7
    t9 = e_u2*t7
    t10 = (e_theta_y1*e_theta_y1*e_theta_y1)
    t11 = (0.0035714285714285713)*t1
    t12 = e_w1*t11
    t13 = e_w2*t11
    t14 = l*t1
    t15 = (0.007142857142857143)*t14
    t16 = (e_theta_y2*e_theta_y2)
    t17 = (e_theta_y2*e_theta_y2*e_theta_y2)
    t18 = (e_theta_z1*e_theta_z1)
    t19 = (e_theta_z1*e_theta_z1*e_theta_z1)
    t20 = e_v1*t11
    t21 = e_v2*t11
    t22 = (e_theta_z2*e_theta_z2)
    t23 = (e_theta_z2*e_theta_z2*e_theta_z2)
    t24 = (0.007142857142857143)*t1
    t25 = t0*t24
    t26 = e_v1*t25
    t27 = e_theta_z1*e_v2
    t28 = e_theta_z2*e_v2
    t29 = e_theta_y1*e_w1
    t30 = t24*t5
    t31 = e_theta_y1*e_w2
    t32 = e_theta_y2*e_w1
    t33 = e_theta_y2*e_w2
    t34 = (0.010714285714285714)*t1
    t35 = t16*t34
    t36 = l*t11
    t37 = e_theta_y1*t12
    t38 = e_theta_y1*t13
    t39 = t34*t6
    t40 = e_theta_z1*t20
    t41 = e_theta_z1*t21
    t42 = e_theta_z2*t20
    t43 = e_theta_z2*t21
    t44 = e_theta_y2*t12
    t45 = e_theta_y2*t13
    t46 = e_theta_z1*t22
    t47 = e_v1*t34
    t48 = e_v2*t34
    t49 = e_theta_z2*t18
    t50 = t1/(l*l*l)
    t51 = (0.2571428571428571)*t50
    t52 = t18*t36
    t53 = t1/l
    t54 = (0.1)*t53
    t55 = e_u1*t54
    t56 = e_u2*t54
    t57 = t36*t6
    t58 = e_v1*t55
    t59 = e_v1*t56
    t60 = e_v1*e_v2
    t61 = t1/(l*l)
    t62 = (1.2)*t61
    t63 = e_u1*t62
    t64 = e_w1*e_w2
    t65 = e_u2*t62
    t66 = (e_w1*e_w1*e_w1)
    t67 = (0.12857142857142856)*t61
    t68 = t66*t67
    t69 = (e_w2*e_w2*e_w2)
    t70 = t67*t69
    t71 = (0.014285714285714285)*t14
    t72 = (0.0011904761904761906)*t14
    t73 = (e_v1*e_v1*e_v1)
    t74 = t67*t73
    t75 = (e_v2*e_v2*e_v2)
    t76 = t67*t75
    t77 = (e_v1*e_v1)
    t78 = (0.6)*t61
    t79 = e_u1*t78
    t80 = (e_v2*e_v2)
    t81 = (e_w1*e_w1)
    t82 = (e_w2*e_w2)
    t83 = e_u2*t78
    t84 = (1.0285714285714285)*t50
    t85 = e_v1*t84
    t86 = e_w1*t84
    t87 = e_theta_z1*e_v1
    t88 = (0.08571428571428572)*t53
    t89 = t87*t88
    t90 = t27*t88
    t91 = (0.2571428571428571)*t61
    t92 = t60*t91
    t93 = e_theta_z2*e_v1
    t94 = t88*t93
    t95 = t28*t88
    t96 = t64*t91
    t97 = t29*t67
    t98 = t31*t67
    t99 = (0.38571428571428573)*t61
    t100 = t82*t99
    t101 = t81*t99
    t102 = (0.04285714285714286)*t53
    t103 = t102*t60
    t104 = (0.12857142857142856)*t53
    t105 = t104*t64
    t106 = t32*t67
    t107 = t33*t67
    t108 = t80*t99
    t109 = e_v1*t67
    t110 = e_theta_z1*t109
    t111 = t77*t99
    t112 = t27*t67
    t113 = t104*t60
    t114 = t102*t64
    t115 = e_theta_z2*t109
    t116 = t28*t67
    t117 = e_v2*t85
    t118 = e_w2*t86
    t119 = (0.02142857142857143)*t53
    t120 = t119*t6
    t121 = (0.06428571428571428)*t53
    t122 = t121*t6
    t123 = t119*t16
    t124 = t121*t16
    t125 = t121*t18
    t126 = t119*t18
    t127 = t121*t22
    t128 = t119*t22
    t129 = (1.542857142857143)*t50
    t130 = (0.5142857142857142)*t50
    t131 = t130*t77
    t132 = t130*t80
    out[0] = (e_theta_y1*e_theta_y1*e_theta_y1*e_theta_y1)*t15 - e_theta_y1*t17*t36 - e_theta_y1*t68 + e_theta_y1*t70 + (e_theta_y2*e_theta_y2*e_theta_y2*e_theta_y2)*t15 - e_theta_y2*t10*t36 - e_theta_y2*t68 + e_theta_y2*t70 + (e_theta_z1*e_theta_z1*e_theta_z1*e_theta_z1)*t15 - e_theta_z1*t23*t36 + e_theta_z1*t26 - e_theta_z1*t58 + e_theta_z1*t59 + e_theta_z1*t74 - e_theta_z1*t76 + (e_theta_z2*e_theta_z2*e_theta_z2*e_theta_z2)*t15 - e_theta_z2*t19*t36 + e_theta_z2*t26 - e_theta_z2*t58 + e_theta_z2*t59 + e_theta_z2*t74 - e_theta_z2*t76 + (e_v1*e_v1*e_v1*e_v1)*t51 + (e_v2*e_v2*e_v2*e_v2)*t51 - e_v2*t73*t84 + (e_w1*e_w1*e_w1*e_w1)*t51 + (e_w2*e_w2*e_w2*e_w2)*t51 - e_w2*t66*t84 + (0.004761904761904762)*t0*t14*t5 - t0*t22*t36 + t0*t3 - t0*t4 - t0*t52 + t10*t12 - t10*t13 - t100*t29 - t100*t32 + t101*t31 + t101*t33 - t103*t16 - t103*t6 - t105*t16 - t105*t6 - t106*t77 - t106*t80 + t107*t77 + t107*t80 + t108*t87 + t108*t93 + t110*t81 + t110*t82 - t111*t27 - t111*t28 - t112*t81 - t112*t82 - t113*t18 - t113*t22 - t114*t18 - t114*t22 + t115*t81 + t115*t82 - t116*t81 - t116*t82 - t117*t81 - t117*t82 - t118*t77 - t118*t80 + t12*t17 + t120*t77 + t120*t80 + t122*t81 + t122*t82 + t123*t77 + t123*t80 + t124*t81 + t124*t82 + t125*t77 + t125*t80 + t126*t81 + t126*t82 + t127*t77 + t127*t80 + t128*t81 + t128*t82 + t129*t77*t80 + t129*t81*t82 - t13*t17 + t131*t81 + t131*t82 + t132*t81 + t132*t82 + t16*t18*t72 + t16*t22*t71 - t16*t36*t5 + t16*t40 - t16*t41 - t16*t42 + t16*t43 + t16*t57 - t16*t8 + t16*t9 + t18*t37 - t18*t38 - t18*t44 + t18*t45 + t18*t6*t71 - t18*t8 + t18*t9 - t19*t20 + t19*t21 - t20*t23 + t21*t23 - t22*t37 + t22*t38 + t22*t44 - t22*t45 + t22*t52 + t22*t6*t72 - t22*t8 + t22*t9 - t25*t27 - t25*t28 + t27*t55 - t27*t56 + t27*t96 + t28*t55 - t28*t56 + t28*t96 - t29*t30 - t29*t35 + t29*t55 - t29*t56 - t29*t89 + t29*t90 + t29*t92 + t3*t5 + t30*t31 - t30*t32 + t30*t33 + t31*t35 - t31*t55 + t31*t56 + t31*t89 - t31*t90 - t31*t92 - t32*t39 + t32*t55 - t32*t56 + t32*t92 - t32*t94 + t32*t95 + t33*t39 - t33*t55 + t33*t56 - t33*t92 + t33*t94 - t33*t95 - t4*t5 - t40*t6 + t41*t6 + t42*t6 - t43*t6 + t46*t47 - t46*t48 + t47*t49 - t48*t49 - t5*t57 + (2.057142857142857)*t50*t60*t64 - t6*t8 + t6*t9 + t60*t63 - t60*t65 + t63*t64 - t64*t65 - t69*t86 - t75*t85 - t77*t79 + t77*t83 - t77*t97 + t77*t98 - t79*t80 - t79*t81 - t79*t82 + t80*t83 - t80*t97 + t80*t98 + t81*t83 + t82*t83 - t87*t96 - t93*t96


@njit(cache=True)
def axial_bending_force(props, e, out):
    """Internal force ∂U_nl/∂e of the axial-bending coupling.

    out: (12,); 1033 operations after CSE.
    """
    A = props[2]
    E = props[5]
    e_theta_y1 = e[3]
    e_theta_y2 = e[9]
    e_theta_z1 = e[4]
    e_theta_z2 = e[10]
    e_u1 = e[0]
    e_u2 = e[6]
    e_v1 = e[1]
    e_v2 = e[7]
    e_w1 = e[2]
    e_w2 = e[8]
    l = props[0]
    t0 = (e_theta_y1*e_theta_y1)
    t1 = A*E
    t2 = (0.06666666666666667)*t1
    t3 = (e_theta_y2*e_theta_y2)
    t4 = (e_theta_z1*e_theta_z1)
    t5 = (e_theta_z2*e_theta_z2)
    t6 = (1.0/(l))
    t7 = e_theta_y1*e_w2
    t8 = t1*t6
    t9 = (0.1)*t8
    t10 = e_theta_y2*t9
    t11 = e_v1*t9
    t12 = (1.0/(l*l))
    t13 = (e_v1*e_v1)
    t14 = t1*t12
    t15 = (0.6)*t14
    t16 = (e_v2*e_v2)
    t17 = (e_w1*e_w1)
    t18 = (e_w2*e_w2)
    t19 = -0.03333333333333333*A*E*e_theta_y1*e_theta_y2 - 0.1*A*E*e_theta_y1*e_w1*t6 - 0.1*A*E*e_theta_y2*e_w1*t6 - 0.03333333333333333*A*E*e_theta_z1*e_theta_z2 - 0.1*A*E*e_theta_z1*e_v2*t6 - 0.1*A*E*e_theta_z2*e_v2*t6 - 1.2*A*E*e_v1*e_v2*t12 - 1.2*A*E*e_w1*e_w2*t12 + e_theta_z1*t11 + e_theta_z2*t11 + e_w2*t10 + t0*t2 + t13*t15 + t15*t16 + t15*t17 + t15*t18 + t2*t3 + t2*t4 + t2*t5 + t7*t9
    t20 = (e_theta_z1*e_theta_z1*e_theta_z1)
    t21 = (0.0035714285714285713)*t1
    t22 = t20*t21
    t23 = (e_theta_z2*e_theta_z2*e_theta_z2)
    t24 = t21*t23
    t25 = e_theta_y2*t1
    t26 = (0.007142857142857143)*e_theta_y1
    t27 = e_theta_z1*t26
    t28 = e_theta_z2*t25
    t29 = e_theta_z1*t21
    t30 = t0*t29
    t31 = e_theta_z2*t21
    t32 = t0*t31
    t33 = t29*t3
    t34 = t3*t31
    t35 = (0.010714285714285714)*t1
    t36 = t35*t5
    t37 = e_theta_z1*t36
    t38 = t35*t4
    t39 = e_theta_z2*t38
    t40 = e_theta_z1*e_u1
    t41 = e_u2*t9
    t42 = e_theta_z2*t9
    t43 = (1.2)*t14
    t44 = e_u1*t43
    t45 = e_u2*t43
    t46 = (e_v1*e_v1*e_v1)
    t47 = (1.0/(l*l*l))
    t48 = t1*t47
    t49 = (1.0285714285714285)*t48
    t50 = (e_v2*e_v2*e_v2)
    t51 = e_w1*t8
    t52 = (0.08571428571428572)*t51
    t53 = e_theta_y1*e_theta_z1
    t54 = e_theta_z1*t8
    t55 = (0.08571428571428572)*t7
    t56 = e_theta_y1*e_w1
    t57 = (0.2571428571428571)*t14
    t58 = e_v1*t57
    t59 = e_v2*t57
    t60 = e_theta_y2*e_theta_z2
    t61 = e_w2*t8
    t62 = (0.08571428571428572)*t60
    t63 = e_v1*e_w1
    t64 = e_theta_y2*e_w2
    t65 = e_w1*t59
    t66 = e_theta_z1*t14
    t67 = e_v1*e_v2
    t68 = (0.7714285714285715)*t67
    t69 = (0.2571428571428571)*e_w2
    t70 = e_w1*t69
    t71 = e_theta_z2*t14
    t72 = (2.057142857142857)*t48
    t73 = e_w2*t72
    t74 = e_v2*e_w1
    t75 = e_v1*t8
    t76 = (0.04285714285714286)*t75
    t77 = e_v2*t8
    t78 = (0.04285714285714286)*t77
    t79 = (0.38571428571428573)*t14
    t80 = e_theta_z1*t13
    t81 = t16*t79
    t82 = (0.12857142857142856)*t14
    t83 = e_theta_z1*t82
    t84 = (0.12857142857142856)*t75
    t85 = (0.12857142857142856)*t77
    t86 = e_theta_z2*t13
    t87 = e_theta_z2*t82
    t88 = (3.085714285714286)*t48
    t89 = e_v1*t49
    t90 = e_v2*t13
    t91 = e_v2*t49
    t92 = -e_theta_y2*t57*t63 + e_theta_y2*t65 + e_theta_z1*t41 + e_theta_z1*t81 + e_theta_z2*t81 - e_u1*t42 + e_u2*t42 + e_v1*t16*t88 - e_v1*t44 + e_v1*t45 + e_v2*t44 - e_v2*t45 + t0*t76 - t0*t78 + t17*t83 + t17*t87 + t17*t89 - t17*t91 + t18*t83 + t18*t87 + t18*t89 - t18*t91 - t22 - t24 + t25*t27 + t26*t28 + t3*t76 - t3*t78 - t30 + t32 + t33 - t34 + t37 + t39 + t4*t84 - t4*t85 - t40*t9 + t46*t49 - t49*t50 + t5*t84 - t5*t85 - t52*t53 - t52*t60 + t54*t55 - t56*t58 + t56*t59 + t58*t64 + t58*t7 - t59*t64 - t59*t7 + t61*t62 - t63*t73 - t66*t68 - t66*t70 - t68*t71 - t70*t71 + t73*t74 + t79*t80 + t79*t86 - t88*t90
    t93 = (e_theta_y1*e_theta_y1*e_theta_y1)
    t94 = (e_theta_y2*e_theta_y2*e_theta_y2)
    t95 = t1*t27
    t96 = (0.007142857142857143)*e_theta_z1
    t97 = t3*t35
    t98 = e_theta_y1*t97
    t99 = e_theta_y1*t21
    t100 = t5*t99
    t101 = t0*t35
    t102 = e_theta_y2*t101
    t103 = e_theta_y2*t21
    t104 = t103*t4
    t105 = (e_w1*e_w1*e_w1)
    t106 = (e_w2*e_w2*e_w2)
    t107 = e_theta_z1*e_v1
    t108 = e_theta_z1*e_v2
    t109 = e_w1*t67
    t110 = e_theta_y1*t82
    t111 = e_theta_y1*t79
    t112 = (0.12857142857142856)*t61
    t113 = e_theta_y2*t82
    t114 = e_theta_y2*t79
    t115 = (0.04285714285714286)*t61
    t116 = e_w2*t49
    t117 = e_w2*t17
    t118 = -0.08571428571428572*A*E*e_theta_y1*e_theta_z1*e_v2*t6 - 0.1*A*E*e_theta_y1*e_u1*t6 - 0.2571428571428571*A*E*e_theta_y1*e_v1*e_v2*t12 - 0.7714285714285715*A*E*e_theta_y1*e_w1*e_w2*t12 - 0.0035714285714285713*A*E*e_theta_y1*t4 - 0.08571428571428572*A*E*e_theta_y2*e_theta_z2*e_v2*t6 - 0.1*A*E*e_theta_y2*e_u1*t6 - 0.2571428571428571*A*E*e_theta_y2*e_v1*e_v2*t12 - 0.7714285714285715*A*E*e_theta_y2*e_w1*e_w2*t12 - 0.0035714285714285713*A*E*e_theta_y2*t5 - 0.2571428571428571*A*E*e_theta_z1*e_v1*e_w1*t12 - 0.2571428571428571*A*E*e_theta_z1*e_v2*e_w2*t12 - 0.2571428571428571*A*E*e_theta_z2*e_v1*e_w1*t12 - 0.2571428571428571*A*E*e_theta_z2*e_v2*e_w2*t12 - 1.2*A*E*e_u1*e_w2*t12 - 1.2*A*E*e_u2*e_w1*t12 - 2.057142857142857*A*E*e_v1*e_v2*e_w2*t47 - 0.12857142857142856*A*E*e_w1*t0*t6 - 1.0285714285714285*A*E*e_w1*t13*t47 - 1.0285714285714285*A*E*e_w1*t16*t47 - 3.085714285714286*A*E*e_w1*t18*t47 - 0.12857142857142856*A*E*e_w1*t3*t6 - 0.04285714285714286*A*E*e_w1*t4*t6 - 0.04285714285714286*A*E*e_w1*t5*t6 - 1.0285714285714285*A*E*t105*t47 - 0.0035714285714285713*A*E*t93 - 0.0035714285714285713*A*E*t94 + e_theta_y1*e_u2*t9 + e_theta_z2*t95 + e_u1*e_w1*t43 + e_u2*t10 + e_v1*t69*t71 + e_w1*t108*t57 + e_w2*t107*t57 + e_w2*t45 + t0*t112 + t100 + t102 + t104 + t106*t49 + t109*t72 + t110*t13 + t110*t16 + t111*t17 + t111*t18 + t112*t3 + t113*t13 + t113*t16 + t114*t17 + t114*t18 + t115*t4 + t115*t5 + t116*t13 + t116*t16 + t117*t88 + t28*t96 + (0.08571428571428572)*t53*t75 + t62*t75 + (0.2571428571428571)*t71*t74 + t98
    t119 = e_w1*t97
    t120 = e_w2*t101
    t121 = (0.13333333333333333)*t1
    t122 = e_theta_y1*e_u1
    t123 = (0.03333333333333333)*t1
    t124 = e_theta_y2*t123
    t125 = e_w1*t21
    t126 = t125*t5
    t127 = e_w2*t21
    t128 = t127*t4
    t129 = l*t1
    t130 = (0.02857142857142857)*t129
    t131 = t125*t4
    t132 = t127*t5
    t133 = e_u2*t121
    t134 = e_w1*t101
    t135 = e_w2*t97
    t136 = e_v1*t95
    t137 = (0.007142857142857143)*t28
    t138 = e_v2*t137
    t139 = e_v2*t95
    t140 = t129*t3
    t141 = e_v1*t137
    t142 = t129*t5
    t143 = e_theta_y1*t8
    t144 = (0.04285714285714286)*t143
    t145 = (0.12857142857142856)*t143
    t146 = (0.08571428571428572)*t67
    t147 = (0.08571428571428572)*e_theta_z1
    t148 = t147*t75
    t149 = t147*t77
    t150 = e_theta_z2*t129
    t151 = e_theta_y2*t129
    t152 = e_theta_z2*t151
    t153 = (0.004761904761904762)*t152
    t154 = e_w1*t82
    t155 = (0.02142857142857143)*t25
    t156 = e_u1*t9
    t157 = e_theta_z2*t1
    t158 = e_v2*t26
    t159 = t25*t96
    t160 = t157*t96
    t161 = t157*t26
    t162 = e_w2*t82
    t163 = e_v1*t159 + e_v1*t161 - e_v2*t159 + e_w1*t156 - e_w1*t160 - e_w1*t18*t79 - e_w1*t41 - e_w2*t156 + e_w2*t160 + e_w2*t41 - e_w2*t57*t67 - t105*t82 + t106*t82 + t109*t57 + t117*t79 - t13*t154 + t13*t162 - t154*t16 - t155*t56 + t155*t7 - t157*t158 + t16*t162
    t164 = e_v1*t38
    t165 = e_v2*t36
    t166 = e_u1*t121
    t167 = e_theta_z2*t123
    t168 = e_v1*t21
    t169 = t0*t168
    t170 = e_v2*t21
    t171 = t170*t3
    t172 = t168*t3
    t173 = t0*t170
    t174 = e_v1*t36
    t175 = e_v2*t38
    t176 = t1*t7*t96
    t177 = e_w1*t137
    t178 = e_w1*t95
    t179 = e_w2*t137
    t180 = (0.04285714285714286)*t54
    t181 = (0.12857142857142856)*t8
    t182 = (0.2571428571428571)*t67
    t183 = (0.08571428571428572)*t56
    t184 = e_w1*t61
    t185 = e_v2*t82
    t186 = (0.02142857142857143)*t157
    t187 = e_v2*t9
    t188 = e_v1*t82
    t189 = -e_u1*t11 + e_u1*t187 + e_u2*t11 - e_u2*t187 + e_v1*t25*t26 + e_v1*t81 - e_w1*t159 - e_w1*t161 + e_w2*t159 - e_w2*t57*t63 + e_w2*t65 + t107*t186 - t108*t186 + (0.007142857142857143)*t157*t7 - t158*t25 - t17*t185 + t17*t188 - t18*t185 + t18*t188 + t46*t82 - t50*t82 - t79*t90
    t190 = e_u2*t123
    t191 = (0.04285714285714286)*t8
    t192 = e_theta_y2*t191
    t193 = e_theta_y2*t181
    t194 = (0.08571428571428572)*e_theta_z2
    t195 = t194*t75
    t196 = t194*t77
    t197 = (0.004761904761904762)*t53
    t198 = e_theta_z2*t191
    t199 = (0.08571428571428572)*t75
    t200 = e_theta_y2*e_w1
    t201 = (0.08571428571428572)*t77
    out[0] = -t19
    out[1] = t92
    out[2] = -t118
    out[3] = e_theta_y1*t130*t4 + e_theta_y1*t133 + (0.002380952380952381)*e_theta_y1*t142 + e_theta_z1*t153 + e_u1*t124 - e_u2*t124 - e_w1*t148 + e_w1*t149 + e_w2*t148 - e_w2*t149 - l*t102 - l*t103*t5 - l*t104 - l*t21*t94 - t119 - t120 - t121*t122 - t126 - t128 + t13*t144 + t130*t93 + t131 + t132 + t134 + t135 - t136 - t138 + t139 + t140*t26 + t141 - t143*t146 + t144*t16 + t145*t17 + t145*t18 - t150*t27 + t163 - 0.2571428571428571*t51*t7
    out[4] = e_theta_y1*t153 + e_theta_z1*t0*t130 + e_theta_z1*t133 + (0.002380952380952381)*e_theta_z1*t140 - e_theta_z1*t166 + e_u1*t167 - e_u2*t167 - l*t24 - l*t32 - l*t34 - l*t39 + t130*t20 + t142*t96 - t147*t184 - t151*t27 + (0.12857142857142856)*t16*t54 - t164 - t165 - t169 + t17*t180 - t171 + t172 + t173 + t174 + t175 - t176 - t177 + t178 + t179 + t18*t180 + t181*t80 - t182*t54 - t183*t75 + t183*t77 + t189 + t55*t75 - t55*t77
    out[5] = 0.0
    out[6] = t19
    out[7] = -t92
    out[8] = t118
    out[9] = -e_theta_y1*t190 + e_theta_y2*t130*t5 + e_theta_y2*t133 - e_theta_y2*t146*t8 - e_theta_y2*t166 - 0.2571428571428571*e_theta_y2*t184 - e_w1*t195 + e_w1*t196 + e_w2*t195 - e_w2*t196 - l*t100 - l*t21*t93 - l*t4*t99 - l*t98 + (0.007142857142857143)*t0*t151 + t119 + t120 + t122*t123 + t126 + t128 + t13*t192 + t130*t94 - t131 - t132 - t134 - t135 + t136 + t138 - t139 - t141 + t150*t197 + (0.002380952380952381)*t151*t4 - t152*t96 + t16*t192 + t163 + t17*t193 + t18*t193
    out[10] = -e_theta_z1*t190 + e_theta_z2*t130*t3 + e_theta_z2*t133 + e_theta_z2*t16*t181 - e_theta_z2*t166 - e_theta_z2*t182*t8 - l*t22 - l*t30 - l*t33 - l*t37 + (0.002380952380952381)*t0*t150 + t123*t40 + t130*t23 + (0.007142857142857143)*t150*t4 + t151*t197 - t152*t26 + t164 + t165 + t169 + t17*t198 + t171 - t172 - t173 - t174 - t175 + t176 + t177 - t178 - t179 + t18*t198 + t181*t86 - t184*t194 + t189 - t199*t200 + t199*t64 + t200*t201 - t201*t64
    out[11] = 0.0

#: (row, column) of the entries of axial_bending_tangent that are not identically zero, row-major
AXIAL_BENDING_TANGENT_NONZERO = ((0, 1), (0, 2), (0, 3), (0, 4), (0, 7), (0, 8), (0, 9), (0, 10), (1, 0), (1, 1), (1, 2), (1, 3), (1, 4), (1, 6), (1, 7), (1, 8), (1, 9), (1, 10), (2, 0), (2, 1), (2, 2), (2, 3), (2, 4), (2, 6), (2, 7), (2, 8), (2, 9), (2, 10), (3, 0), (3, 1), (3, 2), (3, 3), (3, 4), (3, 6), (3, 7), (3, 8), (3, 9), (3, 10), (4, 0), (4, 1), (4, 2), (4, 3), (4, 4), (4, 6), (4, 7), (4, 8), (4, 9), (4, 10), (6, 1), (6, 2), (6, 3), (6, 4), (6, 7), (6, 8), (6, 9), (6, 10), (7, 0), (7, 1), (7, 2), (7, 3), (7, 4), (7, 6), (7, 7), (7, 8), (7, 9), (7, 10), (8, 0), (8, 1), (8, 2), (8, 3), (8, 4), (8, 6), (8, 7), (8, 8), (8, 9), (8, 10), (9, 0), (9, 1), (9, 2), (9, 3), (9, 4), (9, 6), (9, 7), (9, 8), (9, 9), (9, 10), (10, 0), (10, 1), (10, 2), (10, 3), (10, 4), (10, 6), (10, 7), (10, 8), (10, 9), (10, 10))


@njit(cache=True)
def axial_bending_tangent(props, e, out):
    """Tangent stiffness ∂²U_nl/∂e² of the axial-bending coupling.

    out: (12, 12); 711 operations after CSE.
    """
    A = props[2]
    E = props[5]
    e_theta_y1 = e[3]
    e_theta_y2 = e[9]
    e_theta_z1 = e[4]
    e_theta_z2 = e[10]
    e_u1 = e[0]
    e_u2 = e[6]
    e_v1 = e[1]
    e_v2 = e[7]
    e_w1 = e[2]
    e_w2 = e[8]
    l = props[0]
    t0 = (1.0/(l))
    t1 = (0.1)*t0
    t2 = A*E
    t3 = e_theta_z1*t2
    t4 = t1*t2
    t5 = e_v1*t2
    t6 = (1.0/(l*l))
    t7 = (1.2)*t6
    t8 = -1.2*A*E*e_v2*t6 + e_theta_z2*t4 + t1*t3 + t5*t7
    t9 = -t8
    t10 = t2*t7
    t11 = e_theta_y1*t4 + e_theta_y2*t4 - e_w1*t10 + e_w2*t10
    t12 = (0.13333333333333333)*t2
    t13 = e_w1*t4
    t14 = e_w2*t4
    t15 = -0.03333333333333333*A*E*e_theta_y2 + e_theta_y1*t12 - t13 + t14
    t16 = t1*t5
    t17 = e_v2*t4
    t18 = -0.03333333333333333*A*E*e_theta_z2 + e_theta_z1*t12 + t16 - t17
    t19 = -t11
    t20 = (0.03333333333333333)*t2
    t21 = e_theta_y1*t20 - e_theta_y2*t12 + t13 - t14
    t22 = e_theta_z1*t20 - e_theta_z2*t12 - t16 + t17
    t23 = (e_theta_y1*e_theta_y1)
    t24 = t0*t2
    t25 = (0.04285714285714286)*t24
    t26 = (e_theta_y2*e_theta_y2)
    t27 = (e_theta_z1*e_theta_z1)
    t28 = (0.12857142857142856)*t24
    t29 = (e_theta_z2*e_theta_z2)
    t30 = (e_w1*e_w1)
    t31 = (1.0/(l*l*l))
    t32 = t2*t31
    t33 = (1.0285714285714285)*t32
    t34 = (e_w2*e_w2)
    t35 = (e_v1*e_v1)
    t36 = (3.085714285714286)*t32
    t37 = (e_v2*e_v2)
    t38 = t31*t5
    t39 = e_v2*t38
    t40 = (2.057142857142857)*e_w2
    t41 = e_w1*t32
    t42 = (0.7714285714285715)*t6
    t43 = e_v2*t3
    t44 = e_theta_z2*t2
    t45 = e_v2*t42
    t46 = (0.2571428571428571)*e_w1
    t47 = t2*t6
    t48 = e_theta_y1*t47
    t49 = e_theta_y2*t2
    t50 = t49*t6
    t51 = (0.2571428571428571)*e_w2
    t52 = t42*t5
    t53 = -e_u1*t10 + e_u2*t10
    t54 = e_theta_z1*t52 + e_theta_z2*t52 + t23*t25 + t25*t26 + t27*t28 + t28*t29 + t30*t33 + t33*t34 + t35*t36 + t36*t37 - 6.171428571428572*t39 - t40*t41 - t42*t43 - t44*t45 - t46*t48 - t46*t50 + t48*t51 + t50*t51 + t53
    t55 = (0.08571428571428572)*e_theta_y1
    t56 = t0*t3
    t57 = t5*t6
    t58 = (0.2571428571428571)*t57
    t59 = (0.08571428571428572)*e_theta_y2
    t60 = e_theta_z2*t24
    t61 = t51*t6
    t62 = -0.2571428571428571*A*E*e_theta_y1*e_v2*t6 - 0.2571428571428571*A*E*e_theta_y2*e_v2*t6 - 0.2571428571428571*A*E*e_theta_z1*e_w1*t6 - 0.2571428571428571*A*E*e_theta_z2*e_w1*t6 - 2.057142857142857*A*E*e_v1*e_w1*t31 - 2.057142857142857*A*E*e_v2*e_w2*t31 + e_theta_y1*t58 + e_theta_y2*t58 + (2.057142857142857)*e_v2*t41 + t3*t61 + t38*t40 + t44*t61 + t55*t56 + t59*t60
    t63 = -t62
    t64 = (0.007142857142857143)*e_theta_y1
    t65 = t3*t64
    t66 = (0.007142857142857143)*e_theta_y2
    t67 = t44*t66
    t68 = t24*t55
    t69 = (0.08571428571428572)*t56
    t70 = t0*t5
    t71 = t44*t64
    t72 = t3*t66
    t73 = e_v2*t47
    t74 = -t46*t57 + t46*t73 + t51*t57 - t51*t73 + t71 + t72
    t75 = -e_v2*t68 - e_w1*t69 + e_w2*t69 + t55*t70 - t65 + t67 + t74
    t76 = (0.010714285714285714)*t2
    t77 = t27*t76
    t78 = (0.0035714285714285713)*t2
    t79 = t23*t78
    t80 = t26*t78
    t81 = t29*t76
    t82 = (0.2571428571428571)*t43
    t83 = (0.2571428571428571)*t70
    t84 = t49*t64
    t85 = e_theta_z2*t3
    t86 = (0.02142857142857143)*t85
    t87 = (0.12857142857142856)*t47
    t88 = (0.38571428571428573)*t47
    t89 = -e_u1*t4 + e_u2*t4
    t90 = -e_w2*t46*t47 + t30*t87 + t34*t87 + t35*t88 + t37*t88 - t45*t5 + t84 + t86 + t89
    t91 = e_theta_z1*t83 - e_w1*t68 + e_w2*t68 - t0*t82 - t77 - t79 + t80 + t81 + t90
    t92 = t24*t59
    t93 = (0.08571428571428572)*t60
    t94 = -e_v2*t92 - e_w1*t93 + e_w2*t93 + t59*t70 + t65 - t67 + t74
    t95 = (0.2571428571428571)*e_v2
    t96 = e_theta_z2*t83 - e_w1*t92 + e_w2*t92 - t60*t95 + t77 + t79 - t80 - t81 + t90
    t97 = (0.7714285714285715)*t48
    t98 = t42*t49
    t99 = e_theta_z1*t58 + e_theta_z2*t58 - e_w1*t97 - e_w1*t98 - 6.171428571428572*e_w2*t41 + e_w2*t97 + e_w2*t98 + t23*t28 + t25*t27 + t25*t29 + t26*t28 + t30*t36 + t33*t35 + t33*t37 + t34*t36 - 2.057142857142857*t39 - t44*t6*t95 + t53 - t6*t82
    t100 = t23*t76
    t101 = t27*t78
    t102 = t29*t78
    t103 = t26*t76
    t104 = (0.08571428571428572)*t70
    t105 = (0.007142857142857143)*t85
    t106 = (0.02142857142857143)*e_theta_y1
    t107 = t106*t49
    t108 = -0.2571428571428571*A*E*e_v1*e_v2*t6 - 0.7714285714285715*A*E*e_w1*e_w2*t6 + t105 + t107 + t30*t88 + t34*t88 + t35*t87 + t37*t87 + t89
    t109 = -0.2571428571428571*A*E*e_theta_y1*e_w1*t0 - 0.08571428571428572*A*E*e_theta_z1*e_v2*t0 + e_theta_y1*t24*t51 + e_theta_z1*t104 - t100 - t101 + t102 + t103 + t108
    t110 = -t75
    t111 = -0.2571428571428571*A*E*e_theta_y2*e_w1*t0 - 0.08571428571428572*A*E*e_theta_z2*e_v2*t0 + e_theta_y2*t24*t51 + e_theta_z2*t104 + t100 + t101 - t102 - t103 + t108
    t112 = -t94
    t113 = (0.02142857142857143)*t49
    t114 = e_w1*t113
    t115 = (0.007142857142857143)*e_v2
    t116 = t115*t44
    t117 = l*t2
    t118 = (0.02857142857142857)*t117
    t119 = (0.007142857142857143)*t5
    t120 = e_theta_z2*t119
    t121 = (0.007142857142857143)*t117
    t122 = (0.002380952380952381)*t117
    t123 = (0.08571428571428572)*t117
    t124 = e_w2*t113
    t125 = t106*t2
    t126 = e_w2*t125
    t127 = e_theta_z1*t119
    t128 = t115*t3
    t129 = e_w1*t125
    t130 = -t126 - t127 + t128 + t129
    t131 = e_w2*t24
    t132 = -e_u1*t12 + e_u2*t12
    t133 = -e_v2*t104 - l*t105 - l*t107 - t131*t46 + t132 + t25*t35 + t25*t37 + t28*t30 + t28*t34
    t134 = e_v2*t2
    t135 = t134*t66
    t136 = (0.007142857142857143)*t44
    t137 = e_w1*t136
    t138 = t5*t66
    t139 = e_w2*t136
    t140 = (0.004761904761904762)*l
    t141 = t5*t64
    t142 = (0.007142857142857143)*t3
    t143 = e_w2*t142
    t144 = t134*t64
    t145 = e_w1*t142
    t146 = -t141 - t143 + t144 + t145
    t147 = (0.08571428571428572)*e_v2
    t148 = -e_w1*t104 + e_w1*t147*t24 + e_w2*t104 - l*t71 - l*t72 - t131*t147
    t149 = -0.03333333333333333*A*E*e_u1 + e_u2*t20
    t150 = t114 + t116 - t120 - t124
    t151 = t135 + t137 - t138 - t139
    t152 = (0.004761904761904762)*A*E*e_theta_y1*e_theta_z2*l + (0.004761904761904762)*A*E*e_theta_y2*e_theta_z1*l - l*t65 - l*t67 - t146 - t151
    t153 = (0.02142857142857143)*e_v2
    t154 = t153*t44
    t155 = t2*t66
    t156 = e_w1*t155
    t157 = e_w2*t155
    t158 = (0.02142857142857143)*t5
    t159 = e_theta_z2*t158
    t160 = e_theta_z1*t158
    t161 = t2*t64
    t162 = e_w2*t161
    t163 = e_w1*t161
    t164 = t153*t3
    t165 = -t160 - t162 + t163 + t164
    t166 = -0.08571428571428572*e_w1*t131 - l*t84 - l*t86 + t132 + t25*t30 + t25*t34 + t28*t35 + t28*t37 - t70*t95
    t167 = t154 + t156 - t157 - t159
    out[0, 0] = 0.0
    out[0, 1] = out[1, 0] = t9
    out[0, 2] = out[2, 0] = t11
    out[0, 3] = out[3, 0] = -t15
    out[0, 4] = out[4, 0] = -t18
    out[0, 5] = out[5, 0] = 0.0
    out[0, 6] = out[6, 0] = 0.0
    out[0, 7] = out[7, 0] = t8
    out[0, 8] = out[8, 0] = t19
    out[0, 9] = out[9, 0] = t21
    out[0, 10] = out[10, 0] = t22
    out[0, 11] = out[11, 0] = 0.0
    out[1, 1] = t54
    out[1, 2] = out[2, 1] = t63
    out[1, 3] = out[3, 1] = t75
    out[1, 4] = out[4, 1] = t91
    out[1, 5] = out[5, 1] = 0.0
    out[1, 6] = out[6, 1] = t8
    out[1, 7] = out[7, 1] = -t54
    out[1, 8] = out[8, 1] = t62
    out[1, 9] = out[9, 1] = t94
    out[1, 10] = out[10, 1] = t96
    out[1, 11] = out[11, 1] = 0.0
    out[2, 2] = t99
    out[2, 3] = out[3, 2] = -t109
    out[2, 4] = out[4, 2] = t110
    out[2, 5] = out[5, 2] = 0.0
    out[2, 6] = out[6, 2] = t19
    out[2, 7] = out[7, 2] = t62
    out[2, 8] = out[8, 2] = -t99
    out[2, 9] = out[9, 2] = -t111
    out[2, 10] = out[10, 2] = t112
    out[2, 11] = out[11, 2] = 0.0
    out[3, 3] = -t114 - t116 + t118*t27 + t120 + t121*t26 + t122*t29 + t123*t23 + t124 + t130 + t133
    out[3, 4] = out[4, 3] = (0.05714285714285714)*e_theta_y1*l*t3 + e_theta_y2*t140*t44 - t135 - t137 + t138 + t139 + t146 + t148
    out[3, 5] = out[5, 3] = 0.0
    out[3, 6] = out[6, 3] = t15
    out[3, 7] = out[7, 3] = t110
    out[3, 8] = out[8, 3] = t109
    out[3, 9] = out[9, 3] = (0.014285714285714285)*A*E*e_theta_y1*e_theta_y2*l + (0.004761904761904762)*A*E*e_theta_z1*e_theta_z2*l - l*t100 - l*t101 - l*t102 - l*t103 - t130 - t149 - t150
    out[3, 10] = out[10, 3] = t152
    out[3, 11] = out[11, 3] = 0.0
    out[4, 4] = t118*t23 + t121*t29 + t122*t26 + t123*t27 - t154 - t156 + t157 + t159 + t165 + t166
    out[4, 5] = out[5, 4] = 0.0
    out[4, 6] = out[6, 4] = t18
    out[4, 7] = out[7, 4] = -t91
    out[4, 8] = out[8, 4] = t75
    out[4, 9] = out[9, 4] = t152
    out[4, 10] = out[10, 4] = (0.004761904761904762)*A*E*e_theta_y1*e_theta_y2*l + (0.014285714285714285)*A*E*e_theta_z1*e_theta_z2*l - l*t77 - l*t79 - l*t80 - l*t81 - t149 - t165 - t167
    out[4, 11] = out[11, 4] = 0.0
    out[5, 5] = 0.0
    out[5, 6] = out[6, 5] = 0.0
    out[5, 7] = out[7, 5] = 0.0
    out[5, 8] = out[8, 5] = 0.0
    out[5, 9] = out[9, 5] = 0.0
    out[5, 10] = out[10, 5] = 0.0
    out[5, 11] = out[11, 5] = 0.0
    out[6, 6] = 0.0
    out[6, 7] = out[7, 6] = t9
    out[6, 8] = out[8, 6] = t11
    out[6, 9] = out[9, 6] = -t21
    out[6, 10] = out[10, 6] = -t22
    out[6, 11] = out[11, 6] = 0.0
    out[7, 7] = t54
    out[7, 8] = out[8, 7] = t63
    out[7, 9] = out[9, 7] = t112
    out[7, 10] = out[10, 7] = -t96
    out[7, 11] = out[11, 7] = 0.0
    out[8, 8] = t99
    out[8, 9] = out[9, 8] = t111
    out[8, 10] = out[10, 8] = t94
    out[8, 11] = out[11, 8] = 0.0
    out[9, 9] = t118*t29 + t121*t23 + t122*t27 + t123*t26 + t126 + t127 - t128 - t129 + t133 + t150
    out[9, 10] = out[10, 9] = e_theta_y1*t140*t3 + (0.05714285714285714)*e_theta_y2*l*t44 + t141 + t143 - t144 - t145 + t148 + t151
    out[9, 11] = out[11, 9] = 0.0
    out[10, 10] = t118*t26 + t121*t27 + t122*t23 + t123*t29 + t160 + t162 - t163 - t164 + t166 + t167
    out[10, 11] = out[11, 10] = 0.0
    out[11, 11] = 0.0
