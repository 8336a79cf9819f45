# GENERATED FILE - DO NOT EDIT. Regenerate with `make derive`.
# derivation: derive/symbolic.py, derive/kernels.py
# template:   derive/templates/kernels.py.j2
# inputs sha256: a32638cbe081374dc7a2cda0acf9f50361ac8e74125bcadaf55b1fc1ca6a6db9
# sympy 1.14.0; 124 operations in 10 kernels
"""Constant element matrices and load vectors of the rotating 3D drill-string element.

Kernel contract: inputs are flat float64 arrays; `props` is ordered as PROP_NAMES, `e` and `ed`
are the 12 local coordinates (and rates) ordered as DOF_NAMES. Each kernel writes every entry of
the caller-owned `out` and allocates nothing.
"""

from numba import njit

PROP_NAMES = ('l', 'rho', 'A', 'I', 'J', 'E', 'G', 'P1', 'P2', 'c_axial', 'c_lateral', 'c_torsional')
DOF_NAMES = ('u1', 'v1', 'w1', 'theta_y1', 'theta_z1', 'phi1', 'u2', 'v2', 'w2', 'theta_y2', 'theta_z2', 'phi2')
#: the constant element matrices, in the order of the stack linear_matrices fills (and
#: dsfem.model.assembly.assemble_linear returns)
LINEAR_MATRICES = ('mass_translational', 'mass_rotary', 'mass_torsional', 'gyroscopic', 'stiffness_elastic', 'stiffness_geometric', 'damping_viscous')

#: (row, column) of the entries of mass_translational that are not identically zero, row-major
MASS_TRANSLATIONAL_NONZERO = ((0, 0), (0, 6), (1, 1), (1, 4), (1, 7), (1, 10), (2, 2), (2, 3), (2, 8), (2, 9), (3, 2), (3, 3), (3, 8), (3, 9), (4, 1), (4, 4), (4, 7), (4, 10), (6, 0), (6, 6), (7, 1), (7, 4), (7, 7), (7, 10), (8, 2), (8, 3), (8, 8), (8, 9), (9, 2), (9, 3), (9, 8), (9, 9), (10, 1), (10, 4), (10, 7), (10, 10))


@njit(cache=True)
def mass_translational(props, out):
    """Translational consistent mass Mt (docs/theory/energies.md).

    out: (12, 12); 21 operations after CSE.
    """
    A = props[2]
    l = props[0]
    rho = props[1]
    t0 = A*rho
    t1 = l*t0
    t2 = (0.3333333333333333)*t1
    t3 = (0.37142857142857144)*t1
    t4 = (l*l)*t0
    t5 = (0.05238095238095238)*t4
    t6 = (0.12857142857142856)*t1
    t7 = (0.030952380952380953)*t4
    t8 = -t7
    t9 = -t5
    t10 = (l*l*l)*t0
    t11 = (0.009523809523809525)*t10
    t12 = -0.007142857142857143*t10
    out[0, 0] = t2
    out[0, 1] = out[1, 0] = 0.0
    out[0, 2] = out[2, 0] = 0.0
    out[0, 3] = out[3, 0] = 0.0
    out[0, 4] = out[4, 0] = 0.0
    out[0, 5] = out[5, 0] = 0.0
    out[0, 6] = out[6, 0] = (0.16666666666666666)*t1
    out[0, 7] = out[7, 0] = 0.0
    out[0, 8] = out[8, 0] = 0.0
    out[0, 9] = out[9, 0] = 0.0
    out[0, 10] = out[10, 0] = 0.0
    out[0, 11] = out[11, 0] = 0.0
    out[1, 1] = t3
    out[1, 2] = out[2, 1] = 0.0
    out[1, 3] = out[3, 1] = 0.0
    out[1, 4] = out[4, 1] = t5
    out[1, 5] = out[5, 1] = 0.0
    out[1, 6] = out[6, 1] = 0.0
    out[1, 7] = out[7, 1] = t6
    out[1, 8] = out[8, 1] = 0.0
    out[1, 9] = out[9, 1] = 0.0
    out[1, 10] = out[10, 1] = t8
    out[1, 11] = out[11, 1] = 0.0
    out[2, 2] = t3
    out[2, 3] = out[3, 2] = t9
    out[2, 4] = out[4, 2] = 0.0
    out[2, 5] = out[5, 2] = 0.0
    out[2, 6] = out[6, 2] = 0.0
    out[2, 7] = out[7, 2] = 0.0
    out[2, 8] = out[8, 2] = t6
    out[2, 9] = out[9, 2] = t7
    out[2, 10] = out[10, 2] = 0.0
    out[2, 11] = out[11, 2] = 0.0
    out[3, 3] = t11
    out[3, 4] = out[4, 3] = 0.0
    out[3, 5] = out[5, 3] = 0.0
    out[3, 6] = out[6, 3] = 0.0
    out[3, 7] = out[7, 3] = 0.0
    out[3, 8] = out[8, 3] = t8
    out[3, 9] = out[9, 3] = t12
    out[3, 10] = out[10, 3] = 0.0
    out[3, 11] = out[11, 3] = 0.0
    out[4, 4] = t11
    out[4, 5] = out[5, 4] = 0.0
    out[4, 6] = out[6, 4] = 0.0
    out[4, 7] = out[7, 4] = t7
    out[4, 8] = out[8, 4] = 0.0
    out[4, 9] = out[9, 4] = 0.0
    out[4, 10] = out[10, 4] = t12
    out[4, 11] = out[11, 4] = 0.0
    out[5, 5] = 0.0
    out[5, 6] = out[6, 5] = 0.0
    out[5, 7] = out[7, 5] = 0.0
    out[5, 8] = out[8, 5] = 0.0
    out[5, 9] = out[9, 5] = 0.0
    out[5, 10] = out[10, 5] = 0.0
    out[5, 11] = out[11, 5] = 0.0
    out[6, 6] = t2
    out[6, 7] = out[7, 6] = 0.0
    out[6, 8] = out[8, 6] = 0.0
    out[6, 9] = out[9, 6] = 0.0
    out[6, 10] = out[10, 6] = 0.0
    out[6, 11] = out[11, 6] = 0.0
    out[7, 7] = t3
    out[7, 8] = out[8, 7] = 0.0
    out[7, 9] = out[9, 7] = 0.0
    out[7, 10] = out[10, 7] = t9
    out[7, 11] = out[11, 7] = 0.0
    out[8, 8] = t3
    out[8, 9] = out[9, 8] = t5
    out[8, 10] = out[10, 8] = 0.0
    out[8, 11] = out[11, 8] = 0.0
    out[9, 9] = t11
    out[9, 10] = out[10, 9] = 0.0
    out[9, 11] = out[11, 9] = 0.0
    out[10, 10] = t11
    out[10, 11] = out[11, 10] = 0.0
    out[11, 11] = 0.0

#: (row, column) of the entries of mass_rotary that are not identically zero, row-major
MASS_ROTARY_NONZERO = ((1, 1), (1, 4), (1, 7), (1, 10), (2, 2), (2, 3), (2, 8), (2, 9), (3, 2), (3, 3), (3, 8), (3, 9), (4, 1), (4, 4), (4, 7), (4, 10), (7, 1), (7, 4), (7, 7), (7, 10), (8, 2), (8, 3), (8, 8), (8, 9), (9, 2), (9, 3), (9, 8), (9, 9), (10, 1), (10, 4), (10, 7), (10, 10))


@njit(cache=True)
def mass_rotary(props, out):
    """Rotary-inertia mass Mr from ½ρI(θ̇y²+θ̇z²).

    out: (12, 12); 12 operations after CSE.
    """
    I = props[3]
    l = props[0]
    rho = props[1]
    t0 = I*rho
    t1 = (1.2)*t0/l
    t2 = (0.1)*t0
    t3 = -t1
    t4 = -t2
    t5 = l*t0
    t6 = (0.13333333333333333)*t5
    t7 = -0.03333333333333333*t5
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
    out[1, 1] = t1
    out[1, 2] = out[2, 1] = 0.0
    out[1, 3] = out[3, 1] = 0.0
    out[1, 4] = out[4, 1] = t2
    out[1, 5] = out[5, 1] = 0.0
    out[1, 6] = out[6, 1] = 0.0
    out[1, 7] = out[7, 1] = t3
    out[1, 8] = out[8, 1] = 0.0
    out[1, 9] = out[9, 1] = 0.0
    out[1, 10] = out[10, 1] = t2
    out[1, 11] = out[11, 1] = 0.0
    out[2, 2] = t1
    out[2, 3] = out[3, 2] = t4
    out[2, 4] = out[4, 2] = 0.0
    out[2, 5] = out[5, 2] = 0.0
    out[2, 6] = out[6, 2] = 0.0
    out[2, 7] = out[7, 2] = 0.0
    out[2, 8] = out[8, 2] = t3
    out[2, 9] = out[9, 2] = t4
    out[2, 10] = out[10, 2] = 0.0
    out[2, 11] = out[11, 2] = 0.0
    out[3, 3] = t6
    out[3, 4] = out[4, 3] = 0.0
    out[3, 5] = out[5, 3] = 0.0
    out[3, 6] = out[6, 3] = 0.0
    out[3, 7] = out[7, 3] = 0.0
    out[3, 8] = out[8, 3] = t2
    out[3, 9] = out[9, 3] = t7
    out[3, 10] = out[10, 3] = 0.0
    out[3, 11] = out[11, 3] = 0.0
    out[4, 4] = t6
    out[4, 5] = out[5, 4] = 0.0
    out[4, 6] = out[6, 4] = 0.0
    out[4, 7] = out[7, 4] = t4
    out[4, 8] = out[8, 4] = 0.0
    out[4, 9] = out[9, 4] = 0.0
    out[4, 10] = out[10, 4] = t7
    out[4, 11] = out[11, 4] = 0.0
    out[5, 5] = 0.0
    out[5, 6] = out[6, 5] = 0.0
    out[5, 7] = out[7, 5] = 0.0
    out[5, 8] = out[8, 5] = 0.0
    out[5, 9] = out[9, 5] = 0.0
    out[5, 10] = out[10, 5] = 0.0
    out[5, 11] = out[11, 5] = 0.0
    out[6, 6] = 0.0
    out[6, 7] = out[7, 6] = 0.0
    out[6, 8] = out[8, 6] = 0.0
    out[6, 9] = out[9, 6] = 0.0
    out[6, 10] = out[10, 6] = 0.0
    out[6, 11] = out[11, 6] = 0.0
    out[7, 7] = t1
    out[7, 8] = out[8, 7] = 0.0
    out[7, 9] = out[9, 7] = 0.0
    out[7, 10] = out[10, 7] = t4
    out[7, 11] = out[11, 7] = 0.0
    out[8, 8] = t1
    out[8, 9] = out[9, 8] = t2
    out[8, 10] = out[10, 8] = 0.0
    out[8, 11] = out[11, 8] = 0.0
    out[9, 9] = t6
    out[9, 10] = out[10, 9] = 0.0
    out[9, 11] = out[11, 9] = 0.0
    out[10, 10] = t6
    out[10, 11] = out[11, 10] = 0.0
    out[11, 11] = 0.0

#: (row, column) of the entries of mass_torsional that are not identically zero, row-major
MASS_TORSIONAL_NONZERO = ((5, 5), (5, 11), (11, 5), (11, 11))


@njit(cache=True)
def mass_torsional(props, out):
    """Torsional mass Mφ from ½ρJφ̇².

    out: (12, 12); 4 operations after CSE.
    """
    J = props[4]
    l = props[0]
    rho = props[1]
    t0 = J*l*rho
    t1 = (0.3333333333333333)*t0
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
    out[1, 5] = out[5, 1] = 0.0
    out[1, 6] = out[6, 1] = 0.0
    out[1, 7] = out[7, 1] = 0.0
    out[1, 8] = out[8, 1] = 0.0
    out[1, 9] = out[9, 1] = 0.0
    out[1, 10] = out[10, 1] = 0.0
    out[1, 11] = out[11, 1] = 0.0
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
    out[4, 5] = out[5, 4] = 0.0
    out[4, 6] = out[6, 4] = 0.0
    out[4, 7] = out[7, 4] = 0.0
    out[4, 8] = out[8, 4] = 0.0
    out[4, 9] = out[9, 4] = 0.0
    out[4, 10] = out[10, 4] = 0.0
    out[4, 11] = out[11, 4] = 0.0
    out[5, 5] = t1
    out[5, 6] = out[6, 5] = 0.0
    out[5, 7] = out[7, 5] = 0.0
    out[5, 8] = out[8, 5] = 0.0
    out[5, 9] = out[9, 5] = 0.0
    out[5, 10] = out[10, 5] = 0.0
    out[5, 11] = out[11, 5] = (0.16666666666666666)*t0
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
    out[7, 11] = out[11, 7] = 0.0
    out[8, 8] = 0.0
    out[8, 9] = out[9, 8] = 0.0
    out[8, 10] = out[10, 8] = 0.0
    out[8, 11] = out[11, 8] = 0.0
    out[9, 9] = 0.0
    out[9, 10] = out[10, 9] = 0.0
    out[9, 11] = out[11, 9] = 0.0
    out[10, 10] = 0.0
    out[10, 11] = out[11, 10] = 0.0
    out[11, 11] = t1

#: (row, column) of the entries of gyroscopic that are not identically zero, row-major
GYROSCOPIC_NONZERO = ((1, 2), (1, 3), (1, 8), (1, 9), (2, 1), (2, 4), (2, 7), (2, 10), (3, 1), (3, 4), (3, 7), (3, 10), (4, 2), (4, 3), (4, 8), (4, 9), (7, 2), (7, 3), (7, 8), (7, 9), (8, 1), (8, 4), (8, 7), (8, 10), (9, 1), (9, 4), (9, 7), (9, 10), (10, 2), (10, 3), (10, 8), (10, 9))


@njit(cache=True)
def gyroscopic(props, out):
    """Gyroscopic matrix per unit Ω (skew), from −ρJΩθyθ̇z.

    out: (12, 12); 13 operations after CSE.
    """
    J = props[4]
    l = props[0]
    rho = props[1]
    t0 = J*rho
    t1 = (1.2)*t0/l
    t2 = (0.1)*t0
    t3 = -t2
    t4 = -t1
    t5 = l*t0
    t6 = (0.13333333333333333)*t5
    t7 = (0.03333333333333333)*t5
    t8 = -t7
    t9 = -t6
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
    out[1, 2] = t1
    out[1, 3] = t3
    out[1, 4] = 0.0
    out[1, 5] = 0.0
    out[1, 6] = 0.0
    out[1, 7] = 0.0
    out[1, 8] = t4
    out[1, 9] = t3
    out[1, 10] = 0.0
    out[1, 11] = 0.0
    out[2, 0] = 0.0
    out[2, 1] = t4
    out[2, 2] = 0.0
    out[2, 3] = 0.0
    out[2, 4] = t3
    out[2, 5] = 0.0
    out[2, 6] = 0.0
    out[2, 7] = t1
    out[2, 8] = 0.0
    out[2, 9] = 0.0
    out[2, 10] = t3
    out[2, 11] = 0.0
    out[3, 0] = 0.0
    out[3, 1] = t2
    out[3, 2] = 0.0
    out[3, 3] = 0.0
    out[3, 4] = t6
    out[3, 5] = 0.0
    out[3, 6] = 0.0
    out[3, 7] = t3
    out[3, 8] = 0.0
    out[3, 9] = 0.0
    out[3, 10] = t8
    out[3, 11] = 0.0
    out[4, 0] = 0.0
    out[4, 1] = 0.0
    out[4, 2] = t2
    out[4, 3] = t9
    out[4, 4] = 0.0
    out[4, 5] = 0.0
    out[4, 6] = 0.0
    out[4, 7] = 0.0
    out[4, 8] = t3
    out[4, 9] = t7
    out[4, 10] = 0.0
    out[4, 11] = 0.0
    out[5, 0] = 0.0
    out[5, 1] = 0.0
    out[5, 2] = 0.0
    out[5, 3] = 0.0
    out[5, 4] = 0.0
    out[5, 5] = 0.0
    out[5, 6] = 0.0
    out[5, 7] = 0.0
    out[5, 8] = 0.0
    out[5, 9] = 0.0
    out[5, 10] = 0.0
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
    out[7, 3] = t2
    out[7, 4] = 0.0
    out[7, 5] = 0.0
    out[7, 6] = 0.0
    out[7, 7] = 0.0
    out[7, 8] = t1
    out[7, 9] = t2
    out[7, 10] = 0.0
    out[7, 11] = 0.0
    out[8, 0] = 0.0
    out[8, 1] = t1
    out[8, 2] = 0.0
    out[8, 3] = 0.0
    out[8, 4] = t2
    out[8, 5] = 0.0
    out[8, 6] = 0.0
    out[8, 7] = t4
    out[8, 8] = 0.0
    out[8, 9] = 0.0
    out[8, 10] = t2
    out[8, 11] = 0.0
    out[9, 0] = 0.0
    out[9, 1] = t2
    out[9, 2] = 0.0
    out[9, 3] = 0.0
    out[9, 4] = t8
    out[9, 5] = 0.0
    out[9, 6] = 0.0
    out[9, 7] = t3
    out[9, 8] = 0.0
    out[9, 9] = 0.0
    out[9, 10] = t6
    out[9, 11] = 0.0
    out[10, 0] = 0.0
    out[10, 1] = 0.0
    out[10, 2] = t2
    out[10, 3] = t7
    out[10, 4] = 0.0
    out[10, 5] = 0.0
    out[10, 6] = 0.0
    out[10, 7] = 0.0
    out[10, 8] = t3
    out[10, 9] = t9
    out[10, 10] = 0.0
    out[10, 11] = 0.0
    out[11, 0] = 0.0
    out[11, 1] = 0.0
    out[11, 2] = 0.0
    out[11, 3] = 0.0
    out[11, 4] = 0.0
    out[11, 5] = 0.0
    out[11, 6] = 0.0
    out[11, 7] = 0.0
    out[11, 8] = 0.0
    out[11, 9] = 0.0
    out[11, 10] = 0.0
    out[11, 11] = 0.0

#: (row, column) of the entries of stiffness_elastic that are not identically zero, row-major
STIFFNESS_ELASTIC_NONZERO = ((0, 0), (0, 6), (1, 1), (1, 4), (1, 7), (1, 10), (2, 2), (2, 3), (2, 8), (2, 9), (3, 2), (3, 3), (3, 8), (3, 9), (4, 1), (4, 4), (4, 7), (4, 10), (5, 5), (5, 11), (6, 0), (6, 6), (7, 1), (7, 4), (7, 7), (7, 10), (8, 2), (8, 3), (8, 8), (8, 9), (9, 2), (9, 3), (9, 8), (9, 9), (10, 1), (10, 4), (10, 7), (10, 10), (11, 5), (11, 11))


@njit(cache=True)
def stiffness_elastic(props, out):
    """Elastic stiffness: axial, both bending planes, torsion.

    out: (12, 12); 19 operations after CSE.
    """
    A = props[2]
    E = props[5]
    G = props[6]
    I = props[3]
    J = props[4]
    l = props[0]
    t0 = (1.0/(l))
    t1 = E*t0
    t2 = A*t1
    t3 = E*I
    t4 = 12.0*t3/(l*l*l)
    t5 = 6.0*t3/(l*l)
    t6 = -t4
    t7 = -t5
    t8 = I*t1
    t9 = 4.0*t8
    t10 = 2.0*t8
    t11 = G*J*t0
    out[0, 0] = t2
    out[0, 1] = out[1, 0] = 0.0
    out[0, 2] = out[2, 0] = 0.0
    out[0, 3] = out[3, 0] = 0.0
    out[0, 4] = out[4, 0] = 0.0
    out[0, 5] = out[5, 0] = 0.0
    out[0, 6] = out[6, 0] = -t2
    out[0, 7] = out[7, 0] = 0.0
    out[0, 8] = out[8, 0] = 0.0
    out[0, 9] = out[9, 0] = 0.0
    out[0, 10] = out[10, 0] = 0.0
    out[0, 11] = out[11, 0] = 0.0
    out[1, 1] = t4
    out[1, 2] = out[2, 1] = 0.0
    out[1, 3] = out[3, 1] = 0.0
    out[1, 4] = out[4, 1] = t5
    out[1, 5] = out[5, 1] = 0.0
    out[1, 6] = out[6, 1] = 0.0
    out[1, 7] = out[7, 1] = t6
    out[1, 8] = out[8, 1] = 0.0
    out[1, 9] = out[9, 1] = 0.0
    out[1, 10] = out[10, 1] = t5
    out[1, 11] = out[11, 1] = 0.0
    out[2, 2] = t4
    out[2, 3] = out[3, 2] = t7
    out[2, 4] = out[4, 2] = 0.0
    out[2, 5] = out[5, 2] = 0.0
    out[2, 6] = out[6, 2] = 0.0
    out[2, 7] = out[7, 2] = 0.0
    out[2, 8] = out[8, 2] = t6
    out[2, 9] = out[9, 2] = t7
    out[2, 10] = out[10, 2] = 0.0
    out[2, 11] = out[11, 2] = 0.0
    out[3, 3] = t9
    out[3, 4] = out[4, 3] = 0.0
    out[3, 5] = out[5, 3] = 0.0
    out[3, 6] = out[6, 3] = 0.0
    out[3, 7] = out[7, 3] = 0.0
    out[3, 8] = out[8, 3] = t5
    out[3, 9] = out[9, 3] = t10
    out[3, 10] = out[10, 3] = 0.0
    out[3, 11] = out[11, 3] = 0.0
    out[4, 4] = t9
    out[4, 5] = out[5, 4] = 0.0
    out[4, 6] = out[6, 4] = 0.0
    out[4, 7] = out[7, 4] = t7
    out[4, 8] = out[8, 4] = 0.0
    out[4, 9] = out[9, 4] = 0.0
    out[4, 10] = out[10, 4] = t10
    out[4, 11] = out[11, 4] = 0.0
    out[5, 5] = t11
    out[5, 6] = out[6, 5] = 0.0
    out[5, 7] = out[7, 5] = 0.0
    out[5, 8] = out[8, 5] = 0.0
    out[5, 9] = out[9, 5] = 0.0
    out[5, 10] = out[10, 5] = 0.0
    out[5, 11] = out[11, 5] = -t11
    out[6, 6] = t2
    out[6, 7] = out[7, 6] = 0.0
    out[6, 8] = out[8, 6] = 0.0
    out[6, 9] = out[9, 6] = 0.0
    out[6, 10] = out[10, 6] = 0.0
    out[6, 11] = out[11, 6] = 0.0
    out[7, 7] = t4
    out[7, 8] = out[8, 7] = 0.0
    out[7, 9] = out[9, 7] = 0.0
    out[7, 10] = out[10, 7] = t7
    out[7, 11] = out[11, 7] = 0.0
    out[8, 8] = t4
    out[8, 9] = out[9, 8] = t5
    out[8, 10] = out[10, 8] = 0.0
    out[8, 11] = out[11, 8] = 0.0
    out[9, 9] = t9
    out[9, 10] = out[10, 9] = 0.0
    out[9, 11] = out[11, 9] = 0.0
    out[10, 10] = t9
    out[10, 11] = out[11, 10] = 0.0
    out[11, 11] = t11

#: (row, column) of the entries of stiffness_geometric that are not identically zero, row-major
STIFFNESS_GEOMETRIC_NONZERO = ((1, 1), (1, 4), (1, 7), (1, 10), (2, 2), (2, 3), (2, 8), (2, 9), (3, 2), (3, 3), (3, 8), (3, 9), (4, 1), (4, 4), (4, 7), (4, 10), (7, 1), (7, 4), (7, 7), (7, 10), (8, 2), (8, 3), (8, 8), (8, 9), (9, 2), (9, 3), (9, 8), (9, 9), (10, 1), (10, 4), (10, 7), (10, 10))


@njit(cache=True)
def stiffness_geometric(props, out):
    """Geometric (gravity/WOB prestress) stiffness for tension P1 -> P2 linear along the element.

    out: (12, 12); 22 operations after CSE.
    """
    P1 = props[7]
    P2 = props[8]
    l = props[0]
    t0 = (0.6)/l
    t1 = P1*t0 + P2*t0
    t2 = (0.1)*P2
    t3 = -t1
    t4 = (0.1)*P1
    t5 = -t2
    t6 = -t4
    t7 = P2*l
    t8 = l*t4 + (0.03333333333333333)*t7
    t9 = P1*l
    t10 = -0.016666666666666666*t7 - 0.016666666666666666*t9
    t11 = l*t2 + (0.03333333333333333)*t9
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
    out[1, 1] = t1
    out[1, 2] = out[2, 1] = 0.0
    out[1, 3] = out[3, 1] = 0.0
    out[1, 4] = out[4, 1] = t2
    out[1, 5] = out[5, 1] = 0.0
    out[1, 6] = out[6, 1] = 0.0
    out[1, 7] = out[7, 1] = t3
    out[1, 8] = out[8, 1] = 0.0
    out[1, 9] = out[9, 1] = 0.0
    out[1, 10] = out[10, 1] = t4
    out[1, 11] = out[11, 1] = 0.0
    out[2, 2] = t1
    out[2, 3] = out[3, 2] = t5
    out[2, 4] = out[4, 2] = 0.0
    out[2, 5] = out[5, 2] = 0.0
    out[2, 6] = out[6, 2] = 0.0
    out[2, 7] = out[7, 2] = 0.0
    out[2, 8] = out[8, 2] = t3
    out[2, 9] = out[9, 2] = t6
    out[2, 10] = out[10, 2] = 0.0
    out[2, 11] = out[11, 2] = 0.0
    out[3, 3] = t8
    out[3, 4] = out[4, 3] = 0.0
    out[3, 5] = out[5, 3] = 0.0
    out[3, 6] = out[6, 3] = 0.0
    out[3, 7] = out[7, 3] = 0.0
    out[3, 8] = out[8, 3] = t2
    out[3, 9] = out[9, 3] = t10
    out[3, 10] = out[10, 3] = 0.0
    out[3, 11] = out[11, 3] = 0.0
    out[4, 4] = t8
    out[4, 5] = out[5, 4] = 0.0
    out[4, 6] = out[6, 4] = 0.0
    out[4, 7] = out[7, 4] = t5
    out[4, 8] = out[8, 4] = 0.0
    out[4, 9] = out[9, 4] = 0.0
    out[4, 10] = out[10, 4] = t10
    out[4, 11] = out[11, 4] = 0.0
    out[5, 5] = 0.0
    out[5, 6] = out[6, 5] = 0.0
    out[5, 7] = out[7, 5] = 0.0
    out[5, 8] = out[8, 5] = 0.0
    out[5, 9] = out[9, 5] = 0.0
    out[5, 10] = out[10, 5] = 0.0
    out[5, 11] = out[11, 5] = 0.0
    out[6, 6] = 0.0
    out[6, 7] = out[7, 6] = 0.0
    out[6, 8] = out[8, 6] = 0.0
    out[6, 9] = out[9, 6] = 0.0
    out[6, 10] = out[10, 6] = 0.0
    out[6, 11] = out[11, 6] = 0.0
    out[7, 7] = t1
    out[7, 8] = out[8, 7] = 0.0
    out[7, 9] = out[9, 7] = 0.0
    out[7, 10] = out[10, 7] = t6
    out[7, 11] = out[11, 7] = 0.0
    out[8, 8] = t1
    out[8, 9] = out[9, 8] = t4
    out[8, 10] = out[10, 8] = 0.0
    out[8, 11] = out[11, 8] = 0.0
    out[9, 9] = t11
    out[9, 10] = out[10, 9] = 0.0
    out[9, 11] = out[11, 9] = 0.0
    out[10, 10] = t11
    out[10, 11] = out[11, 10] = 0.0
    out[11, 11] = 0.0

#: (row, column) of the entries of damping_viscous that are not identically zero, row-major
DAMPING_VISCOUS_NONZERO = ((0, 0), (0, 6), (1, 1), (1, 4), (1, 7), (1, 10), (2, 2), (2, 3), (2, 8), (2, 9), (3, 2), (3, 3), (3, 8), (3, 9), (4, 1), (4, 4), (4, 7), (4, 10), (5, 5), (5, 11), (6, 0), (6, 6), (7, 1), (7, 4), (7, 7), (7, 10), (8, 2), (8, 3), (8, 8), (8, 9), (9, 2), (9, 3), (9, 8), (9, 9), (10, 1), (10, 4), (10, 7), (10, 10), (11, 5), (11, 11))


@njit(cache=True)
def damping_viscous(props, out):
    """Viscous mud damping: c_axial, c_lateral, c_torsional per unit length.

    out: (12, 12); 24 operations after CSE.
    """
    c_axial = props[9]
    c_lateral = props[10]
    c_torsional = props[11]
    l = props[0]
    t0 = c_axial*l
    t1 = (0.3333333333333333)*t0
    t2 = c_lateral*l
    t3 = (0.37142857142857144)*t2
    t4 = c_lateral*(l*l)
    t5 = (0.05238095238095238)*t4
    t6 = (0.12857142857142856)*t2
    t7 = (0.030952380952380953)*t4
    t8 = -t7
    t9 = -t5
    t10 = c_lateral*(l*l*l)
    t11 = (0.009523809523809525)*t10
    t12 = -0.007142857142857143*t10
    t13 = c_torsional*l
    t14 = (0.3333333333333333)*t13
    out[0, 0] = t1
    out[0, 1] = out[1, 0] = 0.0
    out[0, 2] = out[2, 0] = 0.0
    out[0, 3] = out[3, 0] = 0.0
    out[0, 4] = out[4, 0] = 0.0
    out[0, 5] = out[5, 0] = 0.0
    out[0, 6] = out[6, 0] = (0.16666666666666666)*t0
    out[0, 7] = out[7, 0] = 0.0
    out[0, 8] = out[8, 0] = 0.0
    out[0, 9] = out[9, 0] = 0.0
    out[0, 10] = out[10, 0] = 0.0
    out[0, 11] = out[11, 0] = 0.0
    out[1, 1] = t3
    out[1, 2] = out[2, 1] = 0.0
    out[1, 3] = out[3, 1] = 0.0
    out[1, 4] = out[4, 1] = t5
    out[1, 5] = out[5, 1] = 0.0
    out[1, 6] = out[6, 1] = 0.0
    out[1, 7] = out[7, 1] = t6
    out[1, 8] = out[8, 1] = 0.0
    out[1, 9] = out[9, 1] = 0.0
    out[1, 10] = out[10, 1] = t8
    out[1, 11] = out[11, 1] = 0.0
    out[2, 2] = t3
    out[2, 3] = out[3, 2] = t9
    out[2, 4] = out[4, 2] = 0.0
    out[2, 5] = out[5, 2] = 0.0
    out[2, 6] = out[6, 2] = 0.0
    out[2, 7] = out[7, 2] = 0.0
    out[2, 8] = out[8, 2] = t6
    out[2, 9] = out[9, 2] = t7
    out[2, 10] = out[10, 2] = 0.0
    out[2, 11] = out[11, 2] = 0.0
    out[3, 3] = t11
    out[3, 4] = out[4, 3] = 0.0
    out[3, 5] = out[5, 3] = 0.0
    out[3, 6] = out[6, 3] = 0.0
    out[3, 7] = out[7, 3] = 0.0
    out[3, 8] = out[8, 3] = t8
    out[3, 9] = out[9, 3] = t12
    out[3, 10] = out[10, 3] = 0.0
    out[3, 11] = out[11, 3] = 0.0
    out[4, 4] = t11
    out[4, 5] = out[5, 4] = 0.0
    out[4, 6] = out[6, 4] = 0.0
    out[4, 7] = out[7, 4] = t7
    out[4, 8] = out[8, 4] = 0.0
    out[4, 9] = out[9, 4] = 0.0
    out[4, 10] = out[10, 4] = t12
    out[4, 11] = out[11, 4] = 0.0
    out[5, 5] = t14
    out[5, 6] = out[6, 5] = 0.0
    out[5, 7] = out[7, 5] = 0.0
    out[5, 8] = out[8, 5] = 0.0
    out[5, 9] = out[9, 5] = 0.0
    out[5, 10] = out[10, 5] = 0.0
    out[5, 11] = out[11, 5] = (0.16666666666666666)*t13
    out[6, 6] = t1
    out[6, 7] = out[7, 6] = 0.0
    out[6, 8] = out[8, 6] = 0.0
    out[6, 9] = out[9, 6] = 0.0
    out[6, 10] = out[10, 6] = 0.0
    out[6, 11] = out[11, 6] = 0.0
    out[7, 7] = t3
    out[7, 8] = out[8, 7] = 0.0
    out[7, 9] = out[9, 7] = 0.0
    out[7, 10] = out[10, 7] = t9
    out[7, 11] = out[11, 7] = 0.0
    out[8, 8] = t3
    out[8, 9] = out[9, 8] = t5
    out[8, 10] = out[10, 8] = 0.0
    out[8, 11] = out[11, 8] = 0.0
    out[9, 9] = t11
    out[9, 10] = out[10, 9] = 0.0
    out[9, 11] = out[11, 9] = 0.0
    out[10, 10] = t11
    out[10, 11] = out[11, 10] = 0.0
    out[11, 11] = t14


@njit(cache=True)
def axial_load_unit(props, out):
    """Consistent nodal load of a unit axial load per unit length.

    out: (12,); 1 operations after CSE.
    """
    l = props[0]
    t0 = (0.5)*l
    out[0] = t0
    out[1] = 0.0
    out[2] = 0.0
    out[3] = 0.0
    out[4] = 0.0
    out[5] = 0.0
    out[6] = t0
    out[7] = 0.0
    out[8] = 0.0
    out[9] = 0.0
    out[10] = 0.0
    out[11] = 0.0


@njit(cache=True)
def prestress_force(props, out):
    """Internal force of the static tension, δ∫Pũ′dx.

    out: (12,); 4 operations after CSE.
    """
    P1 = props[7]
    P2 = props[8]
    t0 = (0.5)*P1 + (0.5)*P2
    out[0] = -t0
    out[1] = 0.0
    out[2] = 0.0
    out[3] = 0.0
    out[4] = 0.0
    out[5] = 0.0
    out[6] = t0
    out[7] = 0.0
    out[8] = 0.0
    out[9] = 0.0
    out[10] = 0.0
    out[11] = 0.0


@njit(cache=True)
def lateral_load_unit(props, out):
    """Consistent nodal load of a unit lateral load per unit length along v (low side).

    out: (12,); 4 operations after CSE.
    """
    l = props[0]
    t0 = (0.5)*l
    t1 = (0.08333333333333333)*(l*l)
    out[0] = 0.0
    out[1] = t0
    out[2] = 0.0
    out[3] = 0.0
    out[4] = t1
    out[5] = 0.0
    out[6] = 0.0
    out[7] = t0
    out[8] = 0.0
    out[9] = 0.0
    out[10] = -t1
    out[11] = 0.0


@njit(cache=True)
def linear_matrices(props, out):
    """Every constant element matrix: out[k] = the matrix LINEAR_MATRICES[k].

    out: (7, 12, 12).
    """
    mass_translational(props, out[0])
    mass_rotary(props, out[1])
    mass_torsional(props, out[2])
    gyroscopic(props, out[3])
    stiffness_elastic(props, out[4])
    stiffness_geometric(props, out[5])
    damping_viscous(props, out[6])
