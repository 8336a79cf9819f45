"""Linear subsystems of the assembled string that the laws and analyses above read: the
torsional DOFs alone (stability maps, controller tuning) and the top element's torsional
stiffness (the string torque a top drive feels)."""

from __future__ import annotations

import numpy as np

from dsfem.generated import PROP_NAMES

PROP_LENGTH = PROP_NAMES.index("l")
PROP_POLAR_MOMENT = PROP_NAMES.index("J")
PROP_SHEAR_MODULUS = PROP_NAMES.index("G")


def torsional_subsystem(model):
    """(M, K, C, bit index, top index) restricted to the torsional DOFs; top index −1 for the
    constant-speed table (top twist held), else the top drive's DOF (M includes J_td)."""
    idx = np.nonzero(model.dof_family == "torsional")[0]
    bit = int(np.nonzero(idx == model.bit_torsion_dof)[0][0])
    top = int(np.nonzero(idx == model.top_torsion_dof)[0][0]) if model.has_top_drive else -1
    if model.config.damping.modal_ratio > 0:  # modal damping couples all DOFs: dense
        sub = np.ix_(idx, idx)
        return model.mass[sub], model.stiffness[sub], model.damping[sub], bit, top

    def block(band):  # sparse slicing: the full matrices of a large mesh need not fit in memory
        return model.sparse(band)[idx][:, idx].toarray()

    return (block(model.mass_band), block(model.stiffness_band), block(model.damping_band),
            bit, top)


def string_torque_coefficient(model) -> float:
    """GJ/l of the top element: T_string = GJ/l (φ_top − φ_2)."""
    p = model.mesh.props[0]
    return float(p[PROP_SHEAR_MODULUS] * p[PROP_POLAR_MOMENT] / p[PROP_LENGTH])
